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
