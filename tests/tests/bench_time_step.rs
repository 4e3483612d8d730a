//! Benchmark (ignored by default): the default spreading scene (mesh 1) at
//! the seed's 5 fs and at its automatic coupling step, back to back, in one
//! process on one thread. Prints both wall times, their ratio and the
//! largest relative differences of the contact radius and the wetted area
//! at the automatic run's steps against the 5 fs run interpolated there (from
//! 0.5 ps on, once the drop touches); fails when the contact radius differs
//! by 1 % or more. The contact radius jumps when a ring of faces joins the
//! contact line (0.97 to 1.53 nm near 1.35 ps): a step within one coupling
//! step of a jump of the 5 fs curve is left out of the comparison (the
//! count is printed), since there the two curves differ by when within the
//! coupling step the ring joined.
//!
//!   cargo test --release -p tests --test bench_time_step -- --ignored --nocapture
//!
//! MMCL_BENCH_END (s, default 3e-12) sets the simulated time; 3 ps takes
//! about four minutes, nearly all of it the 5 fs run.

use tests::*;

/// (time, contact radius, wetted area) per recorded step, and the run's
/// step count and wall time, s.
fn spreading(scene: &std::path::Path, out: &std::path::Path, end: &str, record_every: &str) -> (Vec<[f64; 3]>, u64, f64) {
    let o = coupler(&[
        "run",
        scene.to_str().unwrap(),
        "--in-process",
        "--threads",
        "1",
        "--quiet",
        "--end-time",
        end,
        "--record-every",
        record_every,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = observables_csv(out);
    let c = |n: &str| h.iter().position(|x| x == n).unwrap_or_else(|| panic!("no column {n}"));
    let (t, r, a) = (c("time_s"), c("liquid.contact_radius_m"), c("liquid.wetted_area_m2"));
    let summary: serde_json::Value = read_summary(out);
    let series = rows.iter().map(|row| [row[t], row[r], row[a]]).collect();
    (series, summary["steps"].as_u64().unwrap(), summary["wall_s"].as_f64().unwrap())
}

/// Column `k` of `series` linearly interpolated at time `t`.
fn at(series: &[[f64; 3]], t: f64, k: usize) -> f64 {
    let i = series.partition_point(|s| s[0] < t).clamp(1, series.len() - 1);
    let (a, b) = (series[i - 1], series[i]);
    a[k] + (b[k] - a[k]) * (t - a[0]) / (b[0] - a[0])
}

#[test]
#[ignore]
fn automatic_step_against_the_seeds_5_fs() {
    let end = std::env::var("MMCL_BENCH_END").unwrap_or_else(|_| "3e-12".into());
    let d = scratch("bench-time-step");
    let text = std::fs::read_to_string(repo().join("scenes/droplet-spreading.toml")).unwrap();
    assert!(text.contains("dt_s = \"auto\""), "the scene's time step changed");
    let seed = d.join("spreading-5fs.toml");
    std::fs::write(&seed, text.replace("dt_s = \"auto\"", "dt_s = 5.0e-15")).unwrap();
    // The 5 fs run records every 60 fs, about as often as the automatic run
    // steps (30-119 fs): the observables (which integrate the adhesion
    // again) cost the two runs alike.
    let (fine, steps_fine, wall_fine) = spreading(&seed, &d.join("5fs"), &end, "12");
    let (auto, steps_auto, wall_auto) = spreading(&repo().join("scenes/droplet-spreading.toml"), &d.join("auto"), &end, "1");
    let window = auto.get(2).map_or(0.0, |s| s[0] - auto[1][0]);
    let jumps = |t: f64| {
        let r: Vec<f64> = fine.iter().filter(|s| (s[0] - t).abs() <= window).map(|s| s[1]).collect();
        let (lo, hi) = r.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
        hi > 1.05 * lo
    };
    let (mut dr, mut da, mut skipped) = (0.0f64, 0.0f64, 0);
    for s in auto.iter().filter(|s| s[0] >= 5e-13 && s[0] <= fine.last().unwrap()[0]) {
        let (r, a) = (at(&fine, s[0], 1), at(&fine, s[0], 2));
        da = da.max(((s[2] - a) / a).abs());
        if jumps(s[0]) {
            skipped += 1;
            continue;
        }
        dr = dr.max(((s[1] - r) / r).abs());
    }
    println!(
        "{end} s: 5 fs {steps_fine} steps in {wall_fine:.1} s; automatic {steps_auto} steps in {wall_auto:.1} s; speed-up {:.2}",
        wall_fine / wall_auto
    );
    println!("largest relative difference from 0.5 ps on: contact radius {dr:.2e} ({skipped} steps next to a jump left out), wetted area {da:.2e}");
    assert!(dr < 1e-2, "contact radius differs by {dr:e}");
}
