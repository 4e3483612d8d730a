//! The §4(c) probe tip in full (0.1 ns at the automatic step, about 3.5
//! thousand coupling steps: minutes, so ignored by default). Run it with
//!
//! ```text
//! cargo test --release -p tests --test probe_tip -- --ignored
//! ```
//!
//! It holds the README's figures with margins: the meniscus height on the
//! tip when it stops (0.05 ns) and at the end, the climb after the stop,
//! and the plots and ParaView frames the run writes. A second test, in the
//! default suite (five steps), holds `replay export`'s frames of the tip.

use tests::*;

#[test]
#[ignore = "the whole tip scene: about 3.5 thousand coupling steps (minutes)"]
fn capillary_tip_climbs_after_the_stop() {
    let d = scratch("probe-tip-full");
    let out = d.join("run");
    let scene = repo().join("scenes/capillary-tip.toml");
    run_scene(&scene, &out, &["--in-process"]);
    let s: serde_json::Value = read_summary(&out);
    let tip = &s["tip"];
    let f = |k: &str| tip[k].as_f64().unwrap_or_else(|| panic!("{k} missing in {tip}"));
    let (hold, end) = (f("meniscus_height_at_hold_m"), f("meniscus_height_final_m"));
    println!(
        "meniscus {hold:e} m at the stop, {end:e} m at the end; probe force {:e} N at the stop",
        f("probe_force_z_at_hold_n")
    );
    // README: 2.687 nm at the stop, 3.479 nm at the end (30 nm film; the
    // fixed 10 fs reference: 2.696 and 3.553 nm).
    assert!((hold - 2.69e-9).abs() < 0.2e-9, "{tip}");
    assert!((end - 3.48e-9).abs() < 0.3e-9, "{tip}");
    assert!(end - hold > 0.5e-9, "the liquid keeps climbing after the stop: {tip}");
    assert!(f("probe_force_z_mean_after_hold_n") < 0.0, "the meniscus pulls the tip down: {tip}");
    for png in ["meniscus-height.png", "probe-force.png"] {
        assert!(std::fs::metadata(out.join(png)).map(|m| m.len() > 1000).unwrap_or(false), "{png}");
    }
    let frames = std::fs::read_dir(out.join("vtk")).unwrap().count();
    assert!(frames > 20, "{frames} VTK files");
}

/// `replay export` draws the rigid tip as the run's own frames do (a
/// 48 x 25-node latitude-longitude sphere at its recorded pose) and writes
/// no frames for a plate: five steps of the tip scene, every step recorded.
#[test]
fn replay_export_draws_the_tip_where_the_recording_has_it() {
    let d = scratch("probe-tip-export");
    let out = d.join("run");
    let scene = repo().join("scenes/capillary-tip.toml");
    run_scene(&scene, &out, &["--in-process", "--max-steps", "5", "--record-every", "1"]);
    let ex = d.join("export");
    let rec = out.join("recording.mcap");
    let o = coupler(&["replay", rec.to_str().unwrap(), "export", "--out", ex.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let frame = ex.join("solid-interface-000005.vtu");
    let vtu = std::fs::read_to_string(&frame).unwrap_or_else(|e| panic!("{}: {e}", frame.display()));
    assert!(vtu.contains("NumberOfPoints=\"1200\""), "the drawn sphere's 25 rings of 48 nodes");
    // The run's own last frame (step 5) draws the same sphere at the same pose.
    let own = std::fs::read_to_string(out.join("vtk/solid-interface-000005.vtu")).unwrap();
    let points = |s: &str| s[s.find("<Points>").unwrap()..s.find("</Points>").unwrap()].to_string();
    assert_eq!(points(&vtu), points(&own), "export and run draw the tip alike");
    assert!(ex.join("solid-interface.pvd").exists() && ex.join("liquid-interface-000005.vtu").exists());
}
