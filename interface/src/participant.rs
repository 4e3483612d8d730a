//! The `Participant` trait: the only way the coupler talks to a solver (the
//! coupling contract; docs/architecture.md describes the whole data path).
//!
//! The liquid solver, the elastic solid, the rigid plate, the rigid sphere and
//! the coupler's fake participant implement it. The same coupling scheme
//! drives participants in one process (in-memory transport) or in separate
//! processes (iceoryx2 transport, see `transport::ipc::serve`), with bitwise
//! identical results.
//!
//! # Protocol (what the coupler does)
//!
//! 1. [`Participant::describe`] once on each side; the partner's description
//!    (its faces) is handed over with its first state.
//! 2. [`Participant::state`] once for the initial interface (time 0).
//! 3. Each coupling step: [`Participant::save_checkpoint`] (implicit schemes),
//!    then one or more iterations of [`Participant::advance`] with the partner's
//!    frozen state (unilateral traction approximation, seed eq. (3.30)-(3.32)),
//!    each followed by [`Participant::state`]; between iterations of one step,
//!    [`Participant::restore_checkpoint`].
//! 4. [`Participant::observables`] after accepted steps (for recording).
//!
//! # Contract
//!
//! * Determinism: `advance` is a pure function of the state at its start, `dt`
//!   and the partner state: the same inputs give bitwise the same
//!   [`state`](Participant::state), independent of the thread count set by
//!   [`set_threads`](Participant::set_threads) and of the process it runs in.
//! * Checkpoints: `restore_checkpoint` returns the participant bitwise to the
//!   state of the last `save_checkpoint` (time, fields, the interface state,
//!   any internal history such as previous accelerations). One slot: a new save
//!   overwrites it. Restoring without a save is a logic error (may panic).
//! * What must match across participants: both use SI units; a mesh
//!   participant's `state().positions` etc. have `describe().node_count`
//!   entries indexed like `describe().faces`, for the whole run; faces are
//!   oriented with outward normals. Each side computes the adhesion traction
//!   on its own surface from the partner's frozen state and reports it in
//!   `state().tractions` (Pa, per node) and `state().force` (N, total).
//! * A partner of geometry [`Geometry::None`](crate::exchange::Geometry::None)
//!   means "no partner": apply no adhesion.
//! * Errors: a step that cannot be taken (non-finite value, inverted element,
//!   runaway energy, a partner state that breaks the contract) returns
//!   [`ParticipantError`] with a message naming step, element and cause; the
//!   coupler stops the run. A point of one body inside a rigid partner is an
//!   unstable step, not a broken contract ([`ParticipantError::from_adhesion`]).

use crate::adhesion::AdhesionError;
use crate::exchange::{InterfaceDescription, InterfaceState, Observables, StepReport};

/// A participant could not take a step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParticipantError {
    /// The model became unstable or unphysical (non-finite values, inverted
    /// element, runaway energy). The message names step, element and the
    /// stable time step.
    #[error("unstable: {0}")]
    Unstable(String),
    /// The partner state violates the contract (wrong geometry, node count,
    /// non-finite values).
    #[error("bad partner state: {0}")]
    Partner(String),
    /// Anything else (transport failure, peer died, ...).
    #[error("{0}")]
    Other(String),
}

/// One side of the coupling. See the module documentation for the protocol
/// and the contract.
pub trait Participant {
    /// Which body this is and its surface topology. Constant for the run.
    fn describe(&self) -> InterfaceDescription;

    /// Largest stable time step of this participant at its current state, s
    /// (before any safety factor; the coupler applies its own).
    fn stable_dt(&self) -> f64;

    /// The current interface state: after construction the initial one
    /// (time 0), after [`advance`](Participant::advance) the new one, after
    /// [`restore_checkpoint`](Participant::restore_checkpoint) the restored one.
    fn state(&self) -> &InterfaceState;

    /// Advances by `dt` seconds (possibly in substeps) with `partner` frozen
    /// over the step, applying the adhesion traction computed from it.
    /// Afterwards [`state`](Participant::state) returns the new interface
    /// including the tractions applied.
    fn advance(&mut self, dt: f64, partner: &InterfaceState) -> Result<StepReport, ParticipantError>;

    /// Saves everything needed to repeat the next step bitwise.
    fn save_checkpoint(&mut self);

    /// Returns bitwise to the last saved checkpoint.
    fn restore_checkpoint(&mut self);

    /// Scalar observables of the current state (contact angle, contact
    /// radius, reaction force, energies...), keys suffixed with their units.
    fn observables(&self) -> Observables {
        Observables::new()
    }

    /// Sets the number of worker threads this participant may use (the
    /// coupler's thread budget). Must not change results. Default: ignored.
    fn set_threads(&mut self, threads: usize) {
        let _ = threads;
    }
}

impl ParticipantError {
    /// The error of an adhesion evaluation that failed in a coupling step of
    /// `step_s` seconds. A target inside a rigid partner
    /// ([`AdhesionError::Penetration`]) means the bodies moved into each
    /// other within the step: the step was too long for their approach, so
    /// it is a step guard's stop ([`Self::Unstable`]: the run ends with the
    /// steps before it written), with what to do. Any other failure is a
    /// partner state that breaks the contract.
    pub fn from_adhesion(e: &AdhesionError, step_s: f64) -> Self {
        match e {
            AdhesionError::Penetration { partner, .. } => Self::Unstable(format!(
                "a surface point passed into the rigid {partner} ({e}): the coupling step of {step_s:e} s was \
                 too long for the bodies' approach; use time.dt_s = \"auto\" (its approach limit holds a closing \
                 node to a fraction of the equilibrium gap per step) or a shorter step"
            )),
            _ => Self::Partner(e.to_string()),
        }
    }
}

impl<P: Participant + ?Sized> Participant for Box<P> {
    fn describe(&self) -> InterfaceDescription {
        (**self).describe()
    }
    fn stable_dt(&self) -> f64 {
        (**self).stable_dt()
    }
    fn state(&self) -> &InterfaceState {
        (**self).state()
    }
    fn advance(&mut self, dt: f64, partner: &InterfaceState) -> Result<StepReport, ParticipantError> {
        (**self).advance(dt, partner)
    }
    fn save_checkpoint(&mut self) {
        (**self).save_checkpoint()
    }
    fn restore_checkpoint(&mut self) {
        (**self).restore_checkpoint()
    }
    fn observables(&self) -> Observables {
        (**self).observables()
    }
    fn set_threads(&mut self, threads: usize) {
        (**self).set_threads(threads)
    }
}
