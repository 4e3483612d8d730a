//! The micrometre droplet through the user's path (`coupler run
//! scenes/large-droplet.toml`): the coarse-grained law with eta "auto"
//! (about 1000, so the 5 um drop's mesh-1 faces resolve the LJ gap as the
//! 5 nm drop's resolve the molecular one) pulls the drop onto the plate and
//! it spreads by the inertial-capillary law r ~ (gamma R / rho)^(1/4) t^(1/2).

use tests::*;

/// The first 0.2 us (1630 steps, about 10 s), every tenth step recorded.
/// Bars: the early exponent within 0.15 of the inertial-capillary 1/2
/// (measured 0.555 here, 0.46 over the whole 1 us run, README *The
/// micrometre droplet*), the prefactor C of r = C (gamma R / rho)^(1/4)
/// (t - t0)^(1/2) at the end between 1 and 2 (measured 1.55: the first
/// contact comes at the LJ range), the log-log plot written, and the mesh
/// watch's warning between 0.10 and 0.15 us (measured 0.121 us: the
/// elements at the bottom corners of the cube-sphere shear; from there on
/// the figures are those of distorted elements).
#[test]
fn the_micrometre_drop_spreads_by_the_inertial_capillary_law() {
    let d = scratch("large-droplet");
    let out = d.join("run");
    let scene = repo().join("scenes/large-droplet.toml");
    run_scene(&scene, &out, &["--in-process", "--end-time", "2e-7", "--record-every", "10"]);
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let w = &summary["wetting"];
    let n = w["early_exponent"].as_f64().unwrap_or_else(|| panic!("no early law: {w}"));
    let t0 = w["first_contact_s"].as_f64().unwrap();
    let r = w["contact_radius_m"].as_f64().unwrap();
    let t = summary["time_s"].as_f64().unwrap();
    let (gamma, radius, rho): (f64, f64, f64) = (0.0728, 5e-6, 1000.0);
    let c = r / ((gamma * radius / rho).powf(0.25) * (t - t0).sqrt());
    println!(
        "early exponent {n:.3} over {:?} s; r = {r:.4e} m at {t:.3e} s, C = {c:.3}",
        w["early_fit_range_s"]
    );
    assert!((n - 0.5).abs() < 0.15, "early exponent {n}");
    assert!((1.0..2.0).contains(&c), "prefactor {c}");
    let warned = summary["liquid_mesh"]["below_warning_from_s"].as_f64();
    assert!(warned.is_some_and(|t| (1.0e-7..1.5e-7).contains(&t)), "{}", summary["liquid_mesh"]);
    let png = std::fs::read(out.join("contact-radius.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}
