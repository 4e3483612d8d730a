//! The liquid as a coupling participant, built from a scene as the coupler
//! builds it: a small drop just above a rigid plate. The adhesion force it
//! reports is the force it applies (the change of its momentum over a
//! step), the interface it describes is its surface, and a checkpoint
//! repeats steps bitwise.

use interface::adhesion::plate_stress_zz_truncated;
use interface::exchange::{Geometry, InterfaceState, Role};
use interface::participant::Participant;
use interface::scene::{Bodies, Plan};
use liquid_solver::participant::LiquidParticipant;
use liquid_solver::Vec3;
use std::path::Path;

/// A 3 nm water drop (cube-sphere (4, 2)) whose lowest node is about 0.25 nm
/// above a rigid copper plate at z = 0, inside the adhesion range (the
/// faceted mesh is scaled out by 2.3 % to hold its nominal volume).
const SCENE: &str = r#"
name = "drop-above-plate"
[liquid]
shape = "sphere"
radius_m = 3.0e-9
center_m = [0.0, 0.0, 3.32e-9]
divisions = [4, 2]
density_kg_per_m3 = 1000.0
viscosity_pa_s = 0.6e-3
bulk_modulus_pa = 2.2e9
[substrate]
kind = "rigid-plate"
top_z_m = 0.0
[adhesion]
sigma_m = 3.05e-10
epsilon_j = 8.4725e-21
beta_liquid_per_m3 = 3.33e28
beta_solid_per_m3 = 8.47e28
cutoff_m = 1.5e-9
[capillarity]
gamma_gl_n_per_m = 0.0728
target_contact_angle_deg = 50.0
[coupling]
scheme = "serial-explicit"
[time]
dt_s = 5.0e-15
end_time_s = 1.0e-12
"#;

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
    for step in 0..40 {
        // The plate's closed form (2.18) at the surface Gauss points before
        // the step, computed here: t = sigma_zz(z) (e_z . n) e_z.
        let want: Vec3 = p
            .solver()
            .surface_points()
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
    assert_eq!(p.observables()["adhesion_force_z_n"], f.z);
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
