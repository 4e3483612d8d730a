//! The standalone run: `liquid-solver run SCENE --out DIR`.
//!
//! Builds the liquid of a scene without a substrate ([`LiquidBuild`]), steps
//! it to its end time and writes into `DIR` (owned by the run, see
//! [`run_output::OutputDir`]):
//! * `liquid.pvd` with `liquid_NNNNN.vtu` frames at the scene's output interval
//!   (velocity, surface force, pressure, J);
//! * `liquid.csv`, the time series of [`crate::output::CSV_COLUMNS`] at the same interval;
//! * `liquid_signal.csv`, the axial deformation sampled about 4000 times per
//!   run (the input of the oscillation fit);
//! * `summary.json` with the scene name, steps, dt, wall time and the figures
//!   (units in the key names): the Young–Laplace check for every drop and,
//!   with an l = 2 perturbation, the fitted period and decay rate against
//!   Rayleigh and Lamb.
//!
//! A step-guard failure still writes the last frame, the CSV so far and a
//! summary with `"status": "unstable"` before the error is returned.

use crate::analysis::{fit_damped_oscillation, DampedFit, OscillationReference};
use crate::build::{compressible_laplace_radius, LiquidBuild};
use crate::diagnostics::{axial_deformation, diagnostics, volume_moments, Diagnostics};
use crate::error::LiquidError;
use crate::output::{csv_row, write_frame, CSV_COLUMNS};
use crate::solver::{LiquidSolver, StepLimit};
use fem::vtk::VtkSeries;
use interface::scene::{Bodies, Plan, SceneError};
use run_output::{progress_bar, write_json, CsvSeries, FrameClock, OutputDir};
use serde_json::{json, Map, Value};
use std::f64::consts::PI;
use std::path::PathBuf;
use std::time::Instant;

/// Options of a standalone run besides the scene.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output directory (created if missing, owned by the run while it lasts).
    pub out_dir: PathBuf,
    /// Show a progress bar on a terminal.
    pub progress: bool,
}

/// The result of a finished run.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The summary written to `summary.json`.
    pub summary: Value,
    /// The final figures.
    pub final_diagnostics: Diagnostics,
    /// The oscillation fit, for a perturbed drop.
    pub fit: Option<DampedFit>,
}

/// Target number of samples of the deformation signal over a run.
const SIGNAL_SAMPLES: u64 = 4000;

/// Runs a scene without a substrate to its end time, writing output as
/// described in the module docs. A scene with a substrate runs under the
/// coupler and is refused here, naming `substrate.kind`.
pub fn run(plan: &Plan, opts: &RunOptions) -> Result<RunReport, LiquidError> {
    if !matches!(plan.bodies, Bodies::FreeLiquid { .. }) {
        return Err(SceneError::OutOfRange {
            key: "substrate.kind".into(),
            value: format!("\"{}\"", plan.substrate_kind()),
            range: "\"none\" for a standalone liquid run (run scenes with a substrate through the coupler)".into(),
        }
        .into());
    }
    let build = LiquidBuild::from_plan(plan)?;
    let mut out = OutputDir::claim(&opts.out_dir)?;
    let end_time = plan.time.end_time_s;
    let vtk_on = plan.output.vtk;
    let axis = build.perturbation_axis;
    let wall = Instant::now();
    let mut solver = build.solver()?;
    let dt = solver.dt();
    let n_steps = ((end_time / dt) - 0.5).ceil().max(0.0) as u64;
    let stable = solver.initial_stable_time_step();
    tracing::info!(scene = %plan.name, nodes = solver.positions().len(), elements = solver.mesh().elements.len(), dt_s = dt, stable_dt_s = stable.dt_s, steps = n_steps, "liquid run");

    let mut csv = CsvSeries::create(&out.file("liquid.csv")?, &CSV_COLUMNS)?;
    let mut vtk = VtkSeries::create(out.path(), "liquid")?;
    out.file("liquid.pvd")?;
    let first = diagnostics(&mut solver)?;
    let deformation = |s: &LiquidSolver| {
        let (v, _, m) = volume_moments(s.positions(), &s.mesh().elements);
        axial_deformation(&m, v, &axis)
    };
    csv.row(&csv_row(&first, deformation(&solver)))?;
    if vtk_on {
        list_frame(&mut out, &vtk)?;
        write_frame(&mut vtk, &mut solver)?;
    }
    let sample_every = (n_steps / SIGNAL_SAMPLES).max(1);
    let mut signal_t = vec![0.0];
    let mut signal_s = vec![deformation(&solver)];
    let mut clock = FrameClock::new(plan.output.frames.interval_s());

    let bar = progress_bar(opts.progress, n_steps);
    let step_wall = Instant::now();
    let mut failure = None;
    let stop_when_folded = match &plan.bodies {
        Bodies::FreeLiquid { liquid } => liquid.stop_when_folded,
        _ => false,
    };
    for i in 0..n_steps {
        let stepped = match stop_when_folded {
            true => solver.check_folded().and_then(|()| solver.step()),
            false => solver.step(),
        };
        if let Err(e) = stepped {
            failure = Some(e);
            break;
        }
        let t = solver.time_s();
        if (i + 1) % sample_every == 0 {
            signal_t.push(t);
            signal_s.push(deformation(&solver));
        }
        if i + 1 < n_steps && clock.due(t + 0.5 * dt) {
            let d = match diagnostics(&mut solver) {
                Ok(d) => d,
                Err(e) => {
                    failure = Some(e);
                    break;
                }
            };
            csv.row(&csv_row(&d, deformation(&solver)))?;
            if vtk_on {
                list_frame(&mut out, &vtk)?;
                write_frame(&mut vtk, &mut solver)?;
            }
        }
        if i % 64 == 0 {
            bar.set_position(i);
            bar.set_message(format!("t = {:.3e} s", t));
        }
    }
    let stepping_s = step_wall.elapsed().as_secs_f64();
    bar.finish_and_clear();
    write_signal(&out.file("liquid_signal.csv")?, &signal_t, &signal_s)?;
    let summary_path = out.file("summary.json")?;

    let mut summary = Map::new();
    summary.insert("scene".into(), json!(plan.name));
    summary.insert("description".into(), json!(plan.description));
    summary.insert("steps".into(), json!(solver.step_count()));
    summary.insert("dt_s".into(), json!(dt));
    summary.insert("stable_dt_s".into(), json!(stable.dt_s));
    summary.insert(
        "stable_dt_limit".into(),
        json!(match stable.limit {
            StepLimit::Bulk => "bulk",
            StepLimit::Capillary => "capillary",
        }),
    );
    summary.insert("stable_dt_wave_s".into(), json!(stable.wave_s));
    summary.insert("stable_dt_viscous_s".into(), json!(finite_or_null(stable.viscous_s)));
    summary.insert("stable_dt_capillary_s".into(), json!(finite_or_null(stable.capillary_s)));
    summary.insert("end_time_s".into(), json!(solver.time_s()));
    summary.insert("nodes".into(), json!(solver.positions().len()));
    summary.insert("elements".into(), json!(solver.mesh().elements.len()));
    summary.insert("surface_faces".into(), json!(solver.surface_faces().len()));
    summary.insert("threads".into(), json!(rayon::current_num_threads()));
    let element_steps = (solver.mesh().elements.len() as f64) * solver.step_count().max(1) as f64;
    summary.insert("time_per_element_step_s".into(), json!(stepping_s / element_steps));

    if let Some(err) = failure {
        // Leave the failing state behind for inspection, if it is finite.
        if vtk_on && solver.positions().iter().all(|p| p.iter().all(|c| c.is_finite())) {
            list_frame(&mut out, &vtk)?;
            write_frame(&mut vtk, &mut solver)?;
        }
        summary.insert("frames".into(), json!(vtk.len()));
        summary.insert("status".into(), json!("unstable"));
        summary.insert("error".into(), json!(err.to_string()));
        summary.insert("wall_time_s".into(), json!(wall.elapsed().as_secs_f64()));
        write_json(&summary_path, &Value::Object(summary))?;
        return Err(err);
    }

    let last = diagnostics(&mut solver)?;
    csv.row(&csv_row(&last, deformation(&solver)))?;
    if vtk_on {
        list_frame(&mut out, &vtk)?;
        write_frame(&mut vtk, &mut solver)?;
    }
    summary.insert("frames".into(), json!(vtk.len()));
    summary.insert("status".into(), json!("ok"));
    let figures = young_laplace_figures(&build, &solver, &first, &last);
    summary.extend(figures);
    let fit = if build.l2_perturbation != 0.0 {
        let fit = fit_damped_oscillation(&signal_t, &signal_s);
        summary.extend(oscillation_figures(&build, &solver, &last, fit.as_ref()));
        fit
    } else {
        None
    };
    summary.insert("wall_time_s".into(), json!(wall.elapsed().as_secs_f64()));
    let summary = Value::Object(summary);
    write_json(&summary_path, &summary)?;
    Ok(RunReport {
        summary,
        final_diagnostics: last,
        fit,
    })
}

/// Lists the next frame file of `series` in the directory's manifest.
fn list_frame(out: &mut OutputDir, series: &VtkSeries) -> Result<(), LiquidError> {
    out.file(&fem::vtk::frame_file_name("liquid", series.len()))?;
    Ok(())
}

/// The finely sampled deformation signal (about [`SIGNAL_SAMPLES`] rows),
/// the input of the oscillation fit.
fn write_signal(path: &std::path::Path, t: &[f64], s: &[f64]) -> Result<(), LiquidError> {
    let mut text = String::from("t_s,axial_deformation_m\n");
    for (t, s) in t.iter().zip(s) {
        text.push_str(&format!("{t:.10e},{s:.10e}\n"));
    }
    std::fs::write(path, text).map_err(|error| LiquidError::Io {
        path: path.to_path_buf(),
        error,
    })
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// The Young–Laplace figures of the final state (seed §4(a), eq. 4.1).
fn young_laplace_figures(run: &LiquidBuild, solver: &LiquidSolver, first: &Diagnostics, last: &Diagnostics) -> Map<String, Value> {
    let gamma = run.config.capillarity.gamma_gl_n_per_m;
    let kappa = run.config.material.bulk_modulus_pa;
    let r = last.equivalent_radius_m();
    let laplace = 2.0 * gamma / r;
    let mut m = Map::new();
    m.insert("final_radius_m".into(), json!(r));
    m.insert("center_pressure_pa".into(), json!(last.center_pressure_pa));
    m.insert("mean_pressure_pa".into(), json!(last.mean_pressure_pa));
    m.insert("pressure_spread_pa".into(), json!(last.max_pressure_pa - last.min_pressure_pa));
    m.insert("laplace_pressure_pa".into(), json!(laplace));
    m.insert("laplace_error".into(), json!((last.center_pressure_pa - laplace) / laplace));
    m.insert(
        "mean_pressure_laplace_error".into(),
        json!((last.mean_pressure_pa - laplace) / laplace),
    );
    if let Some(v0) = run.nominal_volume_m3 {
        let r0 = (3.0 * v0 / (4.0 * PI)).cbrt();
        m.insert(
            "young_laplace_radius_m".into(),
            json!(compressible_laplace_radius(r0, gamma, kappa)),
        );
    }
    m.insert("final_semi_axes_m".into(), json!(last.semi_axes_m));
    m.insert("initial_volume_m3".into(), json!(first.volume_m3));
    m.insert("final_volume_m3".into(), json!(last.volume_m3));
    // Volume: mass is conserved, so V / V_ref = exp(-p / kappa) for a uniform pressure.
    let v_ref: f64 = solver.reference_volumes().iter().sum();
    m.insert("volume_ratio".into(), json!(last.volume_m3 / v_ref));
    m.insert("volume_ratio_from_pressure".into(), json!((-last.mean_pressure_pa / kappa).exp()));
    m.insert("final_kinetic_energy_j".into(), json!(last.kinetic_energy_j));
    m.insert("initial_energy_j".into(), json!(first.total_energy_j()));
    m.insert("final_energy_j".into(), json!(last.total_energy_j()));
    m
}

/// The oscillating-drop figures: the fitted l = 2 period and decay against
/// the analytic references ([`OscillationReference`]: Rayleigh, Lamb, the
/// viscous normal mode), with the final equal-volume radius R and the final
/// mean density rho = M / V.
fn oscillation_figures(run: &LiquidBuild, solver: &LiquidSolver, last: &Diagnostics, fit: Option<&DampedFit>) -> Map<String, Value> {
    let gamma = run.config.capillarity.gamma_gl_n_per_m;
    let mu = run.config.material.viscosity_pa_s;
    let r = last.equivalent_radius_m();
    let rho = solver.total_mass_kg() / last.volume_m3;
    let reference = OscillationReference::new(gamma, mu, rho, r);
    let mut m = Map::new();
    m.insert("l2_perturbation".into(), json!(run.l2_perturbation));
    m.insert("ohnesorge".into(), json!(reference.ohnesorge));
    m.insert("rayleigh_period_s".into(), json!(reference.rayleigh_period_s));
    m.insert("lamb_decay_rate_per_s".into(), json!(reference.lamb_decay_rate_per_s));
    if let Some((period, decay)) = reference.normal_mode {
        m.insert("normal_mode_period_s".into(), json!(period));
        m.insert("normal_mode_decay_rate_per_s".into(), json!(decay));
    }
    match fit {
        Some(f) => {
            m.insert("period_s".into(), json!(f.period_s()));
            m.insert("decay_rate_per_s".into(), json!(f.decay_rate_per_s));
            m.insert("period_error".into(), json!(reference.period_error(f)));
            m.insert("decay_error".into(), json!(reference.decay_error(f)));
            m.insert("fit_amplitude_m".into(), json!(f.amplitude));
            m.insert("fit_offset_m".into(), json!(f.offset));
            m.insert("fit_relative_rms_residual".into(), json!(f.relative_rms_residual));
            if let (Some(p), Some(d)) = (reference.period_error_vs_normal_mode(f), reference.decay_error_vs_normal_mode(f)) {
                m.insert("period_error_vs_normal_mode".into(), json!(p));
                m.insert("decay_error_vs_normal_mode".into(), json!(d));
            }
        }
        None => {
            m.insert("period_s".into(), Value::Null);
            m.insert("decay_rate_per_s".into(), Value::Null);
            m.insert(
                "fit_note".into(),
                json!("fewer than three zero crossings: run longer than about one period"),
            );
        }
    }
    m
}
