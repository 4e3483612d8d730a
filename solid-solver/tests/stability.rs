//! Stability of the paper's copper surface (mu_S = -8.6 N/m) on the paper's
//! substrate (4036 nodes, 2916 elements): the tangent stiffness at the
//! surface-tension equilibrium has no negative eigenvalue for copper, and
//! does below a threshold bulk stiffness.

use solid_solver::config::CylinderGeometry;
use solid_solver::statics::{solve_static, tangent_inertia, tangent_profile, StaticOptions};
use solid_solver::{ElasticConfig, ElasticSubstrate, SurfaceParams, SvkMaterial};
use std::time::Instant;

fn paper(youngs_pa: f64) -> ElasticSubstrate {
    let mat = SvkMaterial::from_youngs(8940.0, youngs_pa, 0.34).unwrap();
    let mesh = CylinderGeometry::paper().mesh();
    assert_eq!((mesh.n_nodes(), mesh.n_elements()), (4036, 2916));
    ElasticSubstrate::new(mesh, ElasticConfig::new(mat, SurfaceParams::copper())).unwrap()
}

/// The static solve without its stability check: these tests count the
/// negative modes themselves.
const UNCHECKED: StaticOptions = StaticOptions {
    relative_tolerance: 1e-10,
    max_iterations: 30,
    require_stable: false,
};

/// Negative eigenvalues of the tangent at the equilibrium under the surface
/// stress (None when the equilibrium cannot be found).
fn negative_modes(youngs_pa: f64) -> Option<usize> {
    let mut s = paper(youngs_pa);
    solve_static(&mut s, UNCHECKED).ok()?;
    Some(tangent_inertia(&s).unwrap().negative)
}

#[test]
fn copper_surface_is_stable_on_the_paper_substrate() {
    let t0 = Instant::now();
    let s = paper(1.2e11);
    println!("profile {} entries", tangent_profile(&s));
    let mut s = s;
    let rep = solve_static(&mut s, StaticOptions::default()).unwrap();
    let inertia = tangent_inertia(&s).unwrap();
    println!("copper: {rep:?}, inertia {inertia:?}, {:.1} s", t0.elapsed().as_secs_f64());
    assert_eq!(inertia.negative, 0);
    assert_eq!(inertia.zero, 0);
}

#[test]
#[ignore = "bisection over the bulk modulus, about 30 s: cargo test --release -p solid-solver --test stability -- --ignored --nocapture"]
fn stability_threshold_of_the_copper_surface() {
    let (mut lo, mut hi) = (1e9, 1.2e11);
    assert_eq!(negative_modes(hi), Some(0));
    assert_ne!(negative_modes(lo), Some(0));
    while hi / lo > 1.02 {
        let mid = (lo * hi).sqrt();
        let n = negative_modes(mid);
        println!("E = {mid:.4e} Pa: negative modes {n:?}");
        if n == Some(0) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    println!("threshold E between {lo:.4e} and {hi:.4e} Pa (G = E / 2.68 = {:.4e} Pa)", hi / 2.68);
    // The README's 4.6e10 Pa: the 2 % bracket the bisection ends on
    // (4.538e10 to 4.624e10 Pa when measured) must lie within 4.6e10 Pa +- 2 %.
    let claim = 4.6e10;
    assert!(
        lo > claim / 1.02 && hi < claim * 1.02,
        "threshold between {lo:.4e} and {hi:.4e} Pa (bar: within 4.6e10 Pa +- 2 %)"
    );
}

/// Largest displacement from the surface-tension equilibrium after `steps`
/// explicit steps from a small pseudo-random velocity field (1 m/s), m.
/// Returns (initial-scale, final) amplitudes, or None on an instability stop.
fn perturbed_growth(youngs_pa: f64, steps: usize) -> Result<(f64, f64), String> {
    let mut s = paper(youngs_pa);
    solve_static(&mut s, UNCHECKED).map_err(|e| e.to_string())?;
    let x_eq = s.positions().to_vec();
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 33) as f64 / (1u64 << 31) as f64) - 0.5
    };
    let v: Vec<solid_solver::Vec3> = (0..x_eq.len()).map(|_| solid_solver::Vec3::new(rnd(), rnd(), rnd())).collect();
    s.set_initial(&x_eq, &v).map_err(|e| e.to_string())?;
    let dt = 0.5 * s.stable_dt().stable_s;
    let amp = |s: &ElasticSubstrate| s.positions().iter().zip(&x_eq).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    let mut early = 0.0;
    for k in 0..steps {
        s.step(dt).map_err(|e| e.to_string())?;
        if k < 200 {
            early = f64::max(early, amp(&s));
        }
    }
    Ok((early, amp(&s)))
}

#[test]
fn perturbations_stay_bounded_on_copper_and_grow_below_the_threshold() {
    let (early, late) = perturbed_growth(1.2e11, 600).unwrap();
    println!("copper: amplitude {early:e} m in the first 200 steps, {late:e} m after 600");
    assert!(late < 3.0 * early, "copper perturbation grew from {early:e} to {late:e} m");
    // A substrate of a third of copper's stiffness (below E = 4.6e10 Pa): the
    // flat surface wrinkles at the element scale until the bulk's
    // nonlinearity arrests it, orders of magnitude above the perturbation.
    match perturbed_growth(4.0e10, 600) {
        Ok((early_soft, late_soft)) => {
            println!("E = 40 GPa: amplitude {early_soft:e} m in the first 200 steps, {late_soft:e} m after 600");
            assert!(
                late_soft > 100.0 * late,
                "no growth below the threshold: {late_soft:e} m against {late:e} m on copper"
            );
        }
        Err(msg) => {
            println!("E = 40 GPa: stopped: {msg}");
            assert!(msg.contains("unstable"), "{msg}");
        }
    }
}

/// A copper patch of cubic elements of size `h` (8 x 8 x 4 elements, fixed
/// base, roller sides, copper surface on top).
fn patch(h: f64) -> ElasticSubstrate {
    let mut m = fem::generators::box_mesh(8.0 * h, 8.0 * h, 4.0 * h, 8, 8, 4);
    let base = m.node_sets["zmin"].clone();
    m.node_sets.insert("base".into(), base);
    let mut c = ElasticConfig::new(SvkMaterial::copper(), SurfaceParams::copper());
    c.membrane_face_sets = vec!["zmax".into()];
    c.interface_face_set = "zmax".into();
    c.roller_face_sets = ["xmin", "xmax", "ymin", "ymax"].map(String::from).to_vec();
    ElasticSubstrate::new(m, c).unwrap()
}

/// Negative eigenvalues of [`patch`] at its equilibrium.
fn patch_negative_modes(h: f64) -> usize {
    let mut s = patch(h);
    solve_static(&mut s, UNCHECKED).unwrap();
    tangent_inertia(&s).unwrap().negative
}

/// The static start (default options) refuses the unstable patch with a
/// message that names what to change, and accepts the stable one.
#[test]
fn the_static_start_refuses_an_unstable_equilibrium() {
    let nm = 1e-9;
    assert!(solve_static(&mut patch(0.6 * nm), StaticOptions::default()).is_ok());
    let err = solve_static(&mut patch(0.3 * nm), StaticOptions::default())
        .unwrap_err()
        .to_string();
    for want in ["unstable", "negative", "substrate.youngs_modulus_pa", "substrate.mu_s_n_per_m"] {
        assert!(err.contains(want), "{err}");
    }
}

#[test]
fn finer_surface_meshes_make_copper_unstable() {
    // Continuum: unstable below the wavelength 2 pi |mu_S| / G = 1.2 nm;
    // a mesh of cubes of size h resolves a surface zigzag of wavelength 2 h,
    // and the one-layer estimate G > 12 |mu_S| t_e / (4 t_e^2 + h^2) with
    // t_e = h puts the limit at h = 2.4 |mu_S| / G = 0.46 nm.
    let nm = 1e-9;
    let coarse = patch_negative_modes(0.6 * nm);
    let fine = patch_negative_modes(0.3 * nm);
    println!("copper patch: {coarse} negative modes at h = 0.6 nm, {fine} at h = 0.3 nm");
    assert_eq!(coarse, 0);
    assert!(fine > 0);
    let (mut lo, mut hi) = (0.3 * nm, 0.6 * nm);
    while hi - lo > 0.005 * nm {
        let mid = 0.5 * (lo + hi);
        if patch_negative_modes(mid) == 0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    println!("copper becomes unstable below h = {:.3} nm (cubic elements)", hi / nm);
}
