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
/// the figures are those of distorted elements), and the first fold (a
/// corner's scaled Jacobian below zero) reported between 0.16 and 0.18 us
/// (measured 0.171 us).
#[test]
fn the_micrometre_drop_spreads_by_the_inertial_capillary_law() {
    let d = scratch("large-droplet");
    let out = d.join("run");
    let scene = repo().join("scenes/large-droplet.toml");
    run_scene(&scene, &out, &["--in-process", "--end-time", "2e-7", "--record-every", "10"]);
    let summary: serde_json::Value = read_summary(&out);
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
    // The run goes on past the first fold (by default), and says when it came.
    let folded = summary["liquid_mesh"]["folded_from_s"].as_f64();
    assert!(folded.is_some_and(|t| (1.6e-7..1.8e-7).contains(&t)), "{}", summary["liquid_mesh"]);
    assert_eq!(summary["interrupted"], serde_json::Value::Null);
    let png = std::fs::read(out.join("contact-radius.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

/// The same scene with `liquid.stop_when_folded = true`: the liquid refuses
/// to step the first folded mesh, and the run stops as a step guard stops
/// it (exit code 3), naming the element and the key, between 0.16 and
/// 0.18 us (measured: step 2562, 0.1699 us, element 3485 at -0.002), with
/// the summary of the steps before it and the recording closed.
#[test]
fn a_folded_corner_stops_the_run_when_the_scene_asks() {
    let d = scratch("large-droplet-fold");
    let out = d.join("run");
    let text = std::fs::read_to_string(repo().join("scenes/large-droplet.toml")).unwrap();
    let text = text.replacen("bulk_modulus_pa = 2.2e9", "bulk_modulus_pa = 2.2e9\nstop_when_folded = true", 1);
    assert!(text.contains("stop_when_folded"), "the scene's [liquid] changed");
    let scene = d.join("large-droplet-fold.toml");
    std::fs::write(&scene, text).unwrap();
    let o = coupler(&[
        "run",
        scene.to_str().unwrap(),
        "--quiet",
        "--in-process",
        "--end-time",
        "2e-7",
        "--record-every",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    for needle in ["liquid unstable", "folded element", "in element", "liquid.stop_when_folded"] {
        assert!(err.contains(needle), "{needle}: {err}");
    }
    let summary: serde_json::Value = read_summary(&out);
    let why = summary["interrupted"].as_str().unwrap_or_default();
    assert!(why.contains("folded element"), "{summary}");
    let t = summary["time_s"].as_f64().unwrap();
    assert!((1.6e-7..1.8e-7).contains(&t), "stopped at {t:e} s");
    let (_, closed) = read_mcap(&out.join("recording.mcap"));
    assert!(closed, "the recording was not closed");
}

/// The scene with the 5 nm scenes' relay keys (`rezone_below_quality =
/// 0.5`, `rezone_smoothing = "affine"`, `rezone_contact_line = "relay"`)
/// and `stop_when_folded`, to 0.3 us: where the rezones leave the mesh
/// below the tangling warning (0.2636 us, 0.173), its base, within the
/// bottom face, is relayed to ring 8 with the ring's corners laid out from
/// the round line (`liquid_solver::relay::RING_CORNER_ANGLE_DEG`), which
/// lifts it to 0.201, and the rezones after it keep it fair (measured
/// 0.329 at 0.3 us, every tenth step recorded; to 1 us the run never
/// folds, README *The micrometre droplet*). With the corners left on the line that relay would invert
/// an element and is refused: no relay, 0.12 by 0.29 us, a fold at 0.37 us.
#[test]
fn the_micrometre_drop_relayed_to_a_ring_keeps_its_mesh() {
    let d = scratch("large-droplet-relay");
    let out = d.join("run");
    let text = std::fs::read_to_string(repo().join("scenes/large-droplet.toml")).unwrap();
    let keys = "rezone_below_quality = 0.5\nrezone_smoothing = \"affine\"\nrezone_contact_line = \"relay\"\nstop_when_folded = true";
    let text = text.replacen("bulk_modulus_pa = 2.2e9", &format!("bulk_modulus_pa = 2.2e9\n{keys}"), 1);
    assert!(text.contains("rezone_contact_line"), "the scene's [liquid] changed");
    let scene = d.join("large-droplet-relay.toml");
    std::fs::write(&scene, text).unwrap();
    run_scene(&scene, &out, &["--in-process", "--end-time", "3e-7", "--record-every", "10"]);
    let summary: serde_json::Value = read_summary(&out);
    let mesh = &summary["liquid_mesh"];
    let (header, rows) = observables_csv(&out);
    let last = rows.last().unwrap();
    let (quality, t) = (last[column(&header, "liquid.min_scaled_jacobian")], last[column(&header, "time_s")]);
    println!(
        "{} relays, {} rezones, smallest scaled Jacobian {quality:.3} at {t:.4e} s; {mesh}",
        mesh["relays"], mesh["rezones"]
    );
    assert_eq!(mesh["relays"], 1, "one ring relay: {mesh}");
    assert!(mesh["folded_from_s"].is_null() && summary["interrupted"].is_null(), "{summary}");
    assert!(quality > 0.25, "the relayed mesh stays fair: {quality}");
}
