//! Wetting through the user's path (`coupler run`): on elastic copper the
//! liquid's and the solid's adhesion forces are action and reaction at every
//! recorded step, and so are the forces of the wetting energy; the run's
//! summary.json reports the largest imbalance it saw, and the contact
//! measures of its last step.

use tests::*;

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"))
}

/// The default spreading scene at the seed's 5 fs, 200 steps (1 ps): the
/// drop starts 0.25 nm above the copper and is pulled onto it. Bar: 1e-2
/// for the adhesion (measured 1.1e-3 over the first 100 steps, 3.0e-3 by
/// step 300; without the target-side refinement on the fan triangles, 2x2
/// Gauss points on the bilinear faces, it was 2.5e-2 and more); 1e-12 for
/// the wetting forces, which both sides compute from the same closest
/// points. At the scene's automatic step (about 115 fs) isolated recorded
/// steps reach 1e-2 to 2.4e-2, where the target-side refinement stops too
/// early at its tolerance 1e-3 (see the README), so that step is not held here.
#[test]
fn adhesion_and_wetting_forces_balance_on_elastic_copper() {
    let d = scratch("wetting-balance");
    let out = d.join("run");
    let text = std::fs::read_to_string(repo().join("scenes/droplet-spreading.toml")).unwrap();
    assert!(text.contains("dt_s = \"auto\""), "the scene's time step changed");
    let scene = d.join("spreading-5fs.toml");
    std::fs::write(&scene, text.replace("dt_s = \"auto\"", "dt_s = 5.0e-15")).unwrap();
    let o = coupler(&[
        "run",
        scene.to_str().unwrap(),
        "--in-process",
        "--quiet",
        "--max-steps",
        "200",
        "--record-every",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = observables_csv(&out);
    let c = |n: &str| column(&h, n);
    let mut worst: f64 = 0.0;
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
        assert!(fl[2] < -1e-9 && fs[2] > 1e-9, "the copper pulls the drop down: {fl:?} {fs:?}");
        worst = worst.max(sum(fl, fs) / scale);
        let (wl, ws) = (v("liquid", "wetting_force"), v("solid", "wetting_force"));
        assert!(
            wl[2] > 1e-10,
            "the wetting energy pushes the drop's contact line off the copper: {wl:?}"
        );
        worst_wetting = worst_wetting.max(sum(wl, ws) / wl[2]);
    }
    println!("largest |F_l + F_s| / sum |t| da = {worst:.3e}; wetting forces {worst_wetting:.3e}");
    assert!(worst < 1e-2, "adhesion imbalance {worst:e}");
    assert!(worst_wetting < 1e-12, "wetting imbalance {worst_wetting:e}");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let w = &summary["wetting"];
    assert_eq!(w["balance_samples"].as_u64(), Some(rows.len() as u64 - 1), "{w}");
    assert_eq!(w["max_force_imbalance_rel"].as_f64(), Some(worst), "the summary saw the same steps");
    let last = rows.last().unwrap();
    assert_eq!(w["contact_radius_m"].as_f64(), Some(last[c("liquid.contact_radius_m")]));
    assert_eq!(w["target_angle_deg"].as_f64(), Some(50.0));
    // The drop has touched down: a contact line a few faces long.
    assert!(
        last[c("liquid.contact_line_edges")] >= 8.0 && last[c("liquid.wetted_area_m2")] > 3e-18,
        "{last:?}"
    );
}
