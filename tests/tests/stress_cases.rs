//! Stress cases on the default spreading scene (mesh 1, elastic copper),
//! each a short in-process run of the real solvers: a drop thrown at the
//! substrate from farther away, nearly complete wetting, strong
//! hydrophobicity, a substrate whose surface stress makes it unstable, and a
//! coupling step far above the stable one. Each either finishes with every
//! number it wrote finite, or stops with the guard's or the builder's message
//! (exit 3 or 1, never a panic, never a hang), its recording closed.

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};
use tests::*;

/// The default spreading scene with `edits` (from, to) applied; each `from`
/// must be in the scene, so a changed scene fails here rather than testing
/// something else.
fn spreading_with(dir: &Path, name: &str, edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(repo().join("scenes/droplet-spreading.toml")).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "the spreading scene has no `{from}`");
        text = text.replace(from, to);
    }
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// Runs the scene in process for at most `steps` coupling steps; fails if it
/// takes longer than `within`.
fn run(scene: &str, out: &Path, steps: u32, within: Duration) -> Output {
    let t0 = Instant::now();
    let steps = steps.to_string();
    let o = coupler(&[
        "run",
        scene,
        "--in-process",
        "--quiet",
        "--max-steps",
        &steps,
        "--out",
        out.to_str().unwrap(),
    ]);
    let took = t0.elapsed();
    assert!(took < within, "{scene} took {took:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{scene}: {err}");
    o
}

/// Every number the run wrote (CSV series, summary) is finite, and the
/// recording was closed with its summary section.
fn outputs_are_finite(out: &Path) {
    for csv in ["observables.csv", "steps.csv"] {
        let text = std::fs::read_to_string(out.join(csv)).unwrap_or_else(|e| panic!("{csv}: {e}"));
        let mut rows = 0;
        for line in text.lines().skip(1) {
            for cell in line.split(',').filter(|c| !c.is_empty()) {
                if let Ok(v) = cell.parse::<f64>() {
                    assert!(v.is_finite(), "{csv}: {cell} in `{line}`");
                }
            }
            rows += 1;
        }
        assert!(rows > 0, "{csv} has no rows");
    }
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    for bad in ["NaN", "inf", "null"] {
        assert!(!summary.contains(bad), "summary.json holds `{bad}`: {summary}");
    }
    let (msgs, closed) = read_mcap(&out.join("recording.mcap"));
    assert!(closed && !msgs.is_empty(), "the recording was not closed");
}

#[test]
fn a_drop_thrown_from_farther_away_lands_and_spreads() {
    let d = scratch("stress-thrown");
    // The lowest point 2 nm above the copper (0.25 nm in the scene), moving
    // down at 1000 m/s: it lands after about 2 ps, 33 steps.
    let s = spreading_with(
        &d,
        "thrown",
        &[(
            "center_m = [0.0, 0.0, 5.25e-9]",
            "center_m = [0.0, 0.0, 7.0e-9]\ninitial_velocity_m_per_s = [0.0, 0.0, -1000.0]",
        )],
    );
    let out = d.join("out");
    let o = run(&s, &out, 45, Duration::from_secs(240));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    outputs_are_finite(&out);
    let (h, rows) = observables_csv(&out);
    let area = h.iter().position(|c| c == "liquid.wetted_area_m2").unwrap();
    assert!(rows.last().unwrap()[area] > 0.0, "the drop never touched");
}

#[test]
fn nearly_complete_wetting_and_strong_hydrophobicity_run() {
    let d = scratch("stress-angles");
    for angle in ["1.0", "150.0"] {
        let s = spreading_with(
            &d,
            &format!("theta-{angle}"),
            &[("target_contact_angle_deg = 50.0", &format!("target_contact_angle_deg = {angle}"))],
        );
        let out = d.join(format!("out-{angle}"));
        let o = run(&s, &out, 8, Duration::from_secs(240));
        assert!(o.status.success(), "{angle} deg: {}", String::from_utf8_lossy(&o.stderr));
        outputs_are_finite(&out);
    }
}

#[test]
fn a_substrate_past_its_gurtin_murdoch_limit_is_refused_at_the_start() {
    let d = scratch("stress-soft");
    // The paper's copper surface stress is stable on this mesh down to
    // E = 4.6e10 Pa (solid-solver's stability tests); 3e10 Pa is past it.
    let s = spreading_with(&d, "soft", &[("youngs_modulus_pa = 1.2e11", "youngs_modulus_pa = 3.0e10")]);
    let o = run(&s, &d.join("out"), 5, Duration::from_secs(120));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    for want in [
        "unstable",
        "negative eigenvalue",
        "substrate.youngs_modulus_pa",
        "substrate.mu_s_n_per_m",
    ] {
        assert!(err.contains(want), "stderr should name `{want}`: {err}");
    }
}

#[test]
fn a_step_far_above_the_limit_stops_with_the_guards_message() {
    let d = scratch("stress-dt");
    // 1 ps against the automatic 119 fs.
    let s = spreading_with(&d, "huge-dt", &[("dt_s = \"auto\"", "dt_s = 1.0e-12")]);
    let out = d.join("out");
    let o = run(&s, &out, 20, Duration::from_secs(120));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    for want in ["unstable at step", "stable dt", "dt in use"] {
        assert!(err.contains(want), "stderr should name `{want}`: {err}");
    }
    let (_, closed) = read_mcap(&out.join("recording.mcap"));
    assert!(closed, "the recording was not closed");
}
