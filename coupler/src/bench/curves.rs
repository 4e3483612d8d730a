//! `coupler bench --meshes` and `coupler bench --angles`: the default
//! spreading drop with one thing changed at a time, its curves side by side
//! in one run. Every variant runs through `coupler run --in-process` at its
//! automatic step to the same end time, every step recorded.
//!
//! **Meshes** (the seed's figures 12 and 13): `droplet-spreading.toml`,
//! `spreading-mesh2.toml`, `spreading-mesh3.toml` (the same drop, copper
//! and angle on meshes 1, 2 and 3). Each coarser mesh is compared with mesh
//! 3: the largest and the median relative difference of the contact radius
//! from 2 ps on (times within a step of a jump of mesh 3's radius, a ring of
//! faces joining the line, left out of the largest:
//! `super::contact_radius_difference`), the same for the wetted area and
//! the apex height. Writes `meshes.csv`, `meshes.md`, `meshes-radius.png`
//! and `meshes-tilt.png`.
//!
//! **Angles** (the seed's figures 10 and 11): the default scene at target
//! angles 50, 90 and 120 degrees (`capillarity.target_contact_angle_deg`,
//! the calibrated wetting tension of each; the equilibrium scenes' three).
//! When the curves separate: the first time, once both drops are in
//! contact, at which the wetted areas of the most and the least wetting
//! angle differ by more than [`SEPARATION`] of the larger (the area is
//! smooth; the contact radius jumps by a ring's spacing), and the same for
//! the contact radius. Writes
//! `angles.csv`, `angles.md`, `angles-radius.png`, `angles-area.png` and
//! `angles-tilt.png`.
//!
//! **The angles to 1 ns** (`--angles --long`): the same three angles on
//! `droplet-spreading-1ns.toml` (the default drop with the rezone, the
//! relay and the held integral that make a 1 ns run last and pay) to the
//! seed's 1 ns, the three runs at once (each about half an hour of one
//! core), every 10th step recorded and a VTK frame every 50 ps. Writes
//! the same files under the stem `angles-1ns`, and `angles-1ns-angle.png`
//! (the fitted cap's contact angle). A run a step guard stops keeps its
//! curves up to the stop.

use super::{cell, contact_radius_difference, interpolate, num, with_table_keys, BenchArgs, Line, Outcome, RunData, Runner, Scheme};
use anyhow::Context;
use interface::scene::TimeStep;
use std::fmt::Write as _;
use std::path::Path;

/// End time of the mesh comparison, s (`--quick`: 3 ps, meshes 1 and 2).
const MESHES_END_TIME_S: f64 = 2.0e-11;
/// End time of the angles, s (`--quick`: 2 ps, 50 and 120 degrees).
const ANGLES_END_TIME_S: f64 = 3.0e-11;
const QUICK_END_TIME_S: f64 = 3.0e-12;
/// End time of `--angles --long` (the seed's), s (`--quick`: 2 ps, 50 and 120 degrees).
const LONG_ANGLES_END_TIME_S: f64 = 1.0e-9;
/// `--angles --long` records every this many coupling steps (the 1 ns
/// scene's own interval: some 2000 rows a run).
const LONG_RECORD_EVERY: u64 = 10;
/// `--angles --long` writes a VTK frame of each drop every this long, s.
const LONG_FRAME_EVERY_S: f64 = 5.0e-11;
const QUICK_ANGLES_END_TIME_S: f64 = 2.0e-12;

/// The curves are compared from this time on, s (the first ring of faces
/// joins the line at about 1.6 ps on mesh 1).
const COMPARE_FROM_S: f64 = 2.0e-12;

/// Within this time of a jump of the reference radius a time is left out,
/// s: a step of mesh 3 is at most about 0.1 ps.
const JUMP_WINDOW_S: f64 = 2.0e-13;

/// The relative difference at which two angles' curves have separated.
pub const SEPARATION: f64 = 0.05;

/// The target angles of `--angles`, degrees.
const ANGLES: [f64; 3] = [50.0, 90.0, 120.0];

/// One variant's run and its final values.
struct Run {
    label: String,
    status: &'static str,
    detail: String,
    steps: u64,
    wall_s: f64,
    contact_radius_m: f64,
    wetted_area_m2: f64,
    apex_height_m: f64,
    tilt_angle_deg: f64,
    /// The fitted cap's angle at the end, degrees.
    contact_angle_deg: f64,
    data: Option<RunData>,
}

impl Run {
    /// Keeps the run's observables `d` and their final values.
    fn take_curves(&mut self, d: RunData) -> anyhow::Result<()> {
        let last = |n: &str| d.column(n).map(|c| c.last().copied().unwrap_or(f64::NAN));
        self.contact_radius_m = last("liquid.contact_radius_m")?;
        self.wetted_area_m2 = last("liquid.wetted_area_m2")?;
        self.apex_height_m = last("liquid.apex_height_m")?;
        self.tilt_angle_deg = last("liquid.tilt_angle_deg")?;
        self.contact_angle_deg = last("liquid.contact_angle_deg")?;
        self.data = Some(d);
        Ok(())
    }
}

/// How the variants of a study run.
struct Study<'a> {
    /// Name of the study: the runs are `<prefix>-<k>` under `runs/`.
    prefix: &'a str,
    /// End time of every variant, s.
    end_s: f64,
    /// Observables every this many coupling steps (1: every step).
    record_every: u64,
    /// Whether the scenes' VTK frames are kept (every `output.every_s`).
    vtk: bool,
    /// Whether the variants run at once, each on `--threads` solver
    /// threads (the half-hour runs of the 1 ns angles), or one after another.
    concurrent: bool,
    /// The coupling step: the automatic one for every study (a fixed one
    /// only where a test needs a run stopped by a guard).
    step: TimeStep,
}

/// Runs each (label, scene text) as the study says.
fn run_variants(runner: &Runner, study: &Study, variants: &[(String, String)]) -> anyhow::Result<Vec<Run>> {
    if study.concurrent {
        std::thread::scope(|s| {
            let handles: Vec<_> = variants
                .iter()
                .enumerate()
                .map(|(k, (label, text))| s.spawn(move || run_variant(runner, study, k, label, text)))
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .map_err(|_| anyhow::anyhow!("a run of bench --{} panicked", study.prefix))?
                })
                .collect()
        })
    } else {
        variants
            .iter()
            .enumerate()
            .map(|(k, (label, text))| run_variant(runner, study, k, label, text))
            .collect()
    }
}

/// Runs one variant as `<prefix>-<k>` and reads its final values.
fn run_variant(runner: &Runner, study: &Study, k: usize, label: &str, text: &str) -> anyhow::Result<Run> {
    let (prefix, end_s) = (study.prefix, study.end_s);
    let tag = format!("{prefix}-{k}");
    let scene = runner.runs.join(format!("{tag}.toml"));
    let text = if study.vtk {
        text.to_string()
    } else {
        text.replace("vtk = true", "vtk = false")
    };
    std::fs::write(&scene, text).with_context(|| format!("writing {}", scene.display()))?;
    eprintln!("bench --{prefix}: {label}: to {end_s:.3e} s");
    let mut run = Run {
        label: label.to_string(),
        status: "ok",
        detail: String::new(),
        steps: 0,
        wall_s: 0.0,
        contact_radius_m: f64::NAN,
        wetted_area_m2: f64::NAN,
        apex_height_m: f64::NAN,
        tilt_angle_deg: f64::NAN,
        contact_angle_deg: f64::NAN,
        data: None,
    };
    match runner.run(&scene, &tag, Scheme::SerialExplicit, study.step, end_s, study.record_every, None) {
        Outcome::Done(d) => {
            (run.steps, run.wall_s) = (d.steps, d.wall_s);
            run.take_curves(d)?;
        }
        Outcome::Unstable(m) => {
            (run.status, run.detail) = ("unstable", m);
            // A guard's stop keeps the steps before it (`coupler run`
            // writes them): their curves are part of the study.
            let dir = runner.runs.join(&tag);
            if let Ok((header, rows)) = super::read_csv(&dir.join("observables.csv")) {
                let d = RunData {
                    steps: 0,
                    iterations: 0,
                    wall_s: 0.0,
                    header,
                    rows,
                };
                // The steps taken and their wall time: the summary of the
                // steps before the stop.
                let summary = std::fs::read_to_string(dir.join("summary.json"))
                    .ok()
                    .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
                let key = |k: &str| summary.as_ref().and_then(|v| v[k].as_f64());
                run.steps = key("steps").unwrap_or(0.0) as u64;
                run.wall_s = key("wall_s").unwrap_or(f64::NAN);
                run.take_curves(d)?;
            }
        }
        Outcome::Failed(m) => (run.status, run.detail) = ("failed", m),
    }
    eprintln!(
        "bench --{prefix}: {label}: {} in {:.1} s, contact radius {:.4e} m {}",
        run.status, run.wall_s, run.contact_radius_m, run.detail
    );
    Ok(run)
}

/// The final values' cells of a markdown row: status, steps, wall, contact
/// radius, wetted area, apex, tilt.
fn final_cells(r: &Run) -> String {
    let fmt = |v: f64, scale: f64, digits: usize| {
        if v.is_finite() {
            format!("{:.*}", digits, v * scale)
        } else {
            "-".into()
        }
    };
    let status = if r.status == "ok" {
        "ok".to_string()
    } else {
        format!("{}: {}", r.status, r.detail.replace('|', "/"))
    };
    format!(
        "{status} | {} | {:.1} | {} | {} | {} | {}",
        r.steps,
        r.wall_s,
        fmt(r.contact_radius_m, 1e9, 4),
        fmt(r.wetted_area_m2, 1e18, 3),
        fmt(r.apex_height_m, 1e9, 4),
        fmt(r.tilt_angle_deg, 1.0, 1)
    )
}

/// The final values' CSV cells, in the order of [`FINAL_COLUMNS`].
fn final_csv(r: &Run) -> String {
    format!(
        "{},{},{:e},{},{},{},{}",
        r.status,
        r.steps,
        r.wall_s,
        num(r.contact_radius_m),
        num(r.wetted_area_m2),
        num(r.apex_height_m),
        num(r.tilt_angle_deg)
    )
}

const FINAL_COLUMNS: &str = "status,steps,wall_s,contact_radius_m,wetted_area_m2,apex_height_m,tilt_angle_deg";

/// Plots `column` (times `scale`) of every finished run against time, ps.
fn plot_curves(out: &Path, file: &str, runs: &[Run], column: &str, title: &str, ylabel: &str, scale: f64) -> anyhow::Result<()> {
    const COLOURS: [[u8; 3]; 3] = [[31, 119, 180], [214, 39, 40], [44, 160, 44]];
    let mut lines: Vec<Line> = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        let Some(d) = &r.data else { continue };
        let (t, v) = (d.column("time_s")?, d.column(column)?);
        // Before contact the contact measures are 0 (no contact line).
        let (x, y): (Vec<f64>, Vec<f64>) = t
            .iter()
            .zip(&v)
            .filter(|(_, v)| **v > 0.0)
            .map(|(t, v)| (t * 1e12, v * scale))
            .unzip();
        lines.push((r.label.clone(), COLOURS[k % COLOURS.len()], x, y));
    }
    let series: Vec<crate::plot::Series> = lines.iter().map(|(_, c, x, y)| crate::plot::Series { x, y, colour: *c }).collect();
    let legend: Vec<(&str, [u8; 3])> = lines.iter().map(|(l, c, _, _)| (l.as_str(), *c)).collect();
    crate::plot::plot_with_legend(&out.join(file), title, "time, ps", ylabel, &series, false, &legend)
}

/// A column of a run against time, from [`COMPARE_FROM_S`] on (before, the
/// first ring of faces is joining and the contact measures are near zero).
pub(super) fn series(d: &RunData, name: &str) -> anyhow::Result<Vec<[f64; 2]>> {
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

/// A column of a run against time from its first contact on (the first
/// recorded time with a contact line).
fn in_contact(d: &RunData, name: &str) -> anyhow::Result<Vec<[f64; 2]>> {
    let t = d.column("time_s")?;
    let (v, r) = (d.column(name)?, d.column("liquid.contact_radius_m")?);
    let first = r.iter().position(|r| *r > 0.0).unwrap_or(r.len());
    Ok(t.into_iter().zip(v).skip(first).map(|(t, v)| [t, v]).collect())
}

/// The first time of `a` within `b`'s span at which the two differ by more
/// than `fraction` of the larger, s (None if they never do).
pub fn separation_time(a: &[[f64; 2]], b: &[[f64; 2]], fraction: f64) -> Option<f64> {
    let (start, end) = (b.first()?[0], b.last()?[0]);
    a.iter().filter(|s| s[0] >= start && s[0] <= end && b.len() >= 2).find_map(|s| {
        let other = interpolate(b, s[0]);
        ((s[1] - other).abs() > fraction * s[1].abs().max(other.abs())).then_some(s[0])
    })
}

/// `coupler bench --meshes`: runs the comparison and writes its files.
pub(super) fn meshes(runner: &Runner, args: &BenchArgs) -> anyhow::Result<()> {
    let (end, meshes): (f64, &[u8]) = if args.quick {
        (QUICK_END_TIME_S, &[1, 2])
    } else {
        (MESHES_END_TIME_S, &[1, 2, 3])
    };
    let started = std::time::Instant::now();
    let mut variants = Vec::new();
    for &mesh in meshes {
        let name = if mesh == 1 {
            "droplet-spreading".to_string()
        } else {
            format!("spreading-mesh{mesh}")
        };
        let src = args.scenes.join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&src).with_context(|| format!("reading {}", src.display()))?;
        variants.push((format!("mesh {mesh}"), text));
    }
    let study = Study {
        prefix: "meshes",
        end_s: end,
        record_every: 1,
        vtk: false,
        concurrent: false,
        step: TimeStep::Auto,
    };
    let runs = run_variants(runner, &study, &variants)?;
    // (largest, median) relative differences from the finest mesh that finished.
    let mut diffs = vec![[[f64::NAN; 2]; 3]; runs.len()];
    // The finest mesh that ran to the end (a stopped run keeps its curves).
    let finest = runs.iter().rposition(|r| r.status == "ok" && r.data.is_some());
    if let Some(k) = finest {
        let reference = runs[k].data.as_ref().expect("finished");
        let (radius, area, apex) = (
            series(reference, "liquid.contact_radius_m")?,
            series(reference, "liquid.wetted_area_m2")?,
            series(reference, "liquid.apex_height_m")?,
        );
        for (r, out) in runs.iter().zip(diffs.iter_mut()) {
            let Some(d) = &r.data else { continue };
            let run_radius = series(d, "liquid.contact_radius_m")?;
            let (largest, _, _) = contact_radius_difference(&run_radius, &radius, JUMP_WINDOW_S);
            *out = [
                [largest, differences(&run_radius, &radius)[1]],
                differences(&series(d, "liquid.wetted_area_m2")?, &area),
                differences(&series(d, "liquid.apex_height_m")?, &apex),
            ];
        }
    }
    let mut csv = format!("mesh,end_time_s,{FINAL_COLUMNS},contact_radius_difference_max,contact_radius_difference_median,wetted_area_difference_max,wetted_area_difference_median,apex_height_difference_max,apex_height_difference_median,detail\n");
    let mut md = format!(
        "The default spreading drop on meshes {} ({:.0} s in all), each to {:.1} ps at its automatic step; differences from the finest mesh from 2 ps on (largest / median).\n\n",
        meshes.iter().map(|m| m.to_string()).collect::<Vec<_>>().join(", "),
        started.elapsed().as_secs_f64(),
        end * 1e12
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
    for (k, (r, d)) in runs.iter().zip(&diffs).enumerate() {
        let detail = if Some(k) == finest { "the reference" } else { r.detail.as_str() };
        let _ = writeln!(
            csv,
            "{},{end:e},{},{},{},{},{},{},{},{}",
            meshes[k],
            final_csv(r),
            num(d[0][0]),
            num(d[0][1]),
            num(d[1][0]),
            num(d[1][1]),
            num(d[2][0]),
            num(d[2][1]),
            cell(detail)
        );
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            meshes[k],
            final_cells(r),
            pair(d[0]),
            pair(d[1]),
            pair(d[2])
        );
    }
    let out = &args.out;
    std::fs::write(out.join("meshes.csv"), csv).context("writing meshes.csv")?;
    std::fs::write(out.join("meshes.md"), md).context("writing meshes.md")?;
    plot_curves(
        out,
        "meshes-radius.png",
        &runs,
        "liquid.contact_radius_m",
        "contact radius against time, meshes 1-3",
        "contact radius, nm",
        1e9,
    )?;
    plot_curves(
        out,
        "meshes-tilt.png",
        &runs,
        "liquid.tilt_angle_deg",
        "tilt of the contact-line faces, meshes 1-3",
        "tilt angle, deg",
        1.0,
    )?;
    println!(
        "bench --meshes: {} meshes in {:.0} s; {}/meshes.csv, meshes.md, meshes-radius.png, meshes-tilt.png",
        runs.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// `coupler bench --angles`: runs the three target angles and writes their
/// files; with `--long`, on the 1 ns scene ([`long_angles_scene`]) to 1 ns.
pub(super) fn angles(runner: &Runner, args: &BenchArgs) -> anyhow::Result<()> {
    let (end, angles): (f64, &[f64]) = if args.quick {
        (QUICK_ANGLES_END_TIME_S, &[ANGLES[0], ANGLES[2]])
    } else if args.long {
        (LONG_ANGLES_END_TIME_S, &ANGLES)
    } else {
        (ANGLES_END_TIME_S, &ANGLES)
    };
    let study = if args.long {
        Study {
            prefix: "angles-1ns",
            end_s: end,
            record_every: LONG_RECORD_EVERY,
            vtk: !args.quick,
            concurrent: true,
            step: TimeStep::Auto,
        }
    } else {
        Study {
            prefix: "angles",
            end_s: end,
            record_every: 1,
            vtk: false,
            concurrent: false,
            step: TimeStep::Auto,
        }
    };
    let stem = study.prefix;
    let started = std::time::Instant::now();
    let variants = angles
        .iter()
        .map(|&a| {
            let text = if args.long {
                long_angles_scene(&args.scenes, a, end)?
            } else {
                let src = args.scenes.join("droplet-spreading.toml");
                let text = std::fs::read_to_string(&src).with_context(|| format!("reading {}", src.display()))?;
                with_table_keys(&text, "capillarity", &[("target_contact_angle_deg", a)])?
            };
            Ok((format!("{a} deg"), text))
        })
        .collect::<anyhow::Result<Vec<(String, String)>>>()?;
    let runs = run_variants(runner, &study, &variants)?;
    // The most and the least wetting angle that finished.
    let done: Vec<&Run> = runs.iter().filter(|r| r.data.is_some()).collect();
    let separation = |column: &str| -> anyhow::Result<Option<f64>> {
        match (done.first(), done.last()) {
            (Some(a), Some(b)) if done.len() >= 2 => {
                let (a, b) = (a.data.as_ref().expect("done"), b.data.as_ref().expect("done"));
                Ok(separation_time(&in_contact(a, column)?, &in_contact(b, column)?, SEPARATION))
            }
            _ => Ok(None),
        }
    };
    let (area_split, radius_split) = (separation("liquid.wetted_area_m2")?, separation("liquid.contact_radius_m")?);
    let ps = |t: Option<f64>| t.map_or("not within the run".to_string(), |t| format!("{:.2} ps", t * 1e12));
    // The separation times (of the most and least wetting angles) on every row.
    let mut csv = format!(
        "target_angle_deg,end_time_s,{FINAL_COLUMNS},contact_angle_deg,wetted_area_separation_s,contact_radius_separation_s,detail\n"
    );
    let split = |t: Option<f64>| t.map_or(String::new(), |t| format!("{t:e}"));
    let mut md = format!(
        "The {} at target angles {} ({:.0} s in all{}), each to {:.1} ps at its automatic step. The wetted areas of {} and {} differ by more than {:.0} % from {}, the contact radii from {}.\n\n",
        if args.long {
            "spreading drop of `droplet-spreading-1ns.toml` (rezoned, relayed, adhesion held)"
        } else {
            "default spreading drop"
        },
        angles.iter().map(|a| format!("{a}")).collect::<Vec<_>>().join(", "),
        started.elapsed().as_secs_f64(),
        if study.concurrent { ", the runs at once" } else { "" },
        end * 1e12,
        done.first().map_or("-", |r| r.label.as_str()),
        done.last().map_or("-", |r| r.label.as_str()),
        SEPARATION * 100.0,
        ps(area_split),
        ps(radius_split)
    );
    md.push_str("| target angle | status | steps | wall (s) | contact radius (nm) | wetted area (nm²) | apex (nm) | tilt (deg) | contact angle (deg) |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for (a, r) in angles.iter().zip(&runs) {
        let _ = writeln!(
            csv,
            "{a},{end:e},{},{},{},{},{}",
            final_csv(r),
            num(r.contact_angle_deg),
            split(area_split),
            split(radius_split),
            cell(&r.detail)
        );
        let angle = if r.contact_angle_deg.is_finite() {
            format!("{:.2}", r.contact_angle_deg)
        } else {
            "-".into()
        };
        let _ = writeln!(md, "| {a} | {} | {angle} |", final_cells(r));
    }
    let out = &args.out;
    std::fs::write(out.join(format!("{stem}.csv")), csv).with_context(|| format!("writing {stem}.csv"))?;
    std::fs::write(out.join(format!("{stem}.md")), md).with_context(|| format!("writing {stem}.md"))?;
    plot_curves(
        out,
        &format!("{stem}-radius.png"),
        &runs,
        "liquid.contact_radius_m",
        "contact radius against time, three target angles",
        "contact radius, nm",
        1e9,
    )?;
    plot_curves(
        out,
        &format!("{stem}-area.png"),
        &runs,
        "liquid.wetted_area_m2",
        "wetted area against time, three target angles",
        "wetted area, nm^2",
        1e18,
    )?;
    plot_curves(
        out,
        &format!("{stem}-tilt.png"),
        &runs,
        "liquid.tilt_angle_deg",
        "tilt of the contact-line faces, three target angles",
        "tilt angle, deg",
        1.0,
    )?;
    plot_curves(
        out,
        &format!("{stem}-angle.png"),
        &runs,
        "liquid.contact_angle_deg",
        "contact angle (fitted cap) against time, three angles",
        "contact angle, deg",
        1.0,
    )?;
    println!(
        "bench --angles: {} angles in {:.0} s; {}/{stem}.csv, {stem}.md, {stem}-radius.png, {stem}-area.png, {stem}-tilt.png, {stem}-angle.png",
        runs.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// The scene of one of the 1 ns angles: `droplet-spreading-1ns.toml` (the
/// default drop with the rezone, the relay and the held integral that make
/// a 1 ns run last and pay) at `angle_deg`, a VTK frame every
/// [`LONG_FRAME_EVERY_S`] (or at the end, `end_s`, if sooner).
fn long_angles_scene(scenes: &Path, angle_deg: f64, end_s: f64) -> anyhow::Result<String> {
    let src = scenes.join("droplet-spreading-1ns.toml");
    let text = std::fs::read_to_string(&src).with_context(|| format!("reading {}", src.display()))?;
    let text = with_table_keys(&text, "capillarity", &[("target_contact_angle_deg", angle_deg)])?;
    with_table_keys(&text, "output", &[("every_s", LONG_FRAME_EVERY_S.min(end_s))])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_separate_where_they_first_differ_by_the_fraction() {
        let a: Vec<[f64; 2]> = (0..10).map(|k| [k as f64, 1.0]).collect();
        let b: Vec<[f64; 2]> = (0..10).map(|k| [k as f64, 1.0 + 0.02 * k as f64]).collect();
        // 1 + 0.02 k exceeds 1 by 5 % of itself from k = 3 (0.06 / 1.06).
        assert_eq!(separation_time(&a, &b, 0.05), Some(3.0));
        assert_eq!(separation_time(&b, &a, 0.05), Some(3.0));
        assert_eq!(separation_time(&a, &a, 0.05), None);
        assert_eq!(separation_time(&a, &b[..1], 0.05), None);
    }

    #[test]
    fn a_run_a_guard_stops_keeps_its_curves_and_its_summary() {
        // The rigid-plate drop thrown down from 2.75 nm above the plate at
        // 1000 m/s, at a fixed 0.5 ps: five steps in flight, then its
        // surface passes into the plate within the sixth and the plate's
        // guard stops the run (exit 3 in `coupler run`).
        let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let text = std::fs::read_to_string(repo.join("scenes/coupling-rigid-plate.toml"))
            .unwrap()
            .replace(
                "bulk_modulus_pa = 2.2e9",
                "bulk_modulus_pa = 2.2e9\ninitial_velocity_m_per_s = [0.0, 0.0, -1000.0]",
            )
            .replace("center_m = [0.0, 0.0, 5.25e-9]", "center_m = [0.0, 0.0, 8.0e-9]");
        let out = std::env::temp_dir().join(format!("mmcl-bench-stopped-{}", std::process::id()));
        let runs = out.join("runs");
        std::fs::create_dir_all(&runs).unwrap();
        let args = BenchArgs {
            out: out.clone(),
            quick: true,
            stability: false,
            scaling: false,
            substrates: false,
            meshes: false,
            angles: false,
            long: false,
            scenes: repo.join("scenes"),
            threads: 1,
            only: None,
        };
        let runner = Runner { args, runs };
        let study = Study {
            prefix: "stopped",
            end_s: 2.0e-11,
            record_every: 1,
            vtk: false,
            concurrent: false,
            step: TimeStep::Fixed(5.0e-13),
        };
        let run = run_variant(&runner, &study, 0, "thrown", &text).unwrap();
        assert_eq!(run.status, "unstable", "{}", run.detail);
        assert!(run.detail.contains("passed into the rigid plate"), "{}", run.detail);
        // The steps before the stop, from the run's summary.json.
        assert_eq!(run.steps, 5, "{}", run.detail);
        assert!(run.wall_s.is_finite() && run.wall_s > 0.0, "{}", run.wall_s);
        // Their curves: the start and each of the five steps.
        let d = run.data.as_ref().expect("a stopped run keeps its curves");
        let t = d.column("time_s").unwrap();
        assert_eq!(t.len(), 6, "{t:?}");
        assert!((t[5] - 2.5e-12).abs() < 1e-18, "{t:?}");
        // In flight: the lowest point falls by 1000 m/s x 0.5 ps a step.
        let z = d.column("liquid.lowest_z_m").unwrap();
        assert!(z[5] < z[0] - 2.0e-9, "{z:?}");
        assert!(run.apex_height_m.is_finite(), "{}", run.apex_height_m);
        let _ = std::fs::remove_dir_all(&out);
    }
}
