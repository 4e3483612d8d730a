//! Validation against analytic results: Young–Laplace (seed §4(a), eq. 4.1),
//! the volume change under the Laplace pressure, and the oscillating drop
//! (Rayleigh frequency, the damping of the exact viscous normal mode).
//!
//! The default tests run coarse meshes in seconds and hold the README's
//! figures on the paper's mesh 1 in about a minute (`young_laplace_mesh1`,
//! `oscillating_drop_mesh1`). Each bar is the measured value plus or minus a
//! third of it, so a regression that moves a figure either way fails. The
//! ignored tests check that the errors fall from mesh 1 to 2 to 3:
//!
//! ```text
//! cargo test -p liquid-solver --release --test validation -- --ignored --nocapture young_laplace_meshes_2_and_3
//! cargo test -p liquid-solver --release --test validation -- --ignored --nocapture oscillating_drop_meshes_2_and_3
//! ```
//!
//! (about 16 and 4 minutes on two shared cores; the filter `meshes_2_and_3`
//! runs both).

use interface::scene::Plan;
use liquid_solver::build::compressible_laplace_radius;
use liquid_solver::run::{run, RunOptions, RunReport};
use std::path::{Path, PathBuf};

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

fn run_scene_text(text: &str, name: &str) -> RunReport {
    let mut plan = Plan::from_toml_str(text, name, &scenes_dir()).unwrap();
    plan.output.vtk = false;
    // Removed when the guard drops, after a failed run too.
    let dir = tempfile::Builder::new()
        .prefix(&format!("liquid-solver-validation-{name}-"))
        .tempdir()
        .unwrap();
    run(
        &plan,
        &RunOptions {
            out_dir: dir.path().join("out"),
            progress: false,
        },
    )
    .unwrap()
}

fn figure(r: &RunReport, key: &str) -> f64 {
    r.summary[key]
        .as_f64()
        .unwrap_or_else(|| panic!("summary has no number `{key}`: {}", r.summary))
}

/// The final radius against the compressible Young–Laplace radius of the
/// paper's ellipsoid (5, 7.5, 5 nm; gamma 0.0728 N/m, kappa 2.2 GPa), the
/// analytic root of 3 kappa ln(r0 / R) = 2 gamma / R: R / R_YL - 1. Mass is
/// conserved, so the drop is off it only by the extra compression of its
/// excess pressure, about -(laplace error) 2 gamma / (3 kappa R).
fn radius_error(r: &RunReport) -> f64 {
    let r0 = (5.0e-9f64 * 7.5e-9 * 5.0e-9).cbrt();
    figure(r, "final_radius_m") / compressible_laplace_radius(r0, 0.0728, 2.2e9) - 1.0
}

/// The paper's ellipsoid (5, 7.5, 5 nm) of water on a coarse cube-sphere.
fn coarse_ellipsoid(n: usize, m: usize) -> String {
    format!(
        r#"
name = "coarse-ellipsoid-{n}-{m}"
[liquid]
shape = "ellipsoid"
semi_axes_m = [5.0e-9, 7.5e-9, 5.0e-9]
divisions = [{n}, {m}]
density_kg_per_m3 = 1000.0
viscosity_pa_s = 0.6e-3
bulk_modulus_pa = 2.2e9
[capillarity]
gamma_gl_n_per_m = 0.0728
[time]
dt_s = "auto"
end_time_s = 4.0e-10
safety_factor = 0.8
"#
    )
}

#[test]
fn young_laplace_on_coarse_meshes_converges() {
    let mut errors = Vec::new();
    // (n, m) and the radius error against the compressible Young–Laplace
    // radius when measured: -4.46e-5 and -1.98e-5, the extra compression of
    // the excess pressure; bars: within a third of it.
    for (n, m, measured_r_err) in [(4, 2, -4.46e-5), (6, 3, -1.98e-5)] {
        let r = run_scene_text(&coarse_ellipsoid(n, m), "yl");
        let d = &r.final_diagnostics;
        let gamma = 0.0728;
        let radius = figure(&r, "final_radius_m");
        // At rest: the kinetic energy has decayed by many orders of magnitude.
        assert!(d.kinetic_energy_j < 1e-6 * figure(&r, "initial_energy_j"), "{}", r.summary);
        // The semi-axes have relaxed to a sphere (to the mesh's faceting).
        let [a, _, c] = d.semi_axes_m;
        assert!((a - c) / radius < 0.01, "semi-axes {:?}", d.semi_axes_m);
        // Discrete Young–Laplace balance, exact at equilibrium for the
        // volume-averaged pressure: p V = (2/3) gamma A (virtual work of a dilation).
        let balance = d.mean_pressure_pa * d.volume_m3 / (2.0 / 3.0 * gamma * d.surface_area_m2) - 1.0;
        assert!(balance.abs() < 1e-6, "discrete balance off by {balance:e}");
        // The centre pressure against 2 gamma / R: off by the faceting of the
        // discrete sphere (its isoperimetric excess A / (4 pi R^2) - 1).
        let err = figure(&r, "laplace_error");
        let excess = d.surface_area_m2 / (4.0 * std::f64::consts::PI * radius * radius) - 1.0;
        println!(
            "coarse ellipsoid ({n}, {m}): laplace error {err:+.4e}, faceting excess {excess:.4e}, balance {balance:+.2e}, steps {}",
            figure(&r, "steps")
        );
        assert!(
            (err - excess).abs() < 0.03 * excess,
            "laplace error {err:e} against the faceting excess {excess:e}"
        );
        // Volume: the analytic compression, off by the measured excess pressure.
        let r_err = radius_error(&r);
        println!("coarse ellipsoid ({n}, {m}): radius error vs compressible Young-Laplace {r_err:+.4e}");
        assert!(
            (r_err - measured_r_err).abs() < measured_r_err.abs() / 3.0,
            "radius error {r_err:e} (bar: {measured_r_err:e} +- a third)"
        );
        errors.push(err);
    }
    // Faceting error falls with the mesh: 96 faces to 216 faces.
    assert!(
        errors[0] > 0.0 && errors[1] > 0.0 && errors[1] < 0.6 * errors[0],
        "errors {errors:?}"
    );
    assert!(errors[0] < 0.03, "errors {errors:?}");
}

/// A 5.72 nm drop at Oh = 0.01 with a 5 % l = 2 perturbation on a coarse mesh.
fn coarse_oscillating_drop(n: usize, m: usize, end_time_s: f64) -> String {
    let text = std::fs::read_to_string(scenes_dir().join("oscillating-drop.toml")).unwrap();
    text.replace("mesh = \"mesh1\"", &format!("divisions = [{n}, {m}]"))
        .replace("end_time_s = 7.0e-10", &format!("end_time_s = {end_time_s:e}"))
}

#[test]
fn coarse_oscillating_drop_rings_near_rayleigh() {
    let r = run_scene_text(&coarse_oscillating_drop(6, 3, 4.0e-10), "osc");
    let period_err = figure(&r, "period_error");
    let decay_err = figure(&r, "decay_error_vs_normal_mode");
    println!(
        "coarse oscillating drop: period error {period_err:+.5}, decay error vs the normal mode {decay_err:+.5}, steps {}",
        figure(&r, "steps")
    );
    assert!(figure(&r, "ohnesorge") > 0.009 && figure(&r, "ohnesorge") < 0.011);
    // On 864 elements: +0.695 % against Rayleigh and -10.0 % against the
    // exact viscous normal mode when measured; bars: within a third of each,
    // either way.
    assert!(
        (period_err - 0.00695).abs() < 0.00232,
        "period error {period_err} (bar: +0.695 % +- 0.232 %; {})",
        r.summary
    );
    assert!(
        (decay_err + 0.1004).abs() < 0.0335,
        "decay error {decay_err} (bar: -10.04 % +- 3.35 % of the normal mode; {})",
        r.summary
    );
}

/// The scene file with `mesh = "mesh1"` replaced by `mesh` and a fixed dt by "auto".
fn scene_on_mesh(file: &str, mesh: &str) -> String {
    let text = std::fs::read_to_string(scenes_dir().join(file)).unwrap();
    if mesh == "mesh1" {
        text
    } else {
        text.replace("mesh = \"mesh1\"", &format!("mesh = \"{mesh}\""))
            .replace("dt_s = 2.0e-14", "dt_s = \"auto\"")
    }
}

/// The relaxed ellipsoid on `mesh`: (Laplace error of the centre pressure,
/// radius error against the compressible Young–Laplace radius).
fn young_laplace_on(mesh: &str) -> (f64, f64) {
    let r = run_scene_text(&scene_on_mesh("ellipsoid-relaxation.toml", mesh), &format!("young-laplace-{mesh}"));
    let err = figure(&r, "laplace_error");
    let r_err = radius_error(&r);
    println!(
        "Young-Laplace {mesh}: R = {:.5} nm (compressible target {:.5} nm, {r_err:+.3e}), centre p = {:.4} MPa, 2 gamma / R = {:.4} MPa, error {:+.4} %, mean-pressure error {:+.4} %, steps {}, dt {:.3e} s, wall {:.1} s",
        figure(&r, "final_radius_m") * 1e9,
        figure(&r, "young_laplace_radius_m") * 1e9,
        figure(&r, "center_pressure_pa") * 1e-6,
        figure(&r, "laplace_pressure_pa") * 1e-6,
        100.0 * err,
        100.0 * figure(&r, "mean_pressure_laplace_error"),
        figure(&r, "steps"),
        figure(&r, "dt_s"),
        figure(&r, "wall_time_s"),
    );
    (err, r_err)
}

/// The README's figure on the paper's mesh, in the default suite (about 55 s).
#[test]
fn young_laplace_mesh1() {
    let (err, r_err) = young_laplace_on("mesh1");
    // +0.186 % when measured, the faceting excess of the discrete sphere;
    // bar: within a third of it, either way (a 2 % error in the capillary
    // forces moves it by 2 %).
    assert!(
        (err - 0.001859).abs() < 0.00062,
        "laplace error {err} on mesh 1 (bar: +0.186 % +- 0.062 %)"
    );
    // -7.2e-6 when measured (the extra compression of that excess pressure);
    // bar: within a third of it.
    assert!(
        (r_err + 7.2e-6).abs() < 2.4e-6,
        "radius error {r_err:e} on mesh 1 (bar: -7.2e-6 +- 2.4e-6)"
    );
}

#[test]
#[ignore = "paper-scale relaxations on meshes 1, 2 and 3, about 16 minutes"]
fn young_laplace_meshes_2_and_3_improve() {
    let e: Vec<(f64, f64)> = ["mesh1", "mesh2", "mesh3"].into_iter().map(young_laplace_on).collect();
    // The faceting excess is positive and falls with every refinement, and
    // with it the extra compression.
    assert!(
        e[0].0 > e[1].0 && e[1].0 > e[2].0 && e[2].0 > 0.0,
        "laplace errors on meshes 1, 2, 3: {e:?}"
    );
    assert!(
        e[0].1.abs() > e[1].1.abs() && e[1].1.abs() > e[2].1.abs(),
        "radius errors on meshes 1, 2, 3: {e:?}"
    );
}

/// The oscillating drop on `mesh`: (period error against Rayleigh, decay
/// error against the exact viscous normal mode).
fn oscillating_drop_on(mesh: &str) -> (f64, f64) {
    let r = run_scene_text(&scene_on_mesh("oscillating-drop.toml", mesh), &format!("oscillating-{mesh}"));
    let (pe, de) = (figure(&r, "period_error"), figure(&r, "decay_error_vs_normal_mode"));
    println!(
        "Oscillating drop {mesh}: period {:.4} ps (Rayleigh {:.4} ps, {:+.4} %), decay {:.4e} 1/s (Lamb {:.4e} 1/s, {:+.3} %; normal mode {:.4e} 1/s, {:+.3} %), Oh {:.4}, steps {}, dt {:.3e} s",
        figure(&r, "period_s") * 1e12,
        figure(&r, "rayleigh_period_s") * 1e12,
        100.0 * pe,
        figure(&r, "decay_rate_per_s"),
        figure(&r, "lamb_decay_rate_per_s"),
        100.0 * figure(&r, "decay_error"),
        figure(&r, "normal_mode_decay_rate_per_s"),
        100.0 * de,
        figure(&r, "ohnesorge"),
        figure(&r, "steps"),
        figure(&r, "dt_s"),
    );
    (pe, de)
}

/// The README's figures on the paper's mesh, in the default suite (about 20 s).
#[test]
fn oscillating_drop_mesh1() {
    let (pe, de) = oscillating_drop_on("mesh1");
    // +0.492 % when measured; bar: within a third of it, either way, so a
    // 2 % error in the capillary forces (a 1 % shift) fails.
    assert!(
        (pe - 0.00492).abs() < 0.00164,
        "period error {pe} (bar: +0.492 % +- 0.164 % of Rayleigh)"
    );
    // -5.09 % against the exact viscous normal mode when measured (-9.99 %
    // against Lamb, whose Oh -> 0 rate is itself 5.2 % high); bar: within a
    // third of it.
    assert!(
        (de + 0.0509).abs() < 0.0170,
        "decay error {de} (bar: -5.09 % +- 1.70 % of the normal mode)"
    );
}

#[test]
#[ignore = "oscillation on meshes 1, 2 and 3, about 4 minutes"]
fn oscillating_drop_meshes_2_and_3() {
    let e: Vec<(f64, f64)> = ["mesh1", "mesh2", "mesh3"].into_iter().map(oscillating_drop_on).collect();
    // Both errors fall with every refinement.
    assert!(
        e[0].0.abs() > e[1].0.abs() && e[1].0.abs() > e[2].0.abs(),
        "period errors on meshes 1, 2, 3: {e:?}"
    );
    assert!(
        e[0].1.abs() > e[1].1.abs() && e[1].1.abs() > e[2].1.abs(),
        "decay errors (normal mode) on meshes 1, 2, 3: {e:?}"
    );
}
