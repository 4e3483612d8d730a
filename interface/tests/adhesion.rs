//! Verification of the LJ adhesion law: psi against its definition (2.11),
//! the plate (2.18) and sphere (2.19)–(2.21) closed forms against direct
//! quadrature of (2.15), and the meshed-partner quadrature against the closed
//! forms, the balance of forces, determinism and the neighbour search.
//!
//! Tolerances are stated beside each check. "p_max" is the law's largest
//! attractive plate traction (1.06 GPa for water–copper).

use fem::Vec3;
use interface::adhesion::direct::{g_by_quadrature, plate_stress_by_quadrature, psi_by_quadrature, sphere_stress_by_quadrature};
use interface::adhesion::quadrature::{gauss_legendre, integrate};
use interface::adhesion::*;

const NM: f64 = 1e-9;

/// The kernels take nalgebra vectors; the helpers below build geometry with arrays.
fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::from(a)
}

fn v3s(a: &[[f64; 3]]) -> Vec<Vec3> {
    a.iter().map(|p| v3(*p)).collect()
}

/// A target point (the area weight is not used by the law).
fn tgt(x: [f64; 3], n: [f64; 3]) -> Target {
    Target {
        x: v3(x),
        n: v3(n),
        da: 0.0,
    }
}

fn law() -> LjParams {
    LjParams::WATER_COPPER
}

fn p_max() -> f64 {
    max_attractive_traction(&law())
}

/// Log-spaced values from `a` to `b`.
fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64)).collect()
}

// ---------------------------------------------------------------- meshes

type Mesh = (Vec<[f64; 3]>, Vec<[u32; 4]>);

/// An `nu x nv` grid of quads from `origin` spanned by `u` and `v` (normal u x v).
fn grid(mesh: &mut Mesh, origin: [f64; 3], u: [f64; 3], v: [f64; 3], nu: usize, nv: usize) {
    let base = mesh.0.len() as u32;
    for j in 0..=nv {
        for i in 0..=nu {
            let (a, b) = (i as f64 / nu as f64, j as f64 / nv as f64);
            mesh.0.push([
                origin[0] + a * u[0] + b * v[0],
                origin[1] + a * u[1] + b * v[1],
                origin[2] + a * u[2] + b * v[2],
            ]);
        }
    }
    let w = (nu + 1) as u32;
    for j in 0..nv as u32 {
        for i in 0..nu as u32 {
            let a = base + j * w + i;
            mesh.1.push([a, a + 1, a + 1 + w, a + w]);
        }
    }
}

/// Flat square patch of half-width `half` and element size ~`e` in z = 0, normal +z.
fn flat_patch(half: f64, e: f64) -> Mesh {
    let n = (2.0 * half / e).round() as usize;
    let mut m = (vec![], vec![]);
    grid(&mut m, [-half, -half, 0.0], [2.0 * half, 0.0, 0.0], [0.0, 2.0 * half, 0.0], n, n);
    m
}

/// Surface of the box [o, o + l]^3 with `n x n` quads per side, outward normals.
fn cube(o: [f64; 3], l: f64, n: usize) -> Mesh {
    let mut m = (vec![], vec![]);
    let p = |x: f64, y: f64, z: f64| [o[0] + x * l, o[1] + y * l, o[2] + z * l];
    let (ex, ey, ez) = ([l, 0.0, 0.0], [0.0, l, 0.0], [0.0, 0.0, l]);
    grid(&mut m, p(0.0, 0.0, 0.0), ey, ex, n, n); // z = 0, -z
    grid(&mut m, p(0.0, 0.0, 1.0), ex, ey, n, n); // z = l, +z
    grid(&mut m, p(0.0, 0.0, 0.0), ez, ey, n, n); // x = 0, -x
    grid(&mut m, p(1.0, 0.0, 0.0), ey, ez, n, n); // x = l, +x
    grid(&mut m, p(0.0, 0.0, 0.0), ex, ez, n, n); // y = 0, -y
    grid(&mut m, p(0.0, 1.0, 0.0), ez, ex, n, n); // y = l, +y
    m
}

/// Cube-sphere: the surface of [-1, 1]^3 with `n x n` quads per side, nodes
/// projected radially onto the sphere of radius `r` about `c`.
fn cube_sphere(c: [f64; 3], r: f64, n: usize) -> Mesh {
    let mut m = cube([-1.0, -1.0, -1.0], 2.0, n);
    for x in m.0.iter_mut() {
        let l = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        *x = [c[0] + r * x[0] / l, c[1] + r * x[1] / l, c[2] + r * x[2] / l];
    }
    m
}

// Array helpers for building test geometry; they accept the kernels' vectors too.
fn sub(a: impl Into<[f64; 3]>, b: impl Into<[f64; 3]>) -> [f64; 3] {
    let (a, b) = (a.into(), b.into());
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: impl Into<[f64; 3]>, b: impl Into<[f64; 3]>) -> f64 {
    let (a, b) = (a.into(), b.into());
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
fn axpy(a: impl Into<[f64; 3]>, k: f64, b: impl Into<[f64; 3]>) -> [f64; 3] {
    let (a, b) = (a.into(), b.into());
    [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]]
}

/// Quadrature points (target, weight) of an `m x m` Gauss rule on each
/// bilinear quad: positions, unit normals, area weights.
fn quad_gauss_points(mesh: &Mesh, m: usize) -> Vec<(Target, f64)> {
    let (xs, ws) = gauss_legendre(m);
    let mut out = vec![];
    for f in &mesh.1 {
        let p: Vec<[f64; 3]> = f.iter().map(|&i| mesh.0[i as usize]).collect();
        for (i, &xi) in xs.iter().enumerate() {
            for (j, &eta) in xs.iter().enumerate() {
                let n = [
                    (1.0 - xi) * (1.0 - eta) / 4.0,
                    (1.0 + xi) * (1.0 - eta) / 4.0,
                    (1.0 + xi) * (1.0 + eta) / 4.0,
                    (1.0 - xi) * (1.0 + eta) / 4.0,
                ];
                let dxi = [-(1.0 - eta) / 4.0, (1.0 - eta) / 4.0, (1.0 + eta) / 4.0, -(1.0 + eta) / 4.0];
                let deta = [-(1.0 - xi) / 4.0, -(1.0 + xi) / 4.0, (1.0 + xi) / 4.0, (1.0 - xi) / 4.0];
                let (mut x, mut a, mut b) = ([0.0; 3], [0.0; 3], [0.0; 3]);
                for k in 0..4 {
                    x = axpy(x, n[k], p[k]);
                    a = axpy(a, dxi[k], p[k]);
                    b = axpy(b, deta[k], p[k]);
                }
                let c = cross(a, b);
                let jac = norm(c);
                out.push((tgt(x, [c[0] / jac, c[1] / jac, c[2] / jac]), ws[i] * ws[j] * jac));
            }
        }
    }
    out
}

/// Quadrature points of an order-`m` collapsed Gauss rule on each of the four
/// flat triangles fanning from each quad's centre: the geometry the partner
/// quadrature integrates over, so both sides of a force balance see the same
/// surfaces.
fn fan_gauss_points(mesh: &Mesh, m: usize) -> Vec<(Target, f64)> {
    let (xs, ws) = gauss_legendre(m);
    let mut out = vec![];
    for f in &mesh.1 {
        let p: Vec<[f64; 3]> = f.iter().map(|&i| mesh.0[i as usize]).collect();
        let c = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k] + p[3][k]) / 4.0);
        for k in 0..4 {
            let (e1, e2) = (sub(p[k], c), sub(p[(k + 1) % 4], c));
            let nc = cross(e1, e2);
            let twice_area = norm(nc);
            let n = [nc[0] / twice_area, nc[1] / twice_area, nc[2] / twice_area];
            for (i, &xa) in xs.iter().enumerate() {
                let a = 0.5 * (1.0 + xa);
                for (j, &xb) in xs.iter().enumerate() {
                    let b = 0.5 * (1.0 + xb);
                    let x = axpy(axpy(c, a, e1), (1.0 - a) * b, e2);
                    out.push((tgt(x, n), 0.25 * ws[i] * ws[j] * (1.0 - a) * twice_area));
                }
            }
        }
    }
    out
}

fn total_force(law: &LjParams, partner: &Mesh, points: &[(Target, f64)]) -> [f64; 3] {
    let targets: Vec<Target> = points.iter().map(|p| p.0).collect();
    let t = tractions(
        law,
        &Partner::Mesh {
            positions: &v3s(&partner.0),
            faces: &partner.1,
        },
        &targets,
    )
    .unwrap();
    let mut f = [0.0; 3];
    for (ti, (_, w)) in t.iter().zip(points) {
        f = axpy(f, *w, *ti);
    }
    f
}

fn mesh_traction(law: &LjParams, mesh: &Mesh, targets: &[Target]) -> Vec<[f64; 3]> {
    tractions(
        law,
        &Partner::Mesh {
            positions: &v3s(&mesh.0),
            faces: &mesh.1,
        },
        targets,
    )
    .unwrap()
    .into_iter()
    .map(Into::into)
    .collect()
}

// ------------------------------------------------ the law and its closed forms

/// psi (2.12) against adaptive quadrature of its definition (2.11), and G
/// against quadrature of \int_s^inf psi t dt: 1e-10 relative to the size of
/// the larger of the two power terms (psi changes sign at 6^(-1/6) sigma_0).
#[test]
fn psi_and_g_match_their_definitions() {
    let law = law();
    let mut worst: f64 = 0.0;
    for s in logspace(0.1 * NM, 3.0 * NM, 40) {
        let x = law.sigma_m / s;
        let psi_scale = law.epsilon_j * (2.0 / 3.0) * (x.powi(12) / 6.0).max(x.powi(6));
        let e_psi = (law.psi(s) - psi_by_quadrature(&law, s)).abs() / psi_scale;
        let g_scale = law.epsilon_j * law.sigma_m.powi(2) * (x.powi(10) / 90.0).max(x.powi(4) / 6.0);
        let e_g = (law.g(s) - g_by_quadrature(&law, s)).abs() / g_scale;
        worst = worst.max(e_psi).max(e_g);
    }
    println!("psi, G vs quadrature of their definitions: max relative error {worst:.2e}");
    assert!(worst < 1e-10, "{worst:e}");
    // phi has its minimum -epsilon at sigma_0 (2.6).
    assert!((law.phi(law.sigma_m) + law.epsilon_j).abs() < 1e-15 * law.epsilon_j);
}

/// (2.18) against direct quadrature of (2.15) over the plane, 0.1–3 nm above
/// it: 1e-8 relative on sigma_zz (we see ~1e-15), all other components zero to
/// 1e-12 of it; the truncated closed form against quadrature of the truncated psi.
#[test]
fn plate_closed_form_matches_quadrature() {
    let law = law();
    let inf = law.untruncated();
    let (mut worst, mut worst_t, mut worst_off): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for a in logspace(0.1 * NM, 3.0 * NM, 25) {
        let q = plate_stress_by_quadrature(&inf, a);
        let c = plate_stress_zz(&inf, a);
        worst = worst.max(((q[(2, 2)] - c) / c).abs());
        for i in 0..3 {
            for j in 0..3 {
                if (i, j) != (2, 2) {
                    worst_off = worst_off.max(q[(i, j)].abs() / c.abs());
                }
            }
        }
        let ct = plate_stress_zz_truncated(&law, a);
        let qt = plate_stress_by_quadrature(&law, a)[(2, 2)];
        let scale = ct.abs().max(1e-6 * p_max());
        worst_t = worst_t.max(((qt - ct) / scale).abs());
        assert_eq!(plate_normal_traction(&inf, a), -c);
    }
    println!("plate (2.18) vs quadrature: max rel err {worst:.2e} (truncated {worst_t:.2e}), off-diagonal {worst_off:.2e}");
    // Round-off (1.7e-15 and 8.2e-16 when measured); bar: 1e-13, far below
    // any error of the law or of the quadrature.
    assert!(worst < 1e-13 && worst_t < 1e-13 && worst_off < 1e-12);
}

/// (2.19)–(2.21) against direct quadrature of (2.15) over a 5 nm sphere, for
/// points 0.1–3 nm above its surface: every component to 1e-8 relative
/// (off-diagonals to 1e-10 of the largest diagonal). (2.21) as printed
/// agrees; (2.20) as printed does not (its middle term has the wrong sign),
/// and the corrected form does.
#[test]
fn sphere_closed_form_matches_quadrature() {
    let law = law();
    let inf = law.untruncated();
    let r = 5.0 * NM;
    let (mut worst, mut worst_t, mut worst_off, mut printed_zz): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
    let mut printed_xx_min: f64 = f64::INFINITY;
    for gap in logspace(0.1 * NM, 3.0 * NM, 25) {
        let a = r + gap;
        let q = sphere_stress_by_quadrature(&inf, a, r);
        let [xx, zz] = sphere_stress(&inf, a, r);
        for (i, c) in [(0, xx), (1, xx), (2, zz)] {
            worst = worst.max(((q[(i, i)] - c) / c).abs());
        }
        let big = xx.abs().max(zz.abs());
        for i in 0..3 {
            for j in 0..3 {
                if i != j {
                    worst_off = worst_off.max(q[(i, j)].abs() / big);
                }
            }
        }
        let [pxx, pzz] = sphere_stress_as_printed(&inf, a, r);
        printed_zz = printed_zz.max(((pzz - zz) / zz).abs());
        printed_xx_min = printed_xx_min.min(((pxx - xx) / xx).abs());
        // Truncated at the default cutoff (zero once the sphere is beyond it).
        let [txx, tzz] = sphere_stress_truncated(&law, a, r);
        let qt = sphere_stress_by_quadrature(&law, a, r);
        let scale = 1e-9 * p_max();
        worst_t = worst_t
            .max((qt[(0, 0)] - txx).abs() / txx.abs().max(scale))
            .max((qt[(2, 2)] - tzz).abs() / tzz.abs().max(scale));
        // Without a cutoff the truncated form is the closed form.
        let [ixx, izz] = sphere_stress_truncated(&inf, a, r);
        assert!(((ixx - xx) / xx).abs() < 1e-11 && ((izz - zz) / zz).abs() < 1e-11);
    }
    println!("sphere (2.19)-(2.21) vs quadrature: max rel err {worst:.2e} (truncated {worst_t:.2e}), off-diagonal {worst_off:.2e}");
    println!("as printed: (2.21) max rel err {printed_zz:.2e}; (2.20) min rel err {printed_xx_min:.2e}");
    // Round-off (6.0e-15 and 7.9e-14 when measured); bars: 1e-13 and 1e-12.
    assert!(worst < 1e-13 && worst_t < 1e-12 && worst_off < 1e-10);
    assert!(printed_zz < 1e-8, "(2.21) as printed should agree");
    assert!(printed_xx_min > 0.1, "(2.20) as printed should disagree");
}

/// The plate law's derived quantities: p(a0) = 0, the largest attraction at
/// sigma_0 5^(-1/6), and the work of adhesion W = -\int_{a0}^inf p da
/// (truncated: to r_c), all against quadrature/numerics to 1e-10.
#[test]
fn plate_gap_attraction_and_work_of_adhesion() {
    let law = law();
    let inf = law.untruncated();
    let a0 = equilibrium_gap(&law);
    assert!((a0 / NM - 0.194_215_8).abs() < 1e-6, "a0 = {a0:e}");
    assert!(plate_normal_traction(&inf, a0).abs() < 1e-12 * p_max());
    let a0c = equilibrium_gap_truncated(&law);
    assert!(plate_normal_traction_truncated(&law, a0c).abs() < 1e-12 * p_max());
    // The truncated gap moves by 4.4e-5 of itself at r_c = 5 sigma_0.
    assert!(((a0c / a0 - 1.0) - 4.386e-5).abs() < 1e-7, "{}", a0c / a0 - 1.0);
    // The gap stiffness is the derivative of the traction (central
    // differences, 1e-7 relative), -8.5e19 Pa/m at the equilibrium gap.
    for a in [0.9 * a0c, a0c, 1.5 * a0c, 0.8 * NM, 1.4 * NM] {
        let h = 1e-6 * a;
        let fd = (plate_normal_traction_truncated(&law, a + h) - plate_normal_traction_truncated(&law, a - h)) / (2.0 * h);
        let k = interface::adhesion::plate_gap_stiffness_truncated(&law, a);
        assert!((k - fd).abs() < 1e-7 * k.abs().max(1e17), "{a:e}: {k:e} vs {fd:e}");
    }
    let k0 = interface::adhesion::plate_gap_stiffness_truncated(&law, a0c);
    assert!((k0 / -8.5e19 - 1.0).abs() < 0.02, "{k0:e}");
    // Its curvature is the stiffness's derivative likewise.
    for a in [0.9 * a0c, a0c, 1.5 * a0c, 0.8 * NM, 1.4 * NM] {
        let h = 1e-6 * a;
        let k = |a| interface::adhesion::plate_gap_stiffness_truncated(&law, a);
        let fd = (k(a + h) - k(a - h)) / (2.0 * h);
        let c = interface::adhesion::plate_gap_curvature_truncated(&law, a);
        assert!((c - fd).abs() < 1e-7 * c.abs().max(1e27), "{a:e}: {c:e} vs {fd:e}");
    }
    // Largest attraction.
    let am = max_attraction_gap(&law);
    let pm = plate_normal_traction(&inf, am);
    assert!((pm + p_max()).abs() < 1e-14 * p_max());
    for k in [0.99, 1.01] {
        assert!(plate_normal_traction(&inf, k * am) > pm);
    }
    // Work of adhesion against quadrature.
    let w = work_of_adhesion(&law);
    let wq = -interface::adhesion::quadrature::integrate_to_infinity(|a| plate_normal_traction(&inf, a), a0, a0, 1e-14, 0.0).value;
    let wc = work_of_adhesion_truncated(&law);
    let wcq = -integrate(
        |a| plate_normal_traction_truncated(&law, a),
        a0c,
        law.cutoff_m,
        &[2.0 * a0c, 4.0 * a0c],
        1e-14,
        0.0,
    )
    .value;
    println!(
        "W = {w:.6} J/m^2 (quadrature {wq:.6}); truncated at 5 sigma_0: {wc:.6} (quadrature {wcq:.6}), {:.2} % less",
        100.0 * (1.0 - wc / w)
    );
    assert!(((w - wq) / w).abs() < 1e-10 && ((wc - wcq) / wc).abs() < 1e-10);
    // The documented truncation figures of the default cutoff.
    assert!(((1.0 - wc / w) - 0.0429).abs() < 1e-4);
    let cut_err_a0 = (plate_normal_traction_truncated(&law, a0) - plate_normal_traction(&inf, a0)).abs() / p_max();
    assert!((cut_err_a0 - 6.83e-4).abs() < 1e-5, "{cut_err_a0:e}");
}

/// Coarse-graining keeps W (hence the contact angle) and scales lengths by
/// eta and tractions by 1/eta: p'(eta a) = p(a) / eta, to rounding.
#[test]
fn coarse_graining_is_self_similar() {
    let law = law();
    let eta = 2.215;
    let cg = law.coarse_grained(eta).unwrap();
    assert!((work_of_adhesion(&cg) / work_of_adhesion(&law) - 1.0).abs() < 1e-14);
    assert!((work_of_adhesion_truncated(&cg) / work_of_adhesion_truncated(&law) - 1.0).abs() < 1e-12);
    assert!((equilibrium_gap(&cg) / equilibrium_gap(&law) - eta).abs() < 1e-13);
    assert!((max_attractive_traction(&cg) * eta / max_attractive_traction(&law) - 1.0).abs() < 1e-14);
    assert!((cg.cutoff_m / law.cutoff_m - eta).abs() < 1e-14);
    for a in logspace(0.15 * NM, 1.5 * NM, 10) {
        let p = plate_normal_traction_truncated(&law, a);
        let pc = plate_normal_traction_truncated(&cg, eta * a);
        assert!((pc * eta - p).abs() < 1e-12 * p_max());
    }
    assert_eq!(law.coarse_grained(1.0).unwrap(), law);
    assert!(law.coarse_grained(0.5).is_err());
}

/// Bad parameters are rejected with the parameter's name.
#[test]
fn invalid_parameters_are_named() {
    let err = LjParams::new(-1.0, 1e-21, 1e28, 1e28).unwrap_err();
    assert!(err.to_string().contains("sigma_m"), "{err}");
    let err = LjParams::new(3e-10, 0.0, 1e28, 1e28).unwrap_err();
    assert!(err.to_string().contains("epsilon_j"), "{err}");
    let err = law().with_cutoff(0.1e-9).validate().unwrap_err();
    assert!(err.to_string().contains("cutoff_m"), "{err}");
    let bad = (vec![[0.0; 3]; 3], vec![[0u32, 1, 2, 7]]);
    let err = mesh_traction_err(&bad);
    assert!(err.contains("node 7"), "{err}");
    let err = tractions(
        &law(),
        &Partner::Sphere {
            centre: Vec3::zeros(),
            radius: 1e-9,
        },
        &[tgt([0.5e-9, 0.0, 0.0], [1.0, 0.0, 0.0])],
    )
    .unwrap_err();
    assert!(err.to_string().contains("inside the rigid sphere"), "{err}");
}

fn mesh_traction_err(mesh: &Mesh) -> String {
    tractions(
        &law(),
        &Partner::Mesh {
            positions: &v3s(&mesh.0),
            faces: &mesh.1,
        },
        &[tgt([0.0, 0.0, 1e-9], [0.0, 0.0, -1.0])],
    )
    .unwrap_err()
    .to_string()
}

/// The rigid partners of the unified entry point are the truncated closed
/// forms, rotated into place: a tilted plate and an off-centre sphere.
#[test]
fn rigid_partners_use_the_closed_forms() {
    let law = law();
    let normal = [0.3, -0.2, 0.9];
    let l = norm(normal);
    let e = [normal[0] / l, normal[1] / l, normal[2] / l];
    let point = [1e-9, 2e-9, -0.5e-9];
    let gap = 0.3 * NM;
    let x = axpy(axpy(point, gap, e), 1.0, cross(e, [0.0, 0.0, 1e-9]));
    let m = [0.0, 0.6, -0.8];
    let t = tractions(
        &law,
        &Partner::Plate {
            point: v3(point),
            normal: v3(normal),
        },
        &[tgt(x, m)],
    )
    .unwrap()[0];
    let expected = plate_stress_zz_truncated(&law, gap) * dot(e, m);
    for k in 0..3 {
        assert!((t[k] - expected * e[k]).abs() < 1e-12 * p_max(), "{t:?}");
    }
    let (c, r) = ([0.5e-9, -1e-9, 2e-9], 5e-9);
    let dir = [0.6, 0.0, 0.8];
    let x = axpy(c, r + gap, dir);
    let [xx, zz] = sphere_stress_truncated(&law, r + gap, r);
    let t = tractions(&law, &Partner::Sphere { centre: v3(c), radius: r }, &[tgt(x, m)]).unwrap()[0];
    let mn = dot(m, dir);
    for k in 0..3 {
        let want = xx * (m[k] - dir[k] * mn) + zz * mn * dir[k];
        assert!((t[k] - want).abs() < 1e-12 * p_max(), "{t:?}");
    }
}

// ---------------------------------------------------- the meshed partner

/// One flat face, targets above its middle, near an edge, beyond an edge in
/// its plane, below it, with tilted normals: the full stress tensor of the
/// semi-analytic rule against 2-D adaptive quadrature of (2.15) over the
/// face, to 1e-9 of the largest component (also with the cutoff cutting the face).
#[test]
fn single_face_matches_2d_quadrature() {
    let l = 0.8 * NM;
    let mesh: Mesh = (vec![[0.0, 0.0, 0.0], [l, 0.0, 0.0], [l, l, 0.0], [0.0, l, 0.0]], vec![[0, 1, 2, 3]]);
    let cases = [
        [0.4, 0.4, 0.15],
        [0.79, 0.3, 0.15],
        [0.05, 0.02, 0.2],
        [1.1, 0.3, 0.02],
        [0.3, 1.2, 0.0],
        [0.3, 0.5, -0.25],
        [2.0, -1.0, 0.7],
    ];
    for law in [law().untruncated(), law().with_cutoff(0.9 * NM)] {
        let rc = law.cutoff_m / law.sigma_m;
        let pts: Vec<[f64; 3]> = cases.iter().map(|c| [c[0] * NM, c[1] * NM, c[2] * NM]).collect();
        let got = stresses(
            &law,
            &Partner::Mesh {
                positions: &v3s(&mesh.0),
                faces: &mesh.1,
            },
            &v3s(&pts),
        )
        .unwrap();
        for (x, s) in pts.iter().zip(&got) {
            // Reduced coordinates: y on the face, s = y - x.
            let xr = [x[0] / law.sigma_m, x[1] / law.sigma_m, x[2] / law.sigma_m];
            let lr = l / law.sigma_m;
            let mut want = Tensor::zeros();
            for j in 0..3 {
                let outer = |u: f64| {
                    let dx = u - xr[0];
                    // Split the inner integral where the integrand peaks and at the cutoff circle.
                    let mut splits = vec![xr[1]];
                    let r2 = rc * rc - xr[2] * xr[2] - dx * dx;
                    if r2 > 0.0 {
                        splits.extend([xr[1] - r2.sqrt(), xr[1] + r2.sqrt()]);
                    }
                    let inner = |v: f64| {
                        let sv = [dx, v - xr[1], -xr[2]];
                        let sl = norm(sv);
                        if sl >= rc {
                            0.0
                        } else {
                            sv[j] * (2.0 / 3.0) * (sl.powi(-12) / 6.0 - sl.powi(-6))
                        }
                    };
                    integrate(inner, 0.0, lr, &splits, 1e-13, 1e-15).value
                };
                // Outer splits: the peak, and the kinks where the cutoff circle
                // is tangent to a line u = const or crosses the edges v = 0, v = l.
                let mut splits = vec![xr[0]];
                if rc.is_finite() {
                    for dv in [0.0, xr[1], lr - xr[1]] {
                        let r2 = rc * rc - xr[2] * xr[2] - dv * dv;
                        if r2 > 0.0 {
                            splits.extend([xr[0] - r2.sqrt(), xr[0] + r2.sqrt()]);
                        }
                    }
                }
                // n_l = e_z: only row z.
                want[(2, j)] = integrate(outer, 0.0, lr, &splits, 1e-12, 1e-15).value * law.traction_scale();
            }
            let big = want.row(2).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (s[(i, j)] - want[(i, j)]).abs() <= 1e-9 * big,
                        "x = {x:?}, cutoff {:e}: got {:?} want {:?}",
                        law.cutoff_m,
                        s.row(2),
                        want.row(2)
                    );
                }
            }
        }
    }
}

/// A finite flat meshed patch converges to the plate closed form as it is
/// enlarged (untruncated law: the missing far field decays like L^-4) and is
/// independent of its refinement (the quadrature is exact for flat faces, to
/// 1e-9 p_max); with the cutoff, a patch wider than r_c gives the truncated
/// closed form to 1e-9 p_max.
#[test]
fn flat_patch_converges_to_plate() {
    let inf = law().untruncated();
    let gaps = [0.2 * NM, 0.5 * NM, 1.0 * NM];
    let mut last = f64::INFINITY;
    for half in [2.0 * NM, 4.0 * NM, 8.0 * NM, 16.0 * NM] {
        let mesh = flat_patch(half, 0.8 * NM);
        let tg: Vec<Target> = gaps.iter().map(|&g| tgt([0.0, 0.0, g], [0.0, 0.0, -1.0])).collect();
        let t = mesh_traction(&inf, &mesh, &tg);
        let err = t
            .iter()
            .zip(&gaps)
            .map(|(t, &g)| (t[2] - plate_normal_traction(&inf, g)).abs())
            .fold(0.0, f64::max)
            / p_max();
        println!("patch half-width {:4.1} nm: max |t - (2.18)| / p_max = {err:.3e}", half / NM);
        assert!(err < last / 8.0, "error must fall at least 8x per doubling of the patch");
        last = err;
    }
    assert!(last < 1e-5);
    // Refinement changes nothing but rounding.
    let tg = [tgt([0.13 * NM, -0.07 * NM, 0.2 * NM], [0.0, 0.0, -1.0])];
    let coarse = mesh_traction(&inf, &flat_patch(3.2 * NM, 0.8 * NM), &tg)[0][2];
    for e in [0.4 * NM, 0.2 * NM, 0.1 * NM] {
        let fine = mesh_traction(&inf, &flat_patch(3.2 * NM, e), &tg)[0][2];
        assert!((fine - coarse).abs() < 1e-9 * p_max(), "e = {e:e}: {fine} vs {coarse}");
    }
    // With the cutoff: exact once the patch covers the cutoff disc.
    let law = law();
    let mesh = flat_patch(2.4 * NM, 0.8 * NM);
    for g in [0.15 * NM, 0.19 * NM, 0.5 * NM, 1.2 * NM] {
        let t = mesh_traction(&law, &mesh, &[tgt([0.05 * NM, 0.11 * NM, g], [0.0, 0.0, -1.0])])[0];
        assert!((t[2] - plate_normal_traction_truncated(&law, g)).abs() < 1e-9 * p_max());
    }
}

/// The target swept sideways over a flat partner meshed with the paper's
/// 0.8 nm elements, at gaps 0.15–1 nm, straight and with a tilted normal:
/// the normal traction varies by < 1e-3 p_max along the sweep and stays within
/// 1e-4 p_max of the truncated closed form (we see ~1e-11). A fixed 2x2 Gauss
/// rule on the same faces is off by tens of percent of p_max (asserted > 10 %).
#[test]
fn sweep_over_paper_elements_feels_no_bumps() {
    let law = law();
    let e = 0.8 * NM;
    let mesh = flat_patch(4.0 * NM, e);
    let tilt = 0.35f64;
    let normals = [[0.0, 0.0, -1.0], [tilt.sin() * 0.6, tilt.sin() * 0.8, -tilt.cos()]];
    let mut worst_var: f64 = 0.0;
    let mut worst_cf: f64 = 0.0;
    let mut worst_gauss: f64 = 0.0;
    for gap in [0.15 * NM, 0.19 * NM, 0.25 * NM, 0.4 * NM, 0.6 * NM, 1.0 * NM] {
        let mut gauss_err: f64 = 0.0;
        for m in normals {
            for y in [0.0, 0.13 * NM, 0.4 * NM] {
                let tg: Vec<Target> = (0..=48).map(|k| tgt([k as f64 * 2.0 * e / 48.0, y, gap], m)).collect();
                let t = mesh_traction(&law, &mesh, &tg);
                // t = sigma_zz (e_z . m) e_z for the plate.
                let want = plate_stress_zz_truncated(&law, gap) * m[2];
                let tz: Vec<f64> = t.iter().map(|t| t[2]).collect();
                let (lo, hi) = tz
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
                worst_var = worst_var.max((hi - lo) / p_max());
                worst_cf = worst_cf.max(tz.iter().map(|v| (v - want).abs()).fold(0.0, f64::max) / p_max());
                for t in &t {
                    assert!(t[0].abs() < 1e-12 * p_max() && t[1].abs() < 1e-12 * p_max());
                }
                for (k, tgt) in tg.iter().enumerate().step_by(4) {
                    let g = gauss_2x2(&law, &mesh, tgt)[2];
                    gauss_err = gauss_err.max((g - want).abs() / p_max());
                    let _ = k;
                }
            }
        }
        println!("gap {:.2} nm: fixed 2x2 Gauss off by {:.1} % of p_max", gap / NM, 100.0 * gauss_err);
        if gap <= 0.25 * NM {
            worst_gauss = worst_gauss.max(gauss_err);
        }
    }
    println!("sweep: max variation {worst_var:.2e} p_max, max |t - closed form| {worst_cf:.2e} p_max");
    // Round-off (7.4e-13 and 5.7e-13 of p_max when measured); bar: 1e-11,
    // far below the error of any fixed rule (tens of percent, below).
    assert!(worst_var < 1e-11 && worst_cf < 1e-11);
    assert!(
        worst_gauss > 0.1,
        "2x2 Gauss should be off by tens of percent near the gap: {worst_gauss}"
    );
}

/// (2.16) on a meshed partner with a fixed 2x2 Gauss rule per quad (what
/// the semi-analytic rule replaces), with the cutoff.
fn gauss_2x2(law: &LjParams, mesh: &Mesh, t: &Target) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (p, w) in quad_gauss_points(mesh, 2) {
        let s = sub(p.x, t.x);
        let psi = law.psi_truncated(norm(s));
        out = axpy(out, law.beta_product() * w * dot(s, t.n) * psi, p.n);
    }
    out
}

/// A meshed 5 nm sphere converges to the sphere closed form as it is refined
/// (the faces are warped; the error is geometric, O(h^2): the faces sag
/// inside the sphere): the error falls at least 2x per halving of the element
/// size (we see 2.6–3.6x), to below 1e-2 p_max at 0.16 nm elements.
#[test]
fn meshed_sphere_converges_to_closed_form() {
    let law = law();
    let r = 5.0 * NM;
    let dirs = [[0.0, 0.0, 1.0], [0.48, 0.36, 0.8], [0.6, -0.64, 0.48]];
    let gaps = [0.3 * NM, 0.5 * NM, 1.0 * NM];
    let mut last = f64::INFINITY;
    for n in [6, 12, 24, 48] {
        let mesh = cube_sphere([0.0; 3], r, n);
        let mut tg = vec![];
        let mut want = vec![];
        for d in dirs {
            let l = norm(d);
            let d = [d[0] / l, d[1] / l, d[2] / l];
            for g in gaps {
                let m = [-d[0], -d[1], -d[2]];
                tg.push(tgt(axpy([0.0; 3], r + g, d), m));
                // t = sigma . m with m = -d: t . m = sigma_zz.
                want.push(sphere_stress_truncated(&law, r + g, r)[1]);
            }
        }
        let t = mesh_traction(&law, &mesh, &tg);
        let err = t
            .iter()
            .zip(&tg)
            .zip(&want)
            .map(|((t, tg), w)| (dot(*t, tg.n) - w).abs())
            .fold(0.0, f64::max)
            / p_max();
        println!(
            "cube-sphere {n:2}x{n:2} per side (element ~{:.2} nm): max |t.n - closed form| / p_max = {err:.3e}, rate {:.2}",
            std::f64::consts::FRAC_PI_2 * r / n as f64 / NM,
            last / err
        );
        assert!(err < last / 2.0, "error must fall with refinement");
        last = err;
    }
    assert!(last < 1e-2);
}

/// Over two closed surfaces the total adhesive forces cancel (Newton's third
/// law survives the surface–surface form (2.10)/(2.13)); what is left is the
/// quadrature error of the outer integral over the target surfaces, which
/// falls with refinement. Two cubes facing each other across 0.3 nm, offset
/// sideways; two cube-spheres 0.4 nm apart.
/// Refines a pair of closed bodies through `levels`, printing the force
/// imbalance |F_a + F_b| / |F_a| and asserting it shrinks; returns the last.
fn balance_under_refinement(
    law: &LjParams,
    levels: &[usize],
    bodies: impl Fn(usize) -> (Mesh, Mesh),
    points: fn(&Mesh, usize) -> Vec<(Target, f64)>,
) -> f64 {
    let mut last = f64::INFINITY;
    for &n in levels {
        let (a, b) = bodies(n);
        let fa = total_force(law, &b, &points(&a, 3));
        let fb = total_force(law, &a, &points(&b, 3));
        let imbalance = norm([fa[0] + fb[0], fa[1] + fb[1], fa[2] + fb[2]]) / norm(fa);
        println!(
            "  {n:2}x{n:2} per side: F_a = {:+.4e} N (z), |F_a + F_b| / |F_a| = {imbalance:.3e}, rate {:.1}",
            fa[2],
            last / imbalance
        );
        assert!(imbalance < last, "imbalance must shrink with refinement");
        last = imbalance;
    }
    last
}

#[test]
fn forces_between_closed_surfaces_balance() {
    let law = law();
    // Different sizes and meshes, so no symmetry maps one body onto the other.
    println!("a 2 nm and a 1.5 nm cube, 0.3 nm apart (3x3 Gauss per face):");
    let cubes = |n| (cube([0.0; 3], 2.0 * NM, n), cube([0.37 * NM, 0.21 * NM, 2.3 * NM], 1.5 * NM, n + 1));
    assert!(balance_under_refinement(&law, &[2, 4, 8], cubes, quad_gauss_points) < 1e-5);
    println!("cube-spheres of 2 nm and 1.5 nm, 0.4 nm apart (order-3 rule on the fan triangles):");
    let spheres = |n| {
        (
            cube_sphere([0.0; 3], 2.0 * NM, n),
            cube_sphere([0.3 * NM, 0.2 * NM, 3.9 * NM], 1.5 * NM, n + 1),
        )
    };
    assert!(balance_under_refinement(&law, &[3, 6, 12], spheres, fan_gauss_points) < 1e-3);
}

fn targets_around_sphere(r: f64, count: usize) -> Vec<Target> {
    (0..count)
        .map(|k| {
            let u = (k as f64 + 0.5) / count as f64;
            let (z, phi) = (1.0 - 2.0 * u, 2.399_963 * k as f64);
            let s = (1.0 - z * z).sqrt();
            let d = [s * phi.cos(), s * phi.sin(), z];
            // Gaps 0.15 nm to 2 nm: some beyond the cutoff.
            let g = (0.15 + 1.85 * ((k * 7919) % count) as f64 / count as f64) * NM;
            tgt(axpy([0.0; 3], r + g, d), [-d[0] * 0.9 + 0.1, -d[1] * 0.9, -d[2] * 0.9])
        })
        .collect()
}

/// Bitwise identical tractions and stresses on a 1-thread and a 2-thread
/// rayon pool (each target sums its faces in a fixed order).
#[test]
fn deterministic_across_thread_counts() -> Result<(), Box<dyn std::error::Error>> {
    let law = law();
    let mesh = cube_sphere([0.0; 3], 3.0 * NM, 10);
    let tg = targets_around_sphere(3.0 * NM, 400);
    let pts: Vec<Vec3> = tg.iter().map(|t| t.x).collect();
    let partner_positions = v3s(&mesh.0);
    let partner = Partner::Mesh {
        positions: &partner_positions,
        faces: &mesh.1,
    };
    let run = |threads: usize| -> Result<_, Box<dyn std::error::Error>> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        Ok(pool.install(|| (tractions(&law, &partner, &tg), stresses(&law, &partner, &pts))))
    };
    let (t1, s1) = run(1)?;
    let (t2, s2) = run(2)?;
    let (t1, t2, s1, s2) = (t1?, t2?, s1?, s2?);
    let bits = |v: &[Vec3]| {
        v.iter()
            .flat_map(|x| x.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
            .collect::<Vec<u64>>()
    };
    assert_eq!(bits(&t1), bits(&t2));
    let sbits = |v: &[Tensor]| {
        v.iter()
            .flat_map(|x| x.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
            .collect::<Vec<u64>>()
    };
    assert_eq!(sbits(&s1), sbits(&s2));
    assert!(t1.iter().any(|t| t.norm() > 0.0) && t1.iter().any(|t| t.norm() == 0.0));
    Ok(())
}

/// The cell list gives bitwise the same tractions as testing every face.
#[test]
fn cell_list_equals_all_pairs() {
    let law = law();
    let mesh = cube_sphere([1.0 * NM, -2.0 * NM, 0.5 * NM], 3.0 * NM, 12);
    let mut tg = targets_around_sphere(3.0 * NM, 300);
    for t in tg.iter_mut() {
        t.x += v3([1.0 * NM, -2.0 * NM, 0.5 * NM]);
    }
    tg.push(tgt([50.0 * NM, 0.0, 0.0], [1.0, 0.0, 0.0]));
    let partner_positions = v3s(&mesh.0);
    let partner = Partner::Mesh {
        positions: &partner_positions,
        faces: &mesh.1,
    };
    let cell = tractions_with(
        &law,
        &partner,
        &tg,
        &Options {
            search: Search::CellList,
            ..Options::default()
        },
    )
    .unwrap();
    let all = tractions_with(
        &law,
        &partner,
        &tg,
        &Options {
            search: Search::AllPairs,
            ..Options::default()
        },
    )
    .unwrap();
    for (a, b) in cell.iter().zip(&all) {
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
    }
    assert_eq!(cell.last().unwrap(), &Vec3::zeros());
}

/// A triangle given as a quad with a repeated node is a triangle: a flat
/// patch cut into triangles gives the quad patch's traction (to rounding).
#[test]
fn triangles_as_degenerate_quads() {
    let law = law();
    let quads = flat_patch(2.4 * NM, 0.8 * NM);
    let tris: Vec<[u32; 4]> = quads
        .1
        .iter()
        .flat_map(|f| [[f[0], f[1], f[2], f[2]], [f[0], f[2], f[3], f[3]]])
        .collect();
    let tg = [tgt([0.1 * NM, 0.3 * NM, 0.17 * NM], [0.1, 0.0, -0.995])];
    let a = mesh_traction(&law, &quads, &tg)[0];
    let b = mesh_traction(&law, &(quads.0.clone(), tris), &tg)[0];
    for k in 0..3 {
        assert!((a[k] - b[k]).abs() < 1e-10 * p_max(), "{a:?} vs {b:?}");
    }
}

/// The energy density u = -tr(sigma) the solvers apply (edge integrals of
/// A0 in closed form) against the trace of the stress from the graded Gauss
/// rule at tolerance 1e-14, on flat quads (one polygon each), a warped
/// sphere mesh (fan triangles) and a tilted patch whose plane passes close
/// to the targets (the C = 0 branch with |d| > |h|), and against the plate
/// closed form above a flat patch larger than the cutoff.
#[test]
fn energy_density_closed_form_matches_quadrature() {
    let law = law();
    let exact = Options {
        tolerance: 1e-14,
        ..Options::default()
    };
    let e = 0.8 * NM;
    let flat = flat_patch(4.0 * NM, e);
    let sphere = cube_sphere([0.0, 0.0, -4.0 * NM], 4.0 * NM, 6);
    let mut tilted = (vec![], vec![]);
    grid(
        &mut tilted,
        [-2.0 * NM, -2.0 * NM, 0.0],
        [4.0 * NM, 0.0, 1.5 * NM],
        [0.0, 4.0 * NM, 0.0],
        5,
        5,
    );
    let mut worst: f64 = 0.0;
    let mut points = 0;
    for (name, mesh) in [("flat", &flat), ("sphere", &sphere), ("tilted", &tilted)] {
        let pos = v3s(&mesh.0);
        let closed = PartnerMesh::new(&law, &pos, &mesh.1).expect("mesh");
        let graded = PartnerMesh::with_options(&law, &pos, &mesh.1, &exact).expect("mesh");
        let mut mesh_worst: f64 = 0.0;
        for gap in [0.12, 0.19, 0.3, 0.6, 1.0, 1.45] {
            for k in 0..=24 {
                // Across a face, over a node and an edge, and beyond the patch's edge.
                let (x, y) = (k as f64 * 0.21 * NM - 2.3 * NM, 0.37 * NM * (k % 5) as f64 - 0.6 * NM);
                let top = match name {
                    "sphere" => {
                        let r = (x * x + y * y).min(9.0 * NM * NM);
                        (16.0 * NM * NM - r).sqrt() - 4.0 * NM
                    }
                    "tilted" => 1.5 / 4.0 * (x + 2.0 * NM),
                    _ => 0.0,
                };
                let p = v3([x, y, top + gap * NM]);
                let a = closed.energy_density(p);
                let b = -graded.stress(p).trace();
                mesh_worst = mesh_worst.max((a - b).abs() / p_max().max(b.abs()));
                points += 1;
            }
        }
        println!("{name}: max |u_closed - u_graded| = {mesh_worst:.2e} of max(|u|, p_max)");
        worst = worst.max(mesh_worst);
    }
    // Both are the same integral (measured: 7.7e-16, 9.0e-13, 3.0e-14).
    // Bar 1e-11 (round-off; a wrong power or coefficient is off by percents).
    assert!(points > 400 && worst < 1e-11, "closed form off the quadrature by {worst:.2e}");
    // Above a flat patch wider than the cutoff the energy density is the
    // plate's: u = -tr(sigma) = -sigma_zz.
    let pos = v3s(&flat.0);
    let mesh = PartnerMesh::new(&law, &pos, &flat.1).expect("mesh");
    for gap in [0.15, 0.19, 0.4, 1.0] {
        let u = mesh.energy_density(v3([0.11 * NM, -0.07 * NM, gap * NM]));
        let want = -plate_stress_zz_truncated(&law, gap * NM);
        assert!((u - want).abs() < 1e-11 * p_max(), "gap {gap} nm: u {u} against the plate's {want}");
    }
}

/// The batched energy densities (one neighbour search per chunk of
/// consecutive targets) are bitwise the per-point ones, for the cell list
/// and for all pairs, on one and on two threads, with targets scattered so
/// that chunks are wide and some lie beyond the cutoff; and the closest
/// point found through the cell list is all pairs' one.
#[test]
fn batched_energy_densities_equal_per_point() -> Result<(), Box<dyn std::error::Error>> {
    let law = law();
    let mesh = cube_sphere([0.0; 3], 3.0 * NM, 10);
    let mut tg = targets_around_sphere(3.0 * NM, 400);
    // Every seventh target jumps across the sphere: a chunk then spans it.
    for (k, t) in tg.iter_mut().enumerate().filter(|(k, _)| k % 7 == 0) {
        t.x = -t.x * (1.0 + 0.01 * (k % 5) as f64);
    }
    let pos = v3s(&mesh.0);
    // The closest point visits the cell list's faces unsorted: the same
    // answer (face, weights, gap) as all pairs in ascending order.
    let cells = PartnerMesh::new(&law, &pos, &mesh.1)?;
    let all = PartnerMesh::with_options(
        &law,
        &pos,
        &mesh.1,
        &Options {
            search: Search::AllPairs,
            ..Options::default()
        },
    )?;
    let found = tg.iter().filter(|t| cells.closest(t.x).is_some()).count();
    assert!(found > 100 && tg.iter().all(|t| cells.closest(t.x) == all.closest(t.x)));
    for search in [Search::CellList, Search::AllPairs] {
        let m = PartnerMesh::with_options(
            &law,
            &pos,
            &mesh.1,
            &Options {
                search,
                ..Options::default()
            },
        )?;
        let single: Vec<u64> = tg.iter().map(|t| m.energy_density(t.x).to_bits()).collect();
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
            let batch: Vec<u64> = pool.install(|| m.energy_densities(&tg)).iter().map(|u| u.to_bits()).collect();
            assert_eq!(batch, single, "{search:?}, {threads} threads");
        }
        assert!(single.iter().any(|&u| f64::from_bits(u) != 0.0) && single.iter().any(|&u| f64::from_bits(u) == 0.0));
    }
    Ok(())
}

/// A drop resting on a plate: a cube-sphere of 2.5 nm whose cap below a
/// third of its radius is pressed flat onto the law's equilibrium gap above
/// a flat patch, both of elements near the paper's 0.8 nm. Where the flat
/// contact meets the free surface (the contact line) the gap goes from 0.2
/// to 1 nm within one face, and inside the contact it sits at the law's
/// zero, where pm changes of the gap change the traction by 8.5e19 Pa/m.
fn drop_on_patch(law: &LjParams) -> [(Vec<Vec3>, Vec<[u32; 4]>); 2] {
    let r = 2.5 * NM;
    let a0 = equilibrium_gap_truncated(law);
    let mut drop = cube_sphere([0.11 * NM, 0.07 * NM, 0.0], r, 6);
    let flat = -r / 3.0;
    for x in drop.0.iter_mut() {
        x[2] = x[2].max(flat) - flat + a0;
    }
    let patch = flat_patch(4.2 * NM, 0.7 * NM);
    [(v3s(&drop.0), drop.1), (v3s(&patch.0), patch.1)]
}

/// Action and reaction through the user's path: each body integrates the
/// other's traction over its own faces with `PreparedPartner::target_loads`,
/// and the two forces cancel, |F_drop + F_patch| / Σ|t| da, to 1e-3 (the
/// drop is closed, so the exact double integrals cancel; measured 1.9e-4).
/// The plain rule (4 fan triangles, 12 points per face, the same tractions)
/// is off by more than 10 times as much (measured 5.3e-3). The tractions
/// the refinement computed are the partner's tractions at the rule's
/// points, bit for bit.
#[test]
fn target_loads_balance_across_a_contact_line() -> Result<(), Box<dyn std::error::Error>> {
    let law = law();
    let [(dx, df), (px, pf)] = drop_on_patch(&law);
    let on_drop = PreparedPartner::new(
        &law,
        &Partner::Mesh {
            positions: &px,
            faces: &pf,
        },
    )?;
    let on_patch = PreparedPartner::new(
        &law,
        &Partner::Mesh {
            positions: &dx,
            faces: &df,
        },
    )?;
    let (ld, lp) = (on_drop.target_loads(&dx, &df)?, on_patch.target_loads(&px, &pf)?);
    let imbalance = |fa: Vec3, fb: Vec3, scale: f64| (fa + fb).norm() / scale;
    let scale = ld.force_abs_n().max(lp.force_abs_n());
    let adaptive = imbalance(ld.force(), lp.force(), scale);
    let plain = |partner: &PreparedPartner, x: &[Vec3], f: &[[u32; 4]]| -> Result<Vec3, AdhesionError> {
        let points = fem::SurfaceQuadrature::uniform(f.len()).points(x, f);
        let t = partner.tractions(&points)?;
        Ok(t.iter().zip(&points).map(|(t, q)| t * q.da).sum())
    };
    let fixed = imbalance(plain(&on_drop, &dx, &df)?, plain(&on_patch, &px, &pf)?, scale);
    println!(
        "drop {:+.4e} N, patch {:+.4e} N (z); imbalance {adaptive:.2e} adaptive ({} and {} points), {fixed:.2e} plain",
        ld.force().z,
        lp.force().z,
        ld.points.len(),
        lp.points.len()
    );
    assert!(ld.force().z < -1e-9, "the patch pulls the drop down: {}", ld.force());
    assert!(adaptive < 1e-3, "{adaptive:e}");
    assert!(fixed > 10.0 * adaptive, "the plain rule {fixed:e} against {adaptive:e}");
    for loads in [&ld, &lp] {
        let partner = if std::ptr::eq(loads, &ld) { &on_drop } else { &on_patch };
        let fresh = partner.tractions(&loads.points)?;
        assert!(fresh
            .iter()
            .zip(&loads.tractions)
            .all(|(a, b)| a.map(f64::to_bits) == b.map(f64::to_bits)));
    }
    Ok(())
}
