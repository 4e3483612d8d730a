//! `coupler scene check FILE [--json]`: validates a scene and reports what a
//! run would build (meshes, counts, quality, time steps), without running it.

use anyhow::Result;
use interface::exchange::Role;
use interface::scene::{Bodies, Plan, SubstratePlan, TimeStep};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `coupler scene check`.
#[derive(clap::Args)]
pub struct CheckArgs {
    /// The scene file (TOML).
    pub file: PathBuf,
    /// Print a JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Validates the scene, builds its meshes and prints the summary.
pub fn run(args: &CheckArgs) -> Result<()> {
    let plan = Plan::from_file(&args.file)?;
    let mut report = summarise(&plan)?;
    report["time"]["limits_at_start"] = limits(&plan)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&plan, &report);
    }
    Ok(())
}

/// The JSON summary of a validated scene: the meshes come from the solvers'
/// own builders, so the counts, volume and area are those of the meshes
/// that run.
#[cfg(feature = "solvers")]
pub fn summarise(plan: &Plan) -> Result<serde_json::Value> {
    let liquid = match plan.liquid() {
        Some(l) => {
            let build = liquid_solver::build::LiquidBuild::from_plan(plan).map_err(crate::solvers::liquid_error)?;
            let mesh = &build.mesh;
            let faces = mesh.boundary_quads();
            json!({
                "shape": l.body.shape_name(),
                "nodes": mesh.n_nodes(),
                "elements": mesh.n_elements(),
                "surface_faces": faces.len(),
                "min_scaled_jacobian": fem::quality::min_scaled_jacobian(mesh),
                "volume_m3": fem::surface::enclosed_volume(&mesh.nodes, &faces),
                "nominal_volume_m3": build.nominal_volume_m3,
                "surface_area_m2": fem::surface::total_area(&mesh.nodes, &faces),
                "rezone": l.rezone_below_quality.map(|q| json!({
                    "below_quality": q,
                    "smoothing": l.rezone_smoothing,
                    "contact_line": l.rezone_contact_line,
                })),
                "stop_when_folded": l.stop_when_folded,
            })
        }
        None => json!({"shape": null, "nodes": 0, "elements": 0, "surface_faces": 0}),
    };
    let elastic = match &plan.bodies {
        Bodies::Wetting {
            substrate: SubstratePlan::Elastic(e),
            ..
        }
        | Bodies::LoadedSubstrate { substrate: e, .. } => Some(e),
        _ => None,
    };
    let kind = plan.substrate_kind();
    let substrate = match elastic {
        Some(e) => {
            let mesh = solid_solver::config::CylinderGeometry::of(e).mesh();
            json!({
                "kind": kind,
                "nodes": mesh.n_nodes(),
                "elements": mesh.n_elements(),
                "surface_faces": mesh.face_sets.get("top").map_or(0, Vec::len),
                "min_scaled_jacobian": fem::quality::min_scaled_jacobian(&mesh),
            })
        }
        None => json!({"kind": kind, "nodes": 0, "elements": 0, "surface_faces": 0}),
    };
    let (dt, steps) = match plan.time.dt_s {
        TimeStep::Fixed(dt) => (json!(dt), json!((plan.time.end_time_s / dt).ceil() as u64)),
        TimeStep::Auto => (json!("auto"), serde_json::Value::Null),
    };
    let wetting = match &plan.bodies {
        Bodies::Wetting {
            liquid, adhesion, wetting, ..
        } => {
            let switch = adhesion.switch();
            let gamma_gl = liquid.gamma_gl_n_per_m;
            let gamma_w = wetting.gamma_w_n_per_m(gamma_gl, adhesion);
            let target = match wetting {
                interface::scene::Wetting::TargetAngle { degrees } => json!(degrees),
                interface::scene::Wetting::Tension { .. } => serde_json::Value::Null,
            };
            let young_deg = ((switch.work_of_adhesion_j_per_m2() - gamma_w) / gamma_gl)
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees();
            let tau = switch.line_tension_n(gamma_gl, gamma_w);
            let size_corrected = tau
                .zip(
                    liquid
                        .body
                        .nominal_volume_m3()
                        .filter(|_| matches!(liquid.body, interface::scene::LiquidBody::Sphere { .. })),
                )
                .and_then(|(tau_n, volume)| {
                    let line = crate::wetting::LineTension {
                        tau_n,
                        gamma_gl_n_per_m: gamma_gl,
                    };
                    crate::wetting::cap_under_line_tension(volume, young_deg, line).map(|c| c.0)
                });
            json!({
                "refresh_gap_fraction": adhesion.refresh_gap_fraction,
                "refresh_distance_m": adhesion.refresh_distance_m(Role::Liquid),
                "work_of_adhesion_j_per_m2": switch.work_of_adhesion_j_per_m2(),
                "equilibrium_gap_m": switch.equilibrium_gap_m(),
                "gamma_gl_n_per_m": gamma_gl,
                "gamma_w_n_per_m": gamma_w,
                "target_contact_angle_deg": target,
                // Young's angle of these tensions: cos(theta) = (W - gamma_w) / gamma_GL.
                "young_angle_deg": young_deg,
                "line_tension_n": tau,
                // Where a drop of the liquid's volume rests under that tension.
                "size_corrected_angle_deg": size_corrected,
                // Gauss points per side of each face's wetted-area rule (1: the centroid).
                "wetted_area_points": liquid.wetted_area_points,
            })
        }
        _ => serde_json::Value::Null,
    };
    Ok(json!({
        "scene": plan.name,
        "liquid": liquid,
        "substrate": substrate,
        "ignored_keys": plan.ignored_keys,
        "adhesion": !wetting.is_null(),
        "wetting": wetting,
        "coupling": {
            "scheme": plan.coupling.scheme,
            "acceleration": plan.coupling.acceleration,
        },
        "time": {"dt_s": dt, "end_time_s": plan.time.end_time_s, "steps": steps},
        "estimated_memory_bytes": plan.estimated_memory_bytes(),
    }))
}

/// What limits the automatic step at the start (`time.dt_s = "auto"`; for a
/// fixed step, what the automatic one would be). Building the participants
/// runs what a run's start runs (the elastic substrate's static equilibrium
/// under its surface stress, which refuses a Gurtin-Murdoch unstable one), so
/// `scene check` refuses what a run would:
/// both participants built through their builders, as a run builds them
/// (`scene check` itself, not [`summarise`], which the scene fuzzing calls).
/// Infinite limits (none applies) are null.
#[cfg(feature = "solvers")]
fn limits(plan: &Plan) -> Result<serde_json::Value> {
    use interface::participant::Participant;
    let finite = |v: f64| if v.is_finite() { json!(v) } else { serde_json::Value::Null };
    let liquid = match plan.liquid() {
        Some(_) => Some(liquid_solver::participant::LiquidParticipant::from_plan(plan).map_err(crate::solvers::liquid_error)?),
        None => None,
    };
    let solid = solid_solver::participant::SolidParticipant::from_plan(plan).map_err(crate::solvers::solid_error)?;
    let l = liquid.as_ref().map(|l| (l.stable_dt(), l.step_limits()));
    let coupling = l.map_or(f64::INFINITY, |l| l.0).min(solid.stable_dt());
    Ok(json!({
        "liquid_wave_s": l.map(|l| finite(l.1.wave_s)),
        "liquid_approach_s": l.map(|l| finite(l.1.approach_s)),
        "liquid_bulk_substep_s": l.map(|l| finite(l.1.bulk_substep_s)),
        "solid_s": finite(solid.sub_stable_dt_s()),
        "solid_approach_s": finite(solid.approach_dt_s()),
        "approach_gap_fraction": solid_solver::participant::APPROACH_GAP_FRACTION,
        "safety_factor": plan.time.safety_factor,
        "coupling_dt_s": finite(coupling * plan.time.safety_factor),
    }))
}

/// Without the solver libraries the participants cannot be built.
#[cfg(not(feature = "solvers"))]
fn limits(_plan: &Plan) -> Result<serde_json::Value> {
    Ok(serde_json::Value::Null)
}

/// Without the solver libraries the meshes cannot be built.
#[cfg(not(feature = "solvers"))]
pub fn summarise(_plan: &Plan) -> Result<serde_json::Value> {
    anyhow::bail!("this coupler was built without the `solvers` feature: `scene check` needs the solvers' mesh builders")
}

fn print_text(plan: &Plan, r: &serde_json::Value) {
    println!("scene `{}` is valid", plan.name);
    if !plan.description.is_empty() {
        println!("  {}", plan.description);
    }
    let l = &r["liquid"];
    if plan.liquid().is_some() {
        println!(
            "  liquid:    {} mesh, {} nodes, {} elements, {} surface faces, min scaled Jacobian {:.3}",
            l["shape"].as_str().unwrap_or("?"),
            l["nodes"],
            l["elements"],
            l["surface_faces"],
            l["min_scaled_jacobian"].as_f64().unwrap_or(f64::NAN)
        );
        let rezone = &l["rezone"];
        if !rezone.is_null() {
            println!(
                "  rezone:    below scaled Jacobian {}, smoothing {}, contact line {}",
                rezone["below_quality"],
                rezone["smoothing"].as_str().unwrap_or("?"),
                rezone["contact_line"].as_str().unwrap_or("?")
            );
        }
        if l["stop_when_folded"].as_bool() == Some(true) {
            println!("  folds:     the run stops at the first folded element corner (liquid.stop_when_folded)");
        }
    } else {
        println!("  liquid:    none (standalone substrate scene)");
    }
    let s = &r["substrate"];
    match plan.substrate_kind() {
        "elastic" => println!("  substrate: elastic, {} nodes, {} elements", s["nodes"], s["elements"]),
        "none" => println!("  substrate: none (free liquid; no adhesion, no wetting terms)"),
        k => println!("  substrate: {k} (closed-form adhesion, no mesh)"),
    }
    if let Bodies::Wetting { adhesion: a, .. } = &plan.bodies {
        println!(
            "  adhesion:  LJ 12-6, sigma {:e} m, epsilon {:e} J, cutoff {:e} m, eta {}{}",
            a.sigma_m,
            a.epsilon_j,
            a.cutoff_m,
            a.coarse_graining_eta,
            if a.coarse_graining_auto {
                format!(
                    " (auto: the gap eta a0 = {:.4e} m and the cutoff eta r_c = {:.4e} m, resolved as on the 5 nm drop)",
                    interface::adhesion::equilibrium_gap_truncated(&a.law(Role::Liquid)),
                    a.coarse_graining_eta * a.cutoff_m
                )
            } else {
                String::new()
            }
        );
        if a.refresh_gap_fraction > 0.0 {
            println!(
                "  held:      the adhesion integral is held until a node it reaches moves {:.4e} m (adhesion.refresh_gap_fraction {} of the equilibrium gap)",
                a.refresh_distance_m(Role::Liquid),
                a.refresh_gap_fraction
            );
        }
    }
    let w = &r["wetting"];
    if !w.is_null() {
        let f = |k: &str| w[k].as_f64().unwrap_or(f64::NAN);
        println!(
            "  wetting:   W = {:.6} J/m^2 (truncated plate law at the equilibrium gap {:.4e} m), gamma_GL = {} N/m, gamma_w = W - gamma_GL cos(theta) = {:.6} N/m (Young angle {:.2} deg)",
            f("work_of_adhesion_j_per_m2"),
            f("equilibrium_gap_m"),
            f("gamma_gl_n_per_m"),
            f("gamma_w_n_per_m"),
            f("young_angle_deg")
        );
        if let Some(tau) = w["line_tension_n"].as_f64() {
            let drop = w["size_corrected_angle_deg"]
                .as_f64()
                .map(|a| format!("; a drop of the liquid's volume rests at {a:.2} deg (cos theta_r = cos theta - tau / (gamma_GL r))"))
                .unwrap_or_default();
            println!("  line:      tension of the contact line tau = {tau:.4e} N (the local Young's law within the cutoff){drop}");
        }
        let points = w["wetted_area_points"].as_u64().unwrap_or(1);
        if points == 1 {
            println!("  wetted:    each face by the switch at its centroid (capillarity.wetted_area_points = 1)");
        } else {
            println!("  wetted:    each face's area integrated over {points} x {points} Gauss points (capillarity.wetted_area_points)");
        }
    }
    for key in &plan.ignored_keys {
        println!(
            "  note:      `{key}` is not used by substrate.kind = \"{}\" and is ignored",
            plan.substrate_kind()
        );
    }
    let t = &r["time"];
    println!(
        "  time:      dt {} s, end {:e} s, steps {}",
        t["dt_s"], plan.time.end_time_s, t["steps"]
    );
    let m = &t["limits_at_start"];
    if !m.is_null() {
        let v = |k: &str| m[k].as_f64().map_or("none".to_string(), |x| format!("{x:.4e} s"));
        let first = match plan.time.dt_s {
            TimeStep::Auto => format!("first step = {} x the smallest = {}", plan.time.safety_factor, v("coupling_dt_s")),
            TimeStep::Fixed(dt) => match m["coupling_dt_s"].as_f64() {
                Some(auto) => format!("the fixed step {dt:e} s is {:.3} x the automatic {}", dt / auto, v("coupling_dt_s")),
                None => format!("the fixed step {dt:e} s (no limit applies)"),
            },
        };
        println!(
            "  dt limits: liquid wave bound {}, liquid approach {}, solid {}, solid approach {} (a moving body may close {} of the LJ gap per step); {first}; liquid bulk substep {}",
            v("liquid_wave_s"),
            v("liquid_approach_s"),
            v("solid_s"),
            v("solid_approach_s"),
            m["approach_gap_fraction"],
            v("liquid_bulk_substep_s"),
        );
    }
    println!(
        "  coupling:  {:?}, acceleration {:?}",
        plan.coupling.scheme, plan.coupling.acceleration
    );
}

// The scene mutations of the interface's property-based tests.
#[cfg(all(test, feature = "solvers"))]
#[path = "../../interface/tests/support/scene_mutations.rs"]
mod scene_mutations;

/// What `scene check` does (validate, then build the meshes through the
/// solvers' builders) over mutated shipped scenes: a summary or a clear
/// error, never a panic.
#[cfg(all(test, feature = "solvers"))]
mod fuzz {
    use super::scene_mutations::{mild_edit, render, scenes_dir, shipped, Case, Scene};
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};
    use std::panic::{catch_unwind, AssertUnwindSafe};
    use std::sync::OnceLock;

    /// Plans estimated above this are validated but not built: a case must
    /// stay fast (mesh 1 with the paper's substrate is about 16 MB).
    const BUILD_CAP_BYTES: f64 = 40e6;

    fn scenes() -> &'static [Scene] {
        static S: OnceLock<Vec<Scene>> = OnceLock::new();
        S.get_or_init(shipped)
    }

    fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    }

    #[test]
    fn scene_check_summarises_or_refuses() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static BUILT: AtomicUsize = AtomicUsize::new(0);
        let config = Config {
            cases: 600,
            rng_seed: RngSeed::Fixed(0x5eed_0101),
            failure_persistence: None,
            ..Config::default()
        };
        let strategy = (any::<usize>(), proptest::collection::vec(mild_edit(), 1..3));
        let result = proptest::test_runner::TestRunner::new(config).run(&strategy, |(scene, edits)| one_case(scene, edits, &BUILT));
        if let Err(e) = result {
            panic!("{e}");
        }
        // The mild edits keep many scenes valid, so the builders do run.
        let built = BUILT.load(Ordering::Relaxed);
        assert!(built > 120, "only {built} of 600 cases reached the builders");
    }

    fn one_case(
        scene: usize,
        edits: Vec<super::scene_mutations::Edit>,
        built: &std::sync::atomic::AtomicUsize,
    ) -> Result<(), TestCaseError> {
        let case = Case::Edits { scene, edits };
        let r = render(&case, scenes());
        let text = String::from_utf8_lossy(&r.bytes).into_owned();
        let plan = match catch_unwind(|| Plan::from_toml_str(&text, "fuzz.toml", &scenes_dir())) {
            Ok(Ok(plan)) => plan,
            Ok(Err(e)) => {
                prop_assert!(!e.to_string().trim().is_empty());
                return Ok(());
            }
            Err(p) => return Err(TestCaseError::fail(format!("plan panicked: {}\n{text}", panic_text(p)))),
        };
        if plan.estimated_memory_bytes() > BUILD_CAP_BYTES {
            return Ok(());
        }
        built.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        match catch_unwind(AssertUnwindSafe(|| summarise(&plan))) {
            Ok(Ok(report)) => {
                for side in ["liquid", "substrate"] {
                    let nodes = report[side]["nodes"].as_u64();
                    prop_assert!(nodes.is_some(), "{side} without a node count: {report}");
                    if nodes != Some(0) {
                        let q = report[side]["min_scaled_jacobian"].as_f64().unwrap_or(f64::NAN);
                        prop_assert!(
                            q > 0.0 && q <= 1.0 + 1e-9,
                            "{side} mesh with min scaled Jacobian {q} built for\n{text}"
                        );
                    }
                }
                if plan.liquid().is_some() {
                    let v = report["liquid"]["volume_m3"].as_f64().unwrap_or(f64::NAN);
                    prop_assert!(v.is_finite() && v > 0.0, "liquid volume {v} for\n{text}");
                }
                if !report["wetting"].is_null() {
                    let g = report["wetting"]["gamma_w_n_per_m"].as_f64().unwrap_or(f64::NAN);
                    prop_assert!(g.is_finite(), "gamma_w {g} for\n{text}");
                    for key in ["line_tension_n", "size_corrected_angle_deg"] {
                        let v = &report["wetting"][key];
                        prop_assert!(v.is_null() || v.as_f64().is_some_and(f64::is_finite), "{key} {v} for\n{text}");
                    }
                }
            }
            Ok(Err(e)) => {
                let msg = format!("{e:#}");
                prop_assert!(msg.trim().len() > 10, "bare message {msg:?} for\n{text}");
            }
            Err(p) => return Err(TestCaseError::fail(format!("scene check panicked: {}\n{text}", panic_text(p)))),
        }
        Ok(())
    }
}
