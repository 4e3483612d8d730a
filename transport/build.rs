//! Fingerprints the sources every solver process is built from (the crates
//! the solver binaries link, the manifests and the lock file), for the
//! build identity the coupler checks before it starts a solver binary
//! (`transport::build_identity`). Any edit to them, a physics kernel as much
//! as the wire format, gives another identity, so a solver binary left over
//! from before the edit is refused instead of run.

use std::path::{Path, PathBuf};

/// Workspace crates compiled into the solver binaries.
const CRATES: &[&str] = &["fem", "interface", "transport", "run-output", "liquid-solver", "solid-solver"];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let root = manifest.parent().expect("transport sits in the workspace").to_path_buf();
    let mut files = vec![root.join("Cargo.toml"), root.join("Cargo.lock")];
    for name in CRATES {
        let krate = root.join(name);
        files.push(krate.join("Cargo.toml"));
        sources(&krate.join("src"), &mut files);
        println!("cargo:rerun-if-changed={}", krate.join("src").display());
    }
    // Sorted by path relative to the root: the same on every machine.
    let mut named: Vec<(String, PathBuf)> = files
        .into_iter()
        .map(|p| (p.strip_prefix(&root).unwrap_or(&p).to_string_lossy().replace('\\', "/"), p))
        .collect();
    named.sort();
    // FNV-1a over each file's relative path and bytes.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes.iter().chain(&[0u8]) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for (name, path) in &named {
        println!("cargo:rerun-if-changed={}", path.display());
        eat(name.as_bytes());
        eat(&std::fs::read(path).unwrap_or_default());
    }
    println!("cargo:rustc-env=MMCL_SOURCE_FINGERPRINT={h:016x}");
}
