//! `coupler scene check` on the shipped scenes and on bad input, through the
//! real binary: exit code 0 with the exact paper counts, or exit code 2 with a
//! message that names the key.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn check(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_coupler"))
        .args(["scene", "check"])
        .args(args)
        .output()
        .expect("run coupler")
}

fn json_of(file: &Path) -> serde_json::Value {
    let out = check(&[file.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}: {}", file.display(), String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

#[test]
fn droplet_spreading_has_the_paper_counts() {
    let v = json_of(&repo().join("scenes/droplet-spreading.toml"));
    assert_eq!(v["liquid"]["nodes"], 4341);
    assert_eq!(v["liquid"]["elements"], 4000);
    assert_eq!(v["liquid"]["surface_faces"], 600);
    assert_eq!(v["substrate"]["kind"], "elastic");
    assert_eq!(v["substrate"]["nodes"], 4036);
    assert_eq!(v["substrate"]["elements"], 2916);
}

/// The calibration and the model's line tension, as printed and as JSON:
/// W and gamma_w of the truncated plate law, tau of the local Young's law
/// and the angle it gives the 5 nm drop.
#[test]
fn the_wetting_calibration_and_line_tension_are_shown() {
    let path = repo().join("scenes/equilibrium-50.toml");
    let w = &json_of(&path)["wetting"];
    let f = |k: &str| w[k].as_f64().unwrap_or_else(|| panic!("{k} in {w}"));
    assert!((f("work_of_adhesion_j_per_m2") - 0.191398).abs() < 1e-6, "{w}");
    assert!((f("gamma_w_n_per_m") - 0.144603).abs() < 1e-6, "{w}");
    assert!((f("young_angle_deg") - 50.0).abs() < 1e-9, "{w}");
    assert!((f("line_tension_n") / 1.5776e-11 - 1.0).abs() < 1e-3, "{w}");
    assert!((f("size_corrected_angle_deg") - 51.86).abs() < 0.01, "{w}");
    let out = check(&[path.to_str().unwrap()]);
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(
        printed.contains("tau = 1.5776e-11 N") && printed.contains("rests at 51.86 deg"),
        "{printed}"
    );
    // The scene integrates each face's wetted area over 4 x 4 points; the
    // default spreading scene takes the centroid.
    assert_eq!(w["wetted_area_points"], 4, "{w}");
    assert!(printed.contains("integrated over 4 x 4 Gauss points"), "{printed}");
    let spreading = repo().join("scenes/droplet-spreading.toml");
    assert_eq!(json_of(&spreading)["wetting"]["wetted_area_points"], 1);
    let printed = String::from_utf8_lossy(&check(&[spreading.to_str().unwrap()]).stdout).into_owned();
    assert!(printed.contains("by the switch at its centroid"), "{printed}");
    // Complete wetting (the micrometre drop at 0 degrees) has no line at rest.
    let w = &json_of(&repo().join("scenes/large-droplet.toml"))["wetting"];
    assert!(w["line_tension_n"].is_null() && w["size_corrected_angle_deg"].is_null(), "{w}");
}

#[test]
fn the_rezone_and_fold_keys_are_shown() {
    let key = "bulk_modulus_pa = 2.2e9";
    let text = base().replace(key, &format!("{key}\nrezone_below_quality = 0.5\nrezone_smoothing = \"affine\""));
    let (path, _dir) = scene_file("rezone", &text);
    let v = json_of(&path);
    assert_eq!(v["liquid"]["rezone"]["below_quality"], 0.5, "{v}");
    assert_eq!(v["liquid"]["rezone"]["smoothing"], "affine", "{v}");
    assert_eq!(v["liquid"]["rezone"]["contact_line"], "held", "{v}");
    let out = check(&[path.to_str().unwrap()]);
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(
        printed.contains("rezone:    below scaled Jacobian 0.5, smoothing affine, contact line held"),
        "{printed}"
    );
    let relay = text.replace("rezone_smoothing", "rezone_contact_line = \"relay\"\nrezone_smoothing");
    let (path, _dir2) = scene_file("relay", &relay);
    assert_eq!(json_of(&path)["liquid"]["rezone"]["contact_line"], "relay");
    assert!(json_of(&repo().join("scenes/droplet-spreading.toml"))["liquid"]["rezone"].is_null());
    // The fold guard: off unless asked, shown when on.
    assert_eq!(
        json_of(&repo().join("scenes/droplet-spreading.toml"))["liquid"]["stop_when_folded"],
        false
    );
    let (path, _dir3) = scene_file("folds", &base().replace(key, &format!("{key}\nstop_when_folded = true")));
    assert_eq!(json_of(&path)["liquid"]["stop_when_folded"], true);
    let printed = String::from_utf8_lossy(&check(&[path.to_str().unwrap()]).stdout).into_owned();
    assert!(printed.contains("stops at the first folded element corner"), "{printed}");
}

#[test]
fn the_held_integral_is_shown() {
    let spreading = repo().join("scenes/droplet-spreading.toml");
    assert_eq!(json_of(&spreading)["wetting"]["refresh_gap_fraction"], 0.0);
    let text = std::fs::read_to_string(&spreading).unwrap();
    let (path, _dir) = scene_file(
        "held",
        &text.replace("cutoff_m = 1.5e-9", "cutoff_m = 1.5e-9\nrefresh_gap_fraction = 0.01"),
    );
    let w = &json_of(&path)["wetting"];
    assert_eq!(w["refresh_gap_fraction"], 0.01, "{w}");
    let d = w["refresh_distance_m"].as_f64().unwrap();
    assert!((d - 0.01 * w["equilibrium_gap_m"].as_f64().unwrap()).abs() < 1e-25, "{w}");
    let printed = String::from_utf8_lossy(&check(&[path.to_str().unwrap()]).stdout).into_owned();
    assert!(
        printed.contains("held:      the adhesion integral is held until a node it reaches moves 1.94"),
        "{printed}"
    );
}

#[test]
fn every_shipped_scene_validates() {
    let mut n = 0;
    for entry in std::fs::read_dir(repo().join("scenes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let v = json_of(&path);
            assert!(v["scene"].is_string());
            n += 1;
        }
    }
    assert!(n >= 6, "expected the six example scenes, found {n}");
}

#[test]
fn rigid_substrate_builds_no_mesh() {
    let v = json_of(&repo().join("scenes/capillary-tip.toml"));
    assert_eq!(v["substrate"]["kind"], "rigid-sphere");
    assert_eq!(v["substrate"]["nodes"], 0);
    assert_eq!(v["substrate"]["elements"], 0);
}

/// Writes `text` as a scene in a fresh temporary directory: its path and the
/// directory's guard (removed when it drops).
fn scene_file(name: &str, text: &str) -> (PathBuf, tempfile::TempDir) {
    let dir = tempfile::Builder::new()
        .prefix(&format!("mmcl-scene-check-{name}-"))
        .tempdir()
        .unwrap();
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    (path, dir)
}

fn base() -> String {
    std::fs::read_to_string(repo().join("scenes/droplet-spreading.toml")).unwrap()
}

/// Asserts exit code 2 and that stderr mentions every `needle`.
fn rejects(name: &str, text: &str, needles: &[&str]) {
    let (path, _dir) = scene_file(name, text);
    let out = check(&[path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{name}: expected exit 2, stderr: {err}");
    assert!(!err.contains("panicked"), "{name}: panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "{name}: stderr should mention `{n}`: {err}");
    }
}

/// A substrate whose static start is unstable (the copper surface stress on
/// E = 3e10 Pa, past its Gurtin-Murdoch limit on this mesh) is refused by
/// `scene check` as by a run (exit 1, naming the keys to change), with the
/// automatic step and with a fixed one; the automatic one is reported
/// beside a fixed step.
#[test]
fn a_gurtin_murdoch_unstable_substrate_is_refused_with_either_step() {
    let soft = base().replace("youngs_modulus_pa = 1.2e11", "youngs_modulus_pa = 3.0e10");
    for dt in ["\"auto\"", "5.0e-15"] {
        let (path, _dir) = scene_file("soft", &soft.replace("dt_s = \"auto\"", &format!("dt_s = {dt}")));
        let out = check(&[path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "dt {dt}: {err}");
        for n in ["negative eigenvalue", "substrate.youngs_modulus_pa", "substrate.mu_s_n_per_m"] {
            assert!(err.contains(n), "dt {dt}: stderr should mention `{n}`: {err}");
        }
    }
    let (path, _dir) = scene_file("fixed", &base().replace("dt_s = \"auto\"", "dt_s = 5.0e-15"));
    let out = check(&[path.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        text.contains("the fixed step 5e-15 s is 0.204 x the automatic 2.4569e-14 s"),
        "{text}"
    );
}

#[test]
fn malformed_toml() {
    rejects("malformed", &base().replace("[liquid]", "[liquid"), &["line"]);
}

#[test]
fn unknown_key() {
    rejects(
        "unknown",
        &base().replace("mesh = \"mesh1\"", "mesh = \"mesh1\"\nradius_nm = 5"),
        &["radius_nm"],
    );
}

#[test]
fn missing_key() {
    rejects("missing", &base().replace("radius_m = 5.0e-9\n", ""), &["liquid.radius_m"]);
    rejects(
        "missing-section",
        &base().replace("[capillarity]\ngamma_gl_n_per_m = 0.0728\ntarget_contact_angle_deg = 50.0\n", ""),
        &["capillarity"],
    );
}

#[test]
fn zero_and_negative_values() {
    rejects(
        "zero-density",
        &base().replace("density_kg_per_m3 = 1000.0", "density_kg_per_m3 = 0.0"),
        &["liquid.density_kg_per_m3", "= 0 "],
    );
    rejects("negative-dt", &base().replace("dt_s = \"auto\"", "dt_s = -5.0e-15"), &["time.dt_s"]);
    rejects(
        "zero-divisions",
        &base().replace("divisions = [18, 9, 3]", "divisions = [18, 0, 3]"),
        &["substrate.divisions"],
    );
}

#[test]
fn values_off_by_orders_of_magnitude() {
    // A 5 m droplet, a modulus given in GPa, a surface tension in mN/m.
    rejects(
        "five-metre",
        &base().replace("radius_m = 5.0e-9", "radius_m = 5.0"),
        &["liquid.radius_m", "1e-4"],
    );
    rejects(
        "modulus-gpa",
        &base().replace("youngs_modulus_pa = 1.2e11", "youngs_modulus_pa = 120.0"),
        &["substrate.youngs_modulus_pa"],
    );
    rejects(
        "gamma-mn",
        &base().replace("gamma_gl_n_per_m = 0.0728", "gamma_gl_n_per_m = 72.8"),
        &["capillarity.gamma_gl_n_per_m"],
    );
}

#[test]
fn impossible_values() {
    rejects(
        "poisson",
        &base().replace("poisson_ratio = 0.34", "poisson_ratio = 0.5"),
        &["substrate.poisson_ratio", "0.5"],
    );
    rejects(
        "angle",
        &base().replace("target_contact_angle_deg = 50.0", "target_contact_angle_deg = 200.0"),
        &["capillarity.target_contact_angle_deg", "180"],
    );
}

#[test]
fn missing_and_broken_mesh_files() {
    let file_scene = |mesh: &str| {
        base()
            .replace("shape = \"sphere\"\nradius_m = 5.0e-9\n", "shape = \"file\"\n")
            .replace("mesh = \"mesh1\"", &format!("mesh_file = \"{mesh}\""))
    };
    rejects(
        "no-mesh-file",
        &file_scene("does-not-exist.msh"),
        &["liquid.mesh_file", "does-not-exist.msh"],
    );
    let (path, _dir) = scene_file("broken-mesh", &file_scene("broken.msh"));
    std::fs::write(
        path.parent().unwrap().join("broken.msh"),
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\nnot numbers\n",
    )
    .unwrap();
    let out = check(&[path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("liquid.mesh_file") && err.contains("broken.msh"), "{err}");
}

#[test]
fn nonexistent_scene_file() {
    let out = check(&["no/such/scene.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/scene.toml"));
}
