//! How the coupling schemes reach a participant: the [`Link`] trait. The
//! in-memory implementation ([`crate::LocalLink`]) holds the participant in
//! the coupler's process; the iceoryx2 one ([`crate::ipc::IpcLink`]) talks to
//! a separate process serving [`crate::ipc::serve`]. A network transport
//! would implement the same trait and its own serve loop.
//!
//! A link is split into `send_advance` and `recv_advance` so parallel schemes
//! can let both participants work at once over IPC. The schemes always pass
//! their own copies of the partner iterate, so a link may run the step at
//! `send_advance` time (the local link does).

use interface::exchange::{InterfaceDescription, InterfaceState, Observables, Role, StepReport};
use interface::participant::ParticipantError;

/// A participant could not be reached or failed.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The participant reported an error for its step. An instability is
    /// shown as the step guard wrote it (it names the solver, the step, the
    /// element and the steps); anything else with the side in front.
    #[error("{}", participant_message(*role, error))]
    Participant {
        /// Which side.
        role: Role,
        /// What it said.
        error: ParticipantError,
    },
    /// The participant's process exited or was killed.
    #[error("{role} solver process {what}")]
    Died {
        /// Which side.
        role: Role,
        /// e.g. "(pid 123) was killed by signal 9 (SIGKILL)".
        what: String,
    },
    /// The participant did not answer in time.
    #[error("{role} solver{pid} did not answer within {timeout_s} s (hung or stopped?)")]
    Timeout {
        /// Which side.
        role: Role,
        /// " (pid N)" or empty.
        pid: String,
        /// The configured timeout, s.
        timeout_s: f64,
    },
    /// SIGINT or SIGTERM was received by the coupler.
    #[error("interrupted by {0}")]
    Interrupted(&'static str),
    /// Any other transport failure.
    #[error("{role} transport: {message}")]
    Transport {
        /// Which side.
        role: Role,
        /// What failed.
        message: String,
    },
}

fn participant_message(role: Role, error: &ParticipantError) -> String {
    match error {
        ParticipantError::Unstable(m) => m.clone(),
        e => format!("{role} participant: {e}"),
    }
}

/// One participant as seen by the coupler.
pub trait Link {
    /// Which side.
    fn role(&self) -> Role;
    /// Its description (fetched when the link was made).
    fn description(&self) -> &InterfaceDescription;
    /// Its latest interface state: initial, after `recv_advance`, after `restore_checkpoint`.
    fn state(&self) -> &InterfaceState;
    /// Its stable time step at the latest state, s.
    fn stable_dt(&self) -> f64;
    /// Hands over the partner's description (its faces); once, before the first step.
    fn set_partner(&mut self, partner: &InterfaceDescription) -> Result<(), LinkError>;
    /// Starts `advance(dt, partner)` for coupling `step`, `iteration`.
    fn send_advance(&mut self, step: u64, iteration: u32, dt: f64, partner: &InterfaceState) -> Result<(), LinkError>;
    /// Completes the advance started by `send_advance`; afterwards `state()` is the new state.
    fn recv_advance(&mut self) -> Result<StepReport, LinkError>;
    /// Saves a checkpoint.
    fn save_checkpoint(&mut self) -> Result<(), LinkError>;
    /// Restores the checkpoint; afterwards `state()` is the restored state.
    fn restore_checkpoint(&mut self) -> Result<(), LinkError>;
    /// Observables of the current state.
    fn observables(&mut self) -> Result<Observables, LinkError>;
    /// Sets the participant's thread count.
    fn set_threads(&mut self, threads: usize) -> Result<(), LinkError>;
    /// Asks the participant to stop (IPC: ends its serve loop).
    fn shutdown(&mut self) -> Result<(), LinkError>;
}
