//! End-to-end: the `liquid-solver` binary on small scenes, and the shipped
//! scenes parse and build.

use std::path::{Path, PathBuf};
use std::process::Command;

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

/// A fresh temporary directory, removed when the guard drops (a failing test too).
fn temp_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("liquid-solver-cli-{name}-"))
        .tempdir()
        .unwrap()
}

const SMALL: &str = r#"
name = "small-drop"
description = "coarse perturbed drop"
[liquid]
shape = "sphere"
radius_m = 5.0e-9
divisions = [4, 2]
density_kg_per_m3 = 1000.0
viscosity_pa_s = 0.6e-3
bulk_modulus_pa = 2.2e9
l2_perturbation = 0.05
[capillarity]
gamma_gl_n_per_m = 0.0728
[time]
dt_s = "auto"
end_time_s = 2.0e-11
[output]
every_s = 5.0e-12
"#;

/// Runs the binary on `scene_text`: its output, the output directory and the
/// guard of the temporary directory holding both.
fn run_binary(scene_text: &str, name: &str) -> (std::process::Output, PathBuf, tempfile::TempDir) {
    let dir = temp_dir(name);
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, scene_text).unwrap();
    let out = dir.path().join("out");
    let output = Command::new(env!("CARGO_BIN_EXE_liquid-solver"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--threads",
            "1",
        ])
        .output()
        .unwrap();
    (output, out, dir)
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn number(s: &serde_json::Value, key: &str) -> f64 {
    s[key].as_f64().unwrap_or_else(|| panic!("summary.json has no number `{key}`: {s}"))
}

#[test]
fn run_writes_vtk_csv_and_summary() {
    let (output, out, _dir) = run_binary(SMALL, "small");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let s = summary(&out);
    assert_eq!(s["scene"], "small-drop");
    assert_eq!(s["status"], "ok");
    // The figures, against values computed here from the scene alone.
    let (r0, gamma, kappa, rho0, mu) = (5.0e-9_f64, 0.0728_f64, 2.2e9_f64, 1000.0_f64, 0.6e-3_f64);
    let close = |key: &str, want: f64, rel: f64| {
        let got = number(&s, key);
        assert!(
            (got / want - 1.0).abs() < rel,
            "{key} = {got:e}, expected {want:e} (within {rel:e})"
        );
    };
    // A cube-sphere (4, 2): (n + 1)^3 + m (6 n^2 + 2) nodes, n^3 + 6 n^2 m elements.
    assert_eq!(
        (s["nodes"].as_u64(), s["elements"].as_u64(), s["surface_faces"].as_u64()),
        (Some(321), Some(256), Some(96))
    );
    // Stepped to 20 ps with the auto step, below the stable step.
    let (dt, steps) = (number(&s, "dt_s"), number(&s, "steps"));
    assert!(dt > 0.0 && dt <= number(&s, "stable_dt_s"), "{s}");
    close("end_time_s", steps * dt, 1e-12);
    assert!((number(&s, "end_time_s") - 2.0e-11).abs() <= 0.5 * dt, "{s}");
    // The drop holds its nominal volume, and the final radius is its volume's.
    let v0 = 4.0 / 3.0 * std::f64::consts::PI * r0.powi(3);
    close("initial_volume_m3", v0, 1e-12);
    let r = (3.0 * number(&s, "final_volume_m3") / (4.0 * std::f64::consts::PI)).cbrt();
    close("final_radius_m", r, 1e-12);
    close("volume_ratio", number(&s, "final_volume_m3") / v0, 1e-12);
    close("laplace_pressure_pa", 2.0 * gamma / r, 1e-12);
    // The compressible Young-Laplace radius solves 3 kappa ln(r0 / R) = 2 gamma / R.
    let ryl = number(&s, "young_laplace_radius_m");
    assert!((3.0 * kappa * (r0 / ryl).ln() * ryl / (2.0 * gamma) - 1.0).abs() < 1e-9, "{ryl:e}");
    // Rayleigh's period 2 pi sqrt(rho R^3 / (8 gamma)) with rho R^3 = rho0 r0^3
    // (mass is conserved), Lamb's rate 5 mu / (rho R^2).
    close(
        "rayleigh_period_s",
        2.0 * std::f64::consts::PI * (rho0 * r0.powi(3) / (8.0 * gamma)).sqrt(),
        1e-12,
    );
    close("lamb_decay_rate_per_s", 5.0 * mu * r / (rho0 * r0.powi(3)), 1e-12);
    // Viscosity only takes energy out.
    assert!(number(&s, "final_energy_j") < number(&s, "initial_energy_j"), "{s}");
    // 20 ps is under a quarter of the period: no fit, and the summary says why.
    assert!(s["period_s"].is_null() && s["decay_rate_per_s"].is_null(), "{s}");
    assert!(s["fit_note"].as_str().is_some_and(|n| n.contains("zero crossings")), "{s}");
    // Frames at 0, 5, 10, 15 ps and the end.
    let pvd = std::fs::read_to_string(out.join("liquid.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 5, "{pvd}");
    let vtu = std::fs::read_to_string(out.join("liquid_000004.vtu")).unwrap();
    for field in ["velocity_m_per_s", "surface_force_n", "pressure_pa", "\"J\""] {
        assert!(vtu.contains(field), "frame lacks {field}");
    }
    let csv = std::fs::read_to_string(out.join("liquid.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t_s,step,semi_axis_1_m"), "{header}");
    assert_eq!(lines.count(), 5);
    // An independent reader (skipped where meshio is not installed; required under CI=true).
    let frame = out.join("liquid_000004.vtu");
    let check = format!(
        "import sys, meshio; m = meshio.read(sys.argv[1]); assert m.points.shape == ({}, 3), m.points.shape; \
         assert 'pressure_pa' in m.cell_data and 'velocity_m_per_s' in m.point_data; print('ok')",
        s["nodes"]
    );
    if let Some(o) = test_support::python_check(
        "independent VTK read (meshio)",
        &["meshio"],
        &["-c", &check, frame.to_str().unwrap()],
    ) {
        assert_eq!(o.trim(), "ok");
    }
}

#[test]
fn unstable_run_exits_with_code_3_and_keeps_its_output() {
    let text = SMALL
        .replace("dt_s = \"auto\"", "dt_s = 3.0e-12")
        .replace("end_time_s = 2.0e-11", "end_time_s = 1.0e-9");
    let (output, out, _dir) = run_binary(&text, "unstable");
    assert_eq!(output.status.code(), Some(3), "{}", String::from_utf8_lossy(&output.stderr));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("step ") && stderr.contains("stable dt") && stderr.contains("unstable"),
        "{stderr}"
    );
    let s = summary(&out);
    assert_eq!(s["status"], "unstable");
    assert!(s["error"].as_str().unwrap().contains("stable dt"));
    let pvd = std::fs::read_to_string(out.join("liquid.pvd")).unwrap();
    assert!(pvd.trim_end().ends_with("</VTKFile>"));
    assert!(std::fs::read_to_string(out.join("liquid.csv")).unwrap().lines().count() >= 2);
}

/// A standalone drop that folds: a 2 x 20 x 2 nm water needle with a
/// hundredth of water's viscosity snaps back and folds an element's corner
/// at about 15 ps (its Gauss points invert only at 38.7 ps, where the step
/// guard stops it). Without `liquid.stop_when_folded` the run to 20 ps
/// finishes; with it the run stops with exit code 3 before the step that
/// would go on from the folded mesh (measured: step 761, 15.22 ps,
/// element 1449 at -0.001), naming the element and the key, and keeps its
/// output.
#[test]
fn a_folded_corner_stops_a_standalone_run_when_the_scene_asks() {
    let needle = std::fs::read_to_string(scenes_dir().join("ellipsoid-relaxation.toml"))
        .unwrap()
        .replace("semi_axes_m = [5.0e-9, 7.5e-9, 5.0e-9]", "semi_axes_m = [2.0e-9, 20.0e-9, 2.0e-9]")
        .replace("viscosity_pa_s = 0.6e-3", "viscosity_pa_s = 1.0e-5")
        .replace("end_time_s = 4.0e-10", "end_time_s = 2.0e-11");
    assert!(needle.contains("20.0e-9") && needle.contains("1.0e-5"), "the shipped scene changed");
    let (output, _out, _dir) = run_binary(&needle, "needle");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let text = needle.replace("bulk_modulus_pa = 2.2e9", "bulk_modulus_pa = 2.2e9\nstop_when_folded = true");
    let (output, out, _dir) = run_binary(&text, "needle-stop");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    for needle in ["folded element", "in element", "liquid.stop_when_folded"] {
        assert!(stderr.contains(needle), "{needle}: {stderr}");
    }
    let s = summary(&out);
    assert_eq!(s["status"], "unstable");
    let t = number(&s, "end_time_s");
    assert!((1.2e-11..1.8e-11).contains(&t), "stopped at {t:e} s");
    assert!(std::fs::read_to_string(out.join("liquid.pvd"))
        .unwrap()
        .trim_end()
        .ends_with("</VTKFile>"));
}

#[test]
fn scene_with_a_substrate_is_refused_with_the_key() {
    let text = SMALL.replace("l2_perturbation = 0.05\n", "").replace("[capillarity]", "[substrate]\nkind = \"rigid-plate\"\n[adhesion]\nsigma_m = 3.05e-10\nepsilon_j = 8.4725e-21\nbeta_liquid_per_m3 = 3.33e28\nbeta_solid_per_m3 = 8.47e28\ncutoff_m = 1.5e-9\n[capillarity]\ntarget_contact_angle_deg = 50.0");
    let (output, _, _dir) = run_binary(&text, "substrate");
    // Bad input for this command: exit code 2, as for any scene error.
    assert_eq!(output.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("substrate.kind"),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn shipped_scenes_parse_and_build() {
    for (file, l2) in [("ellipsoid-relaxation.toml", 0.0), ("oscillating-drop.toml", 0.05)] {
        let plan = interface::scene::Plan::from_file(&scenes_dir().join(file)).unwrap();
        let run = liquid_solver::build::LiquidBuild::from_plan(&plan).unwrap();
        assert_eq!(run.l2_perturbation, l2);
        assert_eq!(run.mesh.elements.len(), 4000, "{file}: mesh 1");
        // The mesh holds the nominal volume.
        let v = fem::quality::mesh_volume(&run.mesh);
        assert!((v / run.nominal_volume_m3.unwrap() - 1.0).abs() < 1e-12, "{file}: {v}");
    }
}
