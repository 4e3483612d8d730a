//! The iceoryx2 [`Link`]: a participant in another process, serving
//! [`super::serve`].
//!
//! Waiting: the link sleeps on the participant's wake event in slices of
//! [`SLICE`]; after each empty slice it checks for SIGINT/SIGTERM, asks its
//! watcher whether the process is still alive (so a killed solver is named
//! within a second) and gives up after the peer timeout (a hung or stopped
//! solver).

use super::wire::{self, command, CommandHeader, StateHeader};
use super::{signals, CouplerPorts, IpcError, Svc};
use crate::link::{Link, LinkError};
use iceoryx2::prelude::Node;
use interface::exchange::{Geometry, InterfaceDescription, InterfaceState, Observables, Role, StepReport};
use interface::participant::ParticipantError;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Sleep slice between liveness checks.
pub const SLICE: Duration = Duration::from_millis(100);

/// Tells whether the participant's process is still there: `Some(what)`
/// describes its death ("(pid 12) was killed by signal 9 (SIGKILL)").
pub type Watch = Box<dyn FnMut() -> Option<String>>;

/// A participant over iceoryx2.
pub struct IpcLink {
    ports: CouplerPorts,
    role: Role,
    desc: InterfaceDescription,
    state: InterfaceState,
    stable_dt: f64,
    checkpoint: InterfaceState,
    checkpoint_dt: f64,
    watch: Watch,
    pid: String,
    timeout: Duration,
    substeps: u32,
}

fn tr(role: Role) -> impl Fn(IpcError) -> LinkError {
    move |e| match e {
        IpcError::Interrupted(s) => LinkError::Interrupted(s),
        e => LinkError::Transport {
            role,
            message: e.to_string(),
        },
    }
}

impl IpcLink {
    /// Opens the channels of `role` in run `run_id`, waits up to
    /// `startup_timeout` for the participant to connect, and fetches its
    /// description and initial state. `pid` is shown in messages ("" if unknown).
    pub fn connect(
        node: &Node<Svc>,
        run_id: &str,
        role: Role,
        watch: Watch,
        pid: Option<u32>,
        timeout: Duration,
        startup_timeout: Duration,
    ) -> Result<Self, LinkError> {
        let ports = CouplerPorts::open(node, run_id, role, 1024).map_err(tr(role))?;
        let mut link = Self {
            ports,
            role,
            desc: InterfaceDescription {
                role,
                name: String::new(),
                geometry: Geometry::None,
                node_count: 0,
                faces: Arc::from(Vec::new()),
            },
            state: InterfaceState::none(),
            stable_dt: f64::INFINITY,
            checkpoint: InterfaceState::none(),
            checkpoint_dt: f64::INFINITY,
            watch,
            pid: pid.map(|p| format!(" (pid {p})")).unwrap_or_default(),
            timeout,
            substeps: 1,
        };
        link.wait_until(startup_timeout, |l| Ok(l.ports.connected().then_some(())))?;
        link.ports
            .send_command(CommandHeader {
                kind: command::DESCRIBE,
                ..Default::default()
            })
            .map_err(tr(role))?;
        link.wait_state(startup_timeout)?;
        let faces = link
            .ports
            .faces
            .try_recv(|h, f| (*h, f.iter().map(|r| r.nodes).collect::<Vec<_>>()))
            .map_err(tr(role))?
            .ok_or_else(|| LinkError::Transport {
                role,
                message: "no faces with the description".into(),
            })?;
        let name = link.take_text()?.unwrap_or_else(|| format!("{role} participant"));
        link.desc = InterfaceDescription {
            role,
            name,
            geometry: Geometry::from_code(faces.0.geometry).unwrap_or(Geometry::None),
            node_count: faces.0.node_count as usize,
            faces: Arc::from(faces.1),
        };
        link.state.faces = link.desc.faces.clone();
        link.checkpoint.assign(&link.state);
        Ok(link)
    }

    fn take_text(&mut self) -> Result<Option<String>, LinkError> {
        self.ports
            .text
            .try_recv(|_, b| String::from_utf8_lossy(b).into_owned())
            .map_err(tr(self.role))
    }

    /// Waits until `f` yields, checking signals, liveness and `timeout`.
    fn wait_until<R>(&mut self, timeout: Duration, mut f: impl FnMut(&mut Self) -> Result<Option<R>, LinkError>) -> Result<R, LinkError> {
        let start = Instant::now();
        loop {
            if let Some(r) = f(self)? {
                return Ok(r);
            }
            if let Some(sig) = signals::termination_requested() {
                return Err(LinkError::Interrupted(sig));
            }
            if let Some(what) = (self.watch)() {
                return Err(LinkError::Died { role: self.role, what });
            }
            if start.elapsed() >= timeout {
                return Err(LinkError::Timeout {
                    role: self.role,
                    pid: self.pid.clone(),
                    timeout_s: timeout.as_secs_f64(),
                });
            }
            self.ports
                .sleep
                .wait(SLICE.min(timeout.saturating_sub(start.elapsed())).max(Duration::from_millis(1)))
                .map_err(tr(self.role))?;
        }
    }

    /// Waits for the next state sample and stores it.
    fn wait_state(&mut self, timeout: Duration) -> Result<StateHeader, LinkError> {
        let role = self.role;
        let h = self.wait_until(timeout, |l| {
            let st = &mut l.state;
            l.ports
                .state
                .try_recv(|h, nodes| {
                    if h.status == 0 {
                        wire::assign(st, h, nodes).map(|_| *h)
                    } else {
                        Ok(*h)
                    }
                })
                .map_err(tr(role))?
                .transpose()
                .map_err(|message| LinkError::Transport { role, message })
        })?;
        if h.status != 0 {
            let msg = self.take_text()?.unwrap_or_else(|| "unknown error".into());
            let error = match h.status {
                StateHeader::STATUS_UNSTABLE => ParticipantError::Unstable(msg),
                StateHeader::STATUS_PARTNER => ParticipantError::Partner(msg),
                _ => ParticipantError::Other(msg),
            };
            return Err(LinkError::Participant { role, error });
        }
        self.stable_dt = if h.stable_dt > 0.0 { h.stable_dt } else { f64::INFINITY };
        self.substeps = h.substeps;
        Ok(h)
    }
}

impl Link for IpcLink {
    fn role(&self) -> Role {
        self.role
    }
    fn description(&self) -> &InterfaceDescription {
        &self.desc
    }
    fn state(&self) -> &InterfaceState {
        &self.state
    }
    fn stable_dt(&self) -> f64 {
        self.stable_dt
    }
    fn set_partner(&mut self, partner: &InterfaceDescription) -> Result<(), LinkError> {
        self.ports.send_partner_faces(partner).map_err(tr(self.role))
    }
    fn send_advance(&mut self, step: u64, iteration: u32, dt: f64, partner: &InterfaceState) -> Result<(), LinkError> {
        self.ports.send_advance(step, iteration, dt, partner).map_err(tr(self.role))
    }
    fn recv_advance(&mut self) -> Result<StepReport, LinkError> {
        self.wait_state(self.timeout)?;
        Ok(StepReport { substeps: self.substeps })
    }
    fn save_checkpoint(&mut self) -> Result<(), LinkError> {
        self.ports
            .send_command(CommandHeader {
                kind: command::SAVE,
                ..Default::default()
            })
            .map_err(tr(self.role))?;
        self.checkpoint.assign(&self.state);
        self.checkpoint_dt = self.stable_dt;
        Ok(())
    }
    fn restore_checkpoint(&mut self) -> Result<(), LinkError> {
        self.ports
            .send_command(CommandHeader {
                kind: command::RESTORE,
                ..Default::default()
            })
            .map_err(tr(self.role))?;
        self.state.assign(&self.checkpoint);
        self.stable_dt = self.checkpoint_dt;
        Ok(())
    }
    fn observables(&mut self) -> Result<Observables, LinkError> {
        self.ports
            .send_command(CommandHeader {
                kind: command::OBSERVE,
                ..Default::default()
            })
            .map_err(tr(self.role))?;
        let role = self.role;
        self.wait_until(self.timeout, |l| {
            l.ports
                .observables
                .try_recv(|_, recs| recs.iter().map(|r| (r.name().to_string(), r.value)).collect::<Observables>())
                .map_err(tr(role))
        })
    }
    fn set_threads(&mut self, threads: usize) -> Result<(), LinkError> {
        let h = CommandHeader {
            kind: command::THREADS,
            threads: threads as u32,
            ..Default::default()
        };
        self.ports.send_command(h).map_err(tr(self.role))
    }
    fn shutdown(&mut self) -> Result<(), LinkError> {
        self.ports
            .send_command(CommandHeader {
                kind: command::SHUTDOWN,
                ..Default::default()
            })
            .map_err(tr(self.role))
    }
}
