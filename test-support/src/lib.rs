//! Helpers shared by the tests of several crates.
//!
//! A few tests read what mmcl writes with independent Python readers
//! (`meshio` for VTK, `mcap` for recordings). [`python_check`] runs such a
//! reader and decides, in one place for every crate, what counts as a skip:
//!
//! * the package (or `python3` itself) is not installed: the check is
//!   reported as `SKIPPED` on stderr (past the test harness's capture) and
//!   the test goes on, except under `CI=true` (how `.ci/run` runs, after
//!   installing the packages), where that is a failure;
//! * the package is installed: the reader must succeed. A failed read is a
//!   failure, never a skip.

use std::ffi::{OsStr, OsString};
use std::io::Write;
use std::process::Command;

/// Whether the tests run as CI runs them: `CI=true`.
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// The Python interpreter: `$PYTHON` when set, else `python3`.
pub fn python() -> OsString {
    std::env::var_os("PYTHON").unwrap_or_else(|| "python3".into())
}

/// Why the packages a check needs cannot be imported.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Missing {
    /// The interpreter itself is not there.
    Python(String),
    /// The interpreter runs but a package is not installed.
    Package(String),
}

/// Whether `modules` import: `Ok(())`, or what is missing. An import that
/// fails for another reason than a missing package (a broken install) panics.
pub fn probe(modules: &[&str]) -> Result<(), Missing> {
    let py = python();
    let import = format!("import {}", modules.join(", "));
    let out = match Command::new(&py).args(["-c", &import]).output() {
        Ok(out) => out,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(Missing::Python(format!("{} not found", py.to_string_lossy()))),
        Err(e) => panic!("could not start {}: {e}", py.to_string_lossy()),
    };
    if out.status.success() {
        return Ok(());
    }
    let err = String::from_utf8_lossy(&out.stderr);
    // Only the packages asked for count as "not installed"; a package that
    // imports but misses a dependency of its own is a broken install.
    match modules.iter().find(|m| err.contains(&format!("No module named '{m}'"))) {
        Some(m) => Err(Missing::Package(format!("Python package `{m}` not installed"))),
        None => panic!("`{import}` failed although the packages are installed:\n{err}"),
    }
}

/// Runs the Python reader `args` (`["-c", SCRIPT, ...]` or `[FILE.py, ...]`),
/// which needs `modules`, for the check named `what`. Returns its stdout, or
/// `None` after a "skipped" notice on stderr when a package is not installed
/// (a failure under `CI=true`).
///
/// # Panics
/// When the reader fails (its stderr is in the message), and under `CI=true`
/// when a package or the interpreter is missing.
pub fn python_check<S: AsRef<OsStr>>(what: &str, modules: &[&str], args: &[S]) -> Option<String> {
    if let Err(missing) = probe(modules) {
        let why = match missing {
            Missing::Python(w) | Missing::Package(w) => w,
        };
        let install = format!("python3 -m pip install {}", modules.join(" "));
        assert!(!in_ci(), "{what}: {why} under CI=true ({install})");
        // Straight to the process's stderr: the test harness captures
        // `eprintln!` of passing tests, and a skip must be seen.
        let _ = writeln!(std::io::stderr(), "SKIPPED: {what}: {why} ({install})");
        return None;
    }
    let out = Command::new(python())
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{what}: could not run {}: {e}", python().to_string_lossy()));
    assert!(
        out.status.success(),
        "{what}: the reader failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    Some(String::from_utf8(out.stdout).expect("the reader prints UTF-8"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_package_is_missing_and_a_present_one_imports() {
        match probe(&["sys"]) {
            // No interpreter here: nothing else to check.
            Err(Missing::Python(_)) => return,
            r => assert_eq!(r, Ok(())),
        }
        assert!(matches!(
            probe(&["sys", "mmcl_no_such_package"]),
            Err(Missing::Package(m)) if m.contains("mmcl_no_such_package")
        ));
    }

    #[test]
    fn a_failing_reader_fails_the_check() {
        if probe(&["sys"]).is_err() {
            return;
        }
        let r = std::panic::catch_unwind(|| python_check("failing reader", &["sys"], &["-c", "import sys; sys.exit('bad file')"]));
        let msg = *r.unwrap_err().downcast::<String>().unwrap();
        assert!(msg.contains("failing reader") && msg.contains("bad file"), "{msg}");
        assert_eq!(python_check("reader", &["sys"], &["-c", "print('ok')"]).as_deref(), Some("ok\n"));
    }
}
