//! Lennard-Jones surface–surface adhesion law (seed §2(b)).
//!
//! * [`LjParams`]: the 12-6 law (2.6), psi (2.12), G(s) = \int_s^inf psi t dt,
//!   cutoff, coarse-graining.
//! * Closed forms: the rigid plate (2.18) ([`plate_stress_zz`] and friends,
//!   [`equilibrium_gap`], [`work_of_adhesion`], [`max_attractive_traction`]) and
//!   the rigid sphere (2.19)–(2.21) ([`sphere_stress`], with a corrected (2.20)),
//!   each also truncated at the cutoff.
//! * Reference quadrature of the definitions (2.11) and (2.15) ([`direct`]).
//! * The general traction (2.15)–(2.16) at target points from a partner
//!   surface mesh or a rigid body: [`tractions`], [`stresses`], [`PartnerMesh`];
//!   [`PreparedPartner`] keeps a partner prepared for a step's many queries
//!   (tractions, the gap of a point to the partner surface).
//!
//! * The wall's linear model over a coupling step, the plate law's normal
//!   stiffness at each node's gap ([`LinearWall`]).
//! * The wetted fraction of a liquid face from its gap to the partner
//!   ([`WettingSwitch`]) and the calibration of the wetting tension.
//!
//! Conventions: SI units throughout (m, J, Pa, m^-3). Phase k feels the
//! traction, phase l is the partner; s = x_l - x_k; the stress is
//! sigma_ij = beta_k beta_l \int n_l,i s_j psi(|s|) da_l and the traction is
//! t_k = sigma . n_k = beta_k beta_l \int n_l (s . n_k) psi da_l.

mod cell_list;
pub mod direct;
mod lj;
mod plate;
mod prepared;
pub mod quadrature;
mod sphere;
mod surface;
mod wall;
mod wetting;

pub use direct::Tensor;
pub use lj::LjParams;
pub use plate::{
    equilibrium_gap, equilibrium_gap_truncated, max_attraction_gap, max_attractive_traction, plate_energy_truncated,
    plate_gap_curvature_truncated, plate_gap_stiffness_truncated, plate_normal_traction, plate_normal_traction_truncated, plate_stress_zz,
    plate_stress_zz_truncated, work_of_adhesion, work_of_adhesion_truncated,
};
pub use prepared::{PreparedPartner, TargetLoads, TARGET_MAX_DEPTH, TARGET_TOLERANCE};
pub use sphere::{sphere_stress, sphere_stress_as_printed, sphere_stress_truncated, SphereStress};
pub use surface::{stresses, stresses_with, tractions, tractions_with, ClosestPoint, Options, Partner, PartnerMesh, Search, Target};
pub use wall::{HeldAdhesion, HeldLoads, HoldCounts, LinearWall, WallSpring, HOLD_BALANCE_DRIFT};
pub use wetting::{RulePoint, WettedAreaRule, WettingReaction, WettingSwitch, MAX_WETTED_AREA_POINTS};

/// Errors of the adhesion law and its quadrature; messages name the
/// offending parameter, its value and the valid range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdhesionError {
    /// A law or option parameter is out of range.
    #[error("adhesion parameter {name} = {value:e} is invalid: must be {range}")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The valid range, in words.
        range: String,
    },
    /// A face refers to a node that does not exist.
    #[error("partner face {face} refers to node {node}, but the mesh has {nodes} nodes (valid 0..{nodes})")]
    FaceIndex {
        /// Face index.
        face: usize,
        /// The bad node index.
        node: u32,
        /// Number of nodes.
        nodes: usize,
    },
    /// Partner geometry that cannot be used (non-finite node, no normal, bad radius).
    #[error("partner geometry: {0}")]
    Geometry(String),
    /// A target lies inside a rigid partner.
    #[error("target {target} lies inside the rigid {partner}: signed distance {distance_m:e} m (must be > 0)")]
    Penetration {
        /// Target index.
        target: usize,
        /// Signed distance from the partner surface, m.
        distance_m: f64,
        /// "plate" or "sphere".
        partner: &'static str,
    },
}
