//! `coupler bench --scaling --quick` (the scaling benchmark at its two
//! smallest sizes, about 15 s): the CSV and the markdown table exist and are
//! well formed, every series has both sizes with finite positive times and a
//! finite slope, the sizes grow, the adhesion rows count their point-face
//! pairs, and bad flags are refused with the flag named. No timing is
//! asserted (the machine is shared): the figures are the benchmark's to print.
//!
//!   cargo test -p tests --test bench_scaling -- --nocapture
//!
//! (With `--release` it builds and runs the binaries of `target/release`.)

use tests::*;

const SERIES: [&str; 5] = ["liquid", "solid", "adhesion-growing", "adhesion-refined", "coupled"];

#[test]
fn quick_scaling_bench_writes_finite_times_and_slopes() {
    let d = scratch("bench-scaling");
    let o = coupler(&["bench", "--scaling", "--quick", "--out", d.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "coupler bench --scaling --quick failed:\n{stderr}");
    println!("{stdout}");

    let csv = std::fs::read_to_string(d.join("scaling.csv")).expect("scaling.csv");
    let md = std::fs::read_to_string(d.join("scaling.md")).expect("scaling.md");
    assert!(stdout.contains(md.trim()), "the table is printed as written");
    let table = CsvTable::parse("scaling.csv", &csv);
    let (col, f, rows) = (|n: &str| table.col(n), |r: &[String], n: &str| table.num(r, n), &table.rows);
    for series in SERIES {
        let of: Vec<&Vec<String>> = rows.iter().filter(|r| r[col("series")] == series).collect();
        assert_eq!(of.len(), 2, "{series}: two sizes in the quick run\n{csv}");
        for r in &of {
            for n in ["wall_s_per_step", "us_per_unit_step"] {
                let v = f(r, n);
                assert!(v.is_finite() && v > 0.0, "{series}: {n} = {v} in {r:?}");
            }
            assert!(f(r, "steps") >= 1.0, "{r:?}");
        }
        let (small, large) = (f(of[0], "count"), f(of[1], "count"));
        assert!(large > 1.5 * small, "{series}: the second size is larger ({small} -> {large})");
        // The slope is the least-squares one of the two rows (for two
        // points the line through them), the same on both rows.
        let slope = f(of[0], "slope");
        let want = (f(of[1], "wall_s_per_step") / f(of[0], "wall_s_per_step")).ln() / (large / small).ln();
        assert!(
            (slope - want).abs() < 1e-9 * want.abs().max(1.0),
            "{series}: slope {slope} against {want}"
        );
        assert_eq!(of[1][col("slope")], of[0][col("slope")]);
        let adhesion = series.starts_with("adhesion");
        for r in &of {
            assert_eq!(r[col("unit")], if adhesion { "points" } else { "elements" }, "{r:?}");
            if adhesion {
                // Each point meets at least one partner face within the cutoff.
                assert!(f(r, "pairs") >= f(r, "count"), "{r:?}");
                assert!(f(r, "slope_pairs").is_finite(), "{r:?}");
            } else {
                assert_eq!(r[col("pairs")], "0", "{r:?}");
            }
        }
        assert!(
            md.lines().any(|l| l.starts_with(&format!("| {series} | {slope:.3} |"))),
            "scaling.md has the slope of {series}:\n{md}"
        );
    }
    assert_eq!(rows.len(), 2 * SERIES.len(), "{csv}");
    let lower = md.to_lowercase();
    assert!(!lower.contains("nan") && !lower.contains("inf"), "{md}");
}

#[test]
fn bad_scaling_flags_are_refused_naming_the_flag() {
    let d = scratch("bench-scaling-bad");
    let out = d.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--only", "nothing"],
            "--only \"nothing\" matches no series of --scaling (valid: liquid, solid",
        ),
        (vec!["--threads", "0"], "--threads must be at least 1"),
        (vec!["--stability"], "'--scaling' cannot be used with '--stability'"),
    ] {
        let mut all = vec!["bench", "--scaling", "--out", out];
        all.extend(&args);
        let o = coupler(&all);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
    assert!(!d.join("scaling.csv").exists(), "nothing is written on bad input");
}
