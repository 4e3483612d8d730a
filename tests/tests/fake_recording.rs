//! Recording and replay with the fake participants: decimation, an
//! independent reader (the Python `mcap` package) against the run's CSV, and
//! `coupler replay` info/export/plot/drive.

use std::ffi::OsStr;
use std::path::Path;
use tests::*;

fn explicit_scene() -> String {
    repo().join("scenes/coupling-fake-explicit.toml").to_str().unwrap().to_string()
}

fn ok(o: &std::process::Output, what: &str) {
    assert!(
        o.status.success(),
        "{what} failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn recording_is_decimated_and_readable_by_python_mcap() {
    let d = scratch("fake-recording");
    let out = d.join("run");
    let o = coupler(&[
        "run",
        &explicit_scene(),
        "--fake",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--record-every",
        "7",
        "--end-time",
        "1e-13",
    ]);
    ok(&o, "run");
    // 100 steps, every 7th plus step 0 and the last: 0, 7, ..., 98, 100 = 16 frames.
    let (msgs, summary) = read_mcap(&out.join("recording.mcap"));
    assert!(summary);
    let c = counts(&msgs);
    assert_eq!(c["/liquid/interface"], 16);
    assert_eq!(c["/coupling/step"], 15);
    assert_eq!(c["/solid/observables"], 16);

    let script = repo().join("tests/python/check_recording.py");
    let Some(report) = test_support::python_check(
        "independent MCAP read (check_recording.py)",
        &["mcap", "zstandard"],
        &[
            script.as_os_str(),
            out.join("recording.mcap").as_os_str(),
            out.join("observables.csv").as_os_str(),
        ],
    ) else {
        return;
    };
    assert!(report.contains("frames 16"), "{report}");
}

#[test]
fn replay_info_export_plot_and_drive() {
    let d = scratch("fake-replay");
    let out = d.join("run");
    let o = coupler(&[
        "run",
        &explicit_scene(),
        "--fake",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--end-time",
        "1e-13",
    ]);
    ok(&o, "run");
    assert_paraview_series(&out);
    let file = out.join("recording.mcap");
    let f = file.to_str().unwrap();
    let info = coupler(&["replay", f, "info"]);
    ok(&info, "info");
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(
        text.contains("/liquid/interface") && text.contains("foxglove.PointCloud") && text.contains("summary section: present"),
        "{text}"
    );
    let ex = d.join("export");
    ok(&coupler(&["replay", f, "export", "--out", ex.to_str().unwrap()]), "export");
    assert!(
        ex.join("observables-liquid.csv").exists()
            && ex.join("liquid-interface.pvd").exists()
            && ex.join("liquid-interface-000100.vtu").exists()
    );
    let pl = d.join("plots");
    ok(&coupler(&["replay", f, "plot", "--out", pl.to_str().unwrap()]), "plot");
    let png = std::fs::read(pl.join("liquid-mean_height_m.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    for p in ["liquid", "solid"] {
        let o = coupler(&["replay", f, "drive", "--participant", p]);
        ok(&o, "drive");
        assert!(String::from_utf8_lossy(&o.stdout).contains("100 steps reproduced bitwise"));
    }
    // A truncated recording (a killed run) is read up to its last complete
    // chunk, and says so; one with no complete chunk is refused.
    let cut = d.join("truncated.mcap");
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = coupler(&["replay", cut.to_str().unwrap(), "info"]);
    ok(&o, "info on a truncated recording");
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("MISSING") && out.contains("damaged: read "), "{out}");
    let recovered: usize = err
        .split("recovered ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    let (all, _) = read_mcap(&file);
    assert!(recovered > 0 && recovered < all.len(), "{err}");
    let ex = d.join("export-truncated");
    ok(
        &coupler(&["replay", cut.to_str().unwrap(), "export", "--out", ex.to_str().unwrap()]),
        "export of a truncated recording",
    );
    assert!(ex.join("steps.csv").exists());
    std::fs::write(&cut, &bytes[..200]).unwrap();
    let o = coupler(&["replay", cut.to_str().unwrap(), "info"]);
    assert!(
        !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("no complete message"),
        "{o:?}"
    );
}

/// The ParaView series a coupled run leaves in `out/vtk`: with
/// `output.every_s = 0` the first and the last state of each mesh interface,
/// readable by meshio where it is installed (required under `CI=true`).
fn assert_paraview_series(out: &Path) {
    for role in ["liquid", "solid"] {
        let pvd = std::fs::read_to_string(out.join(format!("vtk/{role}-interface.pvd"))).expect("a .pvd per mesh interface");
        let files: Vec<&str> = pvd.split("file=\"").skip(1).map(|s| s.split('"').next().unwrap()).collect();
        assert_eq!(
            files,
            [format!("{role}-interface-000000.vtu"), format!("{role}-interface-000100.vtu")],
            "{pvd}"
        );
        for f in &files {
            let vtu = std::fs::read_to_string(out.join("vtk").join(f)).unwrap();
            assert!(vtu.contains("UnstructuredGrid") && vtu.contains("traction_pa"), "{f}");
        }
        let check = "import meshio, sys; m = meshio.read(sys.argv[1]); \
                     assert m.cells[0].type == 'quad' and len(m.points) > 0 and 'velocity_m_per_s' in m.point_data";
        let frame = out.join("vtk").join(files[1]);
        test_support::python_check(
            "independent VTK read of the interface frame (meshio)",
            &["meshio"],
            &[OsStr::new("-c"), OsStr::new(check), frame.as_os_str()],
        );
    }
}
