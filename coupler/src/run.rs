//! `coupler run`: one co-simulation, in three processes over iceoryx2 (the
//! default) or in one process (`--in-process`), with MCAP recording.
//!
//! Output directory (`--out`, default `out/<scene name>`; owned by the run,
//! see `run_output::OutputDir`):
//! * `recording.mcap`: see `record`;
//! * `steps.csv`: one row per step (iterations, residuals, wall time),
//!   flushed per row;
//! * `observables.csv`: one row per recorded step (both participants'
//!   observables, prefixed `liquid.` / `solid.`), flushed per row;
//! * `summary.json`: mode, steps, wall time, time per exchange; written for
//!   a run that SIGINT or SIGTERM or a step guard stopped too, with
//!   `interrupted` saying so.

use crate::interface_vtk::InterfaceVtk;
use crate::record::Recorder;
use crate::schemes::{Coupling, SchemeConfig, StepLog};
use crate::supervise::{exe_dir, Supervisor};
use anyhow::{bail, Context};
use interface::exchange::{Observables, Role};
use interface::participant::ParticipantError;
use interface::scene::{CouplingScheme, Overrides, Plan, TimeStep};
use run_output::{progress_bar, write_json, CsvSeries, OutputDir};
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use transport::ipc::{self, signals, IpcLink};
use transport::{Link, LinkError, LocalLink};

/// Arguments of `coupler run`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RunArgs {
    /// Scene file (TOML).
    pub scene: PathBuf,
    /// Output directory (default: `out/<scene name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Simulated end time, s (default: the scene's `time.end_time_s`).
    #[arg(long)]
    pub end_time: Option<f64>,
    /// Coupling time step, s, or "auto", overriding the scene's `time.dt_s`.
    #[arg(long, value_parser = parse_time_step)]
    pub dt: Option<TimeStep>,
    /// Run both participants inside the coupler process (in-memory transport).
    #[arg(long)]
    pub in_process: bool,
    /// Run id used in every iceoryx2 service name (default: a fresh one).
    #[arg(long)]
    pub run_id: Option<String>,
    /// Do not spawn the solvers: wait for them to join (see scripts/launch).
    #[arg(long)]
    pub attach: bool,
    /// Use the fake participant (analytic sheet motion) on both sides.
    #[arg(long, hide = true)]
    pub fake: bool,
    /// Total solver threads (default: the scene's coupling.threads; 0 = all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seconds without an answer after which a solver counts as hung
    /// (default: the scene's coupling.peer_timeout_s).
    #[arg(long)]
    pub peer_timeout: Option<f64>,
    /// Coupling scheme, overriding the scene's coupling.scheme
    /// (serial-explicit, parallel-explicit, serial-implicit, parallel-implicit).
    #[arg(long)]
    pub scheme: Option<String>,
    /// Acceleration, overriding the scene's coupling.acceleration (none, constant, aitken, iqn-ils).
    #[arg(long)]
    pub acceleration: Option<String>,
    /// Record every n-th step (default: the scene's output.record_every).
    #[arg(long)]
    pub record_every: Option<u64>,
    /// Stop after this many steps.
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// What a finished run reports.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunSummary {
    /// "ipc" or "in-process".
    pub mode: String,
    /// The run id (IPC).
    pub run_id: String,
    /// Steps taken.
    pub steps: u64,
    /// Coupling iterations over all steps.
    pub iterations: u64,
    /// Simulated time reached, s.
    pub time_s: f64,
    /// Wall time of the stepping loop, s.
    pub wall_s: f64,
    /// Wall time per interface exchange (one participant advance), s.
    pub wall_per_exchange_s: f64,
    /// Messages recorded per topic.
    pub recorded: BTreeMap<String, u64>,
    /// Wetting scenes: the force balance and the final contact measures.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wetting: Option<crate::wetting::WettingSummary>,
    /// Probe-tip scenes (a rigid sphere on a path): the meniscus on the
    /// sphere and the probe force, at the hold and at the end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip: Option<crate::tip::TipSummary>,
    /// The liquid mesh's quality over the recorded steps
    /// ([`crate::mesh_quality`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub liquid_mesh: Option<crate::mesh_quality::MeshQualitySummary>,
    /// Why the run ended before its end time (a termination request, or a
    /// step guard's message naming the solver, step and element), if it
    /// did: the figures above are those of the steps taken.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interrupted: Option<String>,
}

/// Runs `coupler run`.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    init_logging();
    let s = execute(args)?;
    // A tip scene has its own summary and no plate-wetting one.
    if let Some(t) = &s.tip {
        let nm = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{:.4} nm", v * 1e9));
        let newton = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{v:.4e} N"));
        println!(
            "tip: meniscus height {} at the hold ({:.3e} s), {} at the end; probe force z {} at the hold, {} at the end, {} over the hold (means)",
            nm(t.meniscus_height_at_hold_m),
            t.hold_time_s,
            nm(Some(t.meniscus_height_final_m).filter(|v| v.is_finite())),
            newton(t.probe_force_z_at_hold_n),
            newton(t.probe_force_z_final_n),
            newton(t.probe_force_z_mean_after_hold_n),
        );
    }
    if let Some(w) = &s.wetting {
        let target = match (w.target_angle_deg, &w.size_corrected) {
            (Some(t), Some(c)) => format!(
                " (target {t} deg; {:.2} deg under the model's line tension {:.3e} N)",
                c.angle_deg, c.line_tension_n
            ),
            (Some(t), None) => format!(" (target {t} deg)"),
            _ => String::new(),
        };
        println!(
            "contact angle {:.2} deg{target}, tilt {:.2} deg, contact radius {:.4e} m, base radius {:.4e} m, apex {:.4e} m; adhesion forces balance to {:.2e}",
            w.contact_angle_deg, w.tilt_angle_deg, w.contact_radius_m, w.base_radius_m, w.apex_height_m, w.max_force_imbalance_rel
        );
        if let Some(f) = &w.final_window {
            println!(
                "from {:.4e} s ({} recorded steps): contact angle {:.2}-{:.2} deg (mean {:.2}), base radius within {:.2e}, internal kinetic energy up to {:.2e} J",
                f.from_s,
                f.samples,
                f.contact_angle_min_deg,
                f.contact_angle_max_deg,
                f.contact_angle_mean_deg,
                f.base_radius_spread_rel,
                f.max_internal_kinetic_energy_j
            );
        }
        if let (Some(h), Some(r), Some(d)) = (w.ridge_height_m, w.ridge_radius_m, w.dip_depth_m) {
            println!("substrate: wetting ridge {h:.3e} m at radius {r:.4e} m, dip {d:.3e} m (against the static start)");
        }
    }
    if let Some(m) = &s.liquid_mesh {
        println!("{}", m.line());
    }
    println!(
        "{} run {}: {} steps, t = {:.6e} s, {} iterations, wall {:.3} s ({:.3e} s per exchange)",
        s.mode, s.run_id, s.steps, s.time_s, s.iterations, s.wall_s, s.wall_per_exchange_s
    );
    Ok(())
}

/// `tracing` to stderr, level from `RUST_LOG` (default `warn`); no-op if already set up.
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into());
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .try_init();
}

/// The solver binary serving `role`, next to the coupler executable.
fn binary_for(role: Role) -> PathBuf {
    exe_dir().join(match role {
        Role::Liquid => "liquid-solver",
        Role::Solid => "solid-solver",
    })
}

/// The program and arguments that serve `role` in its own process: the
/// solver binary next to the coupler (`liquid-solver serve ...`), or, where
/// it has not been built (`cargo run -p coupler` builds only the coupler),
/// this executable's hidden `serve-solver` subcommand, which links the same
/// solver library. Either way the solver runs as a separate process.
fn solver_command(role: Role, run_id: &str, scene: &Path) -> anyhow::Result<(PathBuf, Vec<OsString>)> {
    let exe = binary_for(role);
    let tail: Vec<OsString> = vec!["--run-id".into(), run_id.into(), scene.into()];
    if exe.exists() {
        Ok((exe, std::iter::once("serve".into()).chain(tail).collect()))
    } else {
        let me = std::env::current_exe()?;
        let head: Vec<OsString> = vec!["serve-solver".into(), "--role".into(), role.name().into()];
        Ok((me, head.into_iter().chain(tail).collect()))
    }
}

/// Before anything starts: each solver binary beside the coupler must be
/// of this coupler's build ([`crate::supervise::check_solver`]); where one
/// is missing the coupler serves that solver itself, and says so.
fn check_solver_binaries() -> anyhow::Result<()> {
    for role in [Role::Liquid, Role::Solid] {
        let exe = binary_for(role);
        if exe.exists() {
            crate::supervise::check_solver(&exe, role)?;
        } else {
            eprintln!(
                "note: no {} beside the coupler; the {role} runs as `coupler serve-solver` (the same solver library) in its own process",
                exe.display()
            );
        }
    }
    Ok(())
}

/// Arguments of the hidden `coupler serve-solver` subcommand.
#[derive(clap::Args, Debug)]
pub struct ServeSolverArgs {
    /// Which solver to serve: liquid or solid.
    #[arg(long)]
    pub role: String,
    /// The run to join.
    #[arg(long)]
    pub run_id: String,
    /// The scene file (TOML).
    pub scene: PathBuf,
}

/// Serves one real solver over iceoryx2 from this executable.
pub fn serve_solver(args: &ServeSolverArgs) -> anyhow::Result<()> {
    let role = match args.role.as_str() {
        "liquid" => Role::Liquid,
        "solid" => Role::Solid,
        other => bail!("--role {other}: expected liquid or solid"),
    };
    let plan = Plan::from_file(&args.scene)?;
    let mut p = crate::solvers::participant(&plan, role)?;
    ipc::serve(&mut p, &args.run_id, &Default::default())?;
    Ok(())
}

/// The thread counts for (liquid, solid) from a total budget.
///
/// Serial schemes run one solver at a time, so each may use the whole
/// budget; parallel schemes run both at once and split it (the liquid, the
/// larger model, gets the larger half).
pub fn thread_budget(total: usize, scheme: CouplingScheme) -> (usize, usize) {
    let total = if total == 0 {
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    } else {
        total
    };
    match scheme {
        CouplingScheme::SerialExplicit | CouplingScheme::SerialImplicit => (total, total),
        CouplingScheme::ParallelExplicit | CouplingScheme::ParallelImplicit => {
            let l = total.div_ceil(2).max(1);
            (l, (total - l.min(total)).max(1))
        }
    }
}

fn local_participant(plan: &Plan, role: Role, fake: bool) -> anyhow::Result<Box<dyn interface::participant::Participant>> {
    if fake {
        return Ok(Box::new(crate::fake::FakeSheet::new(crate::fake::FakeConfig::default_for(role))));
    }
    crate::solvers::participant(plan, role)
}

impl RunArgs {
    /// The flags that override scene keys; each goes through its key's check.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            end_time_s: self.end_time,
            dt_s: self.dt,
            threads: self.threads,
            peer_timeout_s: self.peer_timeout,
            scheme: self.scheme.clone(),
            acceleration: self.acceleration.clone(),
            record_every: self.record_every,
        }
    }
}

/// `--dt`: a number of seconds or "auto" (the range is the key's check).
fn parse_time_step(s: &str) -> Result<TimeStep, String> {
    match s {
        "auto" => Ok(TimeStep::Auto),
        _ => s
            .parse::<f64>()
            .map(TimeStep::Fixed)
            .map_err(|_| format!("expected a number of seconds or \"auto\", found {s:?}")),
    }
}

/// Runs the co-simulation and returns its summary.
pub fn execute(args: &RunArgs) -> anyhow::Result<RunSummary> {
    signals::install();
    let plan = Plan::from_file_with(&args.scene, &args.overrides())?;
    if !args.in_process && !args.attach && !args.fake {
        check_solver_binaries()?;
    }
    let end_time = plan.time.end_time_s;
    let out_path = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&plan.name));
    let mut out = OutputDir::claim(&out_path)?;
    let cfg: SchemeConfig = plan.coupling.clone();
    let peer_timeout = Duration::from_secs_f64(cfg.peer_timeout_s);
    let (threads_l, threads_s) = thread_budget(cfg.threads, cfg.scheme);
    let run_id = args.run_id.clone().unwrap_or_else(ipc::new_run_id);
    let mode = if args.in_process { "in-process" } else { "ipc" };

    let mut sup = Supervisor::default();
    // Keep the node alive for the whole run (its ports live in the links).
    let mut _node = None;
    let (liquid, solid): (Box<dyn Link>, Box<dyn Link>) = if args.in_process {
        (
            Box::new(LocalLink::new(local_participant(&plan, Role::Liquid, args.fake)?)),
            Box::new(LocalLink::new(local_participant(&plan, Role::Solid, args.fake)?)),
        )
    } else {
        ipc::validate_run_id(&run_id)?;
        let cleaned = ipc::cleanup_stale();
        if cleaned > 0 {
            tracing::info!(cleaned, "removed stale shared memory of dead processes");
        }
        ipc::claim_run_id(&run_id, !args.attach)?;
        let node = ipc::create_node(&run_id, "coupler")?;
        // Spawned solvers may take a while to build their models; solvers
        // started by hand get the peer timeout, and the id to join is printed.
        let startup = if args.attach {
            let scene = args.scene.display();
            eprintln!(
                "run id {run_id}: waiting up to {} s (coupling.peer_timeout_s) for the solvers to join:\n  \
                 liquid-solver serve --run-id {run_id} {scene}\n  solid-solver serve --run-id {run_id} {scene}",
                cfg.peer_timeout_s
            );
            peer_timeout
        } else {
            peer_timeout.max(Duration::from_secs(60))
        };
        let mut links: Vec<Box<dyn Link>> = Vec::new();
        let mut procs = Vec::new();
        for role in [Role::Liquid, Role::Solid] {
            if args.attach {
                procs.push(None);
                continue;
            }
            let (program, a): (PathBuf, Vec<OsString>) = if args.fake {
                let exe = std::env::current_exe()?;
                (
                    exe,
                    vec![
                        "fake-participant".into(),
                        "--run-id".into(),
                        run_id.clone().into(),
                        "--role".into(),
                        role.name().into(),
                    ],
                )
            } else {
                solver_command(role, &run_id, &args.scene)?
            };
            procs.push(Some(sup.spawn(role, &program, &a)?));
        }
        for (role, p) in [Role::Liquid, Role::Solid].into_iter().zip(&procs) {
            let (watch, pid) = match p {
                Some(p) => (Supervisor::watch(p), Some(p.borrow().pid())),
                None => (attached_watch(&run_id, role), None),
            };
            let link = match IpcLink::connect(&node, &run_id, role, watch, pid, peer_timeout, startup) {
                Ok(l) => l,
                Err(e) => {
                    for l in &mut links {
                        let _ = l.shutdown();
                    }
                    let notes = sup.stop(Duration::from_secs(1));
                    return Err(with_notes(e.into(), &notes));
                }
            };
            links.push(Box::new(link));
        }
        _node = Some(node);
        let s = links.pop().unwrap();
        let l = links.pop().unwrap();
        (l, s)
    };

    let mut coupling = Coupling::new(cfg.clone(), liquid, solid)?;
    coupling.link(Role::Liquid).set_threads(threads_l)?;
    coupling.link(Role::Solid).set_threads(threads_s)?;
    tracing::info!(mode, run_id = %run_id, scheme = ?cfg.scheme, threads_l, threads_s, "coupling started");

    let mut versions = BTreeMap::new();
    versions.insert("mmcl".to_string(), env!("CARGO_PKG_VERSION").to_string());
    versions.insert("iceoryx2".to_string(), "0.10".to_string());
    versions.insert("mcap".to_string(), "0.26".to_string());
    let mut runmeta = BTreeMap::new();
    runmeta.insert("run_id".to_string(), run_id.clone());
    runmeta.insert("mode".to_string(), mode.to_string());
    runmeta.insert("scheme".to_string(), format!("{:?}", cfg.scheme));
    runmeta.insert("acceleration".to_string(), format!("{:?}", cfg.acceleration));
    runmeta.insert("fake".to_string(), args.fake.to_string());
    runmeta.insert("end_time_s".to_string(), format!("{end_time:e}"));
    let mut scenemeta = BTreeMap::new();
    scenemeta.insert("name".to_string(), plan.name.clone());
    scenemeta.insert("toml".to_string(), plan.source.clone());
    let ld = coupling.link(Role::Liquid).description().clone();
    let sd = coupling.link(Role::Solid).description().clone();
    let mut recorder = Some(Recorder::create(
        &out.file("recording.mcap")?,
        plan.output.record_every,
        &[("scene", scenemeta), ("versions", versions), ("run", runmeta)],
        [&ld, &sd],
    )?);

    let result = step_loop(&mut coupling, &plan, args, &mut out, &mut recorder);
    // Stop the participants whatever happened, then close the recording.
    let clean = matches!(&result, Ok(v) if v.interrupted.is_none());
    let stop_err = if clean {
        coupling.shutdown().err()
    } else {
        let _ = coupling.shutdown();
        None
    };
    let grace = Duration::from_secs(if clean { 10 } else { 1 });
    let notes = sup.stop(grace);
    let recorded = match recorder.take() {
        Some(r) => r.finish().context("closing the recording")?,
        None => BTreeMap::new(),
    };
    drop(_node);
    let LoopOutcome {
        steps,
        iterations,
        wall_s: wall,
        wetting,
        tip,
        liquid_mesh,
        interrupted,
    } = match result {
        Ok(v) => v,
        Err(e) => return Err(with_notes(e, &notes)),
    };
    if let Some(e) = stop_err {
        tracing::warn!("stopping the participants: {e}");
    }
    if interrupted.is_none() {
        // (An interrupted run's error carries them.)
        for n in &notes {
            tracing::warn!("{n}");
        }
    }
    let exchanges = if cfg.scheme.is_implicit() { 2 * iterations } else { 2 * steps };
    let summary = RunSummary {
        mode: mode.into(),
        run_id,
        steps,
        iterations,
        time_s: coupling.time(),
        wall_s: wall,
        wall_per_exchange_s: if exchanges > 0 { wall / exchanges as f64 } else { 0.0 },
        recorded,
        wetting,
        tip,
        liquid_mesh,
        interrupted: interrupted.as_ref().map(ToString::to_string),
    };
    write_json(&out.file("summary.json")?, &serde_json::to_value(&summary)?)?;
    match interrupted {
        Some(e) => Err(with_notes(e.into(), &notes)),
        None => Ok(summary),
    }
}

fn with_notes(e: anyhow::Error, notes: &[String]) -> anyhow::Error {
    if notes.is_empty() {
        e
    } else {
        e.context(format!("run stopped; {}", notes.join("; ")))
    }
}

/// A watch for a solver started by hand: its iceoryx2 node must stay alive.
fn attached_watch(run_id: &str, role: Role) -> ipc::Watch {
    let name = ipc::node_name(run_id, role.name());
    let mut seen = false;
    let mut last = Instant::now() - Duration::from_secs(1);
    Box::new(move || {
        if last.elapsed() < Duration::from_millis(500) {
            return None;
        }
        last = Instant::now();
        match ipc::node_alive(&name) {
            Some(true) => {
                seen = true;
                None
            }
            Some(false) => Some(format!("node {name} died")),
            None if seen => Some(format!("node {name} is gone")),
            None => None,
        }
    })
}

/// What the stepping loop ends with. A termination request (SIGINT,
/// SIGTERM) that ended it early is returned too: the summary of the steps
/// taken is written all the same, and the run then fails with it.
struct LoopOutcome {
    /// Steps completed.
    steps: u64,
    /// Coupling iterations over them.
    iterations: u64,
    /// Wall time of the loop, s.
    wall_s: f64,
    /// A wetting scene's summary.
    wetting: Option<crate::wetting::WettingSummary>,
    /// A tip scene's summary.
    tip: Option<crate::tip::TipSummary>,
    /// The liquid mesh's quality over the recorded steps.
    liquid_mesh: Option<crate::mesh_quality::MeshQualitySummary>,
    /// The termination request or the step guard's stop, if one came.
    interrupted: Option<LinkError>,
}

/// The stepping loop.
fn step_loop(
    coupling: &mut Coupling,
    plan: &Plan,
    args: &RunArgs,
    out: &mut OutputDir,
    recorder: &mut Option<Recorder>,
) -> anyhow::Result<LoopOutcome> {
    // The drop on a plane: not the probe tip, whose liquid has no contact
    // line on a plane (its measures are the tip summary's).
    let mut tracker = match &plan.bodies {
        interface::scene::Bodies::Wetting {
            substrate: interface::scene::SubstratePlan::RigidSphere(_),
            ..
        } => None,
        interface::scene::Bodies::Wetting {
            liquid, adhesion, wetting, ..
        } => {
            let gamma = liquid.gamma_gl_n_per_m;
            let line = adhesion
                .switch()
                .line_tension_n(gamma, wetting.gamma_w_n_per_m(gamma, adhesion))
                .map(|tau_n| crate::wetting::LineTension {
                    tau_n,
                    gamma_gl_n_per_m: gamma,
                });
            Some(crate::wetting::WettingTracker::new(
                match wetting {
                    interface::scene::Wetting::TargetAngle { degrees } => Some(*degrees),
                    interface::scene::Wetting::Tension { .. } => None,
                },
                line,
            ))
        }
        _ => None,
    };
    let mut tip = match &plan.bodies {
        interface::scene::Bodies::Wetting {
            substrate: interface::scene::SubstratePlan::RigidSphere(sp),
            ..
        } => Some(crate::tip::TipTracker::new(sp.path.last().map_or(0.0, |k| k.0))),
        _ => None,
    };
    let mut quality = crate::mesh_quality::QualityWatch::default();
    let end_time = plan.time.end_time_s;
    let mut steps_csv = CsvSeries::create(
        &out.file("steps.csv")?,
        &[
            "step",
            "time_s",
            "dt_s",
            "iterations",
            "converged",
            "residual_position",
            "residual_traction",
            "wall_s",
        ],
    )?;
    let obs_path = out.file("observables.csv")?;
    let mut obs_csv: Option<(CsvSeries, Vec<String>)> = None;
    let mut record = |coupling: &mut Coupling, log: Option<(&StepLog, f64)>, rec: &mut Recorder| -> anyhow::Result<()> {
        let ol = coupling.link(Role::Liquid).observables()?;
        let os = coupling.link(Role::Solid).observables()?;
        if let Some(t) = tracker.as_mut() {
            t.observe(&ol, &os, log.is_some());
        }
        let step = log.map(|l| l.0.step).unwrap_or(0);
        rec.record(
            step,
            [
                (Role::Liquid, coupling.state(Role::Liquid)),
                (Role::Solid, coupling.state(Role::Solid)),
            ],
            log,
            [(Role::Liquid, &ol), (Role::Solid, &os)],
        )?;
        let flat: Vec<(String, f64)> = prefixed(&ol, "liquid").into_iter().chain(prefixed(&os, "solid")).collect();
        if obs_csv.is_none() {
            let names: Vec<String> = flat.iter().map(|(k, _)| k.clone()).collect();
            let header: Vec<String> = ["step".to_string(), "time_s".to_string()]
                .into_iter()
                .chain(names.iter().cloned())
                .collect();
            obs_csv = Some((CsvSeries::create(&obs_path, &header)?, names));
        }
        let (csv, names) = obs_csv.as_mut().expect("created above");
        let t = coupling.state(Role::Liquid).time.max(coupling.state(Role::Solid).time);
        if let Some(tr) = tracker.as_mut() {
            tr.sample(t, &ol);
        }
        if let Some(tip) = tip.as_mut() {
            tip.observe(t, &ol);
        }
        quality.observe(t, &ol);
        let mut cells = vec![step.to_string(), format!("{t:e}")];
        for n in names.iter() {
            let v = flat.iter().find(|(k, _)| k == n).map(|(_, v)| *v).unwrap_or(f64::NAN);
            cells.push(format!("{v:e}"));
        }
        csv.row_cells(&cells)?;
        Ok(())
    };
    if let Some(rec) = recorder.as_mut() {
        record(coupling, None, rec)?;
    }
    let fixed_dt = match plan.time.dt_s {
        TimeStep::Fixed(dt) => Some(dt),
        TimeStep::Auto => None,
    };
    let safety = plan.time.safety_factor;
    let max_steps = args.max_steps.unwrap_or(u64::MAX);
    let estimate = fixed_dt.map(|dt| (end_time / dt).ceil() as u64).unwrap_or(0).min(max_steps);
    let bar = progress_bar(!args.quiet, estimate);
    let mut vtk = if plan.output.vtk {
        let states = [
            (Role::Liquid, coupling.state(Role::Liquid)),
            (Role::Solid, coupling.state(Role::Solid)),
        ];
        let mut v = InterfaceVtk::create(out, plan.output.frames.interval_s(), states)?;
        v.offer(0, coupling.time(), true, states)?;
        Some(v)
    } else {
        None
    };
    let started = Instant::now();
    let mut iterations = 0u64;
    let eps = end_time * 1e-12;
    let mut interrupted = None;
    // The steps completed (an interrupted step has counted itself already).
    let mut completed = coupling.steps();
    while coupling.time() < end_time - eps && coupling.steps() < max_steps {
        if let Some(sig) = signals::termination_requested() {
            interrupted = Some(LinkError::Interrupted(sig));
            break;
        }
        let dt = match fixed_dt {
            Some(dt) => dt,
            None => {
                let s = coupling.stable_dt();
                if !(s.is_finite() && s > 0.0) {
                    bail!("time.dt_s = \"auto\" but the participants report no stable time step ({s:e} s)");
                }
                s * safety
            }
        };
        let t0 = Instant::now();
        let log = match coupling.step(dt) {
            Ok(log) => log,
            // The request reached the participants within the step: the
            // steps before it stand (their rows and records are written).
            Err(e @ LinkError::Interrupted(_)) => {
                interrupted = Some(e);
                break;
            }
            // A step guard stopped a solver within the step (its state is
            // that of the step's start): the steps before it stand, and the
            // summary, plots and recording are written for them.
            Err(
                e @ LinkError::Participant {
                    error: ParticipantError::Unstable(_),
                    ..
                },
            ) => {
                interrupted = Some(e);
                break;
            }
            Err(e) => return Err(e.into()),
        };
        let wall = t0.elapsed().as_secs_f64();
        completed = log.step;
        iterations += log.iterations as u64;
        steps_csv.row_cells(&[
            log.step.to_string(),
            format!("{:e}", log.time_s),
            format!("{:e}", log.dt_s),
            log.iterations.to_string(),
            log.converged.to_string(),
            format!("{:e}", log.residual_position),
            format!("{:e}", log.residual_traction),
            format!("{wall:e}"),
        ])?;
        let last = coupling.time() >= end_time - eps || coupling.steps() >= max_steps;
        if let Some(rec) = recorder.as_mut() {
            if rec.wants(log.step, last) {
                // The request may reach the participants while they are
                // asked for their observables: the step itself stands.
                if let Err(e) = record(coupling, Some((&log, wall)), rec) {
                    interrupted = Some(interruption(e)?);
                    break;
                }
            }
        }
        if let Some(v) = vtk.as_mut() {
            let states = [
                (Role::Liquid, coupling.state(Role::Liquid)),
                (Role::Solid, coupling.state(Role::Solid)),
            ];
            v.offer(log.step, log.time_s, last, states)?;
        }
        if fixed_dt.is_none() && estimate == 0 {
            bar.set_length(((end_time / dt).ceil() as u64).min(max_steps));
        }
        bar.set_position(log.step);
        bar.set_message(format!(
            "t={:.3e} s it={} res={:.1e}",
            log.time_s, log.iterations, log.residual_position
        ));
        tracing::debug!(
            step = log.step,
            t = log.time_s,
            it = log.iterations,
            res = log.residual_position,
            "step"
        );
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    if let Some(t) = &tracker {
        t.plot_spreading(&out.file("contact-radius.png")?)?;
    }
    let tip = match tip {
        Some(t) => {
            t.plot(&out.file("meniscus-height.png")?, &out.file("probe-force.png")?)?;
            Some(t.finish())
        }
        None => None,
    };
    Ok(LoopOutcome {
        steps: completed,
        iterations,
        wall_s: wall,
        wetting: tracker.map(crate::wetting::WettingTracker::finish),
        tip,
        liquid_mesh: quality.finish(),
        interrupted,
    })
}

/// The termination request an error is, or the error itself.
fn interruption(e: anyhow::Error) -> anyhow::Result<LinkError> {
    match e.downcast::<LinkError>() {
        Ok(l @ LinkError::Interrupted(_)) => Ok(l),
        Ok(l) => Err(l.into()),
        Err(e) => Err(e),
    }
}

fn prefixed(o: &Observables, p: &str) -> Vec<(String, f64)> {
    o.iter().map(|(k, v)| (format!("{p}.{k}"), *v)).collect()
}

/// Runs an embedded scene (e.g. the default spreading scene) through the
/// three processes: writes it to `out/<name>/scene.toml` (the solvers read
/// the scene from a file) and runs it with default options.
#[allow(dead_code)] // for main's default job (no subcommand)
pub fn run_embedded(toml: &str) -> anyhow::Result<()> {
    let plan = Plan::from_toml_str(toml, "embedded scene", Path::new("."))?;
    let out = PathBuf::from("out").join(&plan.name);
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let path = out.join("scene.toml");
    std::fs::write(&path, toml).with_context(|| format!("writing {}", path.display()))?;
    run(&RunArgs {
        scene: path,
        out: Some(out.clone()),
        ..Default::default()
    })?;
    // Something to look at without further commands: PNG plots of every
    // observable and of the coupling iterations.
    let recording = out.join("recording.mcap");
    crate::replay::run(&crate::replay::ReplayArgs {
        file: recording.clone(),
        action: crate::replay::ReplayAction::Plot { out: None },
    })?;
    println!("for ParaView: {}/vtk/liquid-interface.pvd and solid-interface.pvd", out.display());
    Ok(())
}
