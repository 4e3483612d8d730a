//! iceoryx2 transport between the coupler and the solver processes.
//!
//! * Service names: `mmcl/<run-id>/<role>/<channel>`; node names
//!   `mmcl-<run-id>-<who>` ([`service_name`], [`node_name`]). Concurrent runs
//!   with different ids never share a service.
//! * An explicit configuration ([`config`]): iceoryx2 defaults with the file
//!   prefix `mmcl_`, dead-node clean-up on node creation (stale shared memory
//!   of a killed run is removed at the next start, see also
//!   [`cleanup_stale`]). No config file is looked up.
//! * Publish-subscribe with slice payloads of `#[repr(C)]` records
//!   ([`wire`]) and a user header, loaned uninitialised and
//!   written in place ([`Out::send`]); safe overflow off and blocking
//!   back-pressure (a full subscriber queue blocks the publisher: no iterate is
//!   ever dropped). Every send is followed by an iceoryx2 event notification;
//!   receivers sleep on the event listener with a timeout (no busy polling).
//! * [`serve`]: the loop a solver binary runs for its `serve` subcommand;
//!   [`IpcLink`]: the coupler's end of one participant's channels
//!   ([`CouplerPorts`]); [`wire`]: the records.
//!
//! Channels per role (`C` = coupler, `P` = participant):
//!
//! | channel | direction | header | payload |
//! |---|---|---|---|
//! | `command` | C→P | [`CommandHeader`] | partner [`NodeRecord`]s (for `ADVANCE`) |
//! | `partner-faces` | C→P | [`StateHeader`] | partner [`FaceRecord`]s (once) |
//! | `state` | P→C | [`StateHeader`] | own [`NodeRecord`]s |
//! | `faces` | P→C | [`StateHeader`] | own [`FaceRecord`]s (once) |
//! | `observables` | P→C | [`StateHeader`] | [`ObservableRecord`]s |
//! | `text` | P→C | [`StateHeader`] | UTF-8 bytes (name, error messages) |
//! | `wake-participant`, `wake-coupler` | events | | |

mod link;
mod serve;
pub mod signals;
pub mod wire;

pub use link::{IpcLink, Watch, SLICE};
pub use serve::{serve, ServeOptions};

use iceoryx2::node::NodeView;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use interface::exchange::{InterfaceDescription, InterfaceState, Role};
use std::fmt::Debug;
use std::time::Duration;
use wire::{command, CommandHeader, FaceRecord, NodeRecord, ObservableRecord, StateHeader};

/// The iceoryx2 service flavour used (inter-process, shared memory).
pub type Svc = ipc::Service;

/// Subscriber queue length per channel. The protocol is request-reply, so at
/// most a few samples are ever in flight; a full queue blocks the sender.
pub const QUEUE: usize = 8;

/// A transport failure.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    /// An iceoryx2 call failed.
    #[error("iceoryx2: {0}")]
    Iceoryx(String),
    /// The run id is not usable in service names.
    #[error("run id `{0}` is invalid: use 1 to 40 characters of A-Z a-z 0-9 _ -")]
    RunId(String),
    /// A malformed sample arrived.
    #[error("protocol: {0}")]
    Protocol(String),
    /// The coupler of this run went away (or never appeared).
    #[error("the coupler of run `{run_id}` {what}")]
    CouplerGone {
        /// The run id.
        run_id: String,
        /// "is gone" / "did not appear within N s".
        what: String,
    },
    /// SIGINT or SIGTERM.
    #[error("interrupted by {0}")]
    Interrupted(&'static str),
    /// Another live run uses this run id.
    #[error("run id `{run_id}` is in use: the {who} node {node} of another run is alive; choose another --run-id or leave it out")]
    RunIdInUse {
        /// The run id.
        run_id: String,
        /// "coupler", "liquid" or "solid".
        who: &'static str,
        /// The node name.
        node: String,
    },
}

fn ice<E: Debug>(what: &str) -> impl FnOnce(E) -> IpcError + '_ {
    move |e| IpcError::Iceoryx(format!("{what}: {e:?}"))
}

/// Checks that `run_id` is 1 to 40 characters of `[A-Za-z0-9_-]`.
pub fn validate_run_id(run_id: &str) -> Result<(), IpcError> {
    let ok = !run_id.is_empty() && run_id.len() <= 40 && run_id.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if ok {
        Ok(())
    } else {
        Err(IpcError::RunId(run_id.to_string()))
    }
}

/// A fresh run id: `r<pid>-<nanoseconds since the epoch, base 36>`.
pub fn new_run_id() -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let mut n = nanos;
    let mut s = Vec::new();
    while n > 0 {
        let d = (n % 36) as u8;
        s.push(if d < 10 { b'0' + d } else { b'a' + d - 10 });
        n /= 36;
    }
    s.reverse();
    format!("r{}-{}", std::process::id(), String::from_utf8(s).unwrap_or_default())
}

/// The service name of `channel` for `role` in run `run_id`.
pub fn service_name(run_id: &str, role: Role, channel: &str) -> String {
    format!("mmcl/{run_id}/{}/{channel}", role.name())
}

/// The node name of `who` ("coupler", "liquid", "solid") in run `run_id`.
pub fn node_name(run_id: &str, who: &str) -> String {
    format!("mmcl-{run_id}-{who}")
}

/// The explicit iceoryx2 configuration of mmcl: defaults, file prefix
/// `mmcl_`, dead-node clean-up on node creation and destruction.
pub fn config() -> Config {
    let mut c = Config::default();
    c.global.prefix = FileName::new(b"mmcl_").expect("valid prefix");
    c.global.node.cleanup_dead_nodes_on_creation = true;
    c.global.node.cleanup_dead_nodes_on_destruction = true;
    c
}

/// Creates the node `mmcl-<run_id>-<who>` with [`config`]. iceoryx2's own
/// signal handling is off; see [`signals`].
pub fn create_node(run_id: &str, who: &str) -> Result<Node<Svc>, IpcError> {
    validate_run_id(run_id)?;
    iceoryx2::prelude::set_log_level_from_env_or(LogLevel::Warn);
    let name = NodeName::new(&node_name(run_id, who)).map_err(ice("node name"))?;
    NodeBuilder::new()
        .name(&name)
        .config(&config())
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(ice("create node"))
}

/// Removes the resources of dead mmcl nodes (processes killed without
/// cleaning up). Returns how many dead nodes were cleaned. A dead node whose
/// details are gone (killed while being created, or cleaned meanwhile by
/// another process) is left alone: iceoryx2 would clean it with its global
/// configuration, not [`config`], looking up config files and warning.
pub fn cleanup_stale() -> usize {
    let cfg = config();
    let mut dead = Vec::new();
    let _ = Node::<Svc>::list(&cfg, |state| {
        if let NodeState::Dead(view) = state {
            if view.details().is_some() {
                dead.push(view);
            }
        }
        CallbackProgression::Continue
    });
    let n = dead.len();
    for view in dead {
        let _ = view.try_remove_stale_resources();
    }
    n
}

/// Refuses `run_id` when another live run uses it: its coupler node, or
/// (`solvers_too`, when this coupler spawns its own solvers) a solver node
/// of that id is alive. Two runs on one id would exchange each other's
/// samples.
pub fn claim_run_id(run_id: &str, solvers_too: bool) -> Result<(), IpcError> {
    for who in ["coupler", "liquid", "solid"] {
        if who != "coupler" && !solvers_too {
            continue;
        }
        let node = node_name(run_id, who);
        if node_alive(&node) == Some(true) {
            return Err(IpcError::RunIdInUse {
                run_id: run_id.into(),
                who,
                node,
            });
        }
    }
    Ok(())
}

/// Liveness of the nodes called `name`: `Some(true)` if one is alive,
/// `Some(false)` if only dead ones exist, `None` if there is none.
pub fn node_alive(name: &str) -> Option<bool> {
    let cfg = config();
    let mut found = None;
    let _ = Node::<Svc>::list(&cfg, |state| {
        match &state {
            NodeState::Alive(v) if v.details().as_ref().is_some_and(|d| d.name().as_str() == name) => {
                found = Some(true);
                return CallbackProgression::Stop;
            }
            NodeState::Dead(v) if v.details().as_ref().is_some_and(|d| d.name().as_str() == name) => {
                found = Some(false);
            }
            _ => {}
        }
        CallbackProgression::Continue
    });
    found
}

type Factory<H, T> = iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, [T], H>;

/// A record type that can travel as a slice payload.
pub trait Record: Debug + ZeroCopySend + Copy + 'static {}
impl<T: Debug + ZeroCopySend + Copy + 'static> Record for T {}
/// A header type of a sample.
pub trait Header: Debug + ZeroCopySend + Copy + Default + 'static {}
impl<T: Debug + ZeroCopySend + Copy + Default + 'static> Header for T {}

fn open_pubsub<H: Header, T: Record>(node: &Node<Svc>, name: &str) -> Result<Factory<H, T>, IpcError> {
    let sname = ServiceName::new(name).map_err(ice("service name"))?;
    node.service_builder(&sname)
        .publish_subscribe::<[T]>()
        .user_header::<H>()
        .enable_safe_overflow(false)
        .subscriber_max_buffer_size(QUEUE)
        .subscriber_max_borrowed_samples(2)
        .history_size(0)
        .max_publishers(2)
        .max_subscribers(2)
        .max_nodes(4)
        .open_or_create()
        .map_err(|e| IpcError::Iceoryx(format!("open service {name}: {e:?}")))
}

/// The sending end of a channel.
pub struct Out<H: Header, T: Record> {
    factory: Factory<H, T>,
    publisher: Publisher<Svc, [T], H>,
}

impl<H: Header, T: Record> Out<H, T> {
    fn open(node: &Node<Svc>, name: &str, initial_len: usize) -> Result<Self, IpcError> {
        let factory = open_pubsub::<H, T>(node, name)?;
        let publisher = factory
            .publisher_builder()
            .initial_max_slice_len(initial_len.max(1))
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
            .max_loaned_samples(2)
            .create()
            .map_err(|e| IpcError::Iceoryx(format!("publisher {name}: {e:?}")))?;
        Ok(Self { factory, publisher })
    }

    /// Loans a sample of `n` records, writes `header` and each record
    /// `fill(i)` in place into the shared memory, and sends it.
    pub fn send(&self, header: H, n: usize, fill: impl FnMut(usize) -> T) -> Result<(), IpcError> {
        let mut sample = self.publisher.loan_slice_uninit(n).map_err(ice("loan"))?;
        *sample.user_header_mut() = header;
        let sample = sample.write_from_fn(fill);
        sample.send().map_err(ice("send"))?;
        Ok(())
    }

    /// Number of subscribers connected to this channel.
    pub fn subscribers(&self) -> usize {
        self.factory.dynamic_config().number_of_subscribers()
    }
}

/// The receiving end of a channel.
pub struct In<H: Header, T: Record> {
    factory: Factory<H, T>,
    subscriber: Subscriber<Svc, [T], H>,
}

impl<H: Header, T: Record> In<H, T> {
    fn open(node: &Node<Svc>, name: &str) -> Result<Self, IpcError> {
        let factory = open_pubsub::<H, T>(node, name)?;
        let subscriber = factory
            .subscriber_builder()
            .buffer_size(QUEUE)
            .create()
            .map_err(|e| IpcError::Iceoryx(format!("subscriber {name}: {e:?}")))?;
        Ok(Self { factory, subscriber })
    }

    /// Takes the next sample, if any, and hands its header and records to `f`
    /// (borrowed from shared memory; released when `f` returns).
    pub fn try_recv<R>(&self, f: impl FnOnce(&H, &[T]) -> R) -> Result<Option<R>, IpcError> {
        match self.subscriber.receive().map_err(ice("receive"))? {
            Some(sample) => Ok(Some(f(sample.user_header(), sample.payload()))),
            None => Ok(None),
        }
    }

    /// Number of publishers connected to this channel.
    pub fn publishers(&self) -> usize {
        self.factory.dynamic_config().number_of_publishers()
    }
}

fn open_event(node: &Node<Svc>, name: &str) -> Result<iceoryx2::service::port_factory::event::PortFactory<Svc>, IpcError> {
    let sname = ServiceName::new(name).map_err(ice("service name"))?;
    node.service_builder(&sname)
        .event()
        .max_notifiers(4)
        .max_listeners(2)
        .max_nodes(4)
        .open_or_create()
        .map_err(|e| IpcError::Iceoryx(format!("open event {name}: {e:?}")))
}

/// Wakes the other side.
pub struct Wake(Notifier<Svc>);

impl Wake {
    fn open(node: &Node<Svc>, name: &str) -> Result<Self, IpcError> {
        let n = open_event(node, name)?
            .notifier_builder()
            .create()
            .map_err(|e| IpcError::Iceoryx(format!("notifier {name}: {e:?}")))?;
        Ok(Self(n))
    }
    /// Notifies the listener.
    pub fn notify(&self) -> Result<(), IpcError> {
        self.0.notify().map(|_| ()).map_err(ice("notify"))
    }
}

/// Sleeps until woken.
pub struct Sleep(Listener<Svc>);

impl Sleep {
    fn open(node: &Node<Svc>, name: &str) -> Result<Self, IpcError> {
        let l = open_event(node, name)?
            .listener_builder()
            .create()
            .map_err(|e| IpcError::Iceoryx(format!("listener {name}: {e:?}")))?;
        Ok(Self(l))
    }
    /// Blocks until a notification arrives or `timeout` passes; returns
    /// whether one arrived. A signal that interrupts the wait (SIGINT,
    /// SIGTERM) counts as an early wake-up: callers check
    /// [`signals::termination_requested`] in their loop.
    pub fn wait(&self, timeout: Duration) -> Result<bool, IpcError> {
        match self.0.timed_wait(|_| {}, timeout) {
            Ok(n) => Ok(n > 0),
            Err(iceoryx2::port::listener::ListenerWaitError::InterruptSignal) => Ok(false),
            Err(e) => Err(ice("wait")(e)),
        }
    }
}

/// The coupler's end of one participant's channels.
pub struct CouplerPorts {
    /// Which participant.
    pub role: Role,
    /// Commands to the participant.
    pub command: Out<CommandHeader, NodeRecord>,
    /// The partner's faces, once.
    pub partner_faces: Out<StateHeader, FaceRecord>,
    /// The participant's states.
    pub state: In<StateHeader, NodeRecord>,
    /// The participant's faces, once.
    pub faces: In<StateHeader, FaceRecord>,
    /// The participant's observables.
    pub observables: In<StateHeader, ObservableRecord>,
    /// The participant's name and error messages.
    pub text: In<StateHeader, u8>,
    /// Wakes the participant.
    pub wake: Wake,
    /// Sleeps until the participant answers.
    pub sleep: Sleep,
}

impl CouplerPorts {
    /// Opens (or creates) the channels of `role` in run `run_id` on `node`.
    pub fn open(node: &Node<Svc>, run_id: &str, role: Role, initial_len: usize) -> Result<Self, IpcError> {
        let n = |c: &str| service_name(run_id, role, c);
        Ok(Self {
            role,
            command: Out::open(node, &n("command"), initial_len)?,
            partner_faces: Out::open(node, &n("partner-faces"), initial_len)?,
            state: In::open(node, &n("state"))?,
            faces: In::open(node, &n("faces"))?,
            observables: In::open(node, &n("observables"))?,
            text: In::open(node, &n("text"))?,
            wake: Wake::open(node, &n("wake-participant"))?,
            sleep: Sleep::open(node, &n("wake-coupler"))?,
        })
    }

    /// Whether the participant has connected (its command subscriber and state publisher exist).
    pub fn connected(&self) -> bool {
        self.command.subscribers() >= 1 && self.state.publishers() >= 1
    }

    /// Sends a command without node payload.
    pub fn send_command(&self, header: CommandHeader) -> Result<(), IpcError> {
        self.command.send(header, 0, |_| NodeRecord::default())?;
        self.wake.notify()
    }

    /// Sends `ADVANCE` with the partner state written in place.
    pub fn send_advance(&self, step: u64, iteration: u32, dt: f64, partner: &InterfaceState) -> Result<(), IpcError> {
        let header = CommandHeader {
            kind: command::ADVANCE,
            threads: 0,
            step,
            iteration,
            reserved: 0,
            dt,
            partner: wire::header(partner, self.role.partner(), step, iteration),
        };
        self.command.send(header, partner.node_count(), |i| wire::node_record(partner, i))?;
        self.wake.notify()
    }

    /// Sends the partner's faces (once, before the first `ADVANCE`).
    pub fn send_partner_faces(&self, partner: &InterfaceDescription) -> Result<(), IpcError> {
        let header = StateHeader {
            role: partner.role.code(),
            geometry: partner.geometry.code(),
            node_count: partner.node_count as u64,
            ..Default::default()
        };
        self.partner_faces
            .send(header, partner.faces.len(), |i| FaceRecord { nodes: partner.faces[i] })?;
        self.send_command(CommandHeader {
            kind: command::PARTNER_FACES,
            ..Default::default()
        })
    }
}
