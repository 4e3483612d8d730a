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
//! * The 1 ns angles (`--angles --long --quick`, 50 and 120 degrees to
//!   2 ps on `droplet-spreading-1ns.toml`, the runs at once, about 6 s):
//!   the files are written, each run's scene is the 1 ns scene at its
//!   angle, it holds its adhesion integral on some steps (measured at 2 ps:
//!   21 liquid integrals in 39 steps at 50 degrees), and 50 degrees wets
//!   more than 120 (7.48 against 5.49 nm²).
//!
//!   cargo test -p tests --test bench_curves -- --nocapture

use tests::*;

#[test]
fn quick_mesh_comparison_writes_the_curves_of_both_meshes_against_the_finer() {
    let QuickBench { md, csv: table, .. } = quick_bench("--meshes", "meshes", &["meshes-radius.png", "meshes-tilt.png"]);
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
    let QuickBench { md, csv: table, .. } = quick_bench("--angles", "angles", &["angles-radius.png", "angles-area.png", "angles-tilt.png"]);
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

#[test]
fn quick_long_angles_run_the_1ns_scene_at_each_angle_at_once() {
    let pngs = [
        "angles-1ns-radius.png",
        "angles-1ns-area.png",
        "angles-1ns-tilt.png",
        "angles-1ns-angle.png",
    ];
    let QuickBench { md, csv: table, dir } = quick_bench("--angles --long", "angles-1ns", &pngs);
    let (col, f, rows) = (|n: &str| table.col(n), |r: &[String], n: &str| table.num(r, n), &table.rows);
    assert_eq!(rows.len(), 2, "{:?}", rows);
    for (k, (r, angle)) in rows.iter().zip(["5e1", "1.2e2"]).enumerate() {
        assert_eq!(r[col("status")], "ok", "{r:?}");
        // The run's scene is the 1 ns scene (its rezone, relay and hold
        // keys) at this angle.
        let scene = std::fs::read_to_string(dir.join(format!("runs/angles-1ns-{k}.toml"))).unwrap();
        for key in [
            "refresh_gap_fraction = 0.1",
            "rezone_contact_line = \"relay\"",
            &format!("target_contact_angle_deg = {angle}"),
        ] {
            assert!(scene.contains(key), "runs/angles-1ns-{k}.toml lacks `{key}`");
        }
        // Every 10th step recorded, and the integral held on some steps.
        let obs = CsvTable::parse(
            "observables.csv",
            &std::fs::read_to_string(dir.join(format!("runs/angles-1ns-{k}/observables.csv"))).unwrap(),
        );
        let recorded: Vec<f64> = obs.rows.iter().map(|r| obs.num(r, "step")).collect();
        let (last, before) = recorded.split_last().expect("observables");
        assert!(
            before.iter().enumerate().all(|(i, s)| *s == 10.0 * i as f64),
            "recorded steps {recorded:?}"
        );
        assert_eq!(*last, f(r, "steps"), "the last step is recorded");
        let integrals = obs.num(obs.rows.last().unwrap(), "liquid.adhesion_integrals");
        assert!(
            integrals > 0.0 && integrals < f(r, "steps"),
            "{integrals} liquid integrals in {} steps",
            f(r, "steps")
        );
        assert!(f(r, "contact_angle_deg") > 0.0, "{r:?}");
    }
    let (a, b) = (f(&rows[0], "wetted_area_m2"), f(&rows[1], "wetted_area_m2"));
    assert!(a > 1.2 * b, "50 degrees wets {a:e} m^2, 120 degrees {b:e} m^2");
    assert!(md.contains("the runs at once"), "{md}");
}
