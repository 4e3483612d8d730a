//! The mmcl solid solver: the substrate side of the co-simulation.
//!
//! * [`elastic`]: explicit total-Lagrangian St. Venant–Kirchhoff hexahedra
//!   (seed eq. (2.4)), lumped mass, central differences, fixed base and
//!   optional rollers, a deterministic rayon element loop, with a
//!   Gurtin–Murdoch membrane (eq. (3.16)-(3.18), [`surface`]) on the wetted
//!   face, external tractions at surface quadrature points and the support
//!   reaction.
//! * [`rigid`]: the rigid plate and the rigid sphere (no mesh) on a
//!   prescribed piecewise-linear path; they evaluate the closed-form
//!   adhesion (2.18)-(2.21) at a partner's surface points and report the
//!   reaction force.
//! * [`substrate`]: one enum over the three kinds (plus "none"), so a scene
//!   swaps one for another by `substrate.kind`.
//! * [`ridge`]: the wetting ridge, the surface's rise and fall since the start.
//! * [`statics`]: a Newton solver and the tangent's inertia (stability
//!   checks) on a skyline LDL^T factorisation.
//! * [`config`]: the plain configuration and its adapter from a scene;
//!   [`load`] and [`run`]: standalone runs (`solid-solver run`).
//!
//! Units: SI throughout (m, s, kg, Pa, N/m, N, J).
//!
//! # Validation (tests, `cargo test -p solid-solver`)
//!
//! | check | test | result |
//! |---|---|---|
//! | patch test, distorted mesh, uniform F | `elastic_basics` | interior forces 0 to 1e-12, energy exact |
//! | objectivity, large rigid rotation | `elastic_basics` | forces below 1e-9 of a 1e-3-strain force |
//! | uniaxial 1e-4 strain vs Hooke | `elastic_basics` | E to 0.02 %, nu to 0.007 % |
//! | wave speed, `scenes/elastic-wave.toml` | `cli` | 4545.10 vs 4545.34 m/s (-0.005 %) |
//! | top surface stress on a strip vs plate theory | `surface_stress` | contraction 0.24 %, curvature 0.46 % |
//! | membranes on both faces vs the exact nonlinear balance | `surface_stress` | 1e-12 |
//! | copper surface on the paper substrate | `stability` | positive definite; unstable below E = 4.6e10 Pa |
//! | energy without damping | `dynamics` | error ratio 4.0 per halving of dt |
//! | 1 vs 2 threads, checkpoint/restore | `dynamics` | bitwise identical |
//! | rigid plate and sphere closed forms at arbitrary points | `substrates` | equal to `interface::adhesion` |
//!
//! The stability threshold bisection is `#[ignore]`d (about 40 s):
//! `cargo test -p solid-solver --test stability -- --ignored --nocapture`.
//! The benchmark: `cargo bench -p solid-solver --bench step`.

// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod config;
pub mod constraints;
pub mod elastic;
pub mod error;
pub mod load;
pub mod material;
pub mod participant;
pub mod ridge;
pub mod rigid;
pub mod run;
pub mod statics;
pub mod substrate;
pub mod surface;

pub use config::{SolidConfig, SubstrateConfig};
pub use elastic::{ElasticConfig, ElasticState, ElasticSubstrate, Energies, StableDt};
pub use error::SolidError;
pub use fem::SurfacePoint;
pub use interface::guard::{Cause, Instability};
pub use material::SvkMaterial;
pub use rigid::{MotionPath, RigidPlate, RigidSphere};
pub use substrate::{Adhesion, Holding, Substrate, SubstrateCheckpoint};
pub use surface::SurfaceParams;

/// A point or vector in 3-D, SI units of its field.
pub type Vec3 = fem::Vec3;
/// A 3x3 tensor.
pub type Mat3 = fem::Mat3;
