//! What the coupler promises under bad input and faults, tried as a hostile
//! user would: every flag goes through its scene key's check, an output
//! directory and a run id belong to one run at a time, a killed coupler
//! leaves complete CSV rows and a readable recording, a step guard exits 3,
//! and nothing reads without bound.

use std::path::{Path, PathBuf};
use std::process::{Child, Output};
use std::time::{Duration, Instant};
use tests::*;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `coupler` with `args`, which must fail with `code` within `within`,
/// naming every one of `needles` on stderr.
fn refuses(args: &[&str], code: i32, within: Duration, needles: &[&str]) -> String {
    let t0 = Instant::now();
    let o = coupler(args);
    let took = t0.elapsed();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert!(took < within, "{args:?} took {took:?}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr should name `{n}`: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn scene(name: &str) -> String {
    repo().join("scenes").join(name).to_str().unwrap().to_string()
}

fn write_scene(dir: &Path, name: &str, text: &str) -> String {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn every_flag_goes_through_its_keys_check() {
    let s = scene("droplet-spreading.toml");
    let d = scratch("flags");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let quick = Duration::from_secs(10);
    for mode in [&["--in-process"][..], &[][..]] {
        let mut a = vec!["run", &s, "--threads", "100000", "--max-steps", "5", "--quiet", "--out", o];
        a.extend_from_slice(mode);
        refuses(&a, 2, quick, &["--threads", "coupling.threads", "1024"]);
    }
    for bad in ["0", "nan", "-5"] {
        let flag = format!("--peer-timeout={bad}");
        refuses(
            &["run", &s, &flag, "--max-steps", "5", "--quiet", "--out", o],
            2,
            quick,
            &["--peer-timeout", "coupling.peer_timeout_s", "0.05"],
        );
    }
    refuses(
        &["run", &s, "--record-every", "0", "--out", o],
        2,
        quick,
        &["--record-every", "output.record_every"],
    );
    refuses(
        &["run", &s, "--end-time=-1", "--out", o],
        2,
        quick,
        &["--end-time", "time.end_time_s"],
    );
    refuses(
        &["run", &s, "--scheme", "fast", "--out", o],
        2,
        quick,
        &["--scheme", "serial-implicit"],
    );
    let text = std::fs::read_to_string(&s).unwrap().replace("every_s = 1.0e-12", "every_s = 0.0");
    let zero = write_scene(&d, "zero-every.toml", &text);
    refuses(&["scene", "check", &zero], 2, quick, &["output.every_s"]);
    // No run started: the output directory was never created.
    assert!(!out.exists());
}

#[test]
fn bad_scenes_and_files_are_refused_quickly_and_by_name() {
    let d = scratch("bad-files");
    let quick = Duration::from_secs(10);
    let spreading = std::fs::read_to_string(scene("droplet-spreading.toml")).unwrap();
    // A name that would write outside out/.
    let escape = write_scene(
        &d,
        "escape.toml",
        &spreading.replace("name = \"droplet-spreading\"", "name = \"../../escape\""),
    );
    refuses(
        &["run", &escape, "--max-steps", "1", "--in-process"],
        2,
        quick,
        &["name", "../../escape"],
    );
    assert!(!repo().join("../escape").exists());
    // Allowed divisions whose mesh would not fit in memory: refused before building it.
    let huge = write_scene(&d, "huge.toml", &spreading.replace("mesh = \"mesh1\"", "divisions = [200, 200]"));
    refuses(&["scene", "check", &huge], 2, quick, &["liquid.divisions", "GiB"]);
    // A micrometre drop whose volume scaling pushes it into the rigid plate.
    let large = std::fs::read_to_string(scene("large-droplet.toml")).unwrap();
    assert!(large.contains("5.26804e-6"), "the scene's centre changed");
    let sunk = write_scene(&d, "sunk.toml", &large.replace("5.26804e-6", "5.0006e-6"));
    let sunk_out = d.join("sunk-out");
    let sunk_out = sunk_out.to_str().unwrap();
    for verb in [
        vec!["scene", "check", &sunk],
        vec!["run", &sunk, "--max-steps", "1", "--in-process", "--out", sunk_out],
    ] {
        refuses(&verb, 2, quick, &["liquid.center_m", "raise center_m[2]"]);
    }
    // A directory or a device as mesh_file.
    let file_scene = |mesh: &str| {
        spreading
            .replace("shape = \"sphere\"\nradius_m = 5.0e-9\n", "shape = \"file\"\n")
            .replace("mesh = \"mesh1\"", &format!("mesh_file = \"{mesh}\""))
    };
    let dir = write_scene(&d, "dir.toml", &file_scene(d.to_str().unwrap()));
    refuses(&["scene", "check", &dir], 2, quick, &["liquid.mesh_file", "is a directory"]);
    let null = write_scene(&d, "null.toml", &file_scene("/dev/null"));
    refuses(&["scene", "check", &null], 2, quick, &["liquid.mesh_file", "not a regular file"]);
    // Endless files are not read until memory runs out.
    refuses(&["scene", "check", "/dev/zero"], 2, quick, &["/dev/zero", "not a scene file"]);
    refuses(&["replay", "/dev/zero", "info"], 1, quick, &["/dev/zero", "not a recording"]);
    // An OS error is printed once.
    let err = refuses(&["scene", "check", "no/such/scene.toml"], 2, quick, &["no/such/scene.toml"]);
    assert_eq!(err.matches("os error").count(), 1, "{err}");
}

/// A tangled hexahedron or a node at 1e300 in a Gmsh file: `scene check`
/// refuses it naming the element or node.
#[test]
fn broken_gmsh_meshes_are_refused_by_scene_check() {
    let d = scratch("gmsh");
    let spreading = std::fs::read_to_string(scene("droplet-spreading.toml")).unwrap();
    let text = spreading
        .replace("shape = \"sphere\"\nradius_m = 5.0e-9\n", "shape = \"file\"\n")
        .replace("mesh = \"mesh1\"", "mesh_file = \"cube.msh\"");
    let s = write_scene(&d, "cube.toml", &text);
    // One 1 nm hexahedron in Gmsh 4.1 ASCII; `nodes` are its eight corners.
    let msh = |nodes: [[f64; 3]; 8]| fem::gmsh::msh_ascii(&nodes.map(fem::Vec3::from), &[[0, 1, 2, 3, 4, 5, 6, 7]]);
    let n = 1e-9;
    let cube = [
        [0.0, 0.0, 0.0],
        [n, 0.0, 0.0],
        [n, n, 0.0],
        [0.0, n, 0.0],
        [0.0, 0.0, n],
        [n, 0.0, n],
        [n, n, n],
        [0.0, n, n],
    ];
    std::fs::write(d.join("cube.msh"), msh(cube)).unwrap();
    let o = coupler(&["scene", "check", &s]);
    assert!(o.status.success(), "the valid cube: {}", stderr(&o));
    let mut tangled = cube;
    tangled.swap(6, 7);
    std::fs::write(d.join("cube.msh"), msh(tangled)).unwrap();
    refuses(
        &["scene", "check", &s],
        2,
        Duration::from_secs(10),
        &["liquid.mesh_file", "element 0"],
    );
    let mut far = cube;
    far[6][2] = 1e300;
    std::fs::write(d.join("cube.msh"), msh(far)).unwrap();
    refuses(
        &["scene", "check", &s],
        2,
        Duration::from_secs(10),
        &["liquid.mesh_file", "node", "1e300"],
    );
}

/// A long fake run over iceoryx2 into `out`, stepping when this returns.
fn start_long(out: &Path, id: &str, extra: &[&str]) -> Child {
    let s = repo().join("scenes/coupling-fake.toml");
    let mut args = vec![
        "run",
        s.to_str().unwrap(),
        "--fake",
        "--quiet",
        "--end-time",
        "1e-9",
        "--out",
        out.to_str().unwrap(),
        "--run-id",
        id,
    ];
    args.extend_from_slice(extra);
    let child = spawn_coupler(&args);
    let steps = out.join("steps.csv");
    assert!(
        wait_for(Duration::from_secs(30), || std::fs::read_to_string(&steps)
            .map(|t| t.lines().count() > 3)
            .unwrap_or(false)),
        "the long run did not start stepping"
    );
    child
}

fn stop(mut child: Child) {
    kill(child.id(), libc::SIGTERM);
    wait_exit(&mut child, Duration::from_secs(10)).expect("the run stops on SIGTERM");
}

#[test]
fn an_output_directory_belongs_to_one_run() {
    let d = scratch("one-owner");
    let out = d.join("out");
    let first = start_long(&out, &run_id("owner-a"), &[]);
    let s = repo().join("scenes/coupling-fake.toml");
    let o = out.to_str().unwrap();
    let id = run_id("owner-b");
    refuses(
        &["run", s.to_str().unwrap(), "--fake", "--quiet", "--out", o, "--run-id", &id],
        2,
        Duration::from_secs(10),
        &["in use", o],
    );
    stop(first);
    // A later run clears the earlier one's files: no stale frame stays beside the new ones.
    let frames = |out: &PathBuf| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(out.join("vtk"))
            .map(|r| r.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect())
            .unwrap_or_default();
        v.sort();
        v
    };
    assert!(frames(&out).len() > 2, "the stopped run left frames");
    let o2 = coupler(&[
        "run",
        s.to_str().unwrap(),
        "--fake",
        "--quiet",
        "--in-process",
        "--max-steps",
        "3",
        "--out",
        o,
    ]);
    assert!(o2.status.success(), "{}", stderr(&o2));
    let left = frames(&out);
    assert_eq!(
        left,
        [
            "liquid-interface-000000.vtu",
            "liquid-interface-000003.vtu",
            "liquid-interface.pvd",
            "solid-interface-000000.vtu",
            "solid-interface-000003.vtu",
            "solid-interface.pvd"
        ],
        "{left:?}"
    );
    assert_eq!(std::fs::read_to_string(out.join("steps.csv")).unwrap().lines().count(), 4);
}

#[test]
fn a_run_id_belongs_to_one_run() {
    let d = scratch("one-id");
    let id = run_id("shared");
    let first = start_long(&d.join("a"), &id, &[]);
    let s = repo().join("scenes/coupling-fake.toml");
    let b = d.join("b");
    refuses(
        &[
            "run",
            s.to_str().unwrap(),
            "--fake",
            "--quiet",
            "--out",
            b.to_str().unwrap(),
            "--run-id",
            &id,
        ],
        2,
        Duration::from_secs(10),
        &["run id", &id, "in use"],
    );
    // The first run is untouched and still stepping.
    let rows = |p: &Path| std::fs::read_to_string(p.join("steps.csv")).map(|t| t.lines().count()).unwrap_or(0);
    let before = rows(&d.join("a"));
    assert!(wait_for(Duration::from_secs(10), || rows(&d.join("a")) > before));
    stop(first);
}

#[test]
fn a_killed_coupler_leaves_complete_rows_and_a_readable_recording() {
    let d = scratch("sigkill-coupler");
    let out = d.join("out");
    let mut c = start_long(&out, &run_id("kill9"), &["--record-every", "1"]);
    // Killed once the recording holds a complete chunk (replay reads it
    // while it grows), however loaded the machine is: a chunk's bytes land
    // over several writes, so the file's size alone does not say so.
    let rec = out.join("recording.mcap");
    let readable = || coupler(&["replay", rec.to_str().unwrap(), "info"]).status.success();
    assert!(wait_for(Duration::from_secs(30), readable), "no complete chunk in 30 s");
    kill(c.id(), libc::SIGKILL);
    wait_exit(&mut c, Duration::from_secs(10)).expect("the coupler dies");
    for csv in ["steps.csv", "observables.csv"] {
        let text = std::fs::read_to_string(out.join(csv)).unwrap();
        assert!(text.ends_with('\n'), "{csv} ends mid-line");
        let mut lines = text.lines();
        let width = lines.next().unwrap().split(',').count();
        let mut rows = 0;
        for l in lines {
            assert_eq!(l.split(',').count(), width, "{csv}: torn row {l:?}");
            rows += 1;
        }
        assert!(rows > 10, "{csv} kept only {rows} rows");
    }
    let o = coupler(&["replay", rec.to_str().unwrap(), "info"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let info = String::from_utf8_lossy(&o.stdout);
    assert!(info.contains("MISSING") && info.contains("/coupling/step"), "{info}");
    assert!(stderr(&o).contains("recovered"), "{}", stderr(&o));
}

/// A drop thrown at a rigid plate at 1000 m/s with a 10 ps coupling step:
/// the liquid fixes its substeps at the start of each coupling step, the
/// impact shrinks its stable step within it, an element turns inside out and
/// the guard stops the run, exit code 3, in one process and over iceoryx2
/// alike.
/// The default rigid-plate drop thrown down at 1000 m/s, coupled at the step `dt_s`.
fn thrown_drop(dt_s: &str) -> String {
    std::fs::read_to_string(scene("coupling-rigid-plate.toml"))
        .unwrap()
        .replace(
            "bulk_modulus_pa = 2.2e9",
            "bulk_modulus_pa = 2.2e9\ninitial_velocity_m_per_s = [0.0, 0.0, -1000.0]",
        )
        .replace("dt_s = 5.0e-15", &format!("dt_s = {dt_s}"))
}

/// Runs `text` in one process and over iceoryx2: each must stop with exit 3,
/// stderr naming `needles`, the recording closed and `summary.json` written
/// with `interrupted` naming them too.
fn stops_as_a_step_guard(tag: &str, text: &str, needles: &[&str]) {
    let d = scratch(tag);
    let s = write_scene(&d, "scene.toml", text);
    let id = run_id(tag);
    for (mode, out) in [(vec!["--in-process"], "mem"), (vec!["--run-id", id.as_str()], "ipc")] {
        let o = d.join(out);
        let mut a = vec!["run", s.as_str(), "--quiet", "--max-steps", "200", "--out", o.to_str().unwrap()];
        a.extend(mode);
        refuses(&a, 3, Duration::from_secs(60), needles);
        let (_, summary) = read_mcap(&o.join("recording.mcap"));
        assert!(summary, "{out}: the recording was not closed");
        // The summary of the steps before the stop, with the guard's message.
        let json: serde_json::Value = read_summary(&o);
        let why = json["interrupted"].as_str().unwrap_or_default();
        assert!(needles.iter().all(|n| why.contains(n)), "{out}: {json}");
    }
}

#[test]
fn a_step_guard_stop_exits_3() {
    // The liquid's own guard: a coupling step of 10 ps (its substeps are
    // its own, but the wall's linear model is not refreshed within them).
    stops_as_a_step_guard("guard", &thrown_drop("1.0e-11"), &["liquid", "unstable", "stable dt", "step"]);
}

#[test]
fn a_drop_driven_into_the_plate_within_a_step_is_a_guard_stop() {
    // At 1 ps the thrown drop's surface passes into the plate within the
    // first step: the plate's adhesion finds a liquid point inside it. That
    // is a step too long for the approach (exit 3, what to do), not a
    // partner breaking the contract (exit 1, nothing written).
    stops_as_a_step_guard(
        "penetration",
        &thrown_drop("1.0e-12"),
        &["passed into the rigid plate", "coupling step of 1e-12 s", "time.dt_s = \"auto\""],
    );
}

#[test]
fn attach_without_a_run_id_says_how_to_join_and_times_out() {
    let d = scratch("attach");
    let s = scene("droplet-spreading.toml");
    let err = refuses(
        &[
            "run",
            &s,
            "--attach",
            "--peer-timeout",
            "1",
            "--quiet",
            "--out",
            d.join("out").to_str().unwrap(),
        ],
        1,
        Duration::from_secs(20),
        &["run id", "liquid-solver serve --run-id", "did not answer"],
    );
    assert!(!err.contains("iceoryx2:"), "{err}");
}
