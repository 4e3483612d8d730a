//! The real solvers over iceoryx2 (three processes) and in one process give
//! bitwise identical interface data, for an elastic and a rigid substrate;
//! `replay drive` reproduces the liquid of a recording bitwise.

use std::path::Path;
use tests::*;

/// Coupling steps per run: 6 ps of the spreading scene at its automatic step.
const STEPS: &str = "100";

fn run(scene: &str, out: &Path, extra: &[&str]) {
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
}

fn data(path: &Path) -> Vec<Msg> {
    let (msgs, summary) = read_mcap(path);
    assert!(summary);
    msgs.into_iter()
        .filter(|m| m.topic.ends_with("/interface") || m.topic.ends_with("/rigid") || m.topic.ends_with("/observables"))
        .collect()
}

fn equivalent(scene: &str, tag: &str) -> std::path::PathBuf {
    let d = scratch(tag);
    run(scene, &d.join("ipc"), &["--run-id", &run_id(tag)]);
    run(scene, &d.join("mem"), &["--in-process"]);
    let a = data(&d.join("ipc/recording.mcap"));
    let b = data(&d.join("mem/recording.mcap"));
    assert!(a.len() > 400, "{} messages", a.len());
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((&x.topic, x.log_time), (&y.topic, y.log_time));
        assert!(x.data == y.data, "{scene}: {} differs at log time {}", x.topic, x.log_time);
    }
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
