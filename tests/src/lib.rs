//! Helpers for the end-to-end tests: building and locating the binaries,
//! scratch directories, child processes, reading recordings.
//!
//! The tests run the real binaries (`coupler`, `liquid-solver`,
//! `solid-solver`). The first test to need them runs
//! `cargo build --profile test` for the three packages (`--profile release`
//! under `cargo test --release`), so the binaries are the optimised ones of
//! the profile the tests themselves were built with.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The workspace root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

/// The directory holding the binaries of the test profile (`target/debug`).
pub fn bin_dir() -> PathBuf {
    // The test executable lives in <target>/debug/deps.
    let exe = std::env::current_exe().expect("current exe");
    exe.parent().and_then(Path::parent).expect("target dir").to_path_buf()
}

static BUILT: OnceLock<Result<(), String>> = OnceLock::new();

/// The path of binary `name`, building the workspace binaries once.
pub fn bin(name: &str) -> PathBuf {
    let r = BUILT.get_or_init(|| {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let out = Command::new(cargo)
            .current_dir(repo())
            // The binaries of the profile the tests were built with: under
            // `cargo test --release` they live in target/release.
            .args([
                "build",
                "--profile",
                if bin_dir().ends_with("release") { "release" } else { "test" },
            ])
            .args(["-p", "coupler", "-p", "liquid-solver", "-p", "solid-solver", "--bins"])
            .output()
            .map_err(|e| e.to_string())?;
        if out.status.success() {
            Ok(())
        } else {
            Err(String::from_utf8_lossy(&out.stderr).into_owned())
        }
    });
    if let Err(e) = r {
        panic!("building the binaries failed:\n{e}");
    }
    bin_dir().join(name)
}

/// A fresh scratch directory `target/e2e/<name>-<pid>`.
pub fn scratch(name: &str) -> PathBuf {
    let d = bin_dir().join("e2e").join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// A run id unique to this test process and `tag`.
pub fn run_id(tag: &str) -> String {
    format!("t{}-{tag}", std::process::id())
}

/// `coupler` with `args`, output captured.
pub fn coupler(args: &[&str]) -> Output {
    Command::new(bin("coupler"))
        .current_dir(repo())
        .args(args)
        .output()
        .expect("run coupler")
}

/// `coupler run SCENE --quiet --out OUT` with `extra` flags, which must
/// succeed (the failure shows its stderr); what it printed.
pub fn run_scene(scene: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["run", scene.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = coupler(&args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Starts `coupler` with `args` in the background (stdout null, stderr piped).
pub fn spawn_coupler(args: &[&str]) -> Child {
    Command::new(bin("coupler"))
        .current_dir(repo())
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn coupler")
}

/// The child process ids of `pid` (from /proc).
pub fn children_of(pid: u32) -> Vec<u32> {
    let mut out = Vec::new();
    if let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) {
        for t in tasks.flatten() {
            if let Ok(s) = std::fs::read_to_string(t.path().join("children")) {
                out.extend(s.split_whitespace().filter_map(|x| x.parse::<u32>().ok()));
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The command line of `pid`, arguments joined by spaces.
pub fn cmdline(pid: u32) -> String {
    std::fs::read(format!("/proc/{pid}/cmdline"))
        .map(|b| String::from_utf8_lossy(&b).replace('\0', " "))
        .unwrap_or_default()
}

/// Whether process `pid` exists (and is not a zombie).
pub fn alive(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(s) => !s.rsplit(')').next().unwrap_or("").trim_start().starts_with('Z'),
        Err(_) => false,
    }
}

/// Sends `sig` to `pid`.
pub fn kill(pid: u32, sig: i32) {
    // SAFETY: kill(2) on a process the test started.
    unsafe {
        libc::kill(pid as libc::pid_t, sig);
    }
}

/// Polls `f` every 20 ms until it is true or `timeout` passes.
pub fn wait_for(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    f()
}

/// Waits for `child` to exit, up to `timeout`; kills it on timeout.
pub fn wait_exit(child: &mut Child, timeout: Duration) -> Option<std::process::ExitStatus> {
    let start = Instant::now();
    while start.elapsed() < timeout {
        if let Ok(Some(s)) = child.try_wait() {
            return Some(s);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// The solver children of a coupler: (liquid pid, solid pid), waiting up to 30 s.
pub fn solver_children(coupler_pid: u32) -> (u32, u32) {
    let mut found = (0, 0);
    let ok = wait_for(Duration::from_secs(30), || {
        for c in children_of(coupler_pid) {
            let cl = cmdline(c);
            if cl.contains("liquid") {
                found.0 = c;
            } else if cl.contains("solid") {
                found.1 = c;
            }
        }
        found.0 != 0 && found.1 != 0
    });
    assert!(ok, "coupler {coupler_pid} did not start two solvers");
    found
}

/// A message of a recording.
#[derive(Clone, Debug)]
pub struct Msg {
    /// Topic.
    pub topic: String,
    /// Log time, ns.
    pub log_time: u64,
    /// Raw payload.
    pub data: Vec<u8>,
}

/// Reads a recording: its messages and whether its summary (index) is there.
pub fn read_mcap(path: &Path) -> (Vec<Msg>, bool) {
    let buf = std::fs::read(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    let summary = mcap::Summary::read(&buf).ok().flatten().is_some();
    let msgs = mcap::MessageStream::new(&buf)
        .expect("mcap stream")
        .map(|m| {
            let m = m.expect("mcap message");
            Msg {
                topic: m.channel.topic.clone(),
                log_time: m.log_time,
                data: m.data.into_owned(),
            }
        })
        .collect();
    (msgs, summary)
}

/// Asserts that two runs' recordings hold the same interface, rigid-body
/// and observables messages bit for bit (both with their summary); returns
/// how many were compared.
pub fn assert_same_recordings(a: &Path, b: &Path, what: &str) -> usize {
    let data = |p: &Path| {
        let (msgs, summary) = read_mcap(p);
        assert!(summary, "{} has no summary", p.display());
        msgs.into_iter()
            .filter(|m| m.topic.ends_with("/interface") || m.topic.ends_with("/rigid") || m.topic.ends_with("/observables"))
            .collect::<Vec<_>>()
    };
    let (a, b) = (data(a), data(b));
    assert_eq!(a.len(), b.len(), "{what}: message counts");
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((&x.topic, x.log_time), (&y.topic, y.log_time));
        assert!(x.data == y.data, "{what}: {} differs at log time {}", x.topic, x.log_time);
    }
    a.len()
}

/// Message counts per topic.
pub fn counts(msgs: &[Msg]) -> BTreeMap<String, usize> {
    let mut c = BTreeMap::new();
    for m in msgs {
        *c.entry(m.topic.clone()).or_default() += 1;
    }
    c
}

/// The fake-participant test scene.
pub fn fake_scene() -> PathBuf {
    repo().join("scenes/coupling-fake.toml")
}

/// A run's `summary.json` in `out`, parsed (panics naming the path where it
/// is missing or not JSON).
pub fn read_summary(out: &Path) -> serde_json::Value {
    let path = out.join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The columns of a run's `observables.csv` (header names) and its rows.
pub fn observables_csv(out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(out.join("observables.csv")).expect("observables.csv");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().expect("header").split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().expect("a number")).collect())
        .collect();
    (header, rows)
}

/// The index of column `name` in an `observables.csv` header (panics,
/// naming it, if there is none).
pub fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"))
}

/// The cells of a CSV line (double quotes as `coupler bench` writes them).
pub fn csv_cells(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted, mut chars) = (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// A CSV file as `coupler bench` writes it: the header and the rows, each
/// row checked to be as wide as the header.
pub struct CsvTable {
    /// What the messages call it (the file name).
    pub name: String,
    /// The column names.
    pub header: Vec<String>,
    /// The rows' cells.
    pub rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// Parses `text`; panics on a row of another width than the header.
    pub fn parse(name: &str, text: &str) -> Self {
        let mut lines = text.lines();
        let header = csv_cells(lines.next().unwrap_or_else(|| panic!("{name} is empty")));
        let rows: Vec<Vec<String>> = lines.map(csv_cells).collect();
        for r in &rows {
            assert_eq!(r.len(), header.len(), "{name}: a row of another width: {r:?}");
        }
        Self {
            name: name.into(),
            header,
            rows,
        }
    }

    /// The index of column `n`; panics when there is none.
    pub fn col(&self, n: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("{} has no column {n}", self.name))
    }

    /// Cell `n` of row `r` as a number; panics when it is not one.
    pub fn num(&self, r: &[String], n: &str) -> f64 {
        let c = &r[self.col(n)];
        c.parse().unwrap_or_else(|_| panic!("{n} = {c:?} is not a number in {r:?}"))
    }
}

/// What a `coupler bench <mode> --quick` run wrote: its markdown table and
/// its CSV file.
pub struct QuickBench {
    /// The markdown table (`<stem>.md`).
    pub md: String,
    /// The CSV file (`<stem>.csv`).
    pub csv: CsvTable,
    /// The output directory (the runs are under `runs/`).
    pub dir: PathBuf,
}

/// Runs `coupler bench <mode> --quick` into a scratch directory and checks
/// what every study writes: the exit status, `<stem>.md` without a NaN or
/// an infinity (printed), `<stem>.csv` well formed, and each of `pngs` a PNG.
pub fn quick_bench(mode: &str, stem: &str, pngs: &[&str]) -> QuickBench {
    let d = scratch(&format!("bench{}", mode.replace("--", "-").replace(' ', "")));
    let mut args = vec!["bench"];
    args.extend(mode.split_whitespace());
    args.extend(["--quick", "--out", d.to_str().unwrap()]);
    let o = coupler(&args);
    assert!(
        o.status.success(),
        "coupler bench {mode} --quick failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let read = |f: String| std::fs::read_to_string(d.join(&f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    let md = read(format!("{stem}.md"));
    println!("{md}");
    let lower = md.to_lowercase();
    assert!(!lower.contains("nan") && !lower.contains("inf"), "{md}");
    let csv = CsvTable::parse(&format!("{stem}.csv"), &read(format!("{stem}.csv")));
    for png in pngs {
        let bytes = std::fs::read(d.join(png)).unwrap_or_else(|e| panic!("{png}: {e}"));
        assert!(bytes.starts_with(b"\x89PNG"), "{png} is a PNG");
    }
    QuickBench { md, csv, dir: d }
}
