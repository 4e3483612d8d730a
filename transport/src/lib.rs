//! How the coupler reaches its participants.
//!
//! * [`Link`]: the coupler's view of one participant (describe, advance,
//!   checkpoint, observe), the only thing the coupling schemes talk to.
//! * [`LocalLink`]: the participant in the coupler's own process.
//! * [`ipc`]: the participant in another process over iceoryx2 shared
//!   memory: the coupler's [`ipc::IpcLink`] and the participant's
//!   [`ipc::serve`] loop, service naming, zero-copy records, signals.
//!
//! A network transport would be another implementation of [`Link`] with its
//! own serve loop; the coupling contract (`interface`) does not change.

pub mod ipc;
pub mod link;
pub mod local;

pub use link::{Link, LinkError};
pub use local::LocalLink;

/// The build identity of this executable, as the coupler and the solver
/// binaries it starts must share it: the mmcl version and a fingerprint
/// (FNV-1a, taken by this crate's build script) of the sources of every
/// workspace crate a solver binary links, its manifests and the lock file.
/// Deterministic: the same sources give the same identity on any machine
/// and in any profile, and a solver binary left over from other sources
/// (`cargo build -p coupler` after an edit to a kernel) shows another one.
/// `liquid-solver identity` and `solid-solver identity` print it.
pub fn build_identity() -> &'static str {
    concat!("mmcl ", env!("CARGO_PKG_VERSION"), " sources ", env!("MMCL_SOURCE_FINGERPRINT"))
}
