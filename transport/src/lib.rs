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
/// (FNV-1a) of the sources of the coupling contract and of this transport
/// (the wire records, the serve loop, the link). Deterministic: the same
/// sources give the same identity on any machine and in any profile, and a
/// solver binary left over from other sources (`cargo build -p coupler`
/// after an edit) shows another one. `liquid-solver identity` and
/// `solid-solver identity` print it.
pub fn build_identity() -> &'static str {
    const IPC_SOURCES: &[&str] = &[
        include_str!("ipc/mod.rs"),
        include_str!("ipc/wire.rs"),
        include_str!("ipc/serve.rs"),
        include_str!("ipc/link.rs"),
        include_str!("link.rs"),
    ];
    static ID: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    ID.get_or_init(|| {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for src in interface::CONTRACT_SOURCES.iter().chain(IPC_SOURCES) {
            for b in src.bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        format!("mmcl {} contract {h:016x}", env!("CARGO_PKG_VERSION"))
    })
}
