//! The mmcl coupling contract.
//!
//! Everything the liquid solver, the solid solver and the coupler must agree
//! on lives here: units and the validated scene plan ([`units`], [`scene`]),
//! the Lennard-Jones adhesion law with its closed forms and surface quadrature
//! ([`adhesion`]), the interface data the participants exchange
//! ([`exchange`]), the [`participant::Participant`] trait with its
//! protocol, and what a step guard reports ([`guard`]). How the data travels between processes is not part of the
//! contract: that is the `transport` crate.

pub mod adhesion;
pub mod exchange;
pub mod guard;
pub mod participant;
pub mod scene;
pub mod units;
