//! `liquid-solver`: standalone runs of the mmcl liquid droplet.
//!
//! ```text
//! liquid-solver run SCENE --out DIR [--end-time-s T] [--no-vtk] [--threads N] [--quiet]
//! ```
//!
//! Exit codes: 0 success, 2 usage or bad scene, 3 a step guard stopped the
//! run (non-finite value, inverted element, runaway kinetic energy), 1 any
//! other error.

use anyhow::Context;
use clap::{Parser, Subcommand};
use interface::scene::{Overrides, Plan, SceneError};
use liquid_solver::run::{run, RunOptions};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "liquid-solver",
    version,
    about = "mmcl liquid solver: Lagrangian FEM droplet with surface tension"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scene without a substrate and write VTK, CSV and summary.json.
    Run {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Override the scene's end time, s.
        #[arg(long)]
        end_time_s: Option<f64>,
        /// Do not write VTK frames.
        #[arg(long)]
        no_vtk: bool,
        /// Worker threads (default: the scene's coupling.threads, 0 = all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Serve the liquid to a coupler over iceoryx2 (started by `coupler run` or scripts/launch).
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

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()))
        .with_writer(std::io::stderr)
        .init();
    match real_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            let unstable = err
                .chain()
                .any(|c| c.downcast_ref::<liquid_solver::LiquidError>().is_some_and(|e| e.is_instability()));
            let bad_input = err.chain().any(|c| {
                c.downcast_ref::<SceneError>().is_some()
                    || matches!(
                        c.downcast_ref::<liquid_solver::LiquidError>(),
                        Some(liquid_solver::LiquidError::Scene(_))
                    )
            });
            ExitCode::from(if unstable {
                3
            } else if bad_input {
                2
            } else {
                1
            })
        }
    }
}

fn real_main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Identity => {
            println!("{}", transport::build_identity());
            Ok(())
        }
        Command::Serve { run_id, scene } => {
            let plan = Plan::from_file(&scene)?;
            let mut p = liquid_solver::participant::LiquidParticipant::from_plan(&plan)?;
            transport::ipc::serve(&mut p, &run_id, &Default::default())?;
            Ok(())
        }
        Command::Run {
            scene,
            out,
            end_time_s,
            no_vtk,
            threads,
            quiet,
        } => {
            let overrides = Overrides {
                end_time_s,
                threads,
                ..Default::default()
            };
            let mut plan = Plan::from_file_with(&scene, &overrides)?;
            if no_vtk {
                plan.output.vtk = false;
            }
            if plan.coupling.threads > 0 {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(plan.coupling.threads)
                    .build_global()
                    .context("cannot set up the thread pool")?;
            }
            let opts = RunOptions {
                out_dir: out.clone(),
                progress: !quiet,
            };
            let report = run(&plan, &opts)?;
            println!("{}", serde_json::to_string_pretty(&report.summary)?);
            eprintln!("output in {}", out.display());
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_is_consistent() {
        Cli::command().debug_assert();
    }
}
