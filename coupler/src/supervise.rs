//! Spawning and watching the solver processes.
//!
//! Children are started with `PR_SET_PDEATHSIG = SIGKILL`, so they cannot
//! outlive a coupler that is itself killed; their serve loops also watch the
//! coupler's iceoryx2 node. On any failure the coupler asks the survivors to
//! shut down, waits a grace period, then kills what is left (SIGKILL also
//! ends a stopped process) and reaps everything.

use interface::exchange::Role;
use std::cell::RefCell;
use std::ffi::OsString;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus};
use std::rc::Rc;
use std::time::{Duration, Instant};
use transport::ipc::Watch;

/// Name of a signal number.
pub fn signal_name(sig: i32) -> &'static str {
    match sig {
        libc::SIGKILL => "SIGKILL",
        libc::SIGTERM => "SIGTERM",
        libc::SIGINT => "SIGINT",
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGABRT => "SIGABRT",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        libc::SIGHUP => "SIGHUP",
        libc::SIGPIPE => "SIGPIPE",
        _ => "signal",
    }
}

/// "exited with status 3" / "was killed by signal 9 (SIGKILL)".
pub fn describe_status(status: ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exited with status {c}"),
        (None, Some(s)) => format!("was killed by signal {s} ({})", signal_name(s)),
        _ => format!("ended ({status})"),
    }
}

/// A spawned solver process.
pub struct Proc {
    /// Which participant it serves.
    pub role: Role,
    /// Program name, for messages.
    pub name: String,
    child: Child,
    status: Option<ExitStatus>,
}

impl Proc {
    /// Its process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Polls the process; `Some(description)` once it has ended.
    pub fn poll(&mut self) -> Option<String> {
        if self.status.is_none() {
            if let Ok(Some(s)) = self.child.try_wait() {
                self.status = Some(s);
            }
        }
        self.status.map(|s| {
            format!(
                "{} for the {} (pid {}) {}",
                self.name,
                self.role,
                self.child.id(),
                describe_status(s)
            )
        })
    }
}

/// The set of spawned solver processes.
#[derive(Default)]
pub struct Supervisor {
    procs: Vec<Rc<RefCell<Proc>>>,
}

/// The directory of the running executable (where the solver binaries are expected).
pub fn exe_dir() -> PathBuf {
    std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .unwrap_or_else(|| PathBuf::from("."))
}

impl Supervisor {
    /// Spawns `program args...` serving `role`. stdout and stderr are inherited.
    pub fn spawn(&mut self, role: Role, program: &Path, args: &[OsString]) -> anyhow::Result<Rc<RefCell<Proc>>> {
        let mut cmd = Command::new(program);
        cmd.args(args);
        // SAFETY: prctl is async-signal-safe; the closure touches no memory of the parent.
        unsafe {
            cmd.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
                Ok(())
            });
        }
        let child = cmd
            .spawn()
            .map_err(|e| anyhow::anyhow!("cannot start {} for the {role}: {e}", program.display()))?;
        let name = program.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        tracing::info!(role = %role, pid = child.id(), program = %program.display(), "spawned");
        let p = Rc::new(RefCell::new(Proc {
            role,
            name,
            child,
            status: None,
        }));
        self.procs.push(p.clone());
        Ok(p)
    }

    /// A liveness watch for `proc` (for `IpcLink`).
    pub fn watch(proc_: &Rc<RefCell<Proc>>) -> Watch {
        let p = proc_.clone();
        Box::new(move || p.borrow_mut().poll())
    }

    /// Waits up to `grace` for all processes to exit, then kills the rest
    /// with SIGKILL and reaps them. Returns descriptions of abnormal exits.
    pub fn stop(&mut self, grace: Duration) -> Vec<String> {
        let start = Instant::now();
        loop {
            let running = self.procs.iter().filter(|p| p.borrow_mut().poll().is_none()).count();
            if running == 0 || start.elapsed() >= grace {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let mut notes = Vec::new();
        for p in &self.procs {
            let mut p = p.borrow_mut();
            if p.poll().is_none() {
                // SAFETY: plain kill(2) of our own child.
                unsafe {
                    libc::kill(p.child.id() as libc::pid_t, libc::SIGKILL);
                }
                if let Ok(s) = p.child.wait() {
                    p.status = Some(s);
                }
                notes.push(format!(
                    "{} (pid {}) did not stop within {:.1} s and was killed",
                    p.name,
                    p.pid(),
                    grace.as_secs_f64()
                ));
            } else if let Some(s) = p.status {
                if !s.success() {
                    notes.push(format!("{} (pid {}) {}", p.name, p.pid(), describe_status(s)));
                }
            }
        }
        notes
    }
}

impl Drop for Supervisor {
    fn drop(&mut self) {
        self.stop(Duration::ZERO);
    }
}
