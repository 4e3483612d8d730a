//! The mmcl liquid solver: an explicit Lagrangian finite-element droplet of
//! compressible Newtonian liquid (seed eq. 2.3) with surface tension as the
//! exact gradient of a discrete surface energy (weak form 3.37).
//!
//! * [`element`]: the hex8 kernel, mean-dilatation pressure `p = -kappa ln J̄`
//!   and viscous stress `mu (L + L^T)` at the 2x2x2 Gauss points.
//! * [`capillarity`]: area of bilinear surface quads, its exact gradient, the
//!   surface energy `Σ_f A_f [gamma_GL (1 - w_f) + gamma_w w_f]`.
//! * [`solver`]: [`LiquidSolver`], central differences with lumped mass,
//!   stable time step, step guards, external tractions and checkpoints.
//! * [`diagnostics`]: volume, area, pressures, semi-axes, momenta.
//! * [`analysis`]: damped-oscillation fit (period and decay rate).
//! * [`build`]: the one builder of the liquid of a scene plan (mesh and
//!   [`LiquidConfig`]), used by every entry point.
//! * [`participant`]: the liquid as a coupling participant.
//! * [`output`] and [`run`]: the standalone run (`liquid-solver run SCENE --out DIR`).
//!
//! Units are SI throughout (m, s, kg, Pa, N/m, J).

pub mod analysis;
pub mod build;
pub mod capillarity;
pub mod config;
pub mod contact;
pub mod diagnostics;
pub mod element;
pub mod error;
pub mod output;
pub mod participant;
pub mod relay;
pub mod rezone;
pub mod run;
pub mod solver;

pub use config::{CapillarityConfig, LiquidConfig, LiquidMaterial, TimeStepChoice};
pub use error::LiquidError;
pub use interface::guard::{Cause, Instability};
pub use solver::{Energies, Evaluation, LiquidModel, LiquidSolver, LiquidState, PhaseTimes, StableTimeStep, StepLimit};

/// A point or vector in 3-D, m (or m/s, N as the name says).
pub type Vec3 = fem::Vec3;
