//! Wetting through the user's path (`coupler run`): on elastic copper the
//! liquid's and the solid's adhesion forces are action and reaction at every
//! recorded step, and so are the forces of the wetting energy; the run's
//! summary.json reports the largest imbalance it saw, and the contact
//! measures and the copper's wetting ridge of its last step.

use tests::*;

/// The default spreading scene at its automatic step, every step recorded
/// for its first 140 (7 ps): the drop starts 0.25 nm above the copper and
/// is pulled onto it, and rings of faces join the contact at about 4, 5.5
/// and 6 ps. Bars: 1e-2 at every step and a median of 1.5e-3 for the
/// adhesion (measured: largest 5.0e-3 at step 137, median 1.0e-3; with
/// the target-side rule refined for the plate law at the gap instead of
/// the traction itself, 2.47e-2 at step 123, 27 steps above 1e-2 and
/// median 2.2e-3); 1e-12 for the wetting forces, which both sides compute
/// from the same closest points.
#[test]
fn adhesion_and_wetting_forces_balance_on_elastic_copper() {
    let d = scratch("wetting-balance");
    let out = d.join("run");
    let scene = repo().join("scenes/droplet-spreading.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    assert!(text.contains("dt_s = \"auto\""), "the scene's time step changed");
    run_scene(&scene, &out, &["--in-process", "--max-steps", "140", "--record-every", "1"]);
    let (worst, median, worst_wetting) = balance(&out, 1e-2, 1.5e-3);
    println!("wetting forces {worst_wetting:.3e}, largest adhesion imbalance {worst:.3e}, median {median:.3e}");
    let (h, rows) = observables_csv(&out);
    let c = |n: &str| column(&h, n);
    let summary: serde_json::Value = read_summary(&out);
    let w = &summary["wetting"];
    let last = rows.last().unwrap();
    assert_eq!(w["contact_radius_m"].as_f64(), Some(last[c("liquid.contact_radius_m")]));
    assert_eq!(w["target_angle_deg"].as_f64(), Some(50.0));
    // The drop has touched down: a contact line a few faces long.
    assert!(
        last[c("liquid.contact_line_edges")] >= 8.0 && last[c("liquid.wetted_area_m2")] > 3e-18,
        "{last:?}"
    );
    // The copper's wetting ridge: zero before the liquid reaches it, then a
    // rise of a picometre or so (0.92 pm at 20 ps, README *Substrate
    // stiffness*), which the summary reports as of the last step.
    assert_eq!(rows[0][c("solid.ridge_height_m")], 0.0, "nothing reached at the start");
    let ridge = last[c("solid.ridge_height_m")];
    assert!((1e-13..1e-11).contains(&ridge), "ridge {ridge:e} m");
    assert!(
        last[c("solid.ridge_radius_m")] < 5e-9 && last[c("solid.dip_depth_m")] > 0.0,
        "{last:?}"
    );
    assert_eq!(w["ridge_height_m"].as_f64(), Some(ridge));
    assert_eq!(w["ridge_radius_m"].as_f64(), Some(last[c("solid.ridge_radius_m")]));
    assert_eq!(w["dip_depth_m"].as_f64(), Some(last[c("solid.dip_depth_m")]));
}

/// The same scene with each face's wetted area integrated over 4 x 4
/// points (`capillarity.wetted_area_points`): the solid's reaction takes
/// the liquid's points, so the wetting forces still balance to round-off.
/// 100 steps (the first rings of faces join the contact from 4 ps).
/// Measured: wetting forces 2.6e-15, adhesion largest 3.5e-3, median 7.5e-4.
#[test]
fn wetting_forces_balance_with_a_rule_of_points() {
    let d = scratch("wetting-balance-points");
    let text = std::fs::read_to_string(repo().join("scenes/droplet-spreading.toml"))
        .unwrap()
        .replace(
            "target_contact_angle_deg = 50.0",
            "target_contact_angle_deg = 50.0\nwetted_area_points = 4",
        );
    assert!(text.contains("wetted_area_points = 4"), "the scene's angle key moved");
    let scene = d.join("points.toml");
    std::fs::write(&scene, text).unwrap();
    let out = d.join("run");
    run_scene(&scene, &out, &["--in-process", "--max-steps", "100", "--record-every", "1"]);
    let (worst, median, worst_wetting) = balance(&out, 1e-2, 2e-3);
    println!("4 x 4 points: wetting forces {worst_wetting:.3e}, largest adhesion imbalance {worst:.3e}, median {median:.3e}");
}

/// The action and reaction of a run's every recorded step after the
/// first: the adhesion forces' largest and median |F_l + F_s| / sum |t| da
/// (held below `largest` and `median_bar`) and the wetting forces' largest
/// |F_l + F_s| / F_l,z (below 1e-12: both sides compute them from the same
/// closest points), with the summary's largest imbalance the same.
fn balance(out: &std::path::Path, largest: f64, median_bar: f64) -> (f64, f64, f64) {
    let (h, rows) = observables_csv(out);
    let c = |n: &str| column(&h, n);
    let mut worst: f64 = 0.0;
    let mut all = Vec::new();
    let mut worst_wetting: f64 = 0.0;
    for r in &rows[1..] {
        let v = |side: &str, what: &str| {
            [
                r[c(&format!("{side}.{what}_x_n"))],
                r[c(&format!("{side}.{what}_y_n"))],
                r[c(&format!("{side}.{what}_z_n"))],
            ]
        };
        let sum = |a: [f64; 3], b: [f64; 3]| ((a[0] + b[0]).powi(2) + (a[1] + b[1]).powi(2) + (a[2] + b[2]).powi(2)).sqrt();
        let (fl, fs) = (v("liquid", "adhesion_force"), v("solid", "adhesion_force"));
        let scale = r[c("liquid.adhesion_force_abs_n")].max(r[c("solid.adhesion_force_abs_n")]);
        assert!(fl[2] < -1e-10 && fs[2] > 1e-10, "the copper pulls the drop down: {fl:?} {fs:?}");
        worst = worst.max(sum(fl, fs) / scale);
        all.push(sum(fl, fs) / scale);
        let (wl, ws) = (v("liquid", "wetting_force"), v("solid", "wetting_force"));
        assert!(
            wl[2] > 1e-10,
            "the wetting energy pushes the drop's contact line off the copper: {wl:?}"
        );
        worst_wetting = worst_wetting.max(sum(wl, ws) / wl[2]);
    }
    all.sort_by(f64::total_cmp);
    let median = all[all.len() / 2];
    assert!(worst < largest, "adhesion imbalance {worst:e}");
    assert!(median < median_bar, "median adhesion imbalance {median:e}");
    assert!(worst_wetting < 1e-12, "wetting imbalance {worst_wetting:e}");
    let summary: serde_json::Value = read_summary(out);
    let w = &summary["wetting"];
    assert_eq!(w["balance_samples"].as_u64(), Some(rows.len() as u64 - 1), "{w}");
    assert_eq!(w["max_force_imbalance_rel"].as_f64(), Some(worst), "the summary saw the same steps");
    (worst, median, worst_wetting)
}
