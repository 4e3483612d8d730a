//! The real solvers over iceoryx2 (three processes) and in one process give
//! bitwise identical interface data, for an elastic and a rigid substrate
//! (the elastic one also with the adhesion integral held);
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

/// The last recorded observables of the in-process run in `d`, by column.
fn last_observables(d: &Path) -> impl Fn(&str) -> f64 {
    let obs = std::fs::read_to_string(d.join("mem/observables.csv")).unwrap();
    let mut lines = obs.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let last: Vec<String> = lines.last().unwrap().split(',').map(String::from).collect();
    move |k: &str| -> f64 {
        last[head.iter().position(|h| h == k).unwrap_or_else(|| panic!("{k} missing"))]
            .parse()
            .unwrap()
    }
}

/// The spreading scene with the adhesion integral held
/// (`refresh_gap_fraction = 0.1`): each side reads the partner's reported
/// force to end a hold (`HeldAdhesion::balanced`), and over IPC that force
/// crosses the wire, so the held steps too must be the same bits. Both
/// sides hold some of the steps (45 liquid and 66 copper integrals in the
/// 100 steps, measured), and the copper takes some points afresh.
#[test]
fn held_adhesion_ipc_equals_in_process() {
    let text = std::fs::read_to_string(repo().join("scenes/droplet-spreading.toml")).unwrap();
    assert!(text.contains("cutoff_m = 1.5e-9\n"));
    let held = text.replace("cutoff_m = 1.5e-9\n", "cutoff_m = 1.5e-9\nrefresh_gap_fraction = 0.1\n");
    let d = scratch("eq-held-scene");
    let scene = d.join("held-spreading.toml");
    std::fs::write(&scene, held).unwrap();
    let d = equivalent(scene.to_str().unwrap(), "eq-held");
    let get = last_observables(&d);
    for side in ["liquid", "solid"] {
        let n = get(&format!("{side}.adhesion_integrals"));
        assert!(n > 0.0 && n < 90.0, "{side}: {n} integrals in {STEPS} steps");
    }
    assert!(get("solid.adhesion_points_afresh") > 0.0);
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
    let get = last_observables(&d);
    assert!(get("solid.sphere_adhesion_force_z_n").abs() > 1e-10);
    assert!(get("solid.support_adhesion_force_z_n").abs() > 1e-10);
    assert!(get("liquid.probe_force_z_n").abs() > 1e-10);
    assert!(get("liquid.sphere_wetted_area_m2") > 1e-18);
    // The run prints the tip's summary (and no plate-wetting line).
    let printed = run(scene.to_str().unwrap(), &d.join("printed"), &["--in-process"]);
    assert!(printed.contains("tip: meniscus height"), "{printed}");
    assert!(!printed.contains("contact angle"), "{printed}");
}
