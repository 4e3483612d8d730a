//! Consistency of the discrete liquid: rigid motions, uniform dilation,
//! conservation of momentum, determinism across thread counts, the stable
//! time step against the operators' spectra, and the step guards.

use fem::generators::{box_mesh, cube_sphere, ellipsoid};
use liquid_solver::{Cause, LiquidConfig, LiquidError, LiquidSolver, TimeStepChoice, Vec3};
use nalgebra::{Rotation3, Unit};

fn water(dt: Option<f64>) -> LiquidConfig {
    let mut c = LiquidConfig::water();
    if let Some(dt_s) = dt {
        c.time_step = TimeStepChoice::Fixed { dt_s };
    }
    c
}

/// A coarse, distorted drop: ellipsoid 4.5 x 6 x 5 nm, 4^3 inner cube, 2 layers.
fn coarse_drop() -> fem::HexMesh {
    ellipsoid([4.5e-9, 6.0e-9, 5.0e-9], 4, 2)
}

fn max_norm(v: &[Vec3]) -> f64 {
    v.iter().map(|f| f.norm()).fold(0.0, f64::max)
}

#[test]
fn rigid_translation_and_rotation_give_zero_internal_force() {
    let mesh = coarse_drop();
    let mut solver = LiquidSolver::new(mesh.clone(), water(None)).unwrap();
    let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::new(0.2, -1.0, 0.4)), 0.9);
    let shift = Vec3::new(3e-9, -1e-9, 2e-9);
    let omega = Vec3::new(1e9, -2e9, 0.5e9); // rad/s
    let u = Vec3::new(10.0, -5.0, 3.0); // m/s
    let mut s = solver.checkpoint();
    s.positions_m = mesh.nodes.iter().map(|p| rot * p + shift).collect();
    s.velocities_m_per_s = s.positions_m.iter().map(|p| u + omega.cross(p)).collect();
    solver.restore(s).unwrap();
    let e = solver.evaluate().unwrap();
    // Scale of a genuine force: kappa * 1e-6 strain on a face of ~1 nm^2, and the viscous stress
    // mu |omega| on the same face. Rigid motion must stay at round-off below both.
    let pressure_scale = 2.2e9 * 1e-6 * 1e-18;
    let viscous_scale = 0.6e-3 * omega.norm() * 1e-18;
    let f = max_norm(e.internal_forces());
    assert!(
        f < 1e-6 * pressure_scale + 1e-9 * viscous_scale,
        "rigid motion internal force {f:e} N"
    );
    // The pressure stays exactly zero (J = 1 to round-off).
    let p = e.element_pressures().iter().map(|p| p.abs()).fold(0.0, f64::max);
    assert!(p < 1e-4, "pressure {p} Pa under rigid motion");
    // Capillary forces: no resultant and no moment, in any rigid placement.
    let fs = e.surface_forces();
    let sum: Vec3 = fs.iter().sum();
    let moment: Vec3 = e.positions().iter().zip(fs).map(|(x, f)| x.cross(f)).sum();
    let scale = max_norm(fs);
    assert!(sum.norm() < 1e-12 * scale, "capillary resultant {sum}");
    assert!(moment.norm() < 1e-12 * scale * 1e-8, "capillary moment {moment}");
}

#[test]
fn uniform_dilation_gives_exact_pressure() {
    let mesh = coarse_drop();
    let mut config = water(None);
    config.capillarity.gamma_gl_n_per_m = 0.0;
    let mut solver = LiquidSolver::new(mesh.clone(), config).unwrap();
    for scale in [0.99f64, 1.003, 1.05] {
        let mut s = solver.checkpoint();
        s.positions_m = mesh.nodes.iter().map(|p| p * scale).collect();
        s.velocities_m_per_s = vec![Vec3::zeros(); mesh.nodes.len()];
        solver.restore(s).unwrap();
        let ev = solver.evaluate().unwrap();
        let want = -2.2e9 * (scale.powi(3)).ln();
        for (e, (p, j)) in ev.element_pressures().iter().zip(ev.element_j()).enumerate() {
            assert!((j - scale.powi(3)).abs() < 1e-14, "element {e}: J = {j}");
            assert!((p - want).abs() <= 1e-12 * want.abs() + 1e-4, "element {e}: p = {p}, want {want}");
        }
        // A uniform pressure in a free body: interior nodes are in equilibrium,
        // the boundary nodes carry p times their area vectors.
        let surface: std::collections::BTreeSet<usize> = ev.surface_faces().iter().flat_map(|q| q.nodes).collect();
        let interior_max = (0..mesh.nodes.len())
            .filter(|n| !surface.contains(n))
            .map(|n| ev.internal_forces()[n].norm())
            .fold(0.0, f64::max);
        let boundary_max = surface.iter().map(|&n| ev.internal_forces()[n].norm()).fold(0.0, f64::max);
        assert!(
            interior_max < 1e-10 * boundary_max,
            "interior {interior_max:e} vs boundary {boundary_max:e}"
        );
    }
}

#[test]
fn free_drop_conserves_linear_and_angular_momentum() {
    let mesh = coarse_drop();
    let mut config = water(None);
    config.initial_velocity_m_per_s = Vec3::new(3.0, -2.0, 1.0);
    let mut solver = LiquidSolver::new(mesh, config).unwrap();
    // Add a spin and a non-rigid stir so every force is active.
    let mut s = solver.checkpoint();
    for (x, v) in s.positions_m.iter().zip(s.velocities_m_per_s.iter_mut()) {
        *v += Vec3::new(0.0, 0.0, 2e9).cross(x) + Vec3::new(x.y * x.z, x.x * x.x, -x.y * x.x) * 1e17;
    }
    solver.restore(s).unwrap();
    let p0 = solver.linear_momentum();
    let l0 = solver.angular_momentum();
    let mass = solver.total_mass_kg();
    let (c0, k0) = (solver.centre_of_mass(), solver.kinetic_energy_j());
    let vmax = solver.velocities().iter().map(|v| v.norm()).fold(0.0, f64::max);
    for _ in 0..300 {
        solver.step().unwrap();
    }
    let dp = (solver.linear_momentum() - p0).norm();
    let dl = (solver.angular_momentum() - l0).norm();
    // Round-off: relative 1e-12 of the momentum scales M v and M v R.
    let r = 6e-9 + 300.0 * solver.dt() * vmax;
    assert!(dp < 1e-12 * mass * vmax, "linear momentum drift {dp:e} against {:e}", mass * vmax);
    assert!(
        dl < 1e-12 * mass * vmax * r,
        "angular momentum drift {dl:e} against {:e}",
        mass * vmax * r
    );
    // The centre of mass drifts at p0 / M, to round-off.
    let drift = p0 * (solver.time_s() / mass);
    let dc = (solver.centre_of_mass() - c0 - drift).norm();
    assert!(
        dc < 1e-12 * drift.norm(),
        "centre of mass off its drift by {dc:e} m of {:e} m",
        drift.norm()
    );
    // The forces did work: the kinetic energy about the centre of mass went
    // from 1.23e-20 J to 2.67e-20 J when measured (x 2.17, the ellipsoid
    // pulled toward a sphere while viscosity damps the stir); bar: within a
    // third of that ratio. Without forces it would stay 1.
    let k_drift = 0.5 * p0.norm_squared() / mass;
    let ratio = (solver.kinetic_energy_j() - k_drift) / (k0 - k_drift);
    assert!(
        (ratio - 2.17).abs() < 0.72,
        "kinetic energy about the centre of mass x {ratio} (bar: 2.17 +- 0.72)"
    );
}

#[test]
fn changing_the_step_keeps_momentum_and_matches_a_fixed_step() {
    // A coupler may change dt between steps: the variable-step kick must keep
    // the conservation laws, and alternating steps must track a fixed one.
    let mut config = water(None);
    config.initial_velocity_m_per_s = Vec3::new(0.0, 4.0, 0.0);
    let mut varying = LiquidSolver::new(coarse_drop(), config.clone()).unwrap();
    let dt = varying.dt();
    let p0 = varying.linear_momentum();
    let l0 = varying.angular_momentum();
    for i in 0..200 {
        varying.set_dt(if i % 2 == 0 { 0.6 * dt } else { 1.4 * dt });
        varying.step().unwrap();
    }
    let m = varying.total_mass_kg();
    assert!((varying.linear_momentum() - p0).norm() < 1e-12 * m * 4.0);
    assert!((varying.angular_momentum() - l0).norm() < 1e-12 * m * 4.0 * 1e-8);
    let mut fixed = LiquidSolver::new(coarse_drop(), config).unwrap();
    for _ in 0..200 {
        fixed.step().unwrap();
    }
    assert!((varying.time_s() - fixed.time_s()).abs() < 1e-9 * fixed.time_s());
    let dx = varying
        .positions()
        .iter()
        .zip(fixed.positions())
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(dx < 1e-3 * 5e-9, "alternating and fixed steps differ by {dx:e} m");
}

#[test]
fn energy_is_conserved_without_viscosity() {
    let mut config = water(None);
    config.material.viscosity_pa_s = 0.0;
    let mut solver = LiquidSolver::new(coarse_drop(), config).unwrap();
    let d0 = liquid_solver::diagnostics::diagnostics(&mut solver).unwrap();
    // The drop starts at rest: all its kinetic energy is released stored and
    // surface energy. Measure the error against that exchanged energy, not
    // against the total, which is mostly the surface energy that stays put.
    let (mut worst, mut exchanged): (f64, f64) = (0.0, 0.0);
    // Without viscosity nothing damps the liquid's shear-free mesh modes and a
    // Lagrangian mesh eventually tangles; 300 steps stay well clear of that.
    for _ in 0..15 {
        for _ in 0..20 {
            solver.step().unwrap();
        }
        let d = liquid_solver::diagnostics::diagnostics(&mut solver).unwrap();
        worst = worst.max((d.total_energy_j() - d0.total_energy_j()).abs());
        exchanged = exchanged
            .max(d.kinetic_energy_j)
            .max((d.surface_energy_j - d0.surface_energy_j).abs());
    }
    let rel = worst / exchanged;
    println!(
        "energy error {worst:e} J of {exchanged:e} J exchanged ({rel:e}); total {:e} J",
        d0.total_energy_j()
    );
    // Central differences conserve a shadow energy: the error stays bounded at
    // O(dt^2), 3.43e-3 of the exchanged energy when measured; bar: that plus a
    // third. A capillary force 2 % off the gradient of the surface energy
    // makes it 1.9e-2.
    assert!(
        rel < 4.6e-3,
        "energy error {worst:e} J of {exchanged:e} J exchanged: {rel:e} (bar: 4.6e-3)"
    );
}

/// Runs `steps` steps of a perturbed drop in a pool of `threads` threads and
/// returns the bit patterns of the final positions and velocities.
fn run_in_pool(threads: usize, steps: usize) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut solver = LiquidSolver::new(ellipsoid([5e-9, 7.5e-9, 5e-9], 6, 3), water(None)).unwrap();
        solver
            .set_external_forces(&vec![Vec3::new(1e-12, 0.0, -2e-12); solver.positions().len()])
            .unwrap();
        for _ in 0..steps {
            solver.step().unwrap();
        }
        solver
            .positions()
            .iter()
            .chain(solver.velocities())
            .flat_map(|v| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
            .collect()
    })
}

#[test]
fn results_are_bitwise_identical_for_one_and_two_threads() {
    let one = run_in_pool(1, 60);
    let two = run_in_pool(2, 60);
    assert_eq!(one.len(), two.len());
    let differing = one.iter().zip(&two).filter(|(a, b)| a != b).count();
    assert_eq!(differing, 0, "{differing} of {} values differ between 1 and 2 threads", one.len());
    // And across repeated runs.
    assert_eq!(one, run_in_pool(2, 60));
}

#[test]
fn checkpoint_and_restore_repeat_a_step_exactly() {
    let mut solver = LiquidSolver::new(coarse_drop(), water(None)).unwrap();
    for _ in 0..10 {
        solver.step().unwrap();
    }
    let saved = solver.checkpoint();
    for _ in 0..5 {
        solver.step().unwrap();
    }
    let first = solver.checkpoint();
    solver.restore(saved).unwrap();
    for _ in 0..5 {
        solver.step().unwrap();
    }
    assert_eq!(first, solver.checkpoint());
}

#[test]
fn surface_tractions_lump_to_their_resultant() {
    let mut solver = LiquidSolver::new(coarse_drop(), water(None)).unwrap();
    let pts = solver.surface_points();
    // A uniform pressure load t = -p n integrates to zero net force on a closed surface,
    // and a uniform shear t = t0 to t0 times the area.
    let t0 = Vec3::new(1e5, 0.0, 0.0);
    solver.add_surface_tractions(&vec![t0; pts.len()]).unwrap();
    let total: Vec3 = solver.external_forces().iter().sum();
    let area: f64 = pts.iter().map(|p| p.da).sum();
    assert!((total - t0 * area).norm() < 1e-12 * t0.norm() * area);
    solver.clear_external_forces();
    let pressure: Vec<Vec3> = pts.iter().map(|p| -p.n * 1e6).collect();
    solver.add_surface_tractions(&pressure).unwrap();
    let total: Vec3 = solver.external_forces().iter().sum();
    assert!(total.norm() < 1e-9 * 1e6 * area, "{total}");
    assert!(solver.add_surface_tractions(&[t0]).is_err());
}

/// Largest eigenvalue of `M^-1 A` by power iteration, where `apply(u)` returns `A u`.
fn spectral_radius(mass: &[f64], mut apply: impl FnMut(&[Vec3]) -> Vec<Vec3>, iterations: usize) -> f64 {
    let n = mass.len();
    let mut u: Vec<Vec3> = (0..n)
        .map(|i| {
            Vec3::new(
                ((i * 7919) % 13) as f64 - 6.0,
                ((i * 104_729) % 17) as f64 - 8.0,
                ((i * 31) % 11) as f64 - 5.0,
            )
        })
        .collect();
    let mut lambda = 0.0;
    for _ in 0..iterations {
        let au = apply(&u);
        let w: Vec<Vec3> = au.iter().zip(mass).map(|(a, m)| a / *m).collect();
        let nu = u.iter().map(|x| x.norm_squared()).sum::<f64>().sqrt();
        let nw = w.iter().map(|x| x.norm_squared()).sum::<f64>().sqrt();
        lambda = nw / nu;
        u = w.iter().map(|x| x / nw).collect();
    }
    lambda
}

/// Spectral radii of the viscous operator (damping rate, 1/s) and of the
/// volumetric stiffness (frequency, rad/s) at the reference configuration.
fn spectra(mesh: &fem::HexMesh) -> (f64, f64, liquid_solver::StableTimeStep) {
    let mut config = water(None);
    config.capillarity.gamma_gl_n_per_m = 0.0;
    let mut viscous = LiquidSolver::new(mesh.clone(), config.clone()).unwrap();
    let stable = viscous.stable_time_step();
    let mass = viscous.masses().to_vec();
    let lambda = spectral_radius(
        &mass,
        |u| {
            let mut s = viscous.checkpoint();
            s.velocities_m_per_s = u.to_vec();
            viscous.restore(s).unwrap();
            viscous.evaluate().unwrap().internal_forces().iter().map(|f| -f).collect()
        },
        200,
    );
    config.material.viscosity_pa_s = 0.0;
    let mut elastic = LiquidSolver::new(mesh.clone(), config).unwrap();
    let x0 = mesh.nodes.clone();
    let omega2 = spectral_radius(
        &mass,
        |u| {
            let norm = u.iter().map(|x| x.norm_squared()).sum::<f64>().sqrt();
            let eps = 1e-16 / norm;
            let mut s = elastic.checkpoint();
            s.positions_m = x0.iter().zip(u).map(|(x, d)| x + d * eps).collect();
            elastic.restore(s).unwrap();
            elastic.evaluate().unwrap().internal_forces().iter().map(|f| -f / eps).collect()
        },
        200,
    );
    (lambda, omega2.sqrt(), stable)
}

#[test]
fn stable_step_bounds_the_spectrum() {
    // The estimate must not exceed the true bounds 2/lambda and 2/omega (it is
    // conservative), and should not be wastefully small.
    for (name, mesh, slack) in [
        ("uniform box", box_mesh(3e-9, 3e-9, 3e-9, 6, 6, 6), 1.2),
        ("coarse drop", coarse_drop(), 1.8),
        ("cube-sphere", cube_sphere(5e-9, 6, 3), 1.8),
        (
            "paper ellipsoid, mesh 1",
            fem::generators::DropletMesh::Mesh1.ellipsoid([5e-9, 7.5e-9, 5e-9]),
            1.8,
        ),
    ] {
        let (lambda, omega, st) = spectra(&mesh);
        let (true_visc, true_wave) = (2.0 / lambda, 2.0 / omega);
        assert!(
            st.viscous_s <= true_visc,
            "{name}: viscous estimate {:e} above the true bound {true_visc:e}",
            st.viscous_s
        );
        assert!(
            st.wave_s <= true_wave,
            "{name}: wave estimate {:e} above the true bound {true_wave:e}",
            st.wave_s
        );
        assert!(
            st.viscous_s * slack > true_visc,
            "{name}: viscous estimate {:e} far below {true_visc:e}",
            st.viscous_s
        );
        assert!(
            st.wave_s * slack > true_wave,
            "{name}: wave estimate {:e} far below {true_wave:e}",
            st.wave_s
        );
    }
}

#[test]
fn auto_step_is_stable_and_a_far_too_large_step_is_caught() {
    let mut solver = LiquidSolver::new(coarse_drop(), water(None)).unwrap();
    let dt = solver.dt();
    assert!(dt > 0.0 && dt <= 0.5 * solver.stable_time_step().dt_s * (1.0 + 1e-12));
    for _ in 0..400 {
        solver.step().unwrap();
    }
    // Five times the stable step must be caught by a guard, naming the step,
    // a node or element, its position and the stable dt.
    let stable = solver.stable_time_step().dt_s;
    let mut solver = LiquidSolver::new(coarse_drop(), water(Some(5.0 * stable))).unwrap();
    let err = (0..2000)
        .find_map(|_| solver.step().err())
        .expect("the guards stop an unstable run");
    let LiquidError::Unstable(inst) = &err else {
        panic!("unexpected error {err}")
    };
    assert!(inst.element.is_some() || inst.node.is_some());
    assert!(inst.stable_dt_s > 0.0 && (inst.dt_s - 5.0 * stable).abs() < 1e-9 * stable);
    let msg = err.to_string();
    assert!(msg.contains("step ") && msg.contains("stable dt") && msg.contains(" m;"), "{msg}");
}

#[test]
fn inverted_element_is_named() {
    let mesh = coarse_drop();
    let mut solver = LiquidSolver::new(mesh.clone(), water(None)).unwrap();
    // Push one node of element 0 through the opposite face.
    let conn = mesh.elements[0];
    let mut s = solver.checkpoint();
    s.positions_m[conn[0]] = mesh.nodes[conn[6]] * 1.5 - mesh.nodes[conn[0]] * 0.5;
    solver.restore(s).unwrap();
    let err = solver.step().unwrap_err();
    let LiquidError::Unstable(inst) = &err else { panic!("{err}") };
    assert!(matches!(inst.cause, Cause::Inverted { .. }), "{err}");
    assert!(mesh.elements[inst.element.unwrap()].contains(&conn[0]), "{err}");
    assert!(err.to_string().contains("inverted element"), "{err}");
}

#[test]
fn non_finite_external_force_is_caught() {
    let mut solver = LiquidSolver::new(coarse_drop(), water(None)).unwrap();
    solver.external_forces_mut()[7] = Vec3::new(f64::NAN, 0.0, 0.0);
    let err = solver.step().unwrap_err();
    let LiquidError::Unstable(inst) = &err else { panic!("{err}") };
    assert_eq!(inst.node, Some(7));
    assert!(err.to_string().contains("non-finite external force"), "{err}");
}
