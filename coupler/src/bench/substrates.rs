//! `coupler bench --substrates`: the default spreading drop on substrates
//! from copper down to a soft solid, and on copper with its elastic waves
//! damped, side by side in one run.
//!
//! Every case is `scenes/droplet-spreading.toml` (mesh 1, 50 degrees, the
//! automatic step) with only `[substrate]` keys changed, run through
//! `coupler run --in-process` to the same end time. Per case, at the end:
//! the contact radius and the tilt angle of the contact-line faces, the
//! wetting ridge (the largest rise of the substrate's top since its static
//! start, where it is, and the deepest fall; `solid_solver::ridge`), and the
//! largest relative differences of the contact-radius and wetted-area curves
//! from the copper case's (`super::contact_radius_difference`; every step is
//! recorded, and times within a step of a jump of the reference radius, a
//! ring of faces joining the line, are left out of the radius). The ridge is set against the
//! linear-elastic estimate of a line force gamma sin(theta) on a half space,
//!
//!   h = gamma sin(theta) (1 - nu) / (pi mu) ln(L / l),
//!
//! with theta the final tilt angle (the angle at which the free surface
//! pulls on the line), L the slab's height (the fixed base holds the
//! displacement below it) and l the adhesion cutoff (the width over which
//! the LJ tractions spread the line force). The logarithm makes the
//! estimate an order of magnitude, not a figure to a per cent.
//!
//! Copper's Gurtin–Murdoch surface stress destabilises a softer bulk (on
//! this mesh below E = 4.6e10 Pa, `solid-solver` test `stability`), so the
//! soft cases carry no surface stress, and one case with copper's surface
//! on E = 3e10 Pa shows the static start refusing it.
//!
//! Writes `substrates.csv`, `substrates.md` and `ridge.png` (ridge height
//! against shear modulus, log-log, measured and estimated).

use super::curves::series;
use super::{cell, num, with_table_keys, BenchArgs, Line, Outcome, Runner, Scheme};
use anyhow::Context;
use interface::scene::{Bodies, Plan, SubstratePlan, TimeStep};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// End time of every case, s (`--quick`: the two ends of the stiffness range only, to 3 ps).
const END_TIME_S: f64 = 2.0e-11;
const QUICK_END_TIME_S: f64 = 3.0e-12;

/// Copper's Gurtin–Murdoch surface (the default scene's), N/m.
const COPPER_SURFACE: [f64; 3] = [1.0398, 15.6, -8.6];

/// A time series (s, value).
type Curve = Vec<[f64; 2]>;

/// One substrate of the study.
#[derive(Clone, Copy, Debug)]
struct Case {
    label: &'static str,
    youngs_modulus_pa: f64,
    /// gamma_s, lambda_s, mu_s, N/m.
    surface: [f64; 3],
    density_kg_per_m3: f64,
    damping_per_s: f64,
}

const COPPER: Case = Case {
    label: "copper",
    youngs_modulus_pa: 1.2e11,
    surface: COPPER_SURFACE,
    density_kg_per_m3: 8940.0,
    damping_per_s: 0.0,
};

/// The cases; the first is the reference of the curve differences.
fn cases(quick: bool) -> Vec<Case> {
    let soft = |label, e| Case {
        label,
        youngs_modulus_pa: e,
        surface: [0.0; 3],
        ..COPPER
    };
    if quick {
        return vec![COPPER, soft("E = 1e9 Pa, no surface stress", 1.0e9)];
    }
    vec![
        COPPER,
        Case {
            label: "copper, damping 3e11 /s",
            damping_per_s: 3.0e11,
            ..COPPER
        },
        Case {
            label: "copper, damping 1e12 /s",
            damping_per_s: 1.0e12,
            ..COPPER
        },
        Case {
            label: "E = 5e10 Pa, copper's surface",
            youngs_modulus_pa: 5.0e10,
            ..COPPER
        },
        Case {
            label: "E = 3e10 Pa, copper's surface",
            youngs_modulus_pa: 3.0e10,
            ..COPPER
        },
        soft("E = 1.2e11 Pa, no surface stress", 1.2e11),
        soft("E = 1e10 Pa, no surface stress", 1.0e10),
        soft("E = 1e9 Pa, no surface stress", 1.0e9),
        Case {
            label: "E = 1e9 Pa, no surface stress, density 1000",
            density_kg_per_m3: 1000.0,
            ..soft("", 1.0e9)
        },
    ]
}

/// What one case measured.
struct Row {
    case: Case,
    /// Shear modulus E / (2 (1 + nu)), Pa.
    shear_modulus_pa: f64,
    status: &'static str,
    detail: String,
    steps: u64,
    wall_s: f64,
    contact_radius_m: f64,
    tilt_angle_deg: f64,
    ridge_height_m: f64,
    ridge_radius_m: f64,
    dip_depth_m: f64,
    estimate_m: f64,
    /// Largest relative contact-radius difference from the first case.
    curve_difference: f64,
    /// Largest relative wetted-area difference from the first case.
    area_difference: f64,
}

/// The linear-elastic ridge (module docs), m.
fn ridge_estimate(plan: &Plan, tilt_deg: f64) -> f64 {
    let Bodies::Wetting {
        liquid,
        substrate: SubstratePlan::Elastic(e),
        adhesion,
        ..
    } = &plan.bodies
    else {
        return f64::NAN;
    };
    let nu = e.poisson_ratio;
    let mu = e.youngs_modulus_pa / (2.0 * (1.0 + nu));
    let force = liquid.gamma_gl_n_per_m * tilt_deg.to_radians().sin();
    force * (1.0 - nu) / (std::f64::consts::PI * mu) * (e.height_m / adhesion.cutoff_m).ln()
}

/// Runs the study and writes its files.
pub(super) fn run(runner: &Runner, args: &BenchArgs) -> anyhow::Result<()> {
    let src = args.scenes.join("droplet-spreading.toml");
    let text = std::fs::read_to_string(&src).with_context(|| format!("reading {}", src.display()))?;
    let end = if args.quick { QUICK_END_TIME_S } else { END_TIME_S };
    let started = std::time::Instant::now();
    let mut rows: Vec<Row> = Vec::new();
    let mut reference: Option<(Curve, Curve)> = None;
    for (k, case) in cases(args.quick).into_iter().enumerate() {
        let [g, l, m] = case.surface;
        let scene_text = with_table_keys(
            &text,
            "substrate",
            &[
                ("youngs_modulus_pa", case.youngs_modulus_pa),
                ("density_kg_per_m3", case.density_kg_per_m3),
                ("gamma_s_n_per_m", g),
                ("lambda_s_n_per_m", l),
                ("mu_s_n_per_m", m),
                ("damping_per_s", case.damping_per_s),
            ],
        )?;
        let tag = format!("substrate-{k}");
        let scene: PathBuf = runner.runs.join(format!("{tag}.toml"));
        std::fs::write(&scene, scene_text).with_context(|| format!("writing {}", scene.display()))?;
        let plan = Plan::from_file(&scene)?;
        let nu = match &plan.bodies {
            Bodies::Wetting {
                substrate: SubstratePlan::Elastic(e),
                ..
            } => e.poisson_ratio,
            _ => anyhow::bail!("{}: not an elastic substrate", scene.display()),
        };
        eprintln!("bench --substrates: {}: to {end:.3e} s", case.label);
        let mut row = Row {
            case,
            shear_modulus_pa: case.youngs_modulus_pa / (2.0 * (1.0 + nu)),
            status: "ok",
            detail: String::new(),
            steps: 0,
            wall_s: 0.0,
            contact_radius_m: f64::NAN,
            tilt_angle_deg: f64::NAN,
            ridge_height_m: f64::NAN,
            ridge_radius_m: f64::NAN,
            dip_depth_m: f64::NAN,
            estimate_m: f64::NAN,
            curve_difference: f64::NAN,
            area_difference: f64::NAN,
        };
        // Every step recorded: the contact radius jumps when a ring of
        // faces joins the line, and only times a step away from a jump of
        // the reference are compared.
        match runner.run(&scene, &tag, Scheme::SerialExplicit, TimeStep::Auto, end, 1, None) {
            Outcome::Done(d) => {
                row.steps = d.steps;
                row.wall_s = d.wall_s;
                let last = |name: &str| d.column(name).map(|c| c.last().copied().unwrap_or(f64::NAN));
                row.contact_radius_m = last("liquid.contact_radius_m")?;
                row.tilt_angle_deg = last("liquid.tilt_angle_deg")?;
                row.ridge_height_m = last("solid.ridge_height_m")?;
                row.ridge_radius_m = last("solid.ridge_radius_m")?;
                row.dip_depth_m = last("solid.dip_depth_m")?;
                row.estimate_m = ridge_estimate(&plan, row.tilt_angle_deg);
                let curves = (series(&d, "liquid.contact_radius_m")?, series(&d, "liquid.wetted_area_m2")?);
                match &reference {
                    None if k == 0 => {
                        (row.curve_difference, row.area_difference) = (0.0, 0.0);
                        row.detail = "the reference of the curve differences".into();
                        reference = Some(curves);
                    }
                    Some((radius, area)) => {
                        // Within a step (at most 0.2 ps) of a jump of the reference: left out.
                        let (e, n, skipped) = super::contact_radius_difference(&curves.0, radius, 2.0e-13);
                        row.curve_difference = e;
                        row.area_difference = super::contact_radius_difference(&curves.1, area, 0.0).0;
                        row.detail = format!("{n} times compared, {skipped} next to a jump left out");
                    }
                    None => row.detail = "no reference curve".into(),
                }
            }
            // A substrate the static start refuses (past its Gurtin–Murdoch limit) is a row too.
            Outcome::Unstable(msg) => (row.status, row.detail) = ("unstable", msg),
            Outcome::Failed(msg) => (row.status, row.detail) = ("refused", msg),
        }
        eprintln!(
            "bench --substrates: {}: {} in {:.1} s, ridge {:.3e} m at {:.3e} m (estimate {:.3e} m) {}",
            case.label, row.status, row.wall_s, row.ridge_height_m, row.ridge_radius_m, row.estimate_m, row.detail
        );
        rows.push(row);
        write_files(&args.out, &rows, end, started.elapsed().as_secs_f64())?;
    }
    println!(
        "bench --substrates: {} cases in {:.0} s; {}/substrates.csv, substrates.md, ridge.png",
        rows.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

/// Writes substrates.csv, substrates.md and ridge.png.
fn write_files(out: &Path, rows: &[Row], end_s: f64, total_s: f64) -> anyhow::Result<()> {
    let mut csv = String::from(
        "case,youngs_modulus_pa,shear_modulus_pa,gamma_s_n_per_m,lambda_s_n_per_m,mu_s_n_per_m,density_kg_per_m3,damping_per_s,end_time_s,status,steps,wall_s,contact_radius_m,tilt_angle_deg,ridge_height_m,ridge_radius_m,dip_depth_m,ridge_estimate_m,contact_radius_difference_rel,wetted_area_difference_rel,detail\n",
    );
    for r in rows {
        let c = &r.case;
        let _ = writeln!(
            csv,
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{},{:e},{},{},{},{},{},{},{},{},{}",
            cell(c.label),
            c.youngs_modulus_pa,
            r.shear_modulus_pa,
            c.surface[0],
            c.surface[1],
            c.surface[2],
            c.density_kg_per_m3,
            c.damping_per_s,
            end_s,
            r.status,
            r.steps,
            r.wall_s,
            num(r.contact_radius_m),
            num(r.tilt_angle_deg),
            num(r.ridge_height_m),
            num(r.ridge_radius_m),
            num(r.dip_depth_m),
            num(r.estimate_m),
            num(r.curve_difference),
            num(r.area_difference),
            cell(&r.detail)
        );
    }
    std::fs::write(out.join("substrates.csv"), csv).context("writing substrates.csv")?;

    let fmt = |v: f64, scale: f64, digits: usize| {
        if v.is_finite() {
            format!("{:.*}", digits, v * scale)
        } else {
            "-".into()
        }
    };
    let mut md = format!(
        "The default spreading drop on other substrates ({} cases, {:.0} s in all), each to {:.1} ps; the ridge against the linear-elastic estimate gamma sin(tilt) (1 - nu) / (pi mu) ln(H / r_c).\n\n",
        rows.len(),
        total_s,
        end_s * 1e12
    );
    md.push_str("| substrate | E (Pa) | damping (1/s) | status | steps | wall (s) | contact radius (nm) | tilt (deg) | ridge (pm) | at radius (nm) | dip (pm) | estimate (pm) | ridge / estimate | contact-radius curve vs copper | wetted-area curve vs copper |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let c = &r.case;
        let status = if r.status == "ok" {
            "ok".to_string()
        } else {
            format!("{}: {}", r.status, r.detail.replace('|', "/"))
        };
        let _ = writeln!(
            md,
            "| {} | {:.1e} | {} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.label,
            c.youngs_modulus_pa,
            if c.damping_per_s > 0.0 {
                format!("{:.0e}", c.damping_per_s)
            } else {
                "0".into()
            },
            status,
            r.steps,
            r.wall_s,
            fmt(r.contact_radius_m, 1e9, 4),
            fmt(r.tilt_angle_deg, 1.0, 1),
            fmt(r.ridge_height_m, 1e12, 2),
            fmt(r.ridge_radius_m, 1e9, 2),
            fmt(r.dip_depth_m, 1e12, 2),
            fmt(r.estimate_m, 1e12, 2),
            fmt(r.ridge_height_m / r.estimate_m, 1.0, 2),
            if r.curve_difference.is_finite() {
                format!("{:.2e}", r.curve_difference)
            } else {
                "-".into()
            },
            if r.area_difference.is_finite() {
                format!("{:.2e}", r.area_difference)
            } else {
                "-".into()
            },
        );
    }
    std::fs::write(out.join("substrates.md"), md).context("writing substrates.md")?;

    // Undamped cases, one line per surface and density, in order of stiffness.
    let mut lines: Vec<Line> = Vec::new();
    let mut estimate: (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut ok: Vec<&Row> = rows
        .iter()
        .filter(|r| r.status == "ok" && r.case.damping_per_s == 0.0 && r.ridge_height_m > 0.0)
        .collect();
    ok.sort_by(|a, b| a.shear_modulus_pa.total_cmp(&b.shear_modulus_pa));
    const COLOURS: [[u8; 3]; 3] = [[31, 119, 180], [44, 160, 44], [148, 103, 189]];
    for r in &ok {
        let c = &r.case;
        let label = format!(
            "{}, density {}",
            if c.surface == [0.0; 3] {
                "no surface stress"
            } else {
                "copper's surface"
            },
            c.density_kg_per_m3
        );
        let k = match lines.iter().position(|l| l.0 == label) {
            Some(k) => k,
            None => {
                lines.push((label, COLOURS[lines.len() % COLOURS.len()], Vec::new(), Vec::new()));
                lines.len() - 1
            }
        };
        lines[k].2.push(r.shear_modulus_pa);
        lines[k].3.push(r.ridge_height_m);
        if c.surface == [0.0; 3] && c.density_kg_per_m3 == COPPER.density_kg_per_m3 {
            estimate.0.push(r.shear_modulus_pa);
            estimate.1.push(r.estimate_m);
        }
    }
    let red = [214, 39, 40];
    let mut series: Vec<crate::plot::Series> = lines.iter().map(|(_, c, x, y)| crate::plot::Series { x, y, colour: *c }).collect();
    series.push(crate::plot::Series {
        x: &estimate.0,
        y: &estimate.1,
        colour: red,
    });
    let mut legend: Vec<(&str, [u8; 3])> = lines.iter().map(|(l, c, _, _)| (l.as_str(), *c)).collect();
    legend.push(("linear-elastic estimate, no surface stress", red));
    crate::plot::plot_with_legend(
        &out.join("ridge.png"),
        "wetting ridge against the substrate's shear modulus",
        "shear modulus, Pa",
        "ridge height, m",
        &series,
        true,
        &legend,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ridge_estimate_is_the_line_force_on_a_half_space() {
        // The default scene: copper (E 1.2e11 Pa, nu 0.34), H 4.5 nm, r_c 1.5 nm.
        let plan = Plan::from_toml_str(
            include_str!("../../../scenes/droplet-spreading.toml"),
            "droplet-spreading.toml",
            Path::new("scenes"),
        )
        .unwrap();
        let mu = 1.2e11 / (2.0 * 1.34);
        let expected = 0.0728 * 0.66 / (std::f64::consts::PI * mu) * 3.0f64.ln();
        let h = ridge_estimate(&plan, 90.0);
        assert!((h / expected - 1.0).abs() < 1e-12, "{h} against {expected}");
        assert!((ridge_estimate(&plan, 30.0) / h - 0.5).abs() < 1e-12);
    }
}
