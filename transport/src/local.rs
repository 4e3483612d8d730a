//! The in-memory transport: the participant lives in the coupler's process
//! (`coupler run --in-process`, tests, `replay drive`). Results are bitwise
//! those of the iceoryx2 transport.

use crate::link::{Link, LinkError};
use interface::exchange::{InterfaceDescription, InterfaceState, Observables, Role, StepReport};
use interface::participant::{Participant, ParticipantError};

/// A participant in the coupler's own process.
pub struct LocalLink {
    participant: Box<dyn Participant>,
    desc: InterfaceDescription,
    pending: Option<Result<StepReport, ParticipantError>>,
}

impl LocalLink {
    /// Wraps `participant`.
    pub fn new(participant: Box<dyn Participant>) -> Self {
        let desc = participant.describe();
        Self {
            participant,
            desc,
            pending: None,
        }
    }
}

impl Link for LocalLink {
    fn role(&self) -> Role {
        self.desc.role
    }
    fn description(&self) -> &InterfaceDescription {
        &self.desc
    }
    fn state(&self) -> &InterfaceState {
        self.participant.state()
    }
    fn stable_dt(&self) -> f64 {
        self.participant.stable_dt()
    }
    fn set_partner(&mut self, _partner: &InterfaceDescription) -> Result<(), LinkError> {
        // The partner state handed to `advance` carries its faces already.
        Ok(())
    }
    fn send_advance(&mut self, _step: u64, _iteration: u32, dt: f64, partner: &InterfaceState) -> Result<(), LinkError> {
        self.pending = Some(self.participant.advance(dt, partner));
        Ok(())
    }
    fn recv_advance(&mut self) -> Result<StepReport, LinkError> {
        match self.pending.take() {
            Some(Ok(r)) => Ok(r),
            Some(Err(error)) => Err(LinkError::Participant {
                role: self.desc.role,
                error,
            }),
            None => Err(LinkError::Transport {
                role: self.desc.role,
                message: "recv_advance without send_advance".into(),
            }),
        }
    }
    fn save_checkpoint(&mut self) -> Result<(), LinkError> {
        self.participant.save_checkpoint();
        Ok(())
    }
    fn restore_checkpoint(&mut self) -> Result<(), LinkError> {
        self.participant.restore_checkpoint();
        Ok(())
    }
    fn observables(&mut self) -> Result<Observables, LinkError> {
        Ok(self.participant.observables())
    }
    fn set_threads(&mut self, threads: usize) -> Result<(), LinkError> {
        self.participant.set_threads(threads);
        Ok(())
    }
    fn shutdown(&mut self) -> Result<(), LinkError> {
        Ok(())
    }
}
