//! Validation against analytic results: Young–Laplace (seed §4(a), eq. 4.1),
//! the volume change under the Laplace pressure, and the oscillating drop
//! (Rayleigh frequency, Lamb damping).
//!
//! The default tests run coarse meshes in seconds and the issue's bars on the
//! paper's mesh 1 in under a minute (`young_laplace_mesh1`,
//! `oscillating_drop_mesh1`). Meshes 2 and 3 are ignored tests, run with
//!
//! ```text
//! cargo test -p liquid-solver --release --test validation -- --ignored --nocapture
//! ```
//!
//! (meshes 2 and 3 take about 10 minutes each on one core).

use interface::scene::Plan;
use liquid_solver::run::{run, RunOptions, RunReport};
use std::path::{Path, PathBuf};

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("liquid-solver-validation-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run_scene_text(text: &str, name: &str) -> RunReport {
    let mut plan = Plan::from_toml_str(text, name, &scenes_dir()).unwrap();
    plan.output.vtk = false;
    let dir = out_dir(name);
    let report = run(
        &plan,
        &RunOptions {
            out_dir: dir.clone(),
            progress: false,
        },
    )
    .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    report
}

fn figure(r: &RunReport, key: &str) -> f64 {
    r.summary[key]
        .as_f64()
        .unwrap_or_else(|| panic!("summary has no number `{key}`: {}", r.summary))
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
    for (n, m) in [(4, 2), (6, 3)] {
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
        // Volume: only the compression the pressure and kappa predict.
        let v_ratio = figure(&r, "volume_ratio");
        let predicted = (-d.center_pressure_pa / 2.2e9).exp();
        assert!(
            (v_ratio - predicted).abs() < 1e-4 * (1.0 - predicted),
            "volume ratio {v_ratio} against {predicted}"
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
    let decay_err = figure(&r, "decay_error");
    println!(
        "coarse oscillating drop: period error {period_err:+.4}, decay error {decay_err:+.4}, steps {}",
        figure(&r, "steps")
    );
    assert!(figure(&r, "ohnesorge") > 0.009 && figure(&r, "ohnesorge") < 0.011);
    // On 864 elements (+0.7 % and -15 % when written): within 1.5 % of
    // Rayleigh, and the decay within 20 % of Lamb (the exact normal mode is
    // itself 5 % below Lamb at this Oh; the coarse mesh adds the rest).
    assert!(period_err.abs() < 0.015, "period error {period_err} ({})", r.summary);
    assert!(decay_err.abs() < 0.20, "decay error {decay_err} ({})", r.summary);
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

fn young_laplace_on(mesh: &str) -> f64 {
    let r = run_scene_text(&scene_on_mesh("ellipsoid-relaxation.toml", mesh), &format!("young-laplace-{mesh}"));
    let err = figure(&r, "laplace_error");
    println!(
        "Young-Laplace {mesh}: R = {:.5} nm (compressible target {:.5} nm), centre p = {:.4} MPa, 2 gamma / R = {:.4} MPa, error {:+.4} %, mean-pressure error {:+.4} %, steps {}, dt {:.3e} s, wall {:.1} s",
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
    assert!((figure(&r, "final_radius_m") - 5.7015e-9).abs() < 0.002e-9);
    // The volume changed only by the compression exp(-p / kappa) of the pressure reached.
    assert!((figure(&r, "volume_ratio") - figure(&r, "volume_ratio_from_pressure")).abs() < 1e-6);
    err
}

/// The issue's bar on the paper's mesh, in the default suite (about 30 s).
#[test]
fn young_laplace_mesh1() {
    let err = young_laplace_on("mesh1");
    assert!(err.abs() < 0.003, "laplace error {err} on mesh 1 (bar: 0.3 %)");
}

#[test]
#[ignore = "paper-scale relaxations on meshes 2 and 3, about 20 minutes"]
fn young_laplace_meshes_2_and_3_improve() {
    let e1 = 0.00186; // mesh 1, from young_laplace_mesh1
    let e2 = young_laplace_on("mesh2");
    let e3 = young_laplace_on("mesh3");
    assert!(e2.abs() < e1 && e3.abs() < e2.abs(), "errors mesh1 {e1}, mesh2 {e2}, mesh3 {e3}");
}

fn oscillating_drop_on(mesh: &str) -> (f64, f64) {
    let r = run_scene_text(&scene_on_mesh("oscillating-drop.toml", mesh), &format!("oscillating-{mesh}"));
    let (pe, de) = (figure(&r, "period_error"), figure(&r, "decay_error"));
    println!(
        "Oscillating drop {mesh}: period {:.4} ps (Rayleigh {:.4} ps, {:+.3} %), decay {:.4e} 1/s (Lamb {:.4e} 1/s, {:+.2} %; normal-mode theory {:.4e} 1/s), Oh {:.4}, steps {}, dt {:.3e} s",
        figure(&r, "period_s") * 1e12,
        figure(&r, "rayleigh_period_s") * 1e12,
        100.0 * pe,
        figure(&r, "decay_rate_per_s"),
        figure(&r, "lamb_decay_rate_per_s"),
        100.0 * de,
        figure(&r, "normal_mode_decay_rate_per_s"),
        figure(&r, "ohnesorge"),
        figure(&r, "steps"),
        figure(&r, "dt_s"),
    );
    (pe, de)
}

/// The issue's bars on the paper's mesh, in the default suite (about 20 s).
#[test]
fn oscillating_drop_mesh1() {
    let (pe, de) = oscillating_drop_on("mesh1");
    assert!(pe.abs() < 0.01, "period error {pe} (bar: 1 % of Rayleigh)");
    // -10.0 % when written: the exact normal mode is itself 5.2 % below Lamb
    // at Oh = 0.01 and mesh 1 adds 5 % (see the README).
    assert!(de.abs() < 0.10, "decay error {de} (bar: 10 % of Lamb)");
}

#[test]
#[ignore = "oscillation on meshes 2 and 3, about 10 minutes"]
fn oscillating_drop_meshes_2_and_3() {
    for mesh in ["mesh2", "mesh3"] {
        let (pe, de) = oscillating_drop_on(mesh);
        assert!(pe.abs() < 0.01 && de.abs() < 0.10, "{mesh}: period error {pe}, decay error {de}");
    }
}
