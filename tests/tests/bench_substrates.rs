//! `coupler bench --substrates --quick` (the substrate study's two ends, to
//! 3 ps, about 20 s): the default drop on copper and on a soft solid (E = 1e9
//! Pa, no surface stress) through `coupler run --in-process`. Held: the
//! files are written, the wetting ridge sits at the soft solid's contact
//! line, it is more than ten times copper's (the shear moduli differ by
//! 120), and it lies within a factor of the linear-elastic estimate of a
//! line force gamma sin(theta) (measured here: 78 pm against 28 pm, 2.7;
//! 3.9 in the full study at 20 ps, README *Substrate stiffness*).
//!
//!   cargo test -p tests --test bench_substrates -- --nocapture

use tests::*;

#[test]
fn quick_substrate_study_finds_the_ridge_at_the_contact_line_growing_as_the_solid_softens() {
    let QuickBench { md, csv: table, .. } = quick_bench("--substrates", "substrates", &["ridge.png"]);
    let (col, f, rows) = (|n: &str| table.col(n), |r: &[String], n: &str| table.num(r, n), &table.rows);
    assert_eq!(rows.len(), 2, "copper and the soft solid: {rows:?}");
    for r in rows {
        assert_eq!(r[col("status")], "ok", "{r:?}");
        for n in [
            "contact_radius_m",
            "tilt_angle_deg",
            "ridge_height_m",
            "ridge_radius_m",
            "dip_depth_m",
            "ridge_estimate_m",
        ] {
            let v = f(r, n);
            assert!(v.is_finite() && v >= 0.0, "{n} = {v} in {r:?}");
        }
    }
    let (copper, soft) = (&rows[0], &rows[1]);
    assert_eq!(f(copper, "youngs_modulus_pa"), 1.2e11);
    assert_eq!(f(soft, "youngs_modulus_pa"), 1.0e9);
    assert_eq!(f(soft, "gamma_s_n_per_m"), 0.0);
    // The copper row is the reference of the curve differences.
    assert_eq!(f(copper, "contact_radius_difference_rel"), 0.0);
    assert!(f(soft, "contact_radius_difference_rel").is_finite(), "{soft:?}");

    let ridge = f(soft, "ridge_height_m");
    assert!(
        ridge > 10.0 * f(copper, "ridge_height_m"),
        "the soft ridge {ridge:e} m against copper's {:e} m",
        f(copper, "ridge_height_m")
    );
    let offset = f(soft, "ridge_radius_m") - f(soft, "contact_radius_m");
    assert!(
        offset.abs() < 0.5e-9,
        "the soft ridge lies {offset:e} m from the contact line: {soft:?}"
    );
    let ratio = ridge / f(soft, "ridge_estimate_m");
    assert!((1.5..5.0).contains(&ratio), "ridge / estimate = {ratio}: {soft:?}");
    assert!(f(soft, "dip_depth_m") > 10e-12, "the soft solid sinks under the drop: {soft:?}");

    assert!(md.contains("| copper | 1.2e11 |"), "{md}");
}
