//! Rigid plate and sphere (closed forms at arbitrary points, reaction,
//! prescribed path), the elastic substrate's adhesion from a partner mesh,
//! and one interface over every kind.

use interface::adhesion::{plate_normal_traction_truncated, sphere_stress_truncated, LjParams};
use interface::exchange::{Geometry, InterfaceState};
use interface::participant::Participant;
use interface::scene::Plan;
use solid_solver::participant::SolidParticipant;
use solid_solver::{SolidConfig, Substrate, SurfacePoint, Vec3};
use std::path::Path;
use std::sync::Arc;

const NM: f64 = 1e-9;

fn law_liquid_on_solid() -> LjParams {
    LjParams::WATER_COPPER
}

/// A flat square quad grid at height z, normals pointing down (-z), as a
/// liquid's bottom surface: (positions, faces).
fn flat_partner(half: f64, n: usize, z: f64) -> (Vec<Vec3>, Vec<[u32; 4]>) {
    let mut pos = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            pos.push(Vec3::new(
                -half + 2.0 * half * i as f64 / n as f64,
                -half + 2.0 * half * j as f64 / n as f64,
                z,
            ));
        }
    }
    let id = |i: usize, j: usize| (i + (n + 1) * j) as u32;
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            // Clockwise seen from above: outward normal -z.
            faces.push([id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    (pos, faces)
}

#[test]
fn rigid_plate_gives_the_closed_form_at_arbitrary_points_and_the_reaction() {
    let law = law_liquid_on_solid();
    let mut plate = Substrate::build(&solid_solver::SubstrateConfig::RigidPlate { top_z_m: 0.5 * NM }).unwrap();
    // Arbitrary points above the plate with arbitrary unit normals.
    let pts: Vec<SurfacePoint> = (0..50)
        .map(|k| {
            let k = k as f64;
            let x = Vec3::new(
                (k * 0.37).sin() * 7.0 * NM,
                (k * 0.91).cos() * 5.0 * NM,
                0.5 * NM + 0.18 * NM + 0.02 * k * NM,
            );
            let n = Vec3::new((k * 1.3).sin(), (k * 0.7).cos(), -1.0 - 0.1 * k).normalize();
            SurfacePoint {
                x,
                n,
                da: 1e-20 * (1.0 + k),
            }
        })
        .collect();
    let t = plate.closed_form_tractions(&law, &pts).unwrap();
    let mut want_r = Vec3::zeros();
    for (ti, p) in t.iter().zip(&pts) {
        // sigma = sigma_zz e_z e_z (2.18), with sigma_zz = -(normal traction)
        // of the plate law; the traction is -u n = tr(sigma) n = sigma_zz n.
        let a = p.x.z - 0.5 * NM;
        let szz = -plate_normal_traction_truncated(&law, a);
        let want = p.n * szz;
        assert!((ti - want).norm() <= 1e-12 * want.norm().max(1.0), "{ti:?} vs {want:?}");
        want_r -= ti * p.da;
    }
    assert_eq!(plate.reaction_force(), want_r);
    // A flat liquid bottom at the equilibrium-ish gap: the reaction on the
    // plate is the pressure times the area, along -n.
    let (pos, faces) = flat_partner(5.0 * NM, 10, 0.5 * NM + 0.25 * NM);
    let r = plate.adhesion_from_partner(&law, &pos, &faces, None).unwrap().force;
    let p = plate_normal_traction_truncated(&law, 0.25 * NM);
    let want = -p * 100.0 * NM * NM;
    assert!(
        (r.z - want).abs() < 1e-12 * want.abs() && r.x.abs() < 1e-12 * want.abs(),
        "{r:?} vs {want:e}"
    );
}

#[test]
fn rigid_sphere_follows_its_path_and_gives_the_closed_form() {
    let law = law_liquid_on_solid();
    let plan = Plan::from_file(&scenes().join("capillary-tip.toml")).unwrap();
    let cfg = SolidConfig::from_plan(&plan).unwrap();
    let mut s = Substrate::build(&cfg.substrate).unwrap();
    assert_eq!(s.kind(), "rigid-sphere");
    let Substrate::RigidSphere(sphere, _) = &s else { unreachable!() };
    let (r, c0) = (sphere.radius_m, sphere.centre());
    // 0.0125 ns into the push: 2.5 nm down, moving down at 200 m/s.
    for _ in 0..125 {
        s.advance(1e-13).unwrap();
    }
    let mut state = InterfaceState::none();
    s.write_state(&mut state);
    assert_eq!(state.geometry, Geometry::Sphere);
    assert_eq!(state.rigid.radius, r);
    let c = state.rigid.point;
    assert!((c.z - (c0.z - 2.5 * NM)).abs() < 1e-18, "{c:?}");
    assert!((state.rigid.velocity.z + 200.0).abs() < 1e-9);
    // Closed form at arbitrary points outside the sphere.
    let pts: Vec<SurfacePoint> = (0..40)
        .map(|k| {
            let k = k as f64;
            let dir = Vec3::new((k * 0.7).sin(), (k * 1.1).cos(), -(0.5 + 0.3 * (k * 0.3).sin())).normalize();
            let x = c + dir * (r + 0.2 * NM + 0.03 * k * NM);
            SurfacePoint {
                x,
                n: Vec3::new(0.1, -0.2, 1.0).normalize(),
                da: 1e-20,
            }
        })
        .collect();
    let t = s.closed_form_tractions(&law, &pts).unwrap();
    for (ti, p) in t.iter().zip(&pts) {
        let a = (p.x - c).norm();
        let [xx, zz] = sphere_stress_truncated(&law, a, r);
        // sigma = xx (I - e e) + zz e e; t = tr(sigma) n = (2 xx + zz) n.
        let want = p.n * (2.0 * xx + zz);
        assert!((ti - want).norm() <= 1e-12 * want.norm().max(1e-30), "{ti:?} vs {want:?}");
    }
    // Pulled back and held after 0.05 ns.
    for _ in 0..500 {
        s.advance(1e-13).unwrap();
    }
    s.write_state(&mut state);
    assert!((state.rigid.point.z - c0.z).abs() < 1e-18 && state.rigid.velocity == Vec3::zeros());
}

#[test]
fn elastic_substrate_feels_the_partner_mesh_like_a_plate() {
    // The partner is a flat liquid bottom 0.3 nm above the paper substrate,
    // wider than it; away from the rims the mesh traction equals the plate
    // closed form with k = solid, l = liquid.
    let mut law = law_liquid_on_solid();
    std::mem::swap(&mut law.beta_k_per_m3, &mut law.beta_l_per_m3);
    let plan = Plan::from_file(&scenes().join("droplet-spreading.toml")).unwrap();
    let cfg = SolidConfig::from_plan(&plan).unwrap();
    let mut s = Substrate::build(&cfg.substrate).unwrap();
    let gap = 0.3 * NM;
    let (pos, faces) = flat_partner(25.0 * NM, 60, gap);
    let a = s.adhesion_from_partner(&law, &pos, &faces, None).unwrap();
    let (t, force) = (a.tractions, a.force);
    let mut worst: f64 = 0.0;
    for (ti, p) in t.iter().zip(&a.points) {
        // The top has settled under its surface stress: the gap is measured
        // from where the point is.
        let want = plate_normal_traction_truncated(&law, gap - p.x.z);
        if p.x.xy().norm() < 15.0 * NM {
            // The traction on the solid's top is -u n with u = p_n, the plate
            // law's energy density: repulsive or attractive as its sign says.
            worst = worst.max((ti + p.n * want).norm() / want.abs());
        }
    }
    println!("mesh vs plate traction on the substrate: worst relative deviation {worst:.2e}; total force {force:?}");
    assert!(worst < 1e-6, "{worst:e}");
    // The tractions are applied: the total external force equals the reported force.
    let f = s.as_elastic().unwrap().total_external_force();
    assert!((f - force).norm() < 1e-9 * force.norm());
}

fn scenes() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

/// Each kind behind the participant interface, against the same flat liquid
/// bottom 0.3 nm above the substrate's top: the geometry it describes, the
/// adhesion force it reports against the plate law's (exact for the rigid
/// plate; within 0.6 % for the elastic cylinder, measured 0.44 %: its top has
/// settled by picometres under its surface stress, which the gap stiffness
/// feels, and the partner's rim lies inside it), and a checkpoint that
/// repeats a step bitwise.
#[test]
fn every_kind_behind_one_interface() {
    let gap = 0.3 * NM;
    let (pos, faces) = flat_partner(4.0 * NM, 8, gap);
    let area: f64 = fem::surface::gauss_points(&pos, &faces).iter().map(|p| p.da).sum();
    assert!((area / (64.0 * NM * NM) - 1.0).abs() < 1e-12);
    let partner = InterfaceState::mesh(0.0, Arc::from(faces), pos.clone(), vec![Vec3::zeros(); pos.len()]);
    // The plate law's pull on the liquid bottom: p(a) A along +z (p < 0 here: attraction).
    let liquid_law = LjParams::WATER_COPPER.with_cutoff(1.5 * NM);
    let pull = plate_normal_traction_truncated(&liquid_law, gap) * area;
    assert!(pull < 0.0);
    let spreading = std::fs::read_to_string(scenes().join("droplet-spreading.toml")).unwrap();
    let plate = spreading.replace("kind = \"elastic\"", "kind = \"rigid-plate\"");
    let tip = std::fs::read_to_string(scenes().join("capillary-tip.toml")).unwrap();
    for (text, geometry, tolerance) in [
        (&spreading, Geometry::Mesh, 6e-3),
        (&plate, Geometry::Plate, 1e-12),
        (&tip, Geometry::Sphere, 1e-12),
    ] {
        let plan = Plan::from_toml_str(text, "test", &scenes()).unwrap();
        let mut p = SolidParticipant::from_plan(&plan).unwrap();
        let d = p.describe();
        assert_eq!(d.geometry, geometry);
        assert_eq!(p.state().geometry, geometry);
        if geometry == Geometry::Mesh {
            // The copper top: 19 x 19 inner nodes plus 4 x 18 x 9 O-grid nodes,
            // at z = 0 up to the static settling under its surface stress.
            assert_eq!(d.node_count, 361 + 648);
            let settle = p.state().positions.iter().map(|x| x.z.abs()).fold(0.0, f64::max);
            println!("top surface settled by at most {settle:.3e} m");
            assert!(settle > 0.0 && settle < 3e-11, "{settle:e}");
        }
        p.save_checkpoint();
        let before = p.state().clone();
        let dt = 1e-15;
        p.advance(dt, &partner).unwrap();
        let after = p.state().clone();
        let f = after.force;
        if let Some(e) = p.substrate().as_elastic() {
            // What the participant reports is what it applied to the substrate
            // at the step's start: the adhesion force and the reaction of the
            // liquid's wetting energy; since then the adhesion's linear model
            // has followed the copper's motion over the step.
            let o = p.observables();
            let w = Vec3::new(o["wetting_force_x_n"], o["wetting_force_y_n"], o["wetting_force_z_n"]);
            let mut springs = vec![Vec3::zeros(); e.wall().springs().len()];
            e.wall().spring_forces_into(e.positions(), &mut springs);
            let moved: Vec3 = springs.iter().sum();
            let applied = e.total_external_force();
            assert!(w.z != 0.0, "the spreading scene wets: {w:?}");
            assert!(moved != Vec3::zeros(), "the model follows the step's motion");
            assert!(
                (applied + moved - f - w).norm() <= 1e-12 * f.norm(),
                "applied {applied:?} + springs {moved:?}, reported {f:?} + {w:?}"
            );
        }
        if geometry == Geometry::Sphere {
            // The tip, 2 nm above the film, does not reach the partner; its
            // support plate under the film pulls as the rigid plate does.
            let o = p.observables();
            assert_eq!(o["sphere_adhesion_force_z_n"], 0.0);
            assert_eq!(o["support_adhesion_force_z_n"], f.z);
        }
        {
            // The substrate is pulled up by what pulls the liquid down.
            println!("{geometry:?}: relative force error {:.2e}", (f.z + pull).abs() / pull.abs());
            assert!(
                (f.z + pull).abs() <= tolerance * pull.abs(),
                "{geometry:?}: force {f:?} vs {:e}",
                -pull
            );
            assert!(f.xy().norm() <= 1e-3 * pull.abs(), "{f:?}");
        }
        p.restore_checkpoint();
        assert!(p.state().bitwise_eq(&before));
        p.advance(dt, &partner).unwrap();
        assert!(p.state().bitwise_eq(&after), "{geometry:?}: repeated step differs");
    }
}

/// Within its step the elastic substrate feels the adhesion change as its
/// own surface moves, through the gap stiffness's linear model
/// (`interface::adhesion::LinearWall`): a flat liquid bottom at about the
/// equilibrium gap, the whole copper raised by 1 pm towards it, and the
/// force the substrate then applies against the adhesion recomputed at the
/// raised copper. The model follows it to 6.3e-3 of the change (bar 2e-2:
/// the recomputed force carries the adaptive rule's own error, whose
/// refinement moves with the copper: at a quarter of the move the same
/// comparison reads 2e-2); holding the force fixed, as
/// before the model, misses all of it, and a stiffness wrong by a factor
/// of two misses half.
#[test]
fn the_elastic_substrate_feels_the_gap_stiffness_of_its_own_motion() {
    let mut law = law_liquid_on_solid();
    std::mem::swap(&mut law.beta_k_per_m3, &mut law.beta_l_per_m3);
    let law = law.with_cutoff(1.5 * NM);
    let plan = Plan::from_file(&scenes().join("droplet-spreading.toml")).unwrap();
    let cfg = SolidConfig::from_plan(&plan).unwrap();
    let mut s = Substrate::build(&cfg.substrate).unwrap();
    let gap = 0.2 * NM;
    let (pos, faces) = flat_partner(12.0 * NM, 40, gap);
    s.adhesion_from_partner(&law, &pos, &faces, None).unwrap();
    let e = s.as_elastic_mut().unwrap();
    let before = e.total_external_force();
    assert!(e.wall_stable_dt_s().is_finite(), "the nodes under the liquid have springs");
    let raised: Vec<Vec3> = e.positions().iter().map(|x| x + Vec3::z() * 1e-12).collect();
    let v = e.velocities().to_vec();
    e.set_initial(&raised, &v).unwrap();
    let modelled = e.total_external_force() - before;
    let exact = s.adhesion_from_partner(&law, &pos, &faces, None).unwrap().force - before;
    let error = (modelled - exact).norm() / exact.norm();
    println!("force change for a 1 pm rise: modelled {modelled:?}, recomputed {exact:?}: {error:.2e}");
    assert!(exact.z < 0.0, "closing the gap pushes the copper down: {exact:?}");
    assert!(error < 2e-2, "{error:e}");
}
