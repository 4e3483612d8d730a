//! `coupler`: drives an mmcl co-simulation and offers the user-facing tools
//! (scene validation, the adhesion probe, recording replay).
//!
//! `main` only prints the error chain and sets the exit code; the work is in
//! the subcommand modules.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod acceleration;
#[cfg(feature = "solvers")]
mod bench;
mod fake;
mod fit;
mod interface_vtk;
mod mesh_quality;

mod plot;
mod probe;
mod record;
mod replay;
mod run;
mod scene_check;
mod schemes;
mod solvers;
mod supervise;
mod tip;
mod wetting;

#[derive(Parser)]
#[command(name = "coupler", version, about = "mmcl co-simulation coupler and tools")]
struct Cli {
    /// Without a subcommand: the default droplet-spreading scene (embedded).
    #[command(subcommand)]
    command: Option<Command>,
}

/// The default scene, `scenes/droplet-spreading.toml`, embedded so the main
/// job needs no arguments and no files.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/droplet-spreading.toml");

#[derive(Subcommand)]
enum Command {
    /// Print the adhesive stress tensor of the LJ law at a point near a plate or sphere.
    Adhesion(probe::ProbeArgs),
    /// Run a co-simulation: spawn the two solvers, drive the coupling, record MCAP.
    Run(run::RunArgs),
    /// Benchmark: error against wall time over scenes, meshes, steps and schemes; the stability table.
    #[cfg(feature = "solvers")]
    Bench(bench::BenchArgs),
    /// Inspect a recording: info, export (CSV, VTK), plot (PNG), drive (re-run one participant).
    Replay(replay::ReplayArgs),
    /// Serve a fake participant over iceoryx2 (tests).
    #[command(hide = true)]
    FakeParticipant(fake::FakeArgs),
    /// Serve a real solver from this executable (when its binary is not built).
    #[command(hide = true)]
    ServeSolver(run::ServeSolverArgs),
    /// Scene files: validate and summarise.
    Scene {
        #[command(subcommand)]
        command: SceneCommand,
    },
}

#[derive(Subcommand)]
enum SceneCommand {
    /// Validate a scene and print what will be built.
    Check(scene_check::CheckArgs),
}

/// Lets a report command piped into `head` end quietly instead of panicking
/// on a closed stdout. Not for runs: they must close their recording.
fn default_sigpipe() {
    // SAFETY: restoring the default disposition of one signal at start-up,
    // before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if matches!(&cli.command, Some(Command::Adhesion(_) | Command::Scene { .. })) {
        default_sigpipe();
    }
    let result = match &cli.command {
        None => run::run_embedded(DEFAULT_SCENE),
        Some(Command::Adhesion(args)) => probe::run(args),
        Some(Command::Run(args)) => run::run(args),
        #[cfg(feature = "solvers")]
        Some(Command::Bench(args)) => bench::run(args),
        Some(Command::ServeSolver(args)) => run::serve_solver(args),
        Some(Command::Replay(args)) => replay::run(args),
        Some(Command::FakeParticipant(args)) => fake::serve(args),
        Some(Command::Scene {
            command: SceneCommand::Check(args),
        }) => scene_check::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(exit_code(&err))
        }
    }
}

/// Exit code for bad input: usage, a scene error, an output directory or
/// run id in use, a solver binary of another build.
pub const EXIT_USAGE: u8 = 2;
/// Exit code of a run a step guard stopped (a solver went unstable), as
/// for the standalone solvers.
pub const EXIT_UNSTABLE: u8 = 3;

fn exit_code(err: &anyhow::Error) -> u8 {
    use interface::participant::ParticipantError;
    for cause in err.chain() {
        if let Some(transport::LinkError::Participant {
            error: ParticipantError::Unstable(_),
            ..
        }) = cause.downcast_ref()
        {
            return EXIT_UNSTABLE;
        }
        let usage = cause.downcast_ref::<probe::UsageError>().is_some()
            || cause.downcast_ref::<interface::scene::SceneError>().is_some()
            || matches!(cause.downcast_ref(), Some(run_output::OutputError::InUse { .. }))
            || matches!(cause.downcast_ref(), Some(transport::ipc::IpcError::RunIdInUse { .. }))
            || cause.downcast_ref::<supervise::SolverMismatch>().is_some();
        if usage {
            return EXIT_USAGE;
        }
    }
    1
}
