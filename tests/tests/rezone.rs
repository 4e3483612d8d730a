//! The liquid's rezone through the user's path: the default spreading scene
//! with `liquid.rezone_below_quality = 0.7` (the fresh mesh starts at 0.75,
//! so the first rezone comes at step 170, 8.9 ps, as the base spreads) run
//! over iceoryx2 and in one process. The two recordings agree bit for bit,
//! the rezone raises the mesh's quality (measured 0.700 to 0.749), and the
//! measures of the drop do not jump: the volume and the wetted area stay
//! within 3e-3 and 3e-2 of the step before (measured 1.3e-3, the free
//! surface's nodes put back onto its old facets, and 1.5e-2). The mass is
//! held, so the compressible liquid takes the volume back (the unit tests
//! in `liquid-solver/tests/rezone.rs` hold mass and momentum to rounding).

use tests::*;

/// The default spreading scene with `extra` added to its `[liquid]`, written into `d`.
fn rezoned_scene(d: &std::path::Path, name: &str, extra: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(repo().join("scenes/droplet-spreading.toml")).unwrap();
    let key = "bulk_modulus_pa = 2.2e9";
    assert!(text.contains(key), "the scene's liquid changed");
    let scene = d.join(name);
    std::fs::write(&scene, text.replace(key, &format!("{key}\n{extra}"))).unwrap();
    scene
}

/// Runs `scene` for 180 steps, every step recorded, into `d/out`; the
/// output directory and what it printed.
fn run_180(d: &std::path::Path, scene: &std::path::Path, out: &str, extra: &[&str]) -> (std::path::PathBuf, String) {
    let out = d.join(out);
    let args = [&["--max-steps", "180", "--record-every", "1"], extra].concat();
    let printed = run_scene(scene, &out, &args);
    (out, printed)
}

/// The first rezone of the run in `out` raises the quality by more than
/// `rise` from just below 0.7, and moves the volume and the wetted area by
/// less than `volume` and `area` (relative, against the step before).
fn first_rezone_keeps_the_drop(out: &std::path::Path, rise: f64, volume: f64, area: f64) {
    let summary: serde_json::Value = read_summary(out);
    let rezones = summary["liquid_mesh"]["rezones"].as_u64().expect("liquid_mesh.rezones");
    assert!(rezones >= 1, "{summary}");
    let (h, rows) = observables_csv(out);
    let c = |n: &str| column(&h, n);
    let first = rows
        .iter()
        .position(|r| r[c("liquid.rezones")] >= 1.0)
        .expect("a recorded step after the first rezone");
    let (before, after) = (&rows[first - 1], &rows[first]);
    let q = c("liquid.min_scaled_jacobian");
    // The rezone follows the step after the last one recorded above 0.7.
    assert!(
        before[q] < 0.71 && after[q] > before[q] + rise,
        "quality {} -> {}",
        before[q],
        after[q]
    );
    let rel = |k: &str| (after[c(k)] - before[c(k)]).abs() / before[c(k)];
    assert!(rel("liquid.volume_m3") < volume, "volume moved by {:e}", rel("liquid.volume_m3"));
    assert!(
        rel("liquid.wetted_area_m2") < area,
        "wetted area moved by {:e}",
        rel("liquid.wetted_area_m2")
    );
    eprintln!(
        "{}: first rezone at {:.2} ps: quality {:.3} -> {:.3}, volume {:.1e}, wetted area {:.1e}, {} rezones",
        out.display(),
        after[c("time_s")] * 1e12,
        before[q],
        after[q],
        rel("liquid.volume_m3"),
        rel("liquid.wetted_area_m2"),
        rezones
    );
}

/// `scenes/<name>` (a relaying scene) on a coarse drop (divisions [6, 3],
/// the automatic step) with the further `edits` to `end_s`, every step
/// recorded, over iceoryx2 and in one process into `d`; the two recordings
/// agree bit for bit. The in-process run's directory and what it printed.
fn coarse_relayed_run(d: &std::path::Path, name: &str, edits: &[(&str, &str)], end_s: &str, tag: &str) -> (std::path::PathBuf, String) {
    let text = std::fs::read_to_string(repo().join("scenes").join(name)).unwrap();
    for key in [
        "rezone_below_quality = 0.5",
        "rezone_smoothing = \"affine\"",
        "rezone_contact_line = \"relay\"",
    ] {
        assert!(text.contains(key), "the scene relays its contact line: {key}");
    }
    let coarse = [("mesh = \"mesh1\"", "divisions = [6, 3]"), ("dt_s = 2.0e-14", "dt_s = \"auto\"")];
    let mut scene_text = text.clone();
    for &(from, to) in coarse.iter().chain(edits) {
        assert!(scene_text.contains(from), "the scene changed: {from}");
        scene_text = scene_text.replacen(from, to, 1);
    }
    let scene = d.join(format!("{tag}.toml"));
    std::fs::write(&scene, scene_text).unwrap();
    let args = ["--end-time", end_s, "--record-every", "1"];
    let ipc = d.join("ipc");
    run_scene(&scene, &ipc, &[&args[..], &["--run-id", &run_id(tag)]].concat());
    let mem = d.join("mem");
    let printed = run_scene(&scene, &mem, &[&args[..], &["--in-process"]].concat());
    assert_same_recordings(&ipc.join("recording.mcap"), &mem.join("recording.mcap"), tag);
    (mem, printed)
}

/// The observables of the run in `out` (header, rows) and the row of its
/// first step after a relay (the row before it is the step before).
fn first_relay(out: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>, usize) {
    let (h, rows) = observables_csv(out);
    let first = rows
        .iter()
        .position(|r| r[column(&h, "liquid.relays")] >= 1.0)
        .expect("a step after the relay");
    (h, rows, first)
}

#[test]
fn rezoned_spreading_is_the_same_over_ipc_and_keeps_the_drop() {
    let d = scratch("rezone");
    let scene = rezoned_scene(&d, "spreading-rezoned.toml", "rezone_below_quality = 0.7");
    let (ipc, _) = run_180(&d, &scene, "ipc", &["--run-id", &run_id("rezone")]);
    let (mem, printed) = run_180(&d, &scene, "mem", &["--in-process"]);
    assert!(
        printed.contains("liquid mesh: smallest scaled Jacobian") && printed.contains(" rezones ("),
        "{printed}"
    );
    assert_same_recordings(&ipc.join("recording.mcap"), &mem.join("recording.mcap"), "rezoned spreading");
    first_rezone_keeps_the_drop(&mem, 0.02, 3e-3, 3e-2);
}

/// `liquid.rezone_smoothing = "positions"` and `"affine"` through the same
/// path. The first rezone by positions (8.9 ps) raises the quality less,
/// 0.700 to 0.717 (measured), and moves the wetted area more (4.6e-2, bar
/// 6e-2: the free surface's nodes slide farther along it near the line);
/// the enclosed volume is restored, so it moves by less than 3e-3 (measured
/// 9.4e-5; 4.9e-3 without it). The affine smoothing moves the surface
/// alike, but keeps the inner cube's corners, which smoothing by positions
/// contracts: after the same rezones the liquid's bulk substep is longer.
#[test]
fn spreading_rezoned_by_positions_or_affinely_keeps_the_drop() {
    let d = scratch("rezone-positions");
    let run = |smoothing: &str| {
        let scene = rezoned_scene(
            &d,
            &format!("spreading-{smoothing}.toml"),
            &format!("rezone_below_quality = 0.7\nrezone_smoothing = \"{smoothing}\""),
        );
        run_180(&d, &scene, smoothing, &["--in-process"]).0
    };
    let (positions, affine) = (run("positions"), run("affine"));
    first_rezone_keeps_the_drop(&positions, 0.01, 3e-3, 6e-2);
    first_rezone_keeps_the_drop(&affine, 0.01, 3e-3, 6e-2);
    let substep = |out: &std::path::Path| {
        let (h, rows) = observables_csv(out);
        rows.last().unwrap()[column(&h, "liquid.substep_dt_s")]
    };
    let (p, a) = (substep(&positions), substep(&affine));
    eprintln!("bulk substep after the rezones: positions {p:e} s, affine {a:e} s");
    // Measured: 7.9 fs by positions, 17.3 fs affine.
    assert!(a > 1.5 * p, "affine {a:e} s against positions {p:e} s");
}

/// `liquid.rezone_contact_line = "relay"` through the user's path: a coarse
/// cube-sphere drop (6 divisions, 3 layers) spreading at 50 degrees on the
/// rigid plate of `scenes/equilibrium-50.toml` (which relays its contact
/// line and integrates each face's wetted area over 4 x 4 points), at the
/// automatic step, over iceoryx2 and in one process. The two agree bit for
/// bit; the base is handed on to the bottom face and one side row at
/// 58.7 ps (measured; 63.6 ps with the faces wetted at their centroids), so
/// the contact line becomes that row's 24 edges (from 8: the base had been
/// the drop's first four faces, stretched), and across the relay's step the
/// volume moves by less than 1e-3 and the contact radius by less than 2e-2
/// (measured 6.9e-5 and 2.6e-3).
#[test]
fn a_relayed_contact_line_moves_through_the_mesh_and_keeps_the_drop() {
    let d = scratch("relay");
    let (mem, printed) = coarse_relayed_run(&d, "equilibrium-50.toml", &[], "6.6e-11", "relay");
    assert!(printed.contains("relays of the contact line (base: 1 side rows)"), "{printed}");
    let summary: serde_json::Value = read_summary(&mem);
    assert_eq!(summary["liquid_mesh"]["relays"], 1, "{summary}");
    assert_eq!(summary["liquid_mesh"]["relay_rows"], 1, "{summary}");
    let (h, rows, first) = first_relay(&mem);
    let (before, after) = (&rows[first - 1], &rows[first]);
    let c = |n: &str| column(&h, n);
    let rel = |k: &str| (after[c(k)] - before[c(k)]).abs() / before[c(k)];
    eprintln!(
        "relay at {:.2} ps: contact line {} -> {} edges, volume {:.1e}, contact radius {:.1e}, wetted area {:.1e}, quality {:.3} -> {:.3}",
        after[c("time_s")] * 1e12,
        before[c("liquid.contact_line_edges")],
        after[c("liquid.contact_line_edges")],
        rel("liquid.volume_m3"),
        rel("liquid.contact_radius_m"),
        rel("liquid.wetted_area_m2"),
        before[c("liquid.min_scaled_jacobian")],
        after[c("liquid.min_scaled_jacobian")]
    );
    assert!(before[c("liquid.contact_line_edges")] < 24.0);
    assert_eq!(after[c("liquid.contact_line_edges")], 24.0, "one side row of 4 n edges");
    assert!(rel("liquid.volume_m3") < 1e-3, "volume moved by {:e}", rel("liquid.volume_m3"));
    assert!(
        rel("liquid.contact_radius_m") < 2e-2,
        "contact radius moved by {:e}",
        rel("liquid.contact_radius_m")
    );
    assert!(after[c("liquid.min_scaled_jacobian")] > 0.2);
}

/// A hydrophobic drop's base stays within the cube's bottom face and never
/// asks for a side row; where a rezone leaves its mesh tangling, its contact
/// line goes to one of the bottom face's square rings instead. The 120
/// degree scene on a coarse drop (divisions [6, 3], the automatic step),
/// its faces wetted at their centroids, relays to a ring at about 72 ps
/// (measured: the mesh from 0.167 to 0.594, at 138 degrees), over iceoryx2
/// as in one process bit for bit, with the volume and the contact radius
/// kept across the relay's step (measured: 2.9e-5 and 2.9e-3), and its
/// mesh stays above the tangling warning to 120 ps. (With the scene's own
/// 4 x 4 points per face the same drop needs no relay: one rezone, its mesh
/// above 0.50 to 120 ps.)
#[test]
fn a_hydrophobic_base_is_relayed_to_a_ring_of_the_bottom_face() {
    let d = scratch("ring-relay");
    let centroids = [("wetted_area_points = 4", "wetted_area_points = 1")];
    let (mem, _) = coarse_relayed_run(&d, "equilibrium-120.toml", &centroids, "1.2e-10", "ring");
    let summary: serde_json::Value = read_summary(&mem);
    assert!(summary["liquid_mesh"]["relays"].as_u64() >= Some(1), "{summary}");
    assert_eq!(summary["liquid_mesh"]["relay_rows"], 0, "no side row: {summary}");
    let (h, rows, first) = first_relay(&mem);
    let (before, after) = (&rows[first - 1], &rows[first]);
    let c = |n: &str| column(&h, n);
    let rel = |k: &str| (after[c(k)] - before[c(k)]).abs() / before[c(k)];
    eprintln!(
        "ring relay at {:.2} ps: volume {:.1e}, contact radius {:.1e}, quality {:.3} -> {:.3}, angle {:.1}",
        after[c("time_s")] * 1e12,
        rel("liquid.volume_m3"),
        rel("liquid.contact_radius_m"),
        before[c("liquid.min_scaled_jacobian")],
        after[c("liquid.min_scaled_jacobian")],
        after[c("liquid.contact_angle_deg")]
    );
    assert!(before[c("liquid.min_scaled_jacobian")] < 0.2);
    assert!(after[c("liquid.min_scaled_jacobian")] > 0.4);
    assert!(rel("liquid.volume_m3") < 1e-3, "volume moved by {:e}", rel("liquid.volume_m3"));
    assert!(
        rel("liquid.contact_radius_m") < 3e-2,
        "contact radius moved by {:e}",
        rel("liquid.contact_radius_m")
    );
    let worst_after = rows[first..].iter().map(|r| r[c("liquid.min_scaled_jacobian")]).fold(1.0, f64::min);
    assert!(worst_after > 0.2, "the mesh after the relay: {worst_after}");
}

/// The same coarse 120 degree drop with the scene's own 4 x 4 points per
/// face (`capillarity.wetted_area_points`): its surface energy no longer
/// depends on where the nodes sit on the surface, and it keeps its mesh
/// without a relay, over iceoryx2 as in one process bit for bit (measured:
/// one rezone, the mesh above 0.50 to 120 ps; with the centroid, above, its
/// mesh falls to 0.167 by 72 ps and a ring relay lifts it).
#[test]
fn a_hydrophobic_base_wetted_over_points_keeps_its_mesh_without_a_relay() {
    let d = scratch("points-no-relay");
    let (mem, _) = coarse_relayed_run(&d, "equilibrium-120.toml", &[], "1.2e-10", "points");
    let summary: serde_json::Value = read_summary(&mem);
    let mesh = &summary["liquid_mesh"];
    eprintln!("{mesh}");
    assert_eq!(mesh["relays"], 0, "{mesh}");
    assert!(mesh["rezones"].as_u64() <= Some(3), "{mesh}");
    assert!(mesh["min_scaled_jacobian"].as_f64() > Some(0.45), "{mesh}");
}
