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

/// A solver binary beside the coupler that cannot serve it: built from
/// other sources (another identity, or one that predates the handshake),
/// or not runnable. Bad input: exit 2, before anything starts.
#[derive(Debug, thiserror::Error)]
#[error(
    "the {role} solver {path} {problem}, but this coupler is `{ours}`: rebuild them together with \
     `cargo build --release --workspace` (without `--release` for a debug coupler), or remove {path} \
     so the coupler serves the {role} from its own executable"
)]
pub struct SolverMismatch {
    /// The solver binary.
    pub path: PathBuf,
    /// The role it would serve.
    pub role: Role,
    /// What it answered, or why it could not.
    pub problem: String,
    /// This coupler's build identity.
    pub ours: String,
}

/// How long a solver binary may take to print its identity.
const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(5);

/// Runs `program args...` with no input; (exit status, stdout, stderr), or
/// why it could not be run or did not end within [`HANDSHAKE_TIMEOUT`].
fn ask(program: &Path, args: &[&str]) -> Result<(ExitStatus, String, String), String> {
    use std::process::Stdio;
    let dir = std::env::temp_dir();
    let tag = format!("mmcl-handshake-{}-{}", std::process::id(), args.join("-"));
    let (so, se) = (dir.join(format!("{tag}.out")), dir.join(format!("{tag}.err")));
    let files = (std::fs::File::create(&so), std::fs::File::create(&se));
    let (Ok(out), Ok(err)) = files else {
        return Err(format!("cannot create the handshake files in {}", dir.display()));
    };
    // Output to files, not pipes: a binary that prints much cannot block.
    let child = Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn();
    let result = match child {
        Err(e) => Err(format!("cannot be run ({e})")),
        Ok(mut child) => {
            let start = Instant::now();
            loop {
                match child.try_wait() {
                    Ok(Some(status)) => break Ok(status),
                    Ok(None) if start.elapsed() < HANDSHAKE_TIMEOUT => std::thread::sleep(Duration::from_millis(10)),
                    _ => {
                        let _ = child.kill();
                        let _ = child.wait();
                        break Err(format!(
                            "did not answer `{}` within {} s",
                            args.join(" "),
                            HANDSHAKE_TIMEOUT.as_secs()
                        ));
                    }
                }
            }
        }
    };
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_default().trim().to_string();
    let (stdout, stderr) = (read(&so), read(&se));
    let _ = std::fs::remove_file(&so);
    let _ = std::fs::remove_file(&se);
    result.map(|s| (s, stdout, stderr))
}

/// Checks that the solver binary `path` was built from the same sources
/// as this coupler: it must print this coupler's
/// [`transport::build_identity`] for `identity`.
pub fn check_solver(path: &Path, role: Role) -> Result<(), SolverMismatch> {
    let ours = transport::build_identity().to_string();
    let problem = match ask(path, &["identity"]) {
        Err(why) => why,
        Ok((status, out, _)) if status.success() && out == ours => return Ok(()),
        Ok((status, out, _)) if status.success() => format!("is `{out}`"),
        Ok((status, _, err)) => {
            let version = match ask(path, &["--version"]) {
                Ok((s, v, _)) if s.success() && !v.is_empty() => format!("`{v}`"),
                _ => "no version".to_string(),
            };
            let first = err.lines().next().unwrap_or("").trim();
            format!(
                "does not answer the build handshake (`identity` {}{}{first}) and reports {version}: it was built from older sources",
                describe_status(status),
                if first.is_empty() { "" } else { ": " }
            )
        }
    };
    Err(SolverMismatch {
        path: path.to_path_buf(),
        role,
        problem,
        ours,
    })
}
