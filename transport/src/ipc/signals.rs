//! Termination requests (SIGINT, SIGTERM) for the mmcl processes.
//!
//! iceoryx2's own signal handling is disabled on mmcl nodes; instead
//! [`install`] sets an async-signal-safe flag that the coupler's and the
//! solvers' wait loops check at least every 100 ms.

use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::Once;

static SIGNAL: AtomicI32 = AtomicI32::new(0);
static INSTALL: Once = Once::new();

extern "C" fn on_signal(sig: libc::c_int) {
    SIGNAL.store(sig, Ordering::SeqCst);
}

/// Installs the SIGINT and SIGTERM handlers (once per process).
pub fn install() {
    INSTALL.call_once(|| {
        for sig in [libc::SIGINT, libc::SIGTERM] {
            // SAFETY: a zeroed sigaction with a handler that only stores to an
            // atomic is a valid, async-signal-safe disposition.
            unsafe {
                let mut sa: libc::sigaction = std::mem::zeroed();
                sa.sa_sigaction = on_signal as *const () as usize;
                libc::sigemptyset(&mut sa.sa_mask);
                sa.sa_flags = 0;
                libc::sigaction(sig, &sa, std::ptr::null_mut());
            }
        }
    });
}

/// The name of the termination signal received, if any.
pub fn termination_requested() -> Option<&'static str> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        libc::SIGINT => Some("SIGINT"),
        libc::SIGTERM => Some("SIGTERM"),
        _ => Some("a signal"),
    }
}

/// The signal number received (0 if none).
pub fn signal_number() -> i32 {
    SIGNAL.load(Ordering::SeqCst)
}
