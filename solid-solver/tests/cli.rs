//! The `solid-solver` binary: the wave-speed scene end to end, exit code 3
//! on an instability and 2 on a bad scene.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_solid-solver"))
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

/// A fresh temporary directory, removed when the guard drops (a failing test too).
fn temp(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("solid-solver-test-{name}-"))
        .tempdir()
        .unwrap()
}

#[test]
fn elastic_wave_scene_measures_the_dilatational_speed() {
    let tmp = temp("wave");
    let out = tmp.path();
    let st = bin()
        .args([
            "run",
            scenes().join("elastic-wave.toml").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-progress",
        ])
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let c = summary["wave_speed_m_per_s"].as_f64().expect("a measured wave speed");
    let c0 = summary["analytic_wave_speed_m_per_s"].as_f64().unwrap();
    // sqrt(E (1 - nu) / (rho (1 + nu) (1 - 2 nu))) for copper.
    let (e, nu, rho) = (1.2e11_f64, 0.34_f64, 8940.0_f64);
    assert!((c0 - (e * (1.0 - nu) / (rho * (1.0 + nu) * (1.0 - 2.0 * nu))).sqrt()).abs() < 1e-9 * c0);
    println!(
        "wave speed {c:.2} m/s, analytic {c0:.2} m/s, error {:+.4} %",
        100.0 * (c / c0 - 1.0)
    );
    // -0.0053 % when measured (the grid's dispersion); bar: within a third
    // of it, either way. A 2 % error in lambda moves it by +0.5 %.
    let err = c / c0 - 1.0;
    assert!(
        (err + 5.3e-5).abs() < 1.8e-5,
        "wave speed error {:+.4} % (bar: -0.0053 % +- 0.0018 %)",
        100.0 * err
    );
    // Outputs: pvd, frames and the CSV time series.
    assert!(out.join("elastic-wave.pvd").is_file());
    assert!(out.join("elastic-wave_000000.vtu").is_file());
    let csv = std::fs::read_to_string(out.join("elastic-wave.csv")).unwrap();
    assert!(csv.lines().count() > 100 && csv.starts_with("time_s,"));
}

#[test]
fn instability_exits_with_code_3_naming_step_element_and_stable_dt() {
    let tmp = temp("unstable");
    let dir = tmp.path();
    let text = std::fs::read_to_string(scenes().join("substrate-load.toml"))
        .unwrap()
        .replace("dt_s = \"auto\"", "dt_s = 6.0e-13");
    let scene = dir.join("unstable.toml");
    std::fs::write(&scene, text).unwrap();
    let st = bin()
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
            "--no-progress",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(3), "{err}");
    assert!(
        err.contains("step") && err.contains("element") && err.contains("stable dt"),
        "{err}"
    );
    // The CSV written so far survives.
    assert!(dir.join("out/substrate-load.csv").is_file());
}

#[test]
fn bad_scene_exits_with_code_2_naming_the_key() {
    let tmp = temp("bad");
    let dir = tmp.path();
    let text = std::fs::read_to_string(scenes().join("elastic-wave.toml"))
        .unwrap()
        .replace("poisson_ratio = 0.34", "poisson_ratio = 0.5");
    let scene = dir.join("bad.toml");
    std::fs::write(&scene, text).unwrap();
    let st = bin()
        .args(["run", scene.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{err}");
    assert!(err.contains("substrate.poisson_ratio"), "{err}");
}

#[test]
fn substrate_load_scene_settles_with_the_base_reaction_balancing_the_load() {
    let tmp = temp("load");
    let out = tmp.path();
    let st = bin()
        .args([
            "run",
            scenes().join("substrate-load.toml").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-progress",
        ])
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!((s["nodes"].as_u64(), s["elements"].as_u64()), (Some(4036), Some(2916)));
    let r = s["reaction_force_n"][2].as_f64().unwrap();
    let load = s["applied_load_n"][2].as_f64().unwrap();
    // 1 GPa on a 5 nm disc: about 7.9e-8 N, pushing down; the base pushes back.
    assert!(load < -7.5e-8 && load > -8.5e-8, "{load:e}");
    assert!((r + load).abs() < 1e-3 * load.abs(), "reaction {r:e} N vs load {load:e} N");
    assert!(s["top_centre_displacement_z_m"].as_f64().unwrap() < 0.0);
}
