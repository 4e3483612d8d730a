//! Gurtin–Murdoch membrane against closed forms: a free strip whose top
//! carries the surface stress contracts and bends (plate theory with the
//! linearised (3.18)), and one with membranes on both faces only contracts.

use fem::generators::box_mesh;
use fem::HexMesh;
use solid_solver::statics::{solve_static, StaticOptions};
use solid_solver::{ElasticConfig, ElasticSubstrate, SurfaceParams, SvkMaterial};

const NM: f64 = 1e-9;

/// Half of a strip of length 2 `half_len`, thickness `t` and one element
/// across y, with rollers on x = 0 (symmetry) and on both y faces (plane
/// strain), and the two bottom nodes at x = 0 pinned.
fn half_strip(half_len: f64, t: f64, nx: usize, nz: usize) -> HexMesh {
    let w = t / nz as f64;
    let mut m = box_mesh(half_len, w, t, nx, 1, nz);
    let pin: Vec<usize> = (0..m.n_nodes()).filter(|&i| m.nodes[i].x == 0.0 && m.nodes[i].z == 0.0).collect();
    assert_eq!(pin.len(), 2);
    m.node_sets.insert("pin".into(), pin);
    m
}

fn config(surface: SurfaceParams, membrane_sets: &[&str]) -> ElasticConfig {
    let mut c = ElasticConfig::new(SvkMaterial::copper(), surface);
    c.membrane_face_sets = membrane_sets.iter().map(|s| s.to_string()).collect();
    c.interface_face_set = "zmax".into();
    c.fixed_node_sets = vec!["pin".into()];
    c.roller_face_sets = vec!["xmin".into(), "ymin".into(), "ymax".into()];
    c
}

/// Axial strain of the top and bottom fibres between x1 and x2 (y = 0
/// nodes): deformed length of the fibre (the polyline through its nodes,
/// so the rotation of the bending strip does not count as shortening) over
/// its reference length, minus one.
fn fibre_strains(s: &ElasticSubstrate, x1: f64, x2: f64, t: f64) -> (f64, f64) {
    let m = s.mesh();
    let x = s.positions();
    let e = |z: f64| {
        let mut fibre: Vec<usize> = (0..m.n_nodes())
            .filter(|&i| {
                m.nodes[i].y == 0.0
                    && (m.nodes[i].z - z).abs() < 1e-6 * NM
                    && m.nodes[i].x >= x1 - 1e-6 * NM
                    && m.nodes[i].x <= x2 + 1e-6 * NM
            })
            .collect();
        fibre.sort_by(|&a, &b| m.nodes[a].x.total_cmp(&m.nodes[b].x));
        let len: f64 = fibre.windows(2).map(|w| (x[w[1]] - x[w[0]]).norm()).sum();
        let len0: f64 = fibre.windows(2).map(|w| (m.nodes[w[1]] - m.nodes[w[0]]).norm()).sum();
        len / len0 - 1.0
    };
    (e(t), e(0.0))
}

/// Linear plate theory (plane strain, modulus Y = E / (1 - nu^2)): the top
/// membrane force sigma = gamma + K_s eps_top (K_s = lambda_S + 2 mu_S, the
/// linearised (3.18) in uniaxial plane strain) balances the bulk,
/// Y t eps0 + sigma = 0 and Y t^3 / 12 kappa + sigma t / 2 = 0, so
/// eps_top = -4 sigma / (Y t), eps_bottom = 2 sigma / (Y t) and
/// sigma = gamma / (1 + 4 K_s / (Y t)).
fn plate_theory(p: &SurfaceParams, t: f64) -> (f64, f64) {
    let mat = SvkMaterial::copper();
    let (e, nu) = (mat.youngs_modulus_pa(), mat.poisson_ratio());
    let y = e / (1.0 - nu * nu);
    let ks = p.uniaxial_stiffness_n_per_m();
    let sigma = p.gamma_s_n_per_m / (1.0 + 4.0 * ks / (y * t));
    (-4.0 * sigma / (y * t), 2.0 * sigma / (y * t))
}

fn check_bending(p: SurfaceParams) -> (f64, f64) {
    let t = 2.0 * NM;
    let half = 40.0 * NM;
    // 8 layers: the hex8 bulk cannot follow the linear-in-z Poisson
    // thickness strain of bending inside one element, which stiffens bending
    // by O((t_e / t)^2): 1.6 % of curvature with 4 layers, 0.46 % with 8,
    // 0.11 % with 16 (and 640 elements along x).
    let (nx, nz) = (320, 8);
    let mut s = ElasticSubstrate::new(half_strip(half, t, nx, nz), config(p, &["zmax"])).unwrap();
    let rep = solve_static(
        &mut s,
        StaticOptions {
            relative_tolerance: 1e-11,
            // The paper's negative mu_S on 0.25 nm layers is past the
            // Gurtin-Murdoch limit (its zigzag modes are unstable); the
            // smooth bending this compares with plate theory is still the
            // equilibrium found.
            require_stable: false,
            ..StaticOptions::default()
        },
    )
    .unwrap();
    let (top, bot) = fibre_strains(&s, 5.0 * NM, 20.0 * NM, t);
    let (top_w, bot_w) = plate_theory(&p, t);
    let (et, eb) = (top / top_w - 1.0, bot / bot_w - 1.0);
    let eps0 = 0.5 * (top + bot);
    let kappa = (top - bot) / t;
    let eps0_w = 0.5 * (top_w + bot_w);
    let kappa_w = (top_w - bot_w) / t;
    let (e0, ek) = (eps0 / eps0_w - 1.0, kappa / kappa_w - 1.0);
    println!(
        "{p:?}: {} Newton iterations; eps_top {top:e} (theory {top_w:e}, {:+.3} %), eps_bottom {bot:e} (theory {bot_w:e}, {:+.3} %), \
         mid-plane contraction {:+.3} %, curvature {:+.3} %",
        rep.iterations,
        100.0 * et,
        100.0 * eb,
        100.0 * e0,
        100.0 * ek
    );
    (e0, ek)
}

#[test]
fn strip_with_top_surface_stress_contracts_and_bends_as_plate_theory() {
    // Surface elasticity large enough to matter (4 K_s / (Y t) = 0.37) and a
    // small tension so the response is linear.
    let (e0, ek) = check_bending(SurfaceParams {
        gamma_s_n_per_m: 0.01,
        lambda_s_n_per_m: 30.0,
        mu_s_n_per_m: 10.0,
    });
    // +0.236 % and -0.461 % when measured (the README's figures); bars:
    // within a third of each, either way.
    assert!(
        (e0 - 2.36e-3).abs() < 0.79e-3 && (ek + 4.61e-3).abs() < 1.54e-3,
        "contraction {e0:+.5}, curvature {ek:+.5} (bars: +0.236 % +- 0.079 %, -0.461 % +- 0.154 %)"
    );
    // The paper's negative mu_S (K_s = -1.6 N/m), same small tension.
    let (e0, ek) = check_bending(SurfaceParams {
        gamma_s_n_per_m: 0.01,
        lambda_s_n_per_m: 15.6,
        mu_s_n_per_m: -8.6,
    });
    // +0.016 % and -0.686 % when measured; bars: the curvature within a
    // third of it, the contraction (near zero) within the first case's bar.
    assert!(
        (e0 - 0.16e-3).abs() < 0.79e-3 && (ek + 6.86e-3).abs() < 2.29e-3,
        "contraction {e0:+.5}, curvature {ek:+.5} (bars: +0.016 % +- 0.079 %, -0.686 % +- 0.229 %)"
    );
}

/// Exact (nonlinear) homogeneous state of a plane-strain slab with the
/// membrane on both faces: stretch s along x, free thickness. Bulk: E_xx =
/// (s^2 - 1)/2, E_yy = 0, S_zz = 0 gives E_zz = -lambda E_xx / (lambda + 2 mu),
/// P_xx = s S_xx. Membrane (energy of `surface`): J_s = s, E_s = (s^2 - 1)/2,
/// force per reference length gamma + (lambda_S + 2 mu_S) E_s s. Balance per
/// unit width: t P_xx + 2 sigma_s = 0; solved for s by bisection.
fn two_face_stretch(p: &SurfaceParams, t: f64) -> f64 {
    let m = SvkMaterial::copper();
    let (l, mu) = (m.lambda_pa, m.mu_pa);
    let g = |s: f64| {
        let exx = 0.5 * (s * s - 1.0);
        let ezz = -l * exx / (l + 2.0 * mu);
        let sxx = l * (exx + ezz) + 2.0 * mu * exx;
        t * s * sxx + 2.0 * (p.gamma_s_n_per_m + p.uniaxial_stiffness_n_per_m() * exx * s)
    };
    let (mut a, mut b) = (0.9, 1.0);
    for _ in 0..200 {
        let c = 0.5 * (a + b);
        if g(c) > 0.0 {
            b = c;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

#[test]
fn slab_with_membranes_on_both_faces_contracts_uniformly() {
    // The paper's copper surface on both faces of a 2 nm slab: no bending,
    // a uniform contraction of about 0.8 % (large enough that the exact
    // nonlinear balance, not its linearisation, is the reference).
    let p = SurfaceParams::copper();
    let t = 2.0 * NM;
    let mut s = ElasticSubstrate::new(half_strip(40.0 * NM, t, 80, 2), config(p, &["zmax", "zmin"])).unwrap();
    solve_static(&mut s, StaticOptions::default()).unwrap();
    let (top, bot) = fibre_strains(&s, 5.0 * NM, 20.0 * NM, t);
    let want = two_face_stretch(&p, t) - 1.0;
    let mat = SvkMaterial::copper();
    let y = mat.youngs_modulus_pa() / (1.0 - mat.poisson_ratio().powi(2));
    let linear = -2.0 * p.gamma_s_n_per_m / (y * t + 2.0 * p.uniaxial_stiffness_n_per_m());
    println!(
        "two-face contraction: top {top:e}, bottom {bot:e}; exact {want:e} (error {:+.4} %), linearised {linear:e}",
        100.0 * (top / want - 1.0)
    );
    // A homogeneous state is exact on the mesh: 1.4e-14 when measured; bar:
    // the Newton tolerance (1e-10).
    assert!(
        (top / want - 1.0).abs() < 1e-10 && (bot / want - 1.0).abs() < 1e-10,
        "top {top:e}, bottom {bot:e}, exact {want:e}"
    );
    // The in-plane strain is uniform away from the free end: no curvature.
    assert!(((top - bot) / want).abs() < 1e-3);
}
