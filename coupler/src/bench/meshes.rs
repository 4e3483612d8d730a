//! `coupler bench --meshes`: the default spreading drop on meshes 1, 2 and
//! 3 (the seed's figures 12 and 13), side by side in one run.
//!
//! Each mesh's scene (`droplet-spreading.toml`, `spreading-mesh2.toml`,
//! `spreading-mesh3.toml`: the same drop, copper and angle) runs through
//! `coupler run --in-process` at its automatic step to the same end time,
//! every step recorded. Each coarser mesh is compared with mesh 3: the
//! largest and the median relative difference of the contact radius from
//! 2 ps on (times within a step of a jump of mesh 3's radius, a ring of
//! faces joining the line, left out: `super::contact_radius_difference`),
//! the same for the wetted area and the apex height, and the final tilt
//! angle of the contact-line faces. Writes `meshes.csv`, `meshes.md`,
//! `meshes-radius.png` and `meshes-tilt.png` (the curves against time).

use super::{cell, contact_radius_difference, interpolate, num, BenchArgs, Line, Outcome, RunData, Runner, Scheme};
use anyhow::Context;
use interface::scene::TimeStep;
use std::fmt::Write as _;
use std::path::Path;

/// End time, s (`--quick`: 3 ps, meshes 1 and 2).
const END_TIME_S: f64 = 2.0e-11;
const QUICK_END_TIME_S: f64 = 3.0e-12;

/// The curves are compared from this time on, s (the first ring of faces
/// joins the line at about 1.6 ps on mesh 1).
const COMPARE_FROM_S: f64 = 2.0e-12;

/// Within this time of a jump of the reference radius a time is left out,
/// s: a step of mesh 3 is at most about 0.1 ps.
const JUMP_WINDOW_S: f64 = 2.0e-13;

/// What one mesh measured.
struct Row {
    mesh: u8,
    status: &'static str,
    detail: String,
    steps: u64,
    wall_s: f64,
    contact_radius_m: f64,
    wetted_area_m2: f64,
    apex_height_m: f64,
    tilt_angle_deg: f64,
    /// (largest, median) relative differences from the finest mesh.
    radius_difference: [f64; 2],
    area_difference: [f64; 2],
    apex_difference: [f64; 2],
}

/// A column of a run against time, from [`COMPARE_FROM_S`] on.
fn series(d: &RunData, name: &str) -> anyhow::Result<Vec<[f64; 2]>> {
    let t = d.column("time_s")?;
    let v = d.column(name)?;
    Ok(t.into_iter()
        .zip(v)
        .filter(|s| s.0 >= COMPARE_FROM_S)
        .map(|(t, v)| [t, v])
        .collect())
}

/// The largest and the median relative difference of `run` from `reference`
/// at `run`'s times within the reference's span.
fn differences(run: &[[f64; 2]], reference: &[[f64; 2]]) -> [f64; 2] {
    let (start, end) = match (reference.first(), reference.last()) {
        (Some(a), Some(b)) if reference.len() >= 2 => (a[0], b[0]),
        _ => return [f64::NAN; 2],
    };
    let mut d: Vec<f64> = run
        .iter()
        .filter(|s| s[0] >= start && s[0] <= end)
        .map(|s| (s[1] / interpolate(reference, s[0]) - 1.0).abs())
        .filter(|e| e.is_finite())
        .collect();
    if d.is_empty() {
        return [f64::NAN; 2];
    }
    d.sort_by(f64::total_cmp);
    [d[d.len() - 1], d[d.len() / 2]]
}

/// Runs the comparison and writes its files.
pub(super) fn run(runner: &Runner, args: &BenchArgs) -> anyhow::Result<()> {
    let (end, meshes): (f64, &[u8]) = if args.quick {
        (QUICK_END_TIME_S, &[1, 2])
    } else {
        (END_TIME_S, &[1, 2, 3])
    };
    let started = std::time::Instant::now();
    let mut runs: Vec<(Row, Option<RunData>)> = Vec::new();
    for &mesh in meshes {
        let name = if mesh == 1 {
            "droplet-spreading".to_string()
        } else {
            format!("spreading-mesh{mesh}")
        };
        let src = args.scenes.join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&src).with_context(|| format!("reading {}", src.display()))?;
        let scene = runner.runs.join(format!("meshes-{mesh}.toml"));
        // VTK frames off: the comparison needs the series only.
        std::fs::write(&scene, text.replace("vtk = true", "vtk = false")).with_context(|| format!("writing {}", scene.display()))?;
        eprintln!("bench --meshes: mesh {mesh}: to {end:.3e} s");
        let mut row = Row {
            mesh,
            status: "ok",
            detail: String::new(),
            steps: 0,
            wall_s: 0.0,
            contact_radius_m: f64::NAN,
            wetted_area_m2: f64::NAN,
            apex_height_m: f64::NAN,
            tilt_angle_deg: f64::NAN,
            radius_difference: [f64::NAN; 2],
            area_difference: [f64::NAN; 2],
            apex_difference: [f64::NAN; 2],
        };
        let data = match runner.run(
            &scene,
            &format!("meshes-{mesh}"),
            Scheme::SerialExplicit,
            TimeStep::Auto,
            end,
            1,
            None,
        ) {
            Outcome::Done(d) => {
                row.steps = d.steps;
                row.wall_s = d.wall_s;
                let last = |n: &str| d.column(n).map(|c| c.last().copied().unwrap_or(f64::NAN));
                row.contact_radius_m = last("liquid.contact_radius_m")?;
                row.wetted_area_m2 = last("liquid.wetted_area_m2")?;
                row.apex_height_m = last("liquid.apex_height_m")?;
                row.tilt_angle_deg = last("liquid.tilt_angle_deg")?;
                Some(d)
            }
            Outcome::Unstable(m) => {
                (row.status, row.detail) = ("unstable", m);
                None
            }
            Outcome::Failed(m) => {
                (row.status, row.detail) = ("failed", m);
                None
            }
        };
        eprintln!(
            "bench --meshes: mesh {mesh}: {} in {:.1} s, contact radius {:.4e} m {}",
            row.status, row.wall_s, row.contact_radius_m, row.detail
        );
        runs.push((row, data));
    }
    // Against the finest mesh that finished.
    if let Some(k) = runs.iter().rposition(|(_, d)| d.is_some()) {
        let reference = runs[k].1.as_ref().expect("finished");
        let (radius, area, apex) = (
            series(reference, "liquid.contact_radius_m")?,
            series(reference, "liquid.wetted_area_m2")?,
            series(reference, "liquid.apex_height_m")?,
        );
        let finest = runs[k].0.mesh;
        for (row, data) in runs.iter_mut() {
            let Some(d) = data.as_ref() else { continue };
            let run_radius = series(d, "liquid.contact_radius_m")?;
            let (largest, _, _) = contact_radius_difference(&run_radius, &radius, JUMP_WINDOW_S);
            row.radius_difference = [largest, differences(&run_radius, &radius)[1]];
            row.area_difference = differences(&series(d, "liquid.wetted_area_m2")?, &area);
            row.apex_difference = differences(&series(d, "liquid.apex_height_m")?, &apex);
            if row.mesh == finest {
                row.detail = "the reference".into();
            }
        }
    }
    write_files(&args.out, &runs, end, started.elapsed().as_secs_f64())?;
    println!(
        "bench --meshes: {} meshes in {:.0} s; {}/meshes.csv, meshes.md, meshes-radius.png, meshes-tilt.png",
        runs.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

/// Writes meshes.csv, meshes.md and the two plots.
fn write_files(out: &Path, runs: &[(Row, Option<RunData>)], end_s: f64, total_s: f64) -> anyhow::Result<()> {
    let mut csv = String::from(
        "mesh,end_time_s,status,steps,wall_s,contact_radius_m,wetted_area_m2,apex_height_m,tilt_angle_deg,contact_radius_difference_max,contact_radius_difference_median,wetted_area_difference_max,wetted_area_difference_median,apex_height_difference_max,apex_height_difference_median,detail\n",
    );
    let mut md = format!(
        "The default spreading drop on meshes {} ({:.0} s in all), each to {:.1} ps at its automatic step; differences from the finest mesh from 2 ps on (largest / median).\n\n",
        runs.iter().map(|(r, _)| r.mesh.to_string()).collect::<Vec<_>>().join(", "),
        total_s,
        end_s * 1e12
    );
    md.push_str("| mesh | status | steps | wall (s) | contact radius (nm) | wetted area (nm²) | apex (nm) | tilt (deg) | contact radius vs finest | wetted area vs finest | apex vs finest |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    let pair = |d: [f64; 2]| {
        if d[0].is_finite() {
            format!("{:.2e} / {:.2e}", d[0], d[1])
        } else {
            "-".into()
        }
    };
    let fmt = |v: f64, scale: f64, digits: usize| {
        if v.is_finite() {
            format!("{:.*}", digits, v * scale)
        } else {
            "-".into()
        }
    };
    for (r, _) in runs {
        let _ = writeln!(
            csv,
            "{},{:e},{},{},{:e},{},{},{},{},{},{},{},{},{},{},{}",
            r.mesh,
            end_s,
            r.status,
            r.steps,
            r.wall_s,
            num(r.contact_radius_m),
            num(r.wetted_area_m2),
            num(r.apex_height_m),
            num(r.tilt_angle_deg),
            num(r.radius_difference[0]),
            num(r.radius_difference[1]),
            num(r.area_difference[0]),
            num(r.area_difference[1]),
            num(r.apex_difference[0]),
            num(r.apex_difference[1]),
            cell(&r.detail)
        );
        let status = if r.status == "ok" {
            "ok".to_string()
        } else {
            format!("{}: {}", r.status, r.detail.replace('|', "/"))
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {} | {} |",
            r.mesh,
            status,
            r.steps,
            r.wall_s,
            fmt(r.contact_radius_m, 1e9, 4),
            fmt(r.wetted_area_m2, 1e18, 3),
            fmt(r.apex_height_m, 1e9, 4),
            fmt(r.tilt_angle_deg, 1.0, 1),
            pair(r.radius_difference),
            pair(r.area_difference),
            pair(r.apex_difference),
        );
    }
    std::fs::write(out.join("meshes.csv"), csv).context("writing meshes.csv")?;
    std::fs::write(out.join("meshes.md"), md).context("writing meshes.md")?;

    const COLOURS: [[u8; 3]; 3] = [[31, 119, 180], [214, 39, 40], [44, 160, 44]];
    for (file, column, title, ylabel, scale) in [
        (
            "meshes-radius.png",
            "liquid.contact_radius_m",
            "contact radius against time, meshes 1-3",
            "contact radius, nm",
            1e9,
        ),
        (
            "meshes-tilt.png",
            "liquid.tilt_angle_deg",
            "tilt of the contact-line faces, meshes 1-3",
            "tilt angle, deg",
            1.0,
        ),
    ] {
        let mut lines: Vec<Line> = Vec::new();
        for (k, (r, d)) in runs.iter().enumerate() {
            let Some(d) = d else { continue };
            let (t, v) = (d.column("time_s")?, d.column(column)?);
            // Before contact the tilt is undefined (0 with no contact line).
            let (x, y): (Vec<f64>, Vec<f64>) = t
                .iter()
                .zip(&v)
                .filter(|(_, v)| **v > 0.0)
                .map(|(t, v)| (t * 1e12, v * scale))
                .unzip();
            lines.push((format!("mesh {}", r.mesh), COLOURS[k % COLOURS.len()], x, y));
        }
        let series: Vec<crate::plot::Series> = lines.iter().map(|(_, c, x, y)| crate::plot::Series { x, y, colour: *c }).collect();
        let legend: Vec<(&str, [u8; 3])> = lines.iter().map(|(l, c, _, _)| (l.as_str(), *c)).collect();
        crate::plot::plot_with_legend(&out.join(file), title, "time, ps", ylabel, &series, false, &legend)?;
    }
    Ok(())
}
