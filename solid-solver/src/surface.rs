//! Gurtin–Murdoch surface stress on the substrate's wetted face, as membrane
//! elements on its boundary quads (seed eq. (3.13), (3.16)-(3.18)).
//!
//! # The surface energy
//!
//! Each membrane quad carries the stored energy per *reference* area
//!
//! W_s = gamma_S J_s + lambda_S/2 tr(E_s)^2 + mu_S E_s:E_s,
//!
//! where E_s = (g_ab - G_ab)/2 is the surface Green strain built from the
//! current and reference surface metrics g_ab = g_a . g_b, G_ab = G_a . G_b
//! (g_a = dx/dxi_a the covariant tangents), traces and contractions use the
//! reference inverse metric G^ab, and J_s = sqrt(det g / det G) is the area
//! ratio. The nodal forces are minus the exact gradient of sum_q W_s dA_q,
//!
//! f_a = - sum_q w_q sqrt(det G) S^ab dN_a/dxi_a g_b,
//! S^ab = gamma_S J_s g^ab + lambda_S tr(E_s) G^ab + 2 mu_S (G^-1 E_s G^-1)^ab,
//!
//! so the discrete model conserves energy and is objective (it depends on x
//! only through the metric g_ab).
//!
//! # Relation to (3.18)
//!
//! Linearising the first Piola–Kirchhoff surface stress dW_s/dF_s about the
//! reference state, with H = grad_s u and eps_s = sym(P H P):
//! gamma_S J_s F_s^-T -> gamma_S [(1 + tr eps_s) P - H_t^T + (normal part of H)]
//! = gamma_S P + gamma_S tr(eps_s) P - 2 gamma_S eps_s + gamma_S grad_s u, and
//! the quadratic terms give lambda_S tr(eps_s) P + 2 mu_S eps_s. Together
//!
//! sigma_S = gamma_S P + 2 (mu_S - gamma_S) eps_s + (lambda_S + gamma_S) tr(eps_s) P + gamma_S grad_s u,
//!
//! which is (3.18) term by term: the printed small-strain law is the
//! linearisation of W_s. (The elastic tensor of (3.17) inserted into (3.13)
//! would give 2 mu_S eps_s instead of 2 (mu_S - gamma_S) eps_s; (3.18), the
//! Gurtin–Murdoch form, is the one reproduced here, and it follows from the
//! energy above.) The surface strain of (3.20) projects the bulk Almansi
//! strain; E_s here is the membrane's own Green strain, which agrees to first
//! order and needs no bulk deformation gradient.
//!
//! # Stability with negative surface constants
//!
//! The paper's copper surface has mu_S = -8.6 N/m: the membrane alone is
//! unstable in in-plane shear, and lambda_S + 2 mu_S = -1.6 N/m also in
//! in-plane stretch. The bulk stabilises it: for a surface shear wave
//! u_y = a sin(k x) on a half-space of shear modulus G, the energy per area is
//! a^2/4 (G k + mu_S k^2), positive only for k < G / |mu_S|. The continuum
//! therefore has unstable wavelengths below 2 pi |mu_S| / G (1.2 nm for
//! copper), and a discretisation is stable only while it cannot resolve
//! them. For the shortest mesh mode, a surface zigzag of wavelength 2 h over
//! one element layer of thickness t_e, the membrane energy per area is
//! 2 mu_S a^2 / h^2 and the bulk's G a^2 [2 t_e / (3 h^2) + 1 / (6 t_e)], so
//! the mesh is stable for
//!
//! G > G_crit = 12 |mu_S| t_e / (4 t_e^2 + h^2).
//!
//! On the paper's substrate (t_e = 1.5 nm, smallest in-plane size about
//! 1 nm) this gives G_crit of about 1.5e10 Pa; the tangent stiffness at the
//! surface-tension equilibrium (`tests/stability.rs`, Sylvester inertia of
//! its LDL^T factors) first loses positive definiteness at E = 4.6e10 Pa
//! (G = 1.7e10 Pa), so copper (E = 1.2e11 Pa) is stable with a margin of
//! 2.6. Below that stiffness the flat surface wrinkles at the element scale
//! (0.8 nm amplitude at E = 40 GPa, arrested by the bulk's nonlinearity).
//! For cubic elements (t_e = h) the limit is h = 2.4 |mu_S| / G = 0.46 nm
//! for copper (confirmed numerically: 0.459 nm): refining the copper
//! surface mesh below about 0.46 nm makes it unstable, as the continuum is.

use crate::Vec3;
use fem::quad4::{tangents, DN_GAUSS, N_GAUSS};
use fem::{SurfaceMesh, SurfacePoint};

/// Surface parameters of the solid's wetted face (seed eq. (3.17)-(3.18)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceParams {
    /// Surface tension gamma_S, N/m.
    pub gamma_s_n_per_m: f64,
    /// Surface Lamé constant lambda_S, N/m (may be negative).
    pub lambda_s_n_per_m: f64,
    /// Surface Lamé constant mu_S, N/m (may be negative).
    pub mu_s_n_per_m: f64,
}

impl SurfaceParams {
    /// The paper's copper surface (seed §4(b), from Choi et al.):
    /// gamma_S = 1.0398 N/m, lambda_S = 15.6 N/m, mu_S = -8.6 N/m.
    pub fn copper() -> Self {
        Self {
            gamma_s_n_per_m: 1.0398,
            lambda_s_n_per_m: 15.6,
            mu_s_n_per_m: -8.6,
        }
    }

    /// True when all three parameters are zero (no membrane).
    pub fn is_zero(&self) -> bool {
        self.gamma_s_n_per_m == 0.0 && self.lambda_s_n_per_m == 0.0 && self.mu_s_n_per_m == 0.0
    }

    /// Linearised in-plane stiffness of the membrane under uniaxial strain
    /// with the other in-plane strain held at zero, lambda_S + 2 mu_S, N/m.
    pub fn uniaxial_stiffness_n_per_m(&self) -> f64 {
        self.lambda_s_n_per_m + 2.0 * self.mu_s_n_per_m
    }
}

/// One Gauss point of a membrane quad, with its reference geometry.
#[derive(Clone, Copy, Debug)]
pub(crate) struct MembraneGp {
    /// dN_a/dxi_alpha, [alpha][a].
    dn: [[f64; 4]; 2],
    /// Reference metric G_ab.
    g0: [[f64; 2]; 2],
    /// Reference inverse metric G^ab.
    g0inv: [[f64; 2]; 2],
    /// det G_ab.
    det_g0: f64,
    /// Gauss weight times sqrt(det G): the reference area of the point, m².
    da0: f64,
}

/// A membrane element: a boundary quad with its Gauss points.
#[derive(Clone, Debug)]
pub(crate) struct MembraneQuad {
    /// Global node indices, counter-clockwise seen from outside.
    pub nodes: [usize; 4],
    /// The bulk element this face belongs to.
    pub element: usize,
    gp: [MembraneGp; 4],
}

/// Result of one membrane quad: nodal forces, energy and the smallest area ratio.
#[derive(Clone, Copy, Debug)]
pub(crate) struct MembraneOut {
    /// Nodal forces -dW/dx_a, N.
    pub f: [Vec3; 4],
    /// Surface energy of the quad, J.
    pub energy: f64,
    /// Smallest J_s over the Gauss points.
    pub min_js: f64,
}

impl Default for MembraneOut {
    fn default() -> Self {
        Self {
            f: [Vec3::zeros(); 4],
            energy: 0.0,
            min_js: 1.0,
        }
    }
}

fn inv2(m: [[f64; 2]; 2]) -> ([[f64; 2]; 2], f64) {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    ([[m[1][1] / det, -m[0][1] / det], [-m[1][0] / det, m[0][0] / det]], det)
}

fn metric(g: &[Vec3; 2]) -> [[f64; 2]; 2] {
    let m01 = g[0].dot(&g[1]);
    [[g[0].dot(&g[0]), m01], [m01, g[1].dot(&g[1])]]
}

impl MembraneQuad {
    /// Precomputes the reference geometry of a quad with nodes `nodes` at
    /// reference positions `x0`.
    pub fn new(nodes: [usize; 4], element: usize, x0: &[Vec3; 4]) -> Self {
        // The 2x2 Gauss rule (weights 1).
        let gp = DN_GAUSS.map(|dn| {
            let g0 = metric(&tangents(&dn, x0));
            let (g0inv, det_g0) = inv2(g0);
            MembraneGp {
                dn,
                g0,
                g0inv,
                det_g0,
                da0: det_g0.sqrt(),
            }
        });
        Self { nodes, element, gp }
    }

    /// Nodal forces and energy of W_s (module docs) at current positions `x`.
    pub fn forces(&self, x: &[Vec3; 4], p: &SurfaceParams) -> MembraneOut {
        let (gam, lam, mu) = (p.gamma_s_n_per_m, p.lambda_s_n_per_m, p.mu_s_n_per_m);
        let mut out = MembraneOut {
            f: [Vec3::zeros(); 4],
            energy: 0.0,
            min_js: f64::INFINITY,
        };
        for q in &self.gp {
            let g = tangents(&q.dn, x);
            let gm = metric(&g);
            // Surface Green strain (covariant) and its mixed form M = G^-1 E.
            let e = [
                [0.5 * (gm[0][0] - q.g0[0][0]), 0.5 * (gm[0][1] - q.g0[0][1])],
                [0.5 * (gm[1][0] - q.g0[1][0]), 0.5 * (gm[1][1] - q.g0[1][1])],
            ];
            let gi = q.g0inv;
            let mut m = [[0.0; 2]; 2];
            for i in 0..2 {
                for j in 0..2 {
                    m[i][j] = gi[i][0] * e[0][j] + gi[i][1] * e[1][j];
                }
            }
            let tr = m[0][0] + m[1][1];
            let ee = m[0][0] * m[0][0] + 2.0 * m[0][1] * m[1][0] + m[1][1] * m[1][1];
            let (ginv, det_g) = inv2(gm);
            let js = (det_g / q.det_g0).sqrt();
            out.min_js = out.min_js.min(js);
            // S^ab = gamma J g^ab + lambda tr G^ab + 2 mu (G^-1 E G^-1)^ab.
            let mut s = [[0.0; 2]; 2];
            for i in 0..2 {
                for j in 0..2 {
                    let mgi = m[i][0] * gi[0][j] + m[i][1] * gi[1][j];
                    s[i][j] = gam * js * ginv[i][j] + lam * tr * gi[i][j] + 2.0 * mu * mgi;
                }
            }
            out.energy += q.da0 * (gam * js + 0.5 * lam * tr * tr + mu * ee);
            for a in 0..4 {
                let mut fa = Vec3::zeros();
                for al in 0..2 {
                    for be in 0..2 {
                        fa += g[be] * (s[al][be] * q.dn[al][a]);
                    }
                }
                out.f[a] -= fa * q.da0;
            }
        }
        out
    }

    /// Tangent stiffness d(-f)/dx (12x12, node-major) by central differences
    /// of [`MembraneQuad::forces`], with a step of 1e-6 of the current size.
    pub fn tangent(&self, x: &[Vec3; 4], p: &SurfaceParams) -> nalgebra::SMatrix<f64, 12, 12> {
        let size = (x[2] - x[0]).norm().max((x[3] - x[1]).norm());
        let h = 1e-6 * size;
        let mut k = nalgebra::SMatrix::<f64, 12, 12>::zeros();
        for b in 0..4 {
            for j in 0..3 {
                let mut xp = *x;
                let mut xm = *x;
                xp[b][j] += h;
                xm[b][j] -= h;
                let fp = self.forces(&xp, p).f;
                let fm = self.forces(&xm, p).f;
                for a in 0..4 {
                    for i in 0..3 {
                        k[(3 * a + i, 3 * b + j)] = -(fp[a][i] - fm[a][i]) / (2.0 * h);
                    }
                }
            }
        }
        // Symmetrise the round-off (the exact Hessian is symmetric).
        (k + k.transpose()) * 0.5
    }
}

/// The interface surface (the face set that receives external tractions):
/// its quads over the mesh nodes, and the same surface in a local node
/// numbering ([`SurfaceMesh`], what the partner sees). Tractions live at the
/// 2x2 Gauss points of the quads, face-major ([`fem::surface::gauss_points`]).
#[derive(Clone, Debug)]
pub struct InterfaceSurface {
    /// Quads as global node indices.
    pub quads: Vec<[usize; 4]>,
    /// The local numbering: global node of each local node (ascending) and
    /// the quads over the local nodes.
    pub local: SurfaceMesh,
}

impl InterfaceSurface {
    /// The surface over the given quads (global node indices).
    pub fn new(quads: Vec<[usize; 4]>) -> Self {
        let local = SurfaceMesh::from_corner_faces(&quads);
        Self { quads, local }
    }

    /// Number of quadrature points (4 per quad).
    pub fn n_points(&self) -> usize {
        4 * self.quads.len()
    }

    /// Quadrature points at positions `x` (all mesh nodes), quad-major.
    pub fn points(&self, x: &[Vec3]) -> Vec<SurfacePoint> {
        fem::surface::gauss_points(x, &self.quads)
    }

    /// Adds the consistent nodal forces sum_q N_a t_q da_q of point tractions
    /// `t` (Pa, per current area, quad-major) at positions `x` into `f`.
    pub fn add_traction_forces(&self, x: &[Vec3], t: &[Vec3], f: &mut [Vec3]) {
        fem::surface::add_traction_forces(x, &self.quads, t, f);
    }

    /// Interpolates per-node tractions (local numbering) to the quadrature points.
    pub fn nodal_to_points(&self, t_nodes: &[Vec3]) -> Vec<Vec3> {
        let mut out = Vec::with_capacity(self.n_points());
        for face in &self.local.faces {
            for n in &N_GAUSS {
                out.push(fem::quad4::interpolate(n, &face.map(|a| t_nodes[a])));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(h: f64) -> [Vec3; 4] {
        [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(h, 0.0, 0.0),
            Vec3::new(h, h, 0.0),
            Vec3::new(0.0, h, 0.0),
        ]
    }

    fn skewed() -> [Vec3; 4] {
        [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.2, 0.1, 0.0),
            Vec3::new(1.4, 0.9, 0.05),
            Vec3::new(-0.1, 1.1, 0.0),
        ]
    }

    #[test]
    fn forces_are_the_energy_gradient() {
        let x0 = skewed();
        let m = MembraneQuad::new([0, 1, 2, 3], 0, &x0);
        let p = SurfaceParams::copper();
        let mut x = x0;
        x[1] += Vec3::new(0.03, -0.02, 0.04);
        x[2] += Vec3::new(-0.05, 0.01, 0.02);
        let out = m.forces(&x, &p);
        let h = 1e-6;
        for a in 0..4 {
            for i in 0..3 {
                let (mut xp, mut xm) = (x, x);
                xp[a][i] += h;
                xm[a][i] -= h;
                let num = -(m.forces(&xp, &p).energy - m.forces(&xm, &p).energy) / (2.0 * h);
                assert!((num - out.f[a][i]).abs() < 1e-6, "{a} {i}: {num} vs {}", out.f[a][i]);
            }
        }
    }

    #[test]
    fn pure_tension_gives_line_forces_and_area_energy() {
        // gamma only, undeformed square: energy gamma A, forces gamma * edge / 2
        // pulling each corner inwards along both edges.
        let h = 2.0;
        let x = square(h);
        let m = MembraneQuad::new([0, 1, 2, 3], 0, &x);
        let p = SurfaceParams {
            gamma_s_n_per_m: 0.7,
            ..Default::default()
        };
        let out = m.forces(&x, &p);
        assert!((out.energy - 0.7 * h * h).abs() < 1e-12);
        let want = Vec3::new(0.7 * h / 2.0, 0.7 * h / 2.0, 0.0);
        assert!((out.f[0] - want).norm() < 1e-12, "{:?}", out.f[0]);
        // Objectivity: a rigid rotation leaves the energy and rotates forces.
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -1.1, 2.0);
        let xr = x.map(|p| r * p);
        let out_r = m.forces(&xr, &SurfaceParams::copper());
        let out_0 = m.forces(&x, &SurfaceParams::copper());
        assert!((out_r.energy - out_0.energy).abs() < 1e-12);
        for a in 0..4 {
            assert!((out_r.f[a] - r * out_0.f[a]).norm() < 1e-12);
        }
    }

    #[test]
    fn linearisation_matches_eq_3_18() {
        // Uniaxial in-plane stretch eps along x of a unit square: (3.18) gives
        // sigma_xx = gamma + 2 (mu - gamma) eps + (lambda + gamma) eps + gamma eps
        // = gamma + (lambda + 2 mu) eps; the force on the x = 1 edge is sigma_xx * 1.
        let p = SurfaceParams {
            gamma_s_n_per_m: 1.0398,
            lambda_s_n_per_m: 15.6,
            mu_s_n_per_m: -8.6,
        };
        let x0 = square(1.0);
        let m = MembraneQuad::new([0, 1, 2, 3], 0, &x0);
        let eps = 1e-6;
        let x = x0.map(|v| Vec3::new(v.x * (1.0 + eps), v.y, v.z));
        let out = m.forces(&x, &p);
        let edge_force = -(out.f[1].x + out.f[2].x);
        let want = p.gamma_s_n_per_m + (p.lambda_s_n_per_m + 2.0 * p.mu_s_n_per_m) * eps;
        assert!((edge_force - want).abs() < 1e-10, "{edge_force} vs {want}");
        // The tangential (y) edge force under shear u_x = eps y: (3.18) gives
        // sigma_xy = 2 (mu - gamma) eps/2 + gamma * eps (grad u, xy component
        // is d u_x / d y = eps acting on the y = 1 edge).
        let x = x0.map(|v| Vec3::new(v.x + eps * v.y, v.y, v.z));
        let out = m.forces(&x, &p);
        let fx_top = -(out.f[2].x + out.f[3].x);
        let want = (p.mu_s_n_per_m - p.gamma_s_n_per_m) * eps + p.gamma_s_n_per_m * eps;
        assert!((fx_top - want).abs() < 1e-10, "{fx_top} vs {want}");
    }

    #[test]
    fn nodal_tractions_interpolate_to_the_points() {
        let s = InterfaceSurface::new(vec![[10, 11, 12, 13]]);
        assert_eq!(s.local.nodes, vec![10, 11, 12, 13]);
        let t = vec![Vec3::new(1.0, 0.0, 0.0); 4];
        assert!(s.nodal_to_points(&t).iter().all(|p| (p - t[0]).norm() < 1e-15));
    }

    #[test]
    fn traction_forces_integrate_pressure() {
        let x = square(3.0).to_vec();
        let s = InterfaceSurface::new(vec![[0, 1, 2, 3]]);
        let mut f = vec![Vec3::zeros(); 4];
        let t = vec![Vec3::new(0.0, 0.0, -2.0); 4];
        s.add_traction_forces(&x, &t, &mut f);
        let total: Vec3 = f.iter().sum();
        assert!((total.z + 18.0).abs() < 1e-12);
        let pts = s.points(&x);
        assert!((pts.iter().map(|p| p.da).sum::<f64>() - 9.0).abs() < 1e-12);
        assert!((pts[0].n - Vec3::z()).norm() < 1e-15);
    }
}
