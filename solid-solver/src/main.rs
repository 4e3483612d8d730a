//! `solid-solver`: standalone runs of the mmcl substrate.
//!
//! ```text
//! solid-solver run SCENE --out DIR [--threads N] [--no-progress]
//! solid-solver info SCENE
//! ```
//!
//! Exit codes: 0 success, 2 a bad scene or configuration, 3 an instability
//! (the message names step, element, position and the stable time step),
//! 1 anything else.

use anyhow::Context;
use clap::{Parser, Subcommand};
use interface::scene::{Overrides, Plan};
use solid_solver::run::{run, RunOptions};
use solid_solver::{SolidConfig, SolidError, Substrate};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "solid-solver",
    version,
    about = "mmcl substrate: St. Venant-Kirchhoff + Gurtin-Murdoch, rigid plate and sphere"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs a scene standalone with its prescribed load; writes VTK, CSV and summary.json.
    Run {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Worker threads (default: the scene's coupling.threads; 0 = all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        no_progress: bool,
        /// Override the scene's end time, s.
        #[arg(long)]
        end_time: Option<f64>,
    },
    /// Prints the substrate built from a scene: mesh counts, stable time step.
    Info {
        /// The scene file (TOML).
        scene: PathBuf,
    },
    /// Serve the substrate to a coupler over iceoryx2 (started by `coupler run` or scripts/launch).
    Serve {
        /// The run to join (the coupler's --run-id).
        #[arg(long)]
        run_id: String,
        /// The scene file (TOML).
        scene: PathBuf,
    },
    /// Print the build identity the coupler checks before it starts this binary.
    #[command(hide = true)]
    Identity,
}

fn load(path: &Path, overrides: &Overrides) -> Result<(Plan, SolidConfig), SolidError> {
    let plan = Plan::from_file_with(path, overrides)?;
    let cfg = SolidConfig::from_plan(&plan)?;
    Ok((plan, cfg))
}

fn code_of(err: &anyhow::Error) -> u8 {
    if err.chain().any(|c| c.downcast_ref::<interface::scene::SceneError>().is_some()) {
        return 2;
    }
    match err.downcast_ref::<SolidError>() {
        Some(e) if e.is_instability() => 3,
        Some(SolidError::Scene(_) | SolidError::Input { .. } | SolidError::MissingSet { .. }) => 2,
        _ => 1,
    }
}

fn main_inner(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Identity => {
            println!("{}", transport::build_identity());
            Ok(())
        }
        Command::Serve { run_id, scene } => {
            let plan = Plan::from_file(&scene)?;
            let mut p = solid_solver::participant::SolidParticipant::from_plan(&plan)?;
            transport::ipc::serve(&mut p, &run_id, &Default::default())?;
            Ok(())
        }
        Command::Run {
            scene,
            out,
            threads,
            no_progress,
            end_time,
        } => {
            let overrides = Overrides {
                end_time_s: end_time,
                threads,
                ..Default::default()
            };
            let (plan, cfg) = load(&scene, &overrides)?;
            let summary = run(
                &cfg,
                &out,
                &RunOptions {
                    progress: !no_progress,
                    threads: plan.coupling.threads,
                },
            )?;
            println!("{}", serde_json::to_string_pretty(&summary).context("summary")?);
            Ok(())
        }
        Command::Info { scene } => {
            let (_, cfg) = load(&scene, &Overrides::default())?;
            let sub = Substrate::build(&cfg.substrate)?;
            println!("substrate kind: {}", sub.kind());
            if let Some(e) = sub.as_elastic() {
                let s = e.stable_dt();
                println!("nodes: {}, elements: {}", e.mesh().n_nodes(), e.mesh().n_elements());
                println!(
                    "interface quads: {}, points: {}",
                    e.interface().quads.len(),
                    e.interface().n_points()
                );
                println!(
                    "stable dt: {:e} s (element eigenvalue bound {:e} s, wave estimate L/c {:e} s, c_d = {:.1} m/s, L_min = {:e} m)",
                    s.stable_s, s.eigen_bound_s, s.wave_estimate_s, s.wave_speed_m_per_s, s.min_element_length_m
                );
            }
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()))
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    match main_inner(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(code_of(&e))
        }
    }
}
