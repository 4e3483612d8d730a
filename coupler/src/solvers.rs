//! The real participants (liquid solver, elastic or rigid substrate) for the
//! in-process mode, `replay drive` and `serve-solver`. Over IPC the solver
//! binaries serve the same types themselves (`liquid-solver serve`,
//! `solid-solver serve`), built from the same plan by the same builders.

use interface::exchange::Role;
use interface::participant::Participant;
use interface::scene::Plan;

/// Builds the participant of `role` for a scene plan, in this process.
#[cfg(feature = "solvers")]
pub fn participant(plan: &Plan, role: Role) -> anyhow::Result<Box<dyn Participant>> {
    Ok(match role {
        Role::Liquid => Box::new(liquid_solver::participant::LiquidParticipant::from_plan(plan).map_err(liquid_error)?),
        Role::Solid => Box::new(solid_solver::participant::SolidParticipant::from_plan(plan).map_err(solid_error)?),
    })
}

/// A liquid error as an `anyhow` error, with a scene error (a mesh file that
/// does not read) kept as itself so it maps to the bad-input exit code.
#[cfg(feature = "solvers")]
pub fn liquid_error(e: liquid_solver::LiquidError) -> anyhow::Error {
    match e {
        liquid_solver::LiquidError::Scene(s) => s.into(),
        e => e.into(),
    }
}

/// A solid error as an `anyhow` error (scene errors kept as themselves).
#[cfg(feature = "solvers")]
pub fn solid_error(e: solid_solver::SolidError) -> anyhow::Error {
    match e {
        solid_solver::SolidError::Scene(s) => s.into(),
        e => e.into(),
    }
}

/// Builds the participant of `role` for a scene plan, in this process.
#[cfg(not(feature = "solvers"))]
pub fn participant(plan: &Plan, role: Role) -> anyhow::Result<Box<dyn Participant>> {
    let _ = plan;
    anyhow::bail!("this coupler was built without the `solvers` feature: no in-process {role} participant")
}
