//! End-to-end: the `liquid-solver` binary on small scenes, and the shipped
//! scenes parse and build.

use std::path::{Path, PathBuf};
use std::process::Command;

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("liquid-solver-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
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

fn run_binary(scene_text: &str, name: &str) -> (std::process::Output, PathBuf) {
    let dir = temp_dir(name);
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, scene_text).unwrap();
    let out = dir.join("out");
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
    (output, out)
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn run_writes_vtk_csv_and_summary() {
    let (output, out) = run_binary(SMALL, "small");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let s = summary(&out);
    for key in [
        "scene",
        "steps",
        "dt_s",
        "wall_time_s",
        "final_radius_m",
        "center_pressure_pa",
        "laplace_pressure_pa",
        "laplace_error",
        "period_s",
        "rayleigh_period_s",
        "lamb_decay_rate_per_s",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}: {s}");
    }
    assert_eq!(s["scene"], "small-drop");
    assert_eq!(s["status"], "ok");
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
    // An independent reader, where available (CI installs meshio).
    let check = Command::new("python3")
        .args(["-c", "import sys, meshio; m = meshio.read(sys.argv[1]); assert m.points.shape == (%d, 3), m.points.shape; assert 'pressure_pa' in m.cell_data and 'velocity_m_per_s' in m.point_data; print('ok')", out.join("liquid_000004.vtu").to_str().unwrap()].map(|a| a.replace("%d", &s["nodes"].to_string())))
        .output();
    // Under CI=true the reader must be there (.ci/run installs it).
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    match check {
        Ok(o) if !ci && String::from_utf8_lossy(&o.stderr).contains("No module named") => {
            eprintln!("meshio not installed; skipped the independent VTK read")
        }
        Ok(o) => assert!(
            o.status.success(),
            "meshio could not read the frame: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => assert!(!ci, "python3 not found under CI: {e}"),
    }
}

#[test]
fn unstable_run_exits_with_code_3_and_keeps_its_output() {
    let text = SMALL
        .replace("dt_s = \"auto\"", "dt_s = 3.0e-12")
        .replace("end_time_s = 2.0e-11", "end_time_s = 1.0e-9");
    let (output, out) = run_binary(&text, "unstable");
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

#[test]
fn scene_with_a_substrate_is_refused_with_the_key() {
    let text = SMALL.replace("l2_perturbation = 0.05\n", "").replace("[capillarity]", "[substrate]\nkind = \"rigid-plate\"\n[adhesion]\nsigma_m = 3.05e-10\nepsilon_j = 8.4725e-21\nbeta_liquid_per_m3 = 3.33e28\nbeta_solid_per_m3 = 8.47e28\ncutoff_m = 1.5e-9\n[capillarity]\ntarget_contact_angle_deg = 50.0");
    let (output, _) = run_binary(&text, "substrate");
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
