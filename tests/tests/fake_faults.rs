//! Faults with real processes (fake participants served by `coupler
//! fake-participant`): a killed or stopped solver, a signalled coupler,
//! stale shared memory of a killed run.

use std::process::Child;
use std::time::{Duration, Instant};
use tests::*;

/// Starts a long fake run (1e6 steps) and waits until it is stepping.
fn start_long(tag: &str, extra: &[&str]) -> (Child, std::path::PathBuf, String) {
    let d = scratch(tag);
    let scene = fake_scene();
    let out = d.join("out");
    let id = run_id(tag);
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--fake",
        "--quiet",
        "--end-time",
        "1e-9",
        "--out",
        out.to_str().unwrap(),
        "--run-id",
        &id,
    ];
    args.extend_from_slice(extra);
    let child = spawn_coupler(&args);
    let steps = out.join("steps.csv");
    assert!(
        wait_for(Duration::from_secs(30), || std::fs::metadata(&steps)
            .map(|m| m.len() > 0)
            .unwrap_or(false)),
        "run {tag} did not start stepping"
    );
    std::thread::sleep(Duration::from_millis(300));
    (child, out, id)
}

fn stderr_of(child: &mut Child) -> String {
    use std::io::Read;
    let mut s = String::new();
    if let Some(e) = child.stderr.as_mut() {
        let _ = e.read_to_string(&mut s);
    }
    s
}

fn assert_recording_closed(out: &std::path::Path) {
    let (msgs, summary) = read_mcap(&out.join("recording.mcap"));
    assert!(summary, "recording has no summary section (not closed properly)");
    assert!(counts(&msgs).get("/coupling/step").copied().unwrap_or(0) > 0);
}

#[test]
fn killed_solver_is_named_and_the_run_stops_cleanly() {
    // A peer timeout far beyond the detection time: the death must be
    // noticed as a death, not by the timeout.
    let (mut c, out, _) = start_long("sigkill", &["--peer-timeout", "30"]);
    let (liquid, solid) = solver_children(c.id());
    let t0 = Instant::now();
    kill(liquid, libc::SIGKILL);
    let st = wait_exit(&mut c, Duration::from_secs(40)).expect("coupler exits");
    let took = t0.elapsed();
    let err = stderr_of(&mut c);
    assert!(!st.success());
    // Typically well under a second; the bound is generous because a shared
    // two-core machine can stall any process for seconds.
    assert!(took < Duration::from_secs(10), "took {took:?} (peer timeout 30 s)");
    assert!(
        err.contains("liquid") && err.contains("SIGKILL") && err.contains(&liquid.to_string()),
        "stderr: {err}"
    );
    assert!(wait_for(Duration::from_secs(2), || !alive(solid)), "solid solver still running");
    assert_recording_closed(&out);
}

#[test]
fn hung_solver_times_out_and_the_run_stops_cleanly() {
    let (mut c, out, _) = start_long("sigstop", &["--peer-timeout", "1.5"]);
    let (liquid, solid) = solver_children(c.id());
    let t0 = Instant::now();
    kill(solid, libc::SIGSTOP);
    let st = wait_exit(&mut c, Duration::from_secs(20)).expect("coupler exits");
    let took = t0.elapsed();
    let err = stderr_of(&mut c);
    assert!(!st.success());
    // Not before the timeout; the upper bound is generous for a loaded machine.
    assert!(
        took >= Duration::from_millis(1400) && took < Duration::from_secs(15),
        "took {took:?} (peer timeout 1.5 s)"
    );
    assert!(
        err.contains("solid") && err.contains("did not answer within 1.5 s"),
        "stderr: {err}"
    );
    assert!(
        wait_for(Duration::from_secs(2), || !alive(solid) && !alive(liquid)),
        "solvers still running"
    );
    assert_recording_closed(&out);
}

fn signalled_coupler(sig: i32, name: &str) {
    let (mut c, out, _) = start_long(&format!("coupler-{name}"), &[]);
    let (liquid, solid) = solver_children(c.id());
    kill(c.id(), sig);
    let st = wait_exit(&mut c, Duration::from_secs(10)).expect("coupler exits");
    let err = stderr_of(&mut c);
    assert!(!st.success());
    assert!(err.contains(name), "stderr: {err}");
    assert!(
        wait_for(Duration::from_secs(2), || !alive(solid) && !alive(liquid)),
        "solvers still running"
    );
    assert_recording_closed(&out);
    // The steps taken are summarised all the same, and the summary says why
    // the run ended early.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary.json of the stopped run")).unwrap();
    assert_eq!(summary["interrupted"], format!("interrupted by {name}"), "{summary}");
    let steps = summary["steps"].as_u64().unwrap();
    let rows = std::fs::read_to_string(out.join("steps.csv")).unwrap().lines().count() as u64 - 1;
    assert!(steps >= 1 && steps == rows, "summary steps {steps}, steps.csv rows {rows}");
}

#[test]
fn sigint_to_the_coupler_stops_all_three() {
    signalled_coupler(libc::SIGINT, "SIGINT");
}

#[test]
fn sigterm_to_the_coupler_stops_all_three() {
    signalled_coupler(libc::SIGTERM, "SIGTERM");
}

#[test]
fn stale_shared_memory_is_cleaned_at_the_next_start() {
    let (mut c, _out, id) = start_long("stale", &[]);
    let (liquid, solid) = solver_children(c.id());
    // Kill the coupler hard: nobody cleans up; the solvers die with it.
    kill(c.id(), libc::SIGKILL);
    let _ = wait_exit(&mut c, Duration::from_secs(5));
    assert!(
        wait_for(Duration::from_secs(3), || !alive(solid) && !alive(liquid)),
        "solvers outlived the coupler"
    );
    let coupler_node = transport::ipc::node_name(&id, "coupler");
    assert_eq!(
        transport::ipc::node_alive(&coupler_node),
        Some(false),
        "the killed coupler should leave a dead node"
    );
    // The same run id again: starts, cleans the dead nodes, runs to the end.
    let d = scratch("stale-again");
    let scene = fake_scene();
    let o = coupler(&[
        "run",
        scene.to_str().unwrap(),
        "--fake",
        "--quiet",
        "--out",
        d.to_str().unwrap(),
        "--run-id",
        &id,
        "--end-time",
        "2e-14",
    ]);
    assert!(o.status.success(), "rerun failed: {}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(transport::ipc::node_alive(&coupler_node), None, "stale node not cleaned");
}
