//! The participant's end: the loop a solver process runs for its `serve`
//! subcommand.

use super::wire::{self, command, CommandHeader, FaceRecord, NodeRecord, ObservableRecord, StateHeader};
use super::{create_node, node_alive, node_name, service_name, signals, In, IpcError, Out, Sleep, Svc, Wake};
use iceoryx2::prelude::Node;
use interface::exchange::{Geometry, InterfaceState, Observables, Role};
use interface::participant::{Participant, ParticipantError};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Options of [`serve`].
#[derive(Clone, Debug)]
pub struct ServeOptions {
    /// How long to wait for the coupler's node to appear, s.
    pub startup_timeout_s: f64,
    /// How often to check that the coupler is alive while idle, s.
    pub liveness_period_s: f64,
}

impl Default for ServeOptions {
    fn default() -> Self {
        Self {
            startup_timeout_s: 60.0,
            liveness_period_s: 0.5,
        }
    }
}

/// The participant's end of its channels.
struct ParticipantPorts {
    command: In<CommandHeader, NodeRecord>,
    partner_faces: In<StateHeader, FaceRecord>,
    state: Out<StateHeader, NodeRecord>,
    faces: Out<StateHeader, FaceRecord>,
    observables: Out<StateHeader, ObservableRecord>,
    text: Out<StateHeader, u8>,
    wake: Wake,
    sleep: Sleep,
}

impl ParticipantPorts {
    fn open(node: &Node<Svc>, run_id: &str, role: Role, initial_len: usize) -> Result<Self, IpcError> {
        let n = |c: &str| service_name(run_id, role, c);
        Ok(Self {
            command: In::open(node, &n("command"))?,
            partner_faces: In::open(node, &n("partner-faces"))?,
            state: Out::open(node, &n("state"), initial_len)?,
            faces: Out::open(node, &n("faces"), initial_len)?,
            observables: Out::open(node, &n("observables"), 16)?,
            text: Out::open(node, &n("text"), 256)?,
            wake: Wake::open(node, &n("wake-coupler"))?,
            sleep: Sleep::open(node, &n("wake-participant"))?,
        })
    }

    fn send_state(&self, role: Role, s: &InterfaceState, step: u64, iteration: u32, substeps: u32, stable_dt: f64) -> Result<(), IpcError> {
        let mut h = wire::header(s, role, step, iteration);
        h.substeps = substeps;
        h.stable_dt = stable_dt;
        self.state.send(h, s.node_count(), |i| wire::node_record(s, i))?;
        self.wake.notify()
    }

    fn send_text(&self, role: Role, text: &str) -> Result<(), IpcError> {
        let b = text.as_bytes();
        self.text.send(
            StateHeader {
                role: role.code(),
                ..Default::default()
            },
            b.len(),
            |i| b[i],
        )
    }
}

/// Serves `participant` to the coupler of run `run_id` until the coupler
/// sends `SHUTDOWN` (returns `Ok`), goes away, or a termination signal
/// arrives (errors). The solver binaries call this for `serve`:
///
/// ```no_run
/// # fn f(p: &mut dyn interface::participant::Participant) -> Result<(), transport::ipc::IpcError> {
/// transport::ipc::serve(p, "run42", &Default::default())
/// # }
/// ```
///
/// A participant error is reported to the coupler (which stops the run) and
/// the loop goes on until told to shut down.
pub fn serve(participant: &mut dyn Participant, run_id: &str, opts: &ServeOptions) -> Result<(), IpcError> {
    signals::install();
    let desc = participant.describe();
    let role = desc.role;
    let node = create_node(run_id, role.name())?;
    let ports = ParticipantPorts::open(&node, run_id, role, desc.node_count.max(desc.faces.len()))?;
    let coupler = node_name(run_id, "coupler");
    let mut partner = InterfaceState::none();
    let started = Instant::now();
    let mut seen_coupler = false;
    let mut last_check = Instant::now();
    // Tell a waiting coupler we are here.
    ports.wake.notify()?;
    loop {
        if let Some(sig) = signals::termination_requested() {
            return Err(IpcError::Interrupted(sig));
        }
        let handled = ports.command.try_recv(|h, nodes| -> Result<bool, IpcError> {
            match h.kind {
                command::DESCRIBE => {
                    ports.faces.send(
                        StateHeader {
                            role: role.code(),
                            geometry: desc.geometry.code(),
                            node_count: desc.node_count as u64,
                            ..Default::default()
                        },
                        desc.faces.len(),
                        |i| FaceRecord { nodes: desc.faces[i] },
                    )?;
                    ports.send_text(role, &desc.name)?;
                    ports.send_state(role, participant.state(), 0, 0, 1, participant.stable_dt())?;
                }
                command::PARTNER_FACES => {
                    let got = ports.partner_faces.try_recv(|ph, faces| {
                        let mut p = InterfaceState::none();
                        p.geometry = Geometry::from_code(ph.geometry).unwrap_or(Geometry::None);
                        p.faces = Arc::from(faces.iter().map(|f| f.nodes).collect::<Vec<_>>());
                        p.resize(ph.node_count as usize);
                        p
                    })?;
                    partner = got.ok_or_else(|| IpcError::Protocol("PARTNER_FACES without faces sample".into()))?;
                }
                command::ADVANCE => {
                    wire::assign(&mut partner, &h.partner, nodes).map_err(IpcError::Protocol)?;
                    match participant.advance(h.dt, &partner) {
                        Ok(rep) => ports.send_state(
                            role,
                            participant.state(),
                            h.step,
                            h.iteration,
                            rep.substeps,
                            participant.stable_dt(),
                        )?,
                        Err(e) => {
                            let (status, text) = match &e {
                                ParticipantError::Unstable(m) => (StateHeader::STATUS_UNSTABLE, m),
                                ParticipantError::Partner(m) => (StateHeader::STATUS_PARTNER, m),
                                ParticipantError::Other(m) => (StateHeader::STATUS_ERROR, m),
                            };
                            ports.send_text(role, text)?;
                            let mut eh = wire::header(participant.state(), role, h.step, h.iteration);
                            eh.status = status;
                            eh.node_count = 0;
                            ports.state.send(eh, 0, |_| NodeRecord::default())?;
                            ports.wake.notify()?;
                        }
                    }
                }
                command::SAVE => participant.save_checkpoint(),
                command::RESTORE => participant.restore_checkpoint(),
                command::OBSERVE => {
                    let obs: Observables = participant.observables();
                    let recs: Vec<ObservableRecord> = obs.iter().map(|(k, v)| ObservableRecord::new(k, *v)).collect();
                    ports.observables.send(
                        StateHeader {
                            role: role.code(),
                            step: h.step,
                            ..Default::default()
                        },
                        recs.len(),
                        |i| recs[i],
                    )?;
                    ports.wake.notify()?;
                }
                command::THREADS => participant.set_threads(h.threads as usize),
                command::SHUTDOWN => return Ok(true),
                other => return Err(IpcError::Protocol(format!("unknown command {other}"))),
            }
            Ok(false)
        })?;
        match handled {
            Some(Ok(true)) => return Ok(()),
            Some(Ok(false)) => continue,
            Some(Err(e)) => return Err(e),
            None => {}
        }
        if !ports.sleep.wait(Duration::from_secs_f64(opts.liveness_period_s))?
            && last_check.elapsed().as_secs_f64() >= opts.liveness_period_s
        {
            last_check = Instant::now();
            match node_alive(&coupler) {
                Some(true) => seen_coupler = true,
                _ if seen_coupler => {
                    return Err(IpcError::CouplerGone {
                        run_id: run_id.into(),
                        what: "is gone".into(),
                    })
                }
                _ => {
                    if started.elapsed().as_secs_f64() > opts.startup_timeout_s {
                        return Err(IpcError::CouplerGone {
                            run_id: run_id.into(),
                            what: format!("did not appear within {} s", opts.startup_timeout_s),
                        });
                    }
                }
            }
        }
    }
}
