//! A coupler beside solver binaries of another build, or none: the real
//! coupler binary is linked into a fresh directory next to stand-ins for
//! `liquid-solver` (a script that answers the build handshake with another
//! identity, one that predates the handshake, one that hangs, a file that
//! cannot be run), and `coupler run` must refuse before anything starts,
//! naming the binary, both builds and the command that fixes it. Without
//! solver binaries the coupler serves both solvers itself, and says so.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};
use tests::*;

/// `dir/name`: a hard link to the binary `name` (a copy across file systems).
fn place(dir: &Path, name: &str) -> PathBuf {
    let to = dir.join(name);
    if std::fs::hard_link(bin(name), &to).is_err() {
        std::fs::copy(bin(name), &to).unwrap();
    }
    to
}

/// An executable shell script `dir/name`.
fn script(dir: &Path, name: &str, body: &str, mode: u32) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(mode)).unwrap();
    p
}

fn run(coupler: &Path, out: &Path) -> (Output, Duration) {
    let scene = repo().join("scenes/coupling-rigid-plate.toml");
    let t0 = Instant::now();
    let o = Command::new(coupler)
        .current_dir(repo())
        .args([
            "run",
            scene.to_str().unwrap(),
            "--quiet",
            "--max-steps",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("run the coupler");
    (o, t0.elapsed())
}

fn identity(binary: &str) -> String {
    let o = Command::new(bin(binary)).arg("identity").output().unwrap();
    assert!(o.status.success(), "{binary} identity: {o:?}");
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

#[test]
fn solver_binaries_of_another_build_are_refused_before_the_run() {
    let ours = identity("liquid-solver");
    assert_eq!(ours, identity("solid-solver"), "the solvers of one build share its identity");
    assert!(ours.starts_with("mmcl ") && ours.contains(" sources "), "{ours}");
    let root = scratch("solver-versions");
    let cases: [(&str, &str, u32, &[&str]); 4] = [
        (
            "another identity",
            "if [ \"$1\" = identity ]; then echo 'mmcl 0.0.1 sources 0123456789abcdef'; exit 0; fi\necho 'liquid-solver 0.0.1'",
            0o755,
            &["mmcl 0.0.1 sources 0123456789abcdef"],
        ),
        (
            "no handshake",
            "if [ \"$1\" = --version ]; then echo 'liquid-solver 0.0.9'; exit 0; fi\necho \"error: unrecognized subcommand '$1'\" >&2; exit 2",
            0o755,
            &["does not answer the build handshake", "liquid-solver 0.0.9", "unrecognized subcommand"],
        ),
        ("a hang", "sleep 30", 0o755, &["did not answer `identity` within 5 s"]),
        ("not executable", "echo never", 0o644, &["cannot be run"]),
    ];
    for (i, (what, body, mode, needles)) in cases.iter().enumerate() {
        let dir = root.join(format!("case{i}"));
        std::fs::create_dir_all(&dir).unwrap();
        let coupler = place(&dir, "coupler");
        place(&dir, "solid-solver");
        let fake = script(&dir, "liquid-solver", body, *mode);
        let out = dir.join("out");
        let (o, took) = run(&coupler, &out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert!(took < Duration::from_secs(20), "{what}: took {took:?}");
        for n in needles
            .iter()
            .chain(&[fake.to_str().unwrap(), ours.as_str(), "cargo build --release --workspace"])
        {
            assert!(err.contains(n), "{what}: stderr should name `{n}`:\n{err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{what}: the run started (its output directory exists)");
    }
}

#[test]
fn without_solver_binaries_the_coupler_serves_them_itself() {
    let dir = scratch("solver-fallback");
    let coupler = place(&dir, "coupler");
    let out = dir.join("out");
    let (o, _) = run(&coupler, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    for role in ["liquid-solver", "solid-solver"] {
        assert!(
            err.contains(&format!("no {} beside the coupler", dir.join(role).display())) && err.contains("coupler serve-solver"),
            "{err}"
        );
    }
    assert!(String::from_utf8_lossy(&o.stdout).contains("2 steps"), "{o:?}");
    assert!(out.join("recording.mcap").exists());
}

#[test]
fn solver_binaries_of_the_same_build_pass_the_handshake() {
    let dir = scratch("solver-same-build");
    let coupler = place(&dir, "coupler");
    place(&dir, "liquid-solver");
    place(&dir, "solid-solver");
    let (o, _) = run(&coupler, &dir.join("out"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("serve-solver"), "{err}");
}
