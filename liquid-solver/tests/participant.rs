//! The liquid as a coupling participant, built from a scene as the coupler
//! builds it: a small drop just above a rigid plate. The adhesion force it
//! reports is the force it applies (the change of its momentum over a
//! step), the interface it describes is its surface, and a checkpoint
//! repeats steps bitwise.

use interface::adhesion::{plate_stress_zz_truncated, PreparedPartner, HOLD_BALANCE_DRIFT};
use interface::exchange::{Geometry, InterfaceState, Role};
use interface::participant::Participant;
use interface::scene::{Bodies, Plan};
use liquid_solver::participant::LiquidParticipant;
use liquid_solver::Vec3;
use std::path::Path;

/// A 3 nm water drop (cube-sphere (4, 2)) whose lowest node is about 0.25 nm
/// above a rigid copper plate at z = 0, inside the adhesion range (the
/// faceted mesh is scaled out by 2.3 % to hold its nominal volume).
const SCENE: &str = include_str!("drop-above-plate.toml");

const DT: f64 = 5.0e-15;

fn plan() -> Plan {
    Plan::from_toml_str(SCENE, "drop-above-plate", Path::new(".")).unwrap()
}

/// The plate as the solid participant sends it: its top point and normal.
fn plate() -> InterfaceState {
    InterfaceState::plate(0.0, Vec3::zeros(), Vec3::z(), Vec3::zeros())
}

#[test]
fn reported_adhesion_is_the_applied_force() {
    let plan = plan();
    let Bodies::Wetting { adhesion, .. } = &plan.bodies else {
        panic!("a wetting scene")
    };
    let law = adhesion.law(Role::Liquid);
    let mut p = LiquidParticipant::from_plan(&plan).unwrap();
    let plate = plate();
    let prepared = PreparedPartner::new(&law, &plate.as_partner().unwrap()).unwrap();
    for step in 0..40 {
        // The plate's closed form (2.18) at the surface points before the
        // step (the target-side rule the liquid integrates adhesion with),
        // computed here: t = sigma_zz(z) (e_z . n) e_z.
        let (x, faces) = (p.solver().positions(), p.solver().surface_faces());
        let want: Vec3 = prepared
            .target_quadrature(x, faces)
            .points(x, faces)
            .iter()
            .map(|q| Vec3::z() * (plate_stress_zz_truncated(&law, q.x.z) * q.n.z * q.da))
            .sum();
        let (p0, v0) = (p.solver().linear_momentum(), p.solver().velocities().to_vec());
        assert!(DT <= p.stable_dt(), "one substep per step");
        assert_eq!(p.advance(DT, &plate).unwrap().substeps, 1);
        let force = p.state().force;
        assert!(
            (force - want).norm() <= 1e-12 * want.norm(),
            "step {step}: reported {force:?}, closed form {want:?}"
        );
        // Pressure, viscous and capillary forces have no resultant, so the
        // momentum changes by the applied adhesion times the kick: dt/2 on
        // the first step (v^0 to v^1/2), dt after. Round-off is measured
        // against the momentum all forces move, sum_a m_a |dv_a|.
        let kick = if step == 0 { 0.5 * DT } else { DT };
        let dp = p.solver().linear_momentum() - p0;
        let moved: f64 = p
            .solver()
            .masses()
            .iter()
            .zip(p.solver().velocities().iter().zip(&v0))
            .map(|(m, (v, w))| m * (v - w).norm())
            .sum();
        assert!(
            (dp - force * kick).norm() <= 1e-12 * moved,
            "step {step}: momentum change {dp:?} against force x kick {:?} (all forces moved {moved:e} kg m/s)",
            force * kick
        );
    }
    // The plate pulls the drop down, and the observable reports it.
    let f = p.state().force;
    assert!(f.z < 0.0 && f.xy().norm() < 1e-9 * f.z.abs(), "{f:?}");
    // The observable is the adhesion at the current positions against the
    // last partner (the configuration a serial solid step evaluates).
    let (x, faces) = (p.solver().positions(), p.solver().surface_faces());
    let now: f64 = prepared
        .target_quadrature(x, faces)
        .points(x, faces)
        .iter()
        .map(|q| plate_stress_zz_truncated(&law, q.x.z) * q.n.z * q.da)
        .sum();
    let reported = p.observables()["adhesion_force_z_n"];
    assert!((reported - now).abs() <= 1e-12 * now.abs(), "{reported:e} vs {now:e}");
}

/// On a rigid plate a rezone's whole change of the energy ledger is
/// reported (`rezone_ledger_change_j`, surface and adhesion energy
/// included, which `rezone_energy_change_j` leaves out): across the step
/// that rezones, the ledger's total moves by that change and by what a step
/// moves it otherwise. Measured on the 30 degree drop: a rezone at step
/// 1623 changes the ledger by 2.83e-20 J (its kinetic and stored energy by
/// 6.8e-21 J), the total moves by 2.78e-20 J, and by 4.5e-22 J the step
/// before.
#[test]
fn a_rezone_reports_its_change_of_the_energy_ledger() {
    let scene = wetting_plan_text(30.0, 0.6e-3).replace(
        "bulk_modulus_pa = 2.2e9",
        "bulk_modulus_pa = 2.2e9\nrezone_below_quality = 0.7\nrezone_smoothing = \"affine\"",
    );
    let plan = Plan::from_toml_str(&scene, "drop-above-plate", Path::new(".")).unwrap();
    let mut p = LiquidParticipant::from_plan(&plan).unwrap();
    let plate = plate();
    let mut rows = vec![p.observables()];
    while rows.last().unwrap()["rezones"] < 1.0 && rows.len() < 8000 {
        p.advance(DT, &plate).unwrap();
        rows.push(p.observables());
    }
    let k = rows.len() - 1;
    assert_eq!(rows[k]["rezones"], 1.0, "no rezone in {k} steps");
    let total = |i: usize| rows[i]["total_energy_j"];
    let (jump, step) = (total(k) - total(k - 1), (total(k - 1) - total(k - 2)).abs());
    let change = rows[k]["rezone_ledger_change_j"];
    println!(
        "rezone at step {k}: ledger change {change:e} J (kinetic and stored {:e} J), total moved by {jump:e} J, by {step:e} J the step before",
        rows[k]["rezone_energy_change_j"]
    );
    assert!(
        change.abs() > 10.0 * step,
        "the rezone's change {change:e} J is lost in a step's {step:e} J"
    );
    assert!(
        (jump - change).abs() < 3.0 * step,
        "total moved by {jump:e} J, the rezone reports {change:e} J"
    );
}

/// A drop moving as a whole drifts: its kinetic energy is all the centre
/// of mass's, none of it internal (the rest of a drop that slides on a
/// rigid plate is read from `internal_kinetic_energy_j`).
#[test]
fn a_drop_moving_as_a_whole_has_no_internal_kinetic_energy() {
    let scene = SCENE.replace("[substrate]", "initial_velocity_m_per_s = [3.0, -4.0, 0.0]\n[substrate]");
    let plan = Plan::from_toml_str(&scene, "drop-above-plate", Path::new(".")).unwrap();
    let o = LiquidParticipant::from_plan(&plan).unwrap().observables();
    let (ke, internal) = (o["kinetic_energy_j"], o["internal_kinetic_energy_j"]);
    assert!((o["drift_speed_m_per_s"] - 5.0).abs() < 1e-12, "{o:?}");
    assert!(ke > 0.0 && internal.abs() < 1e-12 * ke, "{ke:e} J, internal {internal:e} J");
}

#[test]
fn describes_its_surface_and_repeats_steps_from_a_checkpoint() {
    let mut p = LiquidParticipant::from_plan(&plan()).unwrap();
    let d = p.describe();
    assert_eq!((d.role, d.geometry), (Role::Liquid, Geometry::Mesh));
    // A cube-sphere (4, 2) has 6 n^2 + 2 = 98 surface nodes and 6 n^2 = 96 faces.
    assert_eq!((d.node_count, d.faces.len()), (98, 96));
    let s = p.state();
    assert_eq!((s.geometry, s.node_count(), s.time), (Geometry::Mesh, 98, 0.0));
    assert!(std::sync::Arc::ptr_eq(&s.faces, &d.faces));
    // The faces over the reported nodes close the drop, outward: they
    // enclose its volume (4/3 pi R^3, the mesh holds its nominal volume).
    // V = (1/3) sum_q x_q . n_q da_q, exact for bilinear faces with 2x2 points.
    let v: f64 = fem::surface::gauss_points(&s.positions, &d.faces)
        .iter()
        .map(|q| q.x.dot(&q.n) * q.da / 3.0)
        .sum();
    let nominal = 4.0 / 3.0 * std::f64::consts::PI * 3.0e-9f64.powi(3);
    assert!((v / nominal - 1.0).abs() < 1e-12, "enclosed {v:e} m^3 vs {nominal:e}");
    // The reported nodes are the solver's surface nodes, at rest.
    let lowest = |x: &[Vec3]| x.iter().map(|x| x.z).fold(f64::INFINITY, f64::min);
    assert_eq!(lowest(&s.positions), lowest(p.solver().positions()));
    assert!((lowest(&s.positions) - 0.25e-9).abs() < 0.01e-9, "{:e}", lowest(&s.positions));
    assert!(s.velocities.iter().all(|v| *v == Vec3::zeros()));

    let plate = plate();
    for _ in 0..5 {
        p.advance(DT, &plate).unwrap();
    }
    p.save_checkpoint();
    let (saved, saved_dt) = (p.state().clone(), p.stable_dt());
    let run = |p: &mut LiquidParticipant| {
        for _ in 0..5 {
            p.advance(DT, &plate).unwrap();
        }
        (p.state().clone(), p.solver().checkpoint(), p.stable_dt())
    };
    let first = run(&mut p);
    assert!(!first.0.bitwise_eq(&saved), "the steps moved the interface");
    p.restore_checkpoint();
    assert!(p.state().bitwise_eq(&saved) && p.stable_dt() == saved_dt);
    let again = run(&mut p);
    assert!(again.0.bitwise_eq(&first.0), "the repeated steps differ");
    let bits = |s: &liquid_solver::LiquidState| -> Vec<u64> {
        s.positions_m
            .iter()
            .chain(&s.velocities_m_per_s)
            .flat_map(|v| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
            .collect()
    };
    assert_eq!(bits(&again.1), bits(&first.1), "solver states differ");
    assert_eq!((again.1.step, again.1.time_s.to_bits()), (first.1.step, first.1.time_s.to_bits()));
    assert_eq!(again.2.to_bits(), first.2.to_bits());
}

/// The drop of [`SCENE`] with its wetting tension calibrated for `angle`
/// degrees and the viscosity `viscosity` Pa s.
fn wetting_plan(angle: f64, viscosity: f64) -> Plan {
    Plan::from_toml_str(&wetting_plan_text(angle, viscosity), "drop-above-plate", Path::new(".")).unwrap()
}

/// The scene text of [`wetting_plan`].
fn wetting_plan_text(angle: f64, viscosity: f64) -> String {
    SCENE
        .replace("gamma_w_n_per_m = 0.0728", &format!("target_contact_angle_deg = {angle}"))
        .replace("viscosity_pa_s = 0.6e-3", &format!("viscosity_pa_s = {viscosity:e}"))
}

/// Runs `steps` steps of `dt` against the plate, returning the energy
/// ledger's total after each (J) and the wetted area at the end (m²).
fn ledger(plan: &Plan, steps: usize, dt: f64) -> (Vec<f64>, f64) {
    let mut p = LiquidParticipant::from_plan(plan).unwrap();
    let plate = plate();
    let mut totals = vec![p.observables()["total_energy_j"]];
    for _ in 0..steps {
        p.advance(dt, &plate).unwrap();
        totals.push(p.observables()["total_energy_j"]);
    }
    (totals, p.observables()["wetted_area_m2"])
}

/// Largest |E - E0| / |E0| the ledger may show without viscosity: what the
/// target-side quadrature (tolerance 1e-3 of the largest attraction,
/// re-decided each step) leaves on this coarse 3 nm drop (measured
/// 2.1e-3 at 2 fs and at 1 fs alike, 2.7e-4 with the tolerance at 1e-5;
/// 2.5e-5 on the 5 nm mesh-1 drop). The seed's traction (2.16) sigma . n in
/// place of -u n gives 2.3e-2 here.
const QUADRATURE_DRIFT: f64 = 4e-3;

/// Without viscosity the adhesion, capillary (wetting included) and bulk
/// forces are the gradient of the ledger's energy: the total holds while
/// the drop falls onto the plate and wets it.
#[test]
fn energy_is_conserved_without_viscosity() {
    let (totals, wetted) = ledger(&wetting_plan(50.0, 1e-7), 1500, 2e-15);
    let e0 = totals[0];
    let drift = totals.iter().map(|e| (e - e0).abs()).fold(0.0, f64::max) / e0.abs();
    println!("3 ps, 2 fs steps: largest |E - E0| / |E0| = {drift:.3e}, wetted area {wetted:.3e} m^2");
    assert!(wetted > 1e-18, "the drop wets the plate: {wetted:e} m^2");
    assert!(drift < QUADRATURE_DRIFT, "energy drift {drift:e}");
}

/// The same with each face's wetted area integrated over 4 x 4 points
/// (`capillarity.wetted_area_points`): the forces are the gradient of that
/// energy too, and it holds four times closer (measured 4.2e-4 against
/// 1.8e-3 with the centroid; 5.1e-2 without the points' gap term).
#[test]
fn energy_is_conserved_without_viscosity_with_a_rule_of_points() {
    let text = wetting_plan_text(50.0, 1e-7).replace(
        "target_contact_angle_deg = 50",
        "target_contact_angle_deg = 50\nwetted_area_points = 4",
    );
    assert!(text.contains("wetted_area_points = 4"));
    let plan = Plan::from_toml_str(&text, "drop-above-plate", Path::new(".")).unwrap();
    let (totals, wetted) = ledger(&plan, 1500, 2e-15);
    let e0 = totals[0];
    let drift = totals.iter().map(|e| (e - e0).abs()).fold(0.0, f64::max) / e0.abs();
    println!("3 ps, 2 fs steps, 4 x 4 points: largest |E - E0| / |E0| = {drift:.3e}, wetted area {wetted:.3e} m^2");
    assert!(wetted > 1e-18, "the drop wets the plate: {wetted:e} m^2");
    assert!(drift < 1e-3, "energy drift {drift:e}");
}

/// Largest |E - E0| / |E0| over 3 ps with 20 fs coupling steps: the
/// adhesion integral is taken once per coupling step and the bulk substeps
/// see the LJ wall through its linear model, which misses how the force
/// changes along the surface within the step. Measured 1.05e-2 (2.1e-3 at
/// 2 fs, the figure above); evaluating the integral at every substep gave
/// 3.8e-3 at 20 fs, for several times the cost.
const LONG_STEP_DRIFT: f64 = 2e-2;

/// The same drop with 20 fs coupling steps: the total holds to
/// [`LONG_STEP_DRIFT`]. (Freezing the wall force over the step instead, with
/// no linear model, drifts less here, 4.6e-3, but fails at longer steps:
/// [`long_coupling_steps_follow_short_ones`].)
#[test]
fn energy_is_conserved_over_long_coupling_steps() {
    let plan = wetting_plan(50.0, 1e-7);
    let (totals, wetted) = ledger(&plan, 150, 2e-14);
    let e0 = totals[0];
    let drift = totals.iter().map(|e| (e - e0).abs()).fold(0.0, f64::max) / e0.abs();
    println!("3 ps, 20 fs coupling steps: largest |E - E0| / |E0| = {drift:.3e}, wetted area {wetted:.3e} m^2");
    assert!(wetted > 1e-18, "the drop wets the plate: {wetted:e} m^2");
    assert!(drift < LONG_STEP_DRIFT, "energy drift {drift:e}");
}

/// Runs the viscous drop of [`wetting_plan`] against the plate for `t_end`
/// in coupling steps of `dt`: (wetted area, m², centre-of-mass height, m,
/// at the end, and the largest bulk substep taken, s).
fn fall(t_end: f64, dt: f64) -> (f64, f64, f64) {
    let mut p = LiquidParticipant::from_plan(&wetting_plan(50.0, 0.6e-3)).unwrap();
    let plate = plate();
    let mut substep: f64 = 0.0;
    for _ in 0..(t_end / dt).round() as usize {
        p.advance(dt, &plate).unwrap();
        substep = substep.max(p.observables()["substep_dt_s"]);
    }
    let o = p.observables();
    (o["wetted_area_m2"], p.solver().centre_of_mass().z, substep)
}

/// Coupling steps of 200 fs (the liquid takes three bulk substeps in each)
/// follow the 5 fs run of the drop falling onto the plate and wetting it:
/// wetted area and centre-of-mass height after 4 ps within 3 % and 1e-3
/// (measured +2.05 % and +7.1e-5; the area is +2.1 % at 40 and 100 fs too:
/// the wetting is frozen over a coupling step, and the area counts whole
/// faces). Freezing the wall force over the coupling step instead of its
/// linear model fails both: the drop bounces, wetted area -67 %, height
/// +8.3e-3 (at 100 fs: -7.4 % and +4.3e-4).
#[test]
fn long_coupling_steps_follow_short_ones() {
    let (area_ref, z_ref, _) = fall(4e-12, 5e-15);
    let (area, z, substep) = fall(4e-12, 2e-13);
    let (da, dz) = ((area - area_ref) / area_ref, (z - z_ref) / z_ref);
    println!("4 ps: wetted area {area:.4e} m^2 against {area_ref:.4e} ({da:+.2e}), centre height {z:.5e} m against {z_ref:.5e} ({dz:+.2e}); largest substep {substep:.3e} s");
    assert!(area_ref > 1e-18, "the drop wets the plate: {area_ref:e} m^2");
    assert!(substep < 1e-13, "the liquid substeps: {substep:e} s");
    assert!(da.abs() < 3e-2, "wetted area {da:e}");
    assert!(dz.abs() < 1e-3, "centre-of-mass height {dz:e}");
}

/// With viscosity the total falls, and never climbs back by more than the
/// quadrature noise of the inviscid run.
#[test]
fn energy_only_falls_with_viscosity() {
    let (totals, _) = ledger(&wetting_plan(50.0, 0.6e-3), 1000, 5e-15);
    let e0 = totals[0];
    let mut low = e0;
    let mut climb: f64 = 0.0;
    for &e in &totals {
        low = low.min(e);
        climb = climb.max(e - low);
    }
    let fall = e0 - totals[totals.len() - 1];
    println!(
        "5 ps: energy fell by {fall:.3e} J ({:.2e} of E0); largest climb {climb:.3e} J",
        fall / e0.abs()
    );
    assert!(fall > 10.0 * QUADRATURE_DRIFT * e0.abs(), "the drop dissipates: fell {fall:e} J");
    assert!(climb <= QUADRATURE_DRIFT * e0.abs(), "climbed {climb:e} J");
}

/// A 50 degree cap resting on the plate at the law's equilibrium gap a0,
/// meshed from a cube-sphere ball and read as a mesh file: the contact is
/// measured from the liquid's base (the plate lifted by a0), so the
/// observables give the cap's own angle, base radius and height. Measured
/// from the plate itself the same sphere reads 53.6 degrees, a base radius
/// 5.1 % and a height 13.9 % too large.
#[test]
fn the_contact_is_measured_from_the_liquids_base() {
    let a0 = match &plan().bodies {
        Bodies::Wetting { adhesion, .. } => interface::adhesion::WettingSwitch::new(&adhesion.law(Role::Liquid)).equilibrium_gap_m(),
        _ => unreachable!("the scene wets a plate"),
    };
    let theta = 50f64.to_radians();
    let b = 3.0e-9;
    let rc = b / theta.sin();
    let centre = Vec3::new(0.0, 0.0, a0 - rc * theta.cos());
    // Each node of the unit ball goes along its ray from a point inside the
    // cap: the upper hemisphere onto the cap's sphere (polar angle scaled to
    // the cap's theta), the lower onto the base disc at z = a0.
    let ball = fem::generators::cube_sphere(1.0, 4, 2);
    let inside = Vec3::new(0.0, 0.0, a0 + 0.3 * (rc - rc * theta.cos()));
    let nodes: Vec<Vec3> = ball
        .nodes
        .iter()
        .map(|x| {
            let s = x.norm();
            if s < 1e-12 {
                return inside;
            }
            let u = x / s;
            let phi = u.y.atan2(u.x);
            let surface = if u.z >= 0.0 {
                let psi = u.z.clamp(-1.0, 1.0).acos() * theta / std::f64::consts::FRAC_PI_2;
                centre + Vec3::new(psi.sin() * phi.cos(), psi.sin() * phi.sin(), psi.cos()) * rc
            } else {
                let beta = (-u.z).clamp(-1.0, 1.0).acos();
                Vec3::new(b * beta.sin() * phi.cos(), b * beta.sin() * phi.sin(), a0)
            };
            inside + (surface - inside) * s.min(1.0)
        })
        .collect();
    let msh = fem::gmsh::msh_ascii(&nodes, &ball.elements);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cap.msh"), msh).unwrap();
    let scene = SCENE
        .replace(
            "shape = \"sphere\"\nradius_m = 3.0e-9\ncenter_m = [0.0, 0.0, 3.32e-9]\ndivisions = [4, 2]\n",
            "shape = \"file\"\nmesh_file = \"cap.msh\"\n",
        )
        .replace("gamma_w_n_per_m = 0.0728", "target_contact_angle_deg = 50.0");
    let plan = Plan::from_toml_str(&scene, "cap-on-plate", dir.path()).unwrap();
    let o = LiquidParticipant::from_plan(&plan).unwrap().observables();
    let apex = rc - rc * theta.cos();
    println!(
        "a0 {a0:.4e} m: angle {:.6} deg, base radius {:.6e} m (cap {b:e}), apex {:.6e} m (cap {apex:.6e})",
        o["contact_angle_deg"], o["base_radius_m"], o["apex_height_m"]
    );
    // The nodes above the fit height lie on the cap's sphere: the fit is
    // exact to round-off, so a millidegree and 1e-6 hold it.
    assert!((o["contact_angle_deg"] - 50.0).abs() < 1e-3, "{}", o["contact_angle_deg"]);
    assert!((o["base_radius_m"] / b - 1.0).abs() < 1e-6, "{}", o["base_radius_m"]);
    assert!((o["apex_height_m"] / apex - 1.0).abs() < 1e-6, "{}", o["apex_height_m"]);
}

/// [`SCENE`] on elastic copper (the copper's keys of the default scene),
/// holding the adhesion integral until a node moves `fraction` of the
/// equilibrium gap (0: the integral every step).
fn held_plan(fraction: f64) -> Plan {
    let copper = "kind = \"elastic\"\nradius_m = 20.0e-9\nheight_m = 4.5e-9\ntop_z_m = 0.0\ndivisions = [18, 9, 3]\n\
                  density_kg_per_m3 = 8940.0\nyoungs_modulus_pa = 1.2e11\npoisson_ratio = 0.34";
    let scene = SCENE.replace("kind = \"rigid-plate\"\ntop_z_m = 0.0", copper).replace(
        "cutoff_m = 1.5e-9",
        &format!("cutoff_m = 1.5e-9\nrefresh_gap_fraction = {fraction}"),
    );
    Plan::from_toml_str(&scene, "drop-above-copper", Path::new(".")).unwrap()
}

/// The copper's top as its participant sends it: a flat 12 x 12 nm grid of
/// 0.5 nm faces at height `z`, every node reached by its adhesion (a
/// non-zero traction).
fn copper_top(z: f64) -> InterfaceState {
    let (n, h) = (24usize, 0.5e-9);
    let half = 0.5 * h * n as f64;
    let x: Vec<Vec3> = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| Vec3::new(-half + h * i as f64, -half + h * j as f64, z)))
        .collect();
    let id = |i: usize, j: usize| (i + (n + 1) * j) as u32;
    let faces: Vec<[u32; 4]> = (0..n * n)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]
        })
        .collect();
    let v = vec![Vec3::zeros(); x.len()];
    let mut s = InterfaceState::mesh(0.0, faces.into(), x, v);
    s.tractions = vec![Vec3::new(0.0, 0.0, -1e6); s.positions.len()];
    s
}

/// The held integral follows the copper: the drop's first steps of its fall
/// (its nodes move by less than a picometre) over a copper top that rises
/// by 1.2 pm after two steps. The held run takes its integral once, since
/// no point has moved by 1.94 pm, and its adhesion force at the last
/// step's start follows the integral's change since the first step (the
/// rise pulls 0.9 % harder on the drop) to 1e-3 of that change (1.2e-5
/// measured: over a flat copper top the plate law's expansion to second
/// order is the density's; to first order it was 0.56 % off); the
/// densities of the first integral kept as they were would miss all of
/// it. Once the copper has risen by 3 pm the integral is taken again.
#[test]
fn a_held_integral_follows_the_copper_until_it_moves_too_far() {
    let dt = 10e-15;
    let mut every = LiquidParticipant::from_plan(&held_plan(0.0)).unwrap();
    let mut held = LiquidParticipant::from_plan(&held_plan(0.01)).unwrap();
    assert!(
        !every.observables().contains_key("adhesion_integrals"),
        "the count is for held runs"
    );
    let mut first = Vec3::zeros();
    for mut top in [0.0, 0.0, 1.2e-12, 1.2e-12].map(copper_top) {
        every.advance(dt, &top).unwrap();
        // The copper reports the reaction to the liquid's integral.
        top.force = -every.state().force;
        held.advance(dt, &top).unwrap();
        if first == Vec3::zeros() {
            first = every.state().force;
        }
        println!("integral {:e} N, held {:e} N", every.state().force.z, held.state().force.z);
    }
    assert_eq!(held.observables()["adhesion_integrals"], 1.0);
    assert_eq!(held.observables()["adhesion_points_afresh"], 0.0, "a plate: every point linearised");
    let (change, off) = (
        (every.state().force - first).norm(),
        (held.state().force - every.state().force).norm(),
    );
    println!(
        "change since the first step {change:e} N of {:e} N, held off by {off:e} N",
        first.norm()
    );
    assert!(change > 0.005 * first.norm(), "the rise matters: {change:e} N");
    assert!(off < 1e-3 * change, "{off:e} N against {change:e} N");
    let mut top = copper_top(3e-12);
    every.advance(dt, &top).unwrap();
    top.force = -every.state().force;
    held.advance(dt, &top).unwrap();
    assert_eq!(held.observables()["adhesion_integrals"], 2.0);
}

/// A held integral also ends once the copper's reported adhesion force and
/// the liquid's held one drift apart: with the copper reporting the
/// reaction to the integral, but off by `drift` times the liquid's Σ|t| da
/// from its third step on (the top risen by 0.6 pm, within the distance),
/// the liquid keeps holding at 0.8 `HOLD_BALANCE_DRIFT` and takes the
/// integral again at 1.25 times it.
#[test]
fn a_held_integral_ends_when_the_two_forces_drift_apart() {
    let dt = 10e-15;
    let integrals = |drift: f64| {
        let mut every = LiquidParticipant::from_plan(&held_plan(0.0)).unwrap();
        let mut held = LiquidParticipant::from_plan(&held_plan(0.01)).unwrap();
        for (k, mut top) in [0.0, 0.0, 0.6e-12].map(copper_top).into_iter().enumerate() {
            every.advance(dt, &top).unwrap();
            top.force = -every.state().force;
            if k == 2 {
                let scale = every.observables()["adhesion_force_abs_n"];
                top.force += Vec3::z() * drift * scale;
            }
            held.advance(dt, &top).unwrap();
        }
        held.observables()["adhesion_integrals"]
    };
    assert_eq!(integrals(0.8 * HOLD_BALANCE_DRIFT), 1.0, "within the drift: held");
    assert_eq!(integrals(1.25 * HOLD_BALANCE_DRIFT), 2.0, "beyond it: the integral again");
}
