//! `coupler bench --quick` (the CI subset of the work-precision benchmark,
//! about 1.5 minutes on two cores): the CSV, the markdown table and the PNG
//! exist and are well formed, no cell holds a NaN, every finished row has a
//! finite error and wall time, and the errors are the figures they claim:
//! the spreading scene's contact radius converges (the smaller step is the
//! closer to the finest run), the oscillating drop's period and the
//! ellipsoid's radius sit where the analysis puts them.
//!
//!   cargo test -p tests --test bench_quick -- --nocapture
//!
//! (With `--release` it builds and runs the binaries of `target/release`.)

use tests::*;

#[test]
fn quick_bench_writes_a_consistent_table_and_plot() {
    let d = scratch("bench-quick");
    let o = coupler(&["bench", "--quick", "--out", d.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "coupler bench --quick failed:\n{stderr}");

    let csv = std::fs::read_to_string(d.join("bench.csv")).expect("bench.csv");
    let md = std::fs::read_to_string(d.join("bench.md")).expect("bench.md");
    for (name, text) in [("bench.csv", &csv), ("bench.md", &md)] {
        let lower = text.to_lowercase();
        assert!(
            !lower.contains("nan") && !lower.contains("inf,"),
            "{name} holds a non-finite value:\n{text}"
        );
    }
    let bench = CsvTable::parse("bench.csv", &csv);
    let (col, f, rows) = (|n: &str| bench.col(n), |r: &[String], n: &str| bench.num(r, n), &bench.rows);
    assert!(rows.len() >= 10, "{csv}");
    // The markdown table: a header, a rule and a line per run.
    let table: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
    assert_eq!(table.len(), rows.len() + 2, "{md}");
    assert!(table[1].starts_with("|---"), "{md}");

    let find = |scene: &str, scheme: &str, dt: &str| -> &Vec<String> {
        rows.iter()
            .find(|r| r[col("scene")] == scene && r[col("scheme")] == scheme && r[col("dt")] == dt)
            .unwrap_or_else(|| panic!("no row {scene} {scheme} {dt}:\n{csv}"))
    };
    for r in rows {
        assert_eq!(r[col("status")], "ok", "every quick run finishes: {r:?}");
        let (wall, error, steps) = (f(r, "wall_s"), f(r, "error"), f(r, "steps"));
        assert!(wall.is_finite() && wall > 0.0, "{r:?}");
        assert!(error.is_finite() && error >= 0.0, "{r:?}");
        assert!(steps >= 1.0 && f(r, "iterations") >= steps, "{r:?}");
        assert!(f(r, "dt_s") > 0.0 && f(r, "estimate_s") > 0.0, "{r:?}");
    }
    for scene in ["ellipsoid-relaxation", "oscillating-drop", "equilibrium-50", "droplet-spreading"] {
        assert!(rows.iter().any(|r| r[col("scene")] == scene), "no {scene} row");
    }

    let se = "serial-explicit";
    // Spreading against its finest run (the estimate times 0.5): converges.
    // Measured 1.5e-4 at the estimate, 8.8e-4 at twice it.
    let spread = |dt| f(find("droplet-spreading", se, dt), "error");
    assert_eq!(spread("auto x 0.5"), 0.0, "the reference against itself");
    let (e1, e2) = (spread("auto x 1"), spread("auto x 2"));
    assert!(
        e1 > 0.0 && e1 <= e2 && e2 < 1e-2,
        "spreading: error {e1:e} at the estimate, {e2:e} at twice it"
    );
    // The step doubles exactly.
    let dt = |r: &Vec<String>| f(r, "dt_s");
    let (d1, d2) = (
        dt(find("droplet-spreading", se, "auto x 1")),
        dt(find("droplet-spreading", se, "auto x 2")),
    );
    assert!((d2 / d1 - 2.0).abs() < 1e-12, "{d1:e} {d2:e}");

    // On the rigid plate the liquid subcycles at its own step and the
    // coupling step sets how often the adhesion is re-cut (the wall model
    // holds the nodes in between): the difference from the 5 fs run grows
    // with the step (measured 5.2e-4, 9.9e-4 and 3.6e-3 at 0.5, 1 and 2
    // times the 139.5 fs estimate). Bar: growing, within 2e-3 at the
    // estimate and 1e-2 at twice it.
    assert_eq!(f(find("equilibrium-50", se, "5 fs"), "error"), 0.0);
    let plate = |dt: &str| f(find("equilibrium-50", se, dt), "error");
    let (p0, p1, p2) = (plate("auto x 0.5"), plate("auto x 1"), plate("auto x 2"));
    assert!(
        p0 > 0.0 && p0 <= p1 && p1 <= p2 && p1 < 2e-3 && p2 < 1e-2,
        "equilibrium-50: error {p0:e}, {p1:e}, {p2:e} at 0.5, 1 and 2 times the estimate"
    );
    let implicit = find("equilibrium-50", "serial-implicit/aitken", "auto x 1");
    assert!(
        f(implicit, "iterations") > f(implicit, "steps"),
        "implicit steps iterate: {implicit:?}"
    );

    // The oscillating drop's period against Rayleigh: +0.41 % when measured
    // over 250 ps (+0.49 % in the standalone validation over 700 ps); bar:
    // within a third of it, so a period fitted to the wrong signal or
    // compared with the wrong Rayleigh period fails.
    let pe = f(find("oscillating-drop", se, "auto x 2"), "error");
    assert!((pe - 0.0041).abs() < 0.0041 / 3.0, "period error {pe:e} (bar 4.1e-3 +- a third)");
    // The ellipsoid's radius after 20 ps against the compressible
    // Young-Laplace radius: 2.16e-4 when measured (not yet relaxed); bar:
    // within a third of it.
    for dt in ["auto x 1", "auto x 2"] {
        let e = f(find("ellipsoid-relaxation", se, dt), "error");
        assert!(
            (e - 2.16e-4).abs() < 2.16e-4 / 3.0,
            "ellipsoid at {dt}: radius error {e:e} (bar 2.16e-4 +- a third)"
        );
    }

    // The PNG: a valid signature and an 800 x 500 image header.
    let png = std::fs::read(d.join("work-precision.png")).expect("work-precision.png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&png[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    assert_eq!((be(&png[16..20]), be(&png[20..24])), (800, 500));
    assert!(png.len() > 2000, "{} bytes", png.len());
    println!("{md}");
}
