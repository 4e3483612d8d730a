//! Patch test, objectivity, Hooke's law, stable time step.

use fem::generators::box_mesh;
use fem::HexMesh;
use solid_solver::statics::{solve_static, StaticOptions};
use solid_solver::{ElasticConfig, ElasticSubstrate, Mat3, SurfaceParams, SvkMaterial, Vec3};

const NM: f64 = 1e-9;

fn free_config() -> ElasticConfig {
    let mut c = ElasticConfig::new(SvkMaterial::copper(), SurfaceParams::default());
    c.fixed_node_sets.clear();
    c.interface_face_set = "zmax".into();
    c.membrane_face_sets = vec!["zmax".into()];
    c
}

/// A box with its interior nodes moved pseudo-randomly (a distorted mesh).
fn distorted_box() -> HexMesh {
    let mut m = box_mesh(3.0 * NM, 3.0 * NM, 3.0 * NM, 3, 3, 3);
    let boundary: std::collections::BTreeSet<usize> = m.node_sets.values().flatten().copied().collect();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 33) as f64 / (1u64 << 31) as f64) - 0.5
    };
    for i in 0..m.n_nodes() {
        if !boundary.contains(&i) {
            m.nodes[i] += Vec3::new(rnd(), rnd(), rnd()) * 0.5 * NM;
        }
    }
    m
}

#[test]
fn patch_test_uniform_strain_is_exact() {
    let mesh = distorted_box();
    let interior: Vec<usize> = {
        let b: std::collections::BTreeSet<usize> = mesh.node_sets.values().flatten().copied().collect();
        (0..mesh.n_nodes()).filter(|i| !b.contains(i)).collect()
    };
    let mut s = ElasticSubstrate::new(mesh.clone(), free_config()).unwrap();
    let f = Mat3::new(1.01, 0.003, -0.002, 0.004, 0.995, 0.001, -0.003, 0.002, 1.007);
    let x: Vec<Vec3> = mesh.nodes.iter().map(|p| f * p).collect();
    s.set_initial(&x, &vec![Vec3::zeros(); x.len()]).unwrap();
    let fi = s.internal_forces_now();
    let scale = fi.iter().map(|v| v.norm()).fold(0.0, f64::max);
    for &i in &interior {
        assert!(fi[i].norm() < 1e-12 * scale, "interior node {i}: {:?} (scale {scale:e})", fi[i]);
    }
    // The energy is the exact W(E) V.
    let mat = SvkMaterial::copper();
    let e = (f.transpose() * f - Mat3::identity()) * 0.5;
    let want = mat.energy_density(&e) * 27.0 * NM.powi(3);
    let got = s.energies().strain_j;
    assert!((got - want).abs() < 1e-12 * want, "{got:e} vs {want:e}");
    // Boundary forces equal the traction P N integrated: total force on the
    // x = max face is P e_x * area.
    let p = f * mat.pk2(&e);
    let xmax = &mesh.node_sets["xmax"];
    let total: Vec3 = xmax.iter().map(|&i| fi[i]).sum();
    // Internal force = -(traction needed): the body pulls the face back.
    let want = -(p * Vec3::x()) * 9.0 * NM * NM;
    // Edge nodes also carry shares of the y and z faces' tractions; those of
    // opposite faces cancel, so the face total is exact.
    assert!((total - want).norm() < 1e-10 * want.norm(), "{total:?} vs {want:?}");
}

#[test]
fn large_rigid_rotation_gives_zero_stress() {
    let mesh = distorted_box();
    let mut s = ElasticSubstrate::new(mesh.clone(), free_config()).unwrap();
    let r = nalgebra::Rotation3::from_euler_angles(1.2, -0.7, 2.5).into_inner();
    let x: Vec<Vec3> = mesh.nodes.iter().map(|p| r * p + Vec3::new(1.0, 2.0, 3.0) * NM).collect();
    s.set_initial(&x, &vec![Vec3::zeros(); x.len()]).unwrap();
    let fmax = s.internal_forces_now().iter().map(|v| v.norm()).fold(0.0, f64::max);
    // Scale: the force of a 1e-3 strain on an element face.
    let scale = 1.2e11 * 1e-3 * NM * NM;
    assert!(fmax < 1e-9 * scale, "max force {fmax:e} N after a rigid rotation");
    assert!(s.energies().strain_j.abs() < 1e-25, "{:e}", s.energies().strain_j);
    // A rotated deformed state has the same energy and rotated forces.
    let f = Mat3::new(1.02, 0.01, 0.0, 0.0, 0.99, 0.0, 0.0, 0.0, 1.0);
    let x1: Vec<Vec3> = mesh.nodes.iter().map(|p| f * p).collect();
    let x2: Vec<Vec3> = x1.iter().map(|p| r * p).collect();
    s.set_initial(&x1, &vec![Vec3::zeros(); x1.len()]).unwrap();
    let (e1, f1) = (s.energies().strain_j, s.internal_forces_now().to_vec());
    s.set_initial(&x2, &vec![Vec3::zeros(); x2.len()]).unwrap();
    let (e2, f2) = (s.energies().strain_j, s.internal_forces_now().to_vec());
    assert!((e1 - e2).abs() < 1e-10 * e1);
    let fs = f1.iter().map(|v| v.norm()).fold(0.0, f64::max);
    for i in 0..f1.len() {
        assert!((r * f1[i] - f2[i]).norm() < 1e-9 * fs);
    }
}

/// A 1 x 1 x 2 nm bar on symmetry rollers (x = 0, y = 0, z = 0) under a
/// uniform normal traction on z = 2 nm.
fn uniaxial_bar(damping: f64) -> ElasticSubstrate {
    let mesh = box_mesh(NM, NM, 2.0 * NM, 2, 2, 4);
    let mut c = free_config();
    c.roller_face_sets = vec!["xmin".into(), "ymin".into(), "zmin".into()];
    c.damping_per_s = damping;
    ElasticSubstrate::new(mesh, c).unwrap()
}

fn strains(s: &ElasticSubstrate) -> (f64, f64) {
    let m = s.mesh();
    let u = s.displacements();
    let corner = m
        .nodes
        .iter()
        .position(|p| (p - Vec3::new(NM, NM, 2.0 * NM)).norm() < 1e-20)
        .unwrap();
    (u[corner].z / (2.0 * NM), u[corner].x / NM)
}

#[test]
fn small_strain_uniaxial_matches_hooke() {
    let mat = SvkMaterial::copper();
    let sigma = 1e-4 * mat.youngs_modulus_pa(); // 1e-4 strain
    let mut s = uniaxial_bar(0.0);
    let n = s.interface().n_points();
    // Outward normal of z = max is +z: traction sigma e_z pulls.
    s.set_point_tractions(&vec![Vec3::new(0.0, 0.0, sigma); n]).unwrap();
    let rep = solve_static(&mut s, StaticOptions::default()).unwrap();
    assert!(rep.iterations <= 6, "{rep:?}");
    let (ezz, exx) = strains(&s);
    let e_want = sigma / mat.youngs_modulus_pa();
    let nu_want = mat.poisson_ratio();
    // Strain error (the modulus error with the opposite sign) and Poisson error.
    let err_e = ezz / e_want - 1.0;
    let err_nu = -exx / ezz / nu_want - 1.0;
    println!(
        "uniaxial: eps_zz = {ezz:e} (Hooke {e_want:e}, error {:+.4} %), nu = {:.5} (error {:+.4} %)",
        100.0 * err_e,
        -exx / ezz,
        100.0 * err_nu
    );
    // -0.0218 % and +0.0067 % when measured (finite strain: the load acts on
    // the current area); bars: within a third of each, either way. A 2 %
    // error in lambda moves nu by +0.6 % and E by +0.2 %.
    assert!(
        (err_e + 2.18e-4).abs() < 0.73e-4,
        "strain error {:+.4} % (bar: -0.0218 % +- 0.0073 %)",
        100.0 * err_e
    );
    assert!(
        (err_nu - 0.67e-4).abs() < 0.22e-4,
        "Poisson error {:+.4} % (bar: +0.0067 % +- 0.0022 %)",
        100.0 * err_nu
    );
    // The roller reaction balances the load.
    // (The traction acts per current area, slightly smaller than 1 nm^2.)
    let r = s.reaction_force();
    let load = s.total_external_force();
    assert!((r + load).norm() < 1e-8 * load.norm(), "{r:?} vs {load:?}");
    assert!((load.z / (sigma * NM * NM) - 1.0).abs() < 2e-4);
}

#[test]
fn quasi_static_damped_run_reaches_hooke() {
    // The same bar, loaded dynamically with mass-proportional damping.
    let mat = SvkMaterial::copper();
    let sigma = 1e-4 * mat.youngs_modulus_pa();
    // Lowest (axial) mode of the bar: omega = pi c / (2 L); damp near critical.
    let omega = std::f64::consts::PI * mat.dilatational_wave_speed() / (4.0 * NM);
    let mut s = uniaxial_bar(2.0 * omega);
    let n = s.interface().n_points();
    s.set_point_tractions(&vec![Vec3::new(0.0, 0.0, sigma); n]).unwrap();
    let dt = 0.5 * s.stable_dt().stable_s;
    let steps = (40.0 / omega / dt) as usize;
    for _ in 0..steps {
        s.step(dt).unwrap();
    }
    let (ezz, _) = strains(&s);
    let e_want = sigma / mat.youngs_modulus_pa();
    assert!((ezz / e_want - 1.0).abs() < 0.005, "{ezz:e} vs {e_want:e} after {steps} steps");
    let e = s.energies();
    assert!(e.damping_loss_j > 0.0);
    // Energy balance holds with the damping loss booked.
    assert!((e.total_j()).abs() < 1e-3 * e.external_work_j, "{e:?}");
}

#[test]
fn stable_dt_is_stable_and_not_pessimistic() {
    // Global highest frequency by power iteration on M^-1 K (free cube mesh,
    // linearised at the reference): dt_crit = 2 / omega_max must exceed the
    // reported stable dt.
    let mesh = box_mesh(2.0 * NM, 2.0 * NM, 2.0 * NM, 4, 4, 4);
    let mut c = free_config();
    c.surface = SurfaceParams::copper();
    let mut s = ElasticSubstrate::new(mesh.clone(), c).unwrap();
    let st = s.stable_dt();
    let m = s.masses().to_vec();
    let x0 = mesh.nodes.clone();
    let h = 1e-6 * NM;
    let mut v: Vec<Vec3> = (0..x0.len())
        .map(|i| Vec3::new(((i * 7) % 5) as f64 - 2.0, ((i * 3) % 7) as f64 - 3.0, ((i * 11) % 3) as f64 - 1.0))
        .collect();
    let f0 = {
        s.set_initial(&x0, &vec![Vec3::zeros(); x0.len()]).unwrap();
        s.internal_forces_now().to_vec()
    };
    let mut w2 = 0.0;
    for _ in 0..300 {
        let nv = v.iter().map(|p| p.norm_squared()).sum::<f64>().sqrt();
        v.iter_mut().for_each(|p| *p /= nv);
        let x: Vec<Vec3> = x0.iter().zip(&v).map(|(a, b)| a + b * h).collect();
        s.set_initial(&x, &vec![Vec3::zeros(); x.len()]).unwrap();
        let f = s.internal_forces_now();
        // (M^-1 K) v = -(f(x0 + h v) - f0) / (h m)
        let kv: Vec<Vec3> = (0..x.len()).map(|i| -(f[i] - f0[i]) / (h * m[i])).collect();
        w2 = v.iter().zip(&kv).map(|(a, b)| a.dot(b)).sum::<f64>();
        v = kv;
    }
    let dt_crit = 2.0 / w2.sqrt();
    println!(
        "stable dt {:e} s (wave {:e}, eigen bound {:e}), global critical {dt_crit:e} s, ratio {:.3}",
        st.stable_s,
        st.wave_estimate_s,
        st.eigen_bound_s,
        st.stable_s / dt_crit
    );
    assert!(st.stable_s <= dt_crit * 1.0001);
    assert!(st.stable_s > 0.5 * dt_crit);
}
