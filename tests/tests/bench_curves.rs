//! `coupler bench --meshes --quick` (meshes 1 and 2 to 3 ps, about 40 s)
//! and `coupler bench --angles --quick` (50 and 120 degrees to 2 ps, about
//! 12 s): the default drop through `coupler run --in-process`.
//!
//! * Meshes: the files are written, mesh 2 is the reference, and mesh 1's
//!   curves lie within the bars of mesh 2's (measured: apex height 8.6e-4
//!   at most, wetted area 4.5e-2 median; the full comparison to 20 ps is in
//!   the README, *Mesh convergence*).
//! * Angles: the files are written, the 50 degree drop wets more than the
//!   120 degree one, and the wetted areas separate soon after contact
//!   (measured: 0.26 ps; 7.48 against 5.49 nm² at 2 ps).
//!
//!   cargo test -p tests --test bench_curves -- --nocapture

use tests::*;

#[test]
fn quick_mesh_comparison_writes_the_curves_of_both_meshes_against_the_finer() {
    let QuickBench { md, csv: table } = quick_bench("--meshes", "meshes", &["meshes-radius.png", "meshes-tilt.png"]);
    let (col, f, rows) = (|n: &str| table.col(n), |r: &[String], n: &str| table.num(r, n), &table.rows);
    assert_eq!(rows.len(), 2, "{:?}", rows);
    let (coarse, fine) = (&rows[0], &rows[1]);
    assert_eq!((f(coarse, "mesh"), f(fine, "mesh")), (1.0, 2.0));
    for r in rows {
        assert_eq!(r[col("status")], "ok", "{r:?}");
        assert!(f(r, "steps") > 40.0 && f(r, "contact_radius_m") > 1e-9, "{r:?}");
    }
    assert_eq!(fine[col("detail")], "the reference");
    assert_eq!(f(fine, "apex_height_difference_max"), 0.0);
    let apex = f(coarse, "apex_height_difference_max");
    assert!(apex > 0.0 && apex < 3e-3, "apex {apex:e}: {coarse:?}");
    let area = f(coarse, "wetted_area_difference_median");
    assert!(area > 0.0 && area < 0.1, "wetted area {area:e}: {coarse:?}");
    assert!(f(coarse, "contact_radius_difference_max").is_finite(), "{coarse:?}");
    assert!(md.contains("| 1 | ok |"), "{md}");
}

#[test]
fn quick_angles_wet_less_as_the_target_angle_grows() {
    let QuickBench { md, csv: table } = quick_bench("--angles", "angles", &["angles-radius.png", "angles-area.png", "angles-tilt.png"]);
    let (col, f, rows) = (|n: &str| table.col(n), |r: &[String], n: &str| table.num(r, n), &table.rows);
    assert_eq!(rows.len(), 2, "{:?}", rows);
    let (wetting, repelled) = (&rows[0], &rows[1]);
    assert_eq!((f(wetting, "target_angle_deg"), f(repelled, "target_angle_deg")), (50.0, 120.0));
    for r in rows {
        assert_eq!(r[col("status")], "ok", "{r:?}");
    }
    let (a, b) = (f(wetting, "wetted_area_m2"), f(repelled, "wetted_area_m2"));
    assert!(a > 1.2 * b, "50 degrees wets {a:e} m^2, 120 degrees {b:e} m^2");
    let split = f(wetting, "wetted_area_separation_s");
    assert!(split > 0.0 && split < 1e-12, "the areas separate at {split:e} s");
    assert_eq!(wetting[col("wetted_area_separation_s")], repelled[col("wetted_area_separation_s")]);
    assert!(md.contains("differ by more than 5 % from"), "{md}");
}
