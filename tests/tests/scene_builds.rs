//! Every entry point builds the same model: for every shipped scene with a
//! liquid, the volume and surface area `coupler scene check` reports are,
//! bitwise, the first observables of a coupled run of that scene (the mesh
//! that runs is the mesh that was checked, perturbation and volume scaling
//! included). A scene without a substrate runs coupled too, over iceoryx2.

use std::path::Path;
use tests::*;

/// The step-0 value of `column` in a run's observables.csv.
fn first_observable(out: &Path, column: &str) -> f64 {
    let text = std::fs::read_to_string(out.join("observables.csv")).expect("observables.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let row: Vec<&str> = lines.next().expect("step 0").split(',').collect();
    assert_eq!(row[0], "0", "first row is step 0");
    let k = header
        .iter()
        .position(|h| *h == column)
        .unwrap_or_else(|| panic!("no column {column}"));
    row[k].parse().expect("a number")
}

#[test]
fn scene_check_reports_the_mesh_that_runs() {
    let d = scratch("scene-builds");
    let mut checked = 0;
    let mut scenes: Vec<_> = std::fs::read_dir(repo().join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    scenes.sort();
    for scene in scenes {
        let s = scene.to_str().unwrap();
        let o = coupler(&["scene", "check", s, "--json"]);
        assert!(o.status.success(), "{s}: {}", String::from_utf8_lossy(&o.stderr));
        let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let Some(volume) = report["liquid"]["volume_m3"].as_f64() else {
            continue; // a standalone substrate scene
        };
        let area = report["liquid"]["surface_area_m2"].as_f64().unwrap();
        let out = d.join(report["scene"].as_str().unwrap());
        let o = coupler(&[
            "run",
            s,
            "--in-process",
            "--quiet",
            "--max-steps",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{s}: {}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(
            first_observable(&out, "liquid.volume_m3").to_bits(),
            volume.to_bits(),
            "{s}: volume"
        );
        assert_eq!(
            first_observable(&out, "liquid.surface_area_m2").to_bits(),
            area.to_bits(),
            "{s}: area"
        );
        // A drop holds its nominal volume (within the 1e-12 of the scaling's rounding).
        if let Some(nominal) = report["liquid"]["nominal_volume_m3"].as_f64() {
            assert!((volume / nominal - 1.0).abs() < 1e-12, "{s}: {volume:e} vs nominal {nominal:e}");
        }
        checked += 1;
    }
    assert!(checked >= 8, "only {checked} scenes with a liquid");
}

#[test]
fn a_free_drop_runs_coupled_over_iceoryx2() {
    let d = scratch("free-drop-ipc");
    let s = repo().join("scenes/oscillating-drop.toml");
    let id = run_id("free");
    let o = coupler(&[
        "run",
        s.to_str().unwrap(),
        "--quiet",
        "--max-steps",
        "20",
        "--run-id",
        &id,
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = read_summary(&d);
    assert_eq!(summary["mode"], "ipc");
    assert_eq!(summary["steps"], 20);
    // The perturbed drop starts with no adhesion and some surface energy to ring with.
    assert_eq!(first_observable(&d, "liquid.adhesion_force_z_n"), 0.0);
}
