//! The real solvers over iceoryx2 (three processes) and in one process give
//! bitwise identical interface data, for an elastic and a rigid substrate;
//! `replay drive` reproduces the liquid of a recording bitwise.

use std::path::Path;
use tests::*;

/// Coupling steps per run: 6 ps of the spreading scene at its automatic step.
const STEPS: &str = "100";

/// Runs `scene` into `out`; returns what it printed.
fn run(scene: &str, out: &Path, extra: &[&str]) -> String {
    let s = repo().join(scene);
    let mut args = vec![
        "run",
        s.to_str().unwrap(),
        "--quiet",
        "--record-every",
        "1",
        "--max-steps",
        STEPS,
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = coupler(&args);
    assert!(
        o.status.success(),
        "{scene} {extra:?} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn equivalent(scene: &str, tag: &str) -> std::path::PathBuf {
    let d = scratch(tag);
    run(scene, &d.join("ipc"), &["--run-id", &run_id(tag)]);
    run(scene, &d.join("mem"), &["--in-process"]);
    let n = assert_same_recordings(&d.join("ipc/recording.mcap"), &d.join("mem/recording.mcap"), scene);
    assert!(n > 400, "{n} messages");
    d
}

#[test]
fn elastic_substrate_ipc_equals_in_process_and_replays() {
    let d = equivalent("scenes/droplet-spreading.toml", "eq-elastic");
    let f = d.join("ipc/recording.mcap");
    let o = coupler(&["replay", f.to_str().unwrap(), "drive", "--participant", "liquid", "--steps", "50"]);
    assert!(o.status.success(), "drive failed: {}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("50 steps reproduced bitwise"));
}

#[test]
fn rigid_plate_ipc_equals_in_process() {
    equivalent("scenes/coupling-rigid-plate.toml", "eq-plate");
}

/// The probe tip with the sphere held 0.3 nm above the film from the start,
/// so that both rigid partners act on the liquid in every one of the steps.
#[test]
fn probe_tip_ipc_equals_in_process() {
    let text = std::fs::read_to_string(repo().join("scenes/capillary-tip.toml")).unwrap();
    let start = text.find("path = [").unwrap();
    let end = start + text[start..].find("\n]").unwrap() + 2;
    let held = format!("{}path = [[0.0, 0.0, 0.0, 10.0e-9]]{}", &text[..start], &text[end..])
        .replace("center_m = [0.0, 0.0, 11.7e-9]", "center_m = [0.0, 0.0, 10.0e-9]");
    let d = scratch("eq-tip-scene");
    let scene = d.join("held-tip.toml");
    std::fs::write(&scene, held).unwrap();
    let d = equivalent(scene.to_str().unwrap(), "eq-tip");
    // Both bodies act: the sphere's share of the solid's reaction and the
    // probe force are not zero in the last recorded observables.
    let obs = std::fs::read_to_string(d.join("mem/observables.csv")).unwrap();
    let mut lines = obs.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let last: Vec<&str> = lines.last().unwrap().split(',').collect();
    let get = |k: &str| -> f64 {
        last[head.iter().position(|h| *h == k).unwrap_or_else(|| panic!("{k} missing"))]
            .parse()
            .unwrap()
    };
    assert!(get("solid.sphere_adhesion_force_z_n").abs() > 1e-10, "{obs}");
    assert!(get("solid.support_adhesion_force_z_n").abs() > 1e-10);
    assert!(get("liquid.probe_force_z_n").abs() > 1e-10);
    assert!(get("liquid.sphere_wetted_area_m2") > 1e-18);
    // The run prints the tip's summary (and no plate-wetting line).
    let printed = run(scene.to_str().unwrap(), &d.join("printed"), &["--in-process"]);
    assert!(printed.contains("tip: meniscus height"), "{printed}");
    assert!(!printed.contains("contact angle"), "{printed}");
}
