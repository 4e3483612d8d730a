//! The hex8 kernel of the compressible Newtonian liquid, eq. (2.3):
//!
//! ```text
//! sigma = kappa ln(J) I + mu (L + L^T),     L = grad v,   J = rho_0 / rho.
//! ```
//!
//! Mean dilatation (Nagtegaal, Simo–Taylor–Pister): the volumetric part uses
//! one element-constant `J̄ = v_e / V_e` (current over reference element
//! volume), so the pressure `p = -kappa ln J̄` is constant on the element and
//! the nearly incompressible liquid does not lock. The viscous part
//! `mu (L + L^T)` is evaluated at the 2x2x2 Gauss points.
//!
//! The nodal force of element `e` on its node `a` (the negative internal
//! force, in N) is
//!
//! ```text
//! F_a = -∫_e sigma grad N_a dv
//!     =  p ∂v_e/∂x_a  -  Σ_q  mu (L_q + L_q^T) cof(J_q) dN_a/dxi(q),
//! ```
//!
//! with `cof(J) = det(J) J^-T` the cofactor of the isoparametric Jacobian
//! `J = dx/dxi`, so that `grad N_a det J = cof(J) dN_a/dxi` and
//! `∂v_e/∂x_a = Σ_q cof(J_q) dN_a/dxi(q)`. The 2x2x2 rule integrates both the
//! element volume and its gradient exactly (the integrands are at most
//! quadratic in each reference coordinate), so the pressure force is the exact
//! gradient of the stored energy `Σ_e V_e W(J̄_e)`, `W(J) = kappa (J ln J - J + 1)`,
//! `W'(J) = kappa ln J` (see [`stored_energy_density`]).
//!
//! Rigid motions give zero force: a translation leaves every Jacobian (and
//! velocity gradient) unchanged, a rotation leaves `det J` unchanged and makes
//! `L` skew, so `L + L^T = 0`.

use crate::Vec3;
use fem::hex8::DN_GAUSS;
use fem::quadrature::GAUSS2;

/// The material constants the kernel needs (eq. 2.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KernelMaterial {
    /// Bulk modulus kappa, Pa.
    pub bulk_modulus_pa: f64,
    /// Dynamic viscosity mu, Pa s.
    pub viscosity_pa_s: f64,
}

/// What one element contributes and reports in one force evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementResponse {
    /// Nodal forces on the element's eight nodes, N (pressure plus viscous).
    pub force: [Vec3; 8],
    /// Current element volume v_e, m³.
    pub volume_m3: f64,
    /// Smallest det(dx/dxi) over the Gauss points (volume per unit reference
    /// volume, m³); non-positive means the element is inverted.
    pub min_det: f64,
}

/// Pressure p = -kappa ln J̄ of the mean-dilatation element (eq. 2.3), Pa.
/// Non-positive `j_bar` gives +inf or NaN, which the solver's guards catch.
#[inline]
pub fn pressure(bulk_modulus_pa: f64, j_bar: f64) -> f64 {
    -bulk_modulus_pa * j_bar.ln()
}

/// Stored volumetric energy per unit reference volume, W(J) = kappa (J ln J - J + 1),
/// J/m³. Its derivative W'(J) = kappa ln J is the hydrostatic stress of (2.3),
/// so the pressure forces are minus the gradient of `Σ_e V_e W(J̄_e)`.
#[inline]
pub fn stored_energy_density(bulk_modulus_pa: f64, j: f64) -> f64 {
    bulk_modulus_pa * (j * j.ln() - j + 1.0)
}

/// Cofactor matrix of a 3x3 matrix given by columns `c[0..3]`: the columns of
/// cof(J) = det(J) J^-T are the cross products of the other two columns.
#[inline]
fn cofactor_columns(c: &[Vec3; 3]) -> [Vec3; 3] {
    [c[1].cross(&c[2]), c[2].cross(&c[0]), c[0].cross(&c[1])]
}

/// Volume and exact volume gradient ∂v_e/∂x_a of a hex8 with nodes `x`, m³ and m².
pub fn volume_and_gradient(x: &[Vec3; 8]) -> (f64, [Vec3; 8]) {
    let mut vol = 0.0;
    let mut grad = [Vec3::zeros(); 8];
    for dn in &DN_GAUSS {
        let j = jacobian_columns(x, dn);
        let cof = cofactor_columns(&j);
        vol += j[0].dot(&cof[0]);
        for a in 0..8 {
            grad[a] += cof[0] * dn[0][a] + cof[1] * dn[1][a] + cof[2] * dn[2][a];
        }
    }
    (vol, grad)
}

/// Columns `dx/dxi_j` of the isoparametric Jacobian at one Gauss point.
#[inline]
fn jacobian_columns(x: &[Vec3; 8], dn: &[[f64; 8]; 3]) -> [Vec3; 3] {
    let mut c = [Vec3::zeros(); 3];
    for a in 0..8 {
        c[0] += x[a] * dn[0][a];
        c[1] += x[a] * dn[1][a];
        c[2] += x[a] * dn[2][a];
    }
    c
}

/// Nodal forces of one liquid element (see the module docs), written
/// directly from the formula with the reference gradients of [`DN_GAUSS`].
/// [`element_response`] computes the same in the monomial basis, faster; this
/// version is the reference it is tested against.
///
/// `x`: current nodal positions, m; `v`: nodal velocities, m/s;
/// `ref_volume_m3`: reference volume V_e, m³ (where p = 0).
pub fn element_response_reference(x: &[Vec3; 8], v: &[Vec3; 8], ref_volume_m3: f64, m: &KernelMaterial) -> ElementResponse {
    let &KernelMaterial {
        bulk_modulus_pa: kappa,
        viscosity_pa_s: mu,
    } = m;
    // Per Gauss point: cof(J_q) and the viscous stress times it, sigma_v cof(J_q).
    let mut cof_q = [[Vec3::zeros(); 3]; 8];
    let mut visc_q = [[Vec3::zeros(); 3]; 8];
    let mut volume = 0.0;
    let mut min_det = f64::INFINITY;
    for (q, dn) in DN_GAUSS.iter().enumerate() {
        let jc = jacobian_columns(x, dn);
        let vc = jacobian_columns(v, dn); // dv/dxi_j
        let cof = cofactor_columns(&jc);
        let det = jc[0].dot(&cof[0]);
        min_det = min_det.min(det);
        volume += det;
        // L = (dv/dxi) J^-1 = (dv/dxi) cof^T / det:  L_ik = Σ_j vc_j[i] cof_j[k] / det.
        let inv_det = 1.0 / det;
        let mut l = [[0.0; 3]; 3];
        for i in 0..3 {
            for k in 0..3 {
                l[i][k] = (vc[0][i] * cof[0][k] + vc[1][i] * cof[1][k] + vc[2][i] * cof[2][k]) * inv_det;
            }
        }
        // sigma_v = mu (L + L^T)   (eq. 2.3, viscous part)
        let mut s = [[0.0; 3]; 3];
        for i in 0..3 {
            for k in 0..3 {
                s[i][k] = mu * (l[i][k] + l[k][i]);
            }
        }
        // Columns of sigma_v cof(J).
        for j in 0..3 {
            let c = cof[j];
            visc_q[q][j] = Vec3::new(
                s[0][0] * c[0] + s[0][1] * c[1] + s[0][2] * c[2],
                s[1][0] * c[0] + s[1][1] * c[1] + s[1][2] * c[2],
                s[2][0] * c[0] + s[2][1] * c[1] + s[2][2] * c[2],
            );
        }
        cof_q[q] = cof;
    }
    // Mean dilatation: J̄ = v_e / V_e, p = -kappa ln J̄ (eq. 2.3, volumetric part).
    let p = pressure(kappa, volume / ref_volume_m3);
    let mut force = [Vec3::zeros(); 8];
    for (q, dn) in DN_GAUSS.iter().enumerate() {
        // (p I - sigma_v) cof(J_q), column by column.
        let t = [
            cof_q[q][0] * p - visc_q[q][0],
            cof_q[q][1] * p - visc_q[q][1],
            cof_q[q][2] * p - visc_q[q][2],
        ];
        for a in 0..8 {
            force[a] += t[0] * dn[0][a] + t[1] * dn[1][a] + t[2] * dn[2][a];
        }
    }
    ElementResponse {
        force,
        volume_m3: volume,
        min_det,
    }
}

/// Hex8 node index of the corner with sign bits `b = bx + 2 by + 4 bz`
/// (bit set: +1), i.e. binary corner order to [`hex8::NODE_XI`] order.
const BINARY_TO_NODE: [usize; 8] = [0, 1, 3, 2, 4, 5, 7, 6];

/// Gauss point coordinates (x fastest, as in [`DN_GAUSS`]) and their products.
const QX: [f64; 8] = gauss_coord(1);
const QY: [f64; 8] = gauss_coord(2);
const QZ: [f64; 8] = gauss_coord(4);
const QXY: [f64; 8] = gauss_product(1, 2);
const QXZ: [f64; 8] = gauss_product(1, 4);
const QYZ: [f64; 8] = gauss_product(2, 4);

const fn gauss_coord(bit: usize) -> [f64; 8] {
    let mut out = [0.0; 8];
    let mut q = 0;
    while q < 8 {
        out[q] = if q & bit == 0 { -GAUSS2 } else { GAUSS2 };
        q += 1;
    }
    out
}

const fn gauss_product(a: usize, b: usize) -> [f64; 8] {
    let (x, y) = (gauss_coord(a), gauss_coord(b));
    let mut out = [0.0; 8];
    let mut q = 0;
    while q < 8 {
        out[q] = x[q] * y[q];
        q += 1;
    }
    out
}

/// Coefficients of a nodal field in the monomial basis of the trilinear map,
/// `u(xi) = (1/8) Σ_m A_m xi^m` with `m` the subset of (xi, eta, zeta) in bits
/// (1 = xi, 2 = eta, 4 = zeta): `A_m = Σ_a (Π_{d in m} xi_{a,d}) u_a`, by a
/// 3-stage Walsh–Hadamard butterfly. Returned already divided by 8.
#[inline(always)]
fn monomials(u: &[Vec3; 8]) -> [[f64; 3]; 8] {
    let mut a = [[0.0; 3]; 8];
    for b in 0..8 {
        let p = u[BINARY_TO_NODE[b]];
        a[b] = [0.125 * p.x, 0.125 * p.y, 0.125 * p.z];
    }
    hadamard(&mut a);
    a
}

/// In-place 3-stage Walsh–Hadamard transform over the corner index:
/// `out_m = Σ_b (Π_{d in m} s_d(b)) in_b`, with `s_d = ±1` the sign bits.
#[inline(always)]
fn hadamard(a: &mut [[f64; 3]; 8]) {
    for stride in [1usize, 2, 4] {
        for b in 0..8 {
            if b & stride == 0 {
                for k in 0..3 {
                    let (lo, hi) = (a[b][k], a[b + stride][k]);
                    a[b][k] = lo + hi;
                    a[b + stride][k] = hi - lo;
                }
            }
        }
    }
}

/// The transpose of [`hadamard`]: `out_b = Σ_m (Π_{d in m} s_d(b)) in_m`.
#[inline(always)]
fn hadamard_transposed(a: &mut [[f64; 3]; 8]) {
    for stride in [1usize, 2, 4] {
        for b in 0..8 {
            if b & stride == 0 {
                for k in 0..3 {
                    let (lo, hi) = (a[b][k], a[b + stride][k]);
                    a[b][k] = lo - hi;
                    a[b + stride][k] = lo + hi;
                }
            }
        }
    }
}

/// Nodal forces of one liquid element (see the module docs), the same
/// expression as [`element_response_reference`] in the monomial basis of the
/// trilinear map (Flanagan & Belytschko 1981): with
/// `x = (1/8) Σ_m A_m xi^m`, the Jacobian columns at a Gauss point are
/// `x_xi = A_1 + eta A_3 + zeta A_5 + eta zeta A_7` (and cyclically), and the
/// forces `F_a = Σ_q Σ_j T_q,j dN_a/dxi_j(q)` collect into monomial
/// coefficients `B_m` that one inverse butterfly returns to the nodes. The
/// eight Gauss points are processed as arrays (structure of arrays) so the
/// compiler can vectorise across them.
///
/// `x`: current nodal positions, m; `v`: nodal velocities, m/s;
/// `ref_volume_m3`: reference volume V_e, m³ (where p = 0).
pub fn element_response(x: &[Vec3; 8], v: &[Vec3; 8], ref_volume_m3: f64, m: &KernelMaterial) -> ElementResponse {
    let &KernelMaterial {
        bulk_modulus_pa: kappa,
        viscosity_pa_s: mu,
    } = m;
    let ax = monomials(x);
    let av = monomials(v);
    // jac[j][k][q] = ∂x_k/∂xi_j, vel[j][k][q] = ∂v_k/∂xi_j at Gauss point q.
    let mut jac = [[[0.0; 8]; 3]; 3];
    let mut vel = [[[0.0; 8]; 3]; 3];
    for k in 0..3 {
        for q in 0..8 {
            jac[0][k][q] = ax[1][k] + QY[q] * ax[3][k] + QZ[q] * ax[5][k] + QYZ[q] * ax[7][k];
            jac[1][k][q] = ax[2][k] + QX[q] * ax[3][k] + QZ[q] * ax[6][k] + QXZ[q] * ax[7][k];
            jac[2][k][q] = ax[4][k] + QX[q] * ax[5][k] + QY[q] * ax[6][k] + QXY[q] * ax[7][k];
            vel[0][k][q] = av[1][k] + QY[q] * av[3][k] + QZ[q] * av[5][k] + QYZ[q] * av[7][k];
            vel[1][k][q] = av[2][k] + QX[q] * av[3][k] + QZ[q] * av[6][k] + QXZ[q] * av[7][k];
            vel[2][k][q] = av[4][k] + QX[q] * av[5][k] + QY[q] * av[6][k] + QXY[q] * av[7][k];
        }
    }
    // cof(J) columns: cof_j = J_{j+1} × J_{j+2}; det J = J_0 · cof_0.
    let mut cof = [[[0.0; 8]; 3]; 3];
    let mut det = [0.0; 8];
    for j in 0..3 {
        let (b, c) = ((j + 1) % 3, (j + 2) % 3);
        for q in 0..8 {
            cof[j][0][q] = jac[b][1][q] * jac[c][2][q] - jac[b][2][q] * jac[c][1][q];
            cof[j][1][q] = jac[b][2][q] * jac[c][0][q] - jac[b][0][q] * jac[c][2][q];
            cof[j][2][q] = jac[b][0][q] * jac[c][1][q] - jac[b][1][q] * jac[c][0][q];
        }
    }
    for q in 0..8 {
        det[q] = jac[0][0][q] * cof[0][0][q] + jac[0][1][q] * cof[0][1][q] + jac[0][2][q] * cof[0][2][q];
    }
    let mut volume = 0.0;
    let mut min_det = f64::INFINITY;
    for q in 0..8 {
        volume += det[q];
        min_det = min_det.min(det[q]);
    }
    // L_ik = Σ_j vel_j[i] cof_j[k] / det;  sigma_v = mu (L + L^T)   (eq. 2.3).
    let mut mu_over_det = [0.0; 8];
    for q in 0..8 {
        mu_over_det[q] = mu / det[q];
    }
    let mut sig = [[[0.0; 8]; 3]; 3];
    for i in 0..3 {
        for k in i..3 {
            for q in 0..8 {
                let l_ik = vel[0][i][q] * cof[0][k][q] + vel[1][i][q] * cof[1][k][q] + vel[2][i][q] * cof[2][k][q];
                let l_ki = vel[0][k][q] * cof[0][i][q] + vel[1][k][q] * cof[1][i][q] + vel[2][k][q] * cof[2][i][q];
                let s = mu_over_det[q] * (l_ik + l_ki);
                sig[i][k][q] = s;
                sig[k][i][q] = s;
            }
        }
    }
    // Mean dilatation: J̄ = v_e / V_e, p = -kappa ln J̄ (eq. 2.3).
    let p = pressure(kappa, volume / ref_volume_m3);
    // T_j = (p I - sigma_v) cof_j, per Gauss point.
    let mut t = [[[0.0; 8]; 3]; 3];
    for j in 0..3 {
        for i in 0..3 {
            for q in 0..8 {
                t[j][i][q] = p * cof[j][i][q] - (sig[i][0][q] * cof[j][0][q] + sig[i][1][q] * cof[j][1][q] + sig[i][2][q] * cof[j][2][q]);
            }
        }
    }
    // Monomial coefficients of the nodal forces.
    let mut b = [[0.0; 3]; 8];
    for i in 0..3 {
        let (mut b1, mut b2, mut b4, mut b3, mut b5, mut b6, mut b7) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for q in 0..8 {
            let (t0, t1, t2) = (t[0][i][q], t[1][i][q], t[2][i][q]);
            b1 += t0;
            b2 += t1;
            b4 += t2;
            b3 += QY[q] * t0 + QX[q] * t1;
            b5 += QZ[q] * t0 + QX[q] * t2;
            b6 += QZ[q] * t1 + QY[q] * t2;
            b7 += QYZ[q] * t0 + QXZ[q] * t1 + QXY[q] * t2;
        }
        b[1][i] = b1;
        b[2][i] = b2;
        b[4][i] = b4;
        b[3][i] = b3;
        b[5][i] = b5;
        b[6][i] = b6;
        b[7][i] = b7;
    }
    // F_a = (1/8) Σ_m (Π_{d in m} xi_{a,d}) B_m: the transposed butterfly.
    hadamard_transposed(&mut b);
    let mut force = [Vec3::zeros(); 8];
    for bi in 0..8 {
        force[BINARY_TO_NODE[bi]] = Vec3::new(0.125 * b[bi][0], 0.125 * b[bi][1], 0.125 * b[bi][2]);
    }
    ElementResponse {
        force,
        volume_m3: volume,
        min_det,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fem::hex8;
    use nalgebra::{Rotation3, Vector3};

    fn cube(h: f64) -> [Vec3; 8] {
        hex8::NODE_XI.map(|r| Vec3::new(0.5 * h * (r[0] + 1.0), 0.5 * h * (r[1] + 1.0), 0.5 * h * (r[2] + 1.0)))
    }

    fn distorted() -> [Vec3; 8] {
        let mut x = cube(1.0);
        let d = [
            [0.1, -0.05, 0.02],
            [0.0, 0.08, -0.03],
            [0.07, 0.02, 0.1],
            [-0.04, 0.0, 0.05],
            [0.03, -0.02, 0.0],
            [-0.06, 0.04, 0.02],
            [0.02, 0.09, -0.08],
            [0.05, -0.03, 0.04],
        ];
        for a in 0..8 {
            x[a] += Vec3::new(d[a][0], d[a][1], d[a][2]);
        }
        x
    }

    const MAT: KernelMaterial = KernelMaterial {
        bulk_modulus_pa: 2.2e9,
        viscosity_pa_s: 0.6e-3,
    };

    #[test]
    fn volume_gradient_is_exact() {
        let x = distorted();
        let (v0, g) = volume_and_gradient(&x);
        let h = 1e-6;
        for a in 0..8 {
            for i in 0..3 {
                let mut xp = x;
                xp[a][i] += h;
                let mut xm = x;
                xm[a][i] -= h;
                let fd = (volume_and_gradient(&xp).0 - volume_and_gradient(&xm).0) / (2.0 * h);
                assert!((fd - g[a][i]).abs() < 1e-9, "node {a} dir {i}: {fd} vs {}", g[a][i]);
            }
        }
        assert!(v0 > 0.9 && v0 < 1.2);
    }

    #[test]
    fn rigid_motion_gives_zero_force() {
        let x = distorted();
        let (v0, _) = volume_and_gradient(&x);
        let rot = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8)), 0.7);
        let omega = Vec3::new(0.4, -1.1, 2.0);
        let xr = x.map(|p| rot * p + Vec3::new(3.0, -2.0, 1.0));
        // Rigid velocity field v = u + omega x x.
        let vr = xr.map(|p| Vec3::new(0.5, 0.2, -0.3) + omega.cross(&p));
        let r = element_response(&xr, &vr, v0, &MAT);
        // Round-off scale: kappa eps h^2 (pressure) and mu |omega| h^2 (viscous).
        let scale = MAT.bulk_modulus_pa * f64::EPSILON * 16.0 + MAT.viscosity_pa_s * omega.norm() * 1e-12;
        for f in r.force {
            assert!(f.norm() < scale, "{f} vs {scale}");
        }
        assert!((r.volume_m3 - v0).abs() < 1e-14);
    }

    #[test]
    fn uniform_dilation_gives_exact_pressure() {
        let x = distorted();
        let (v0, _) = volume_and_gradient(&x);
        let s: f64 = 0.97;
        let xs = x.map(|p| p * s);
        let r = element_response(&xs, &[Vec3::zeros(); 8], v0, &MAT);
        let j = r.volume_m3 / v0;
        assert!((j - s.powi(3)).abs() < 1e-14);
        // F_a = p dV/dx_a with p = -kappa ln J.
        let p = -MAT.bulk_modulus_pa * (s.powi(3)).ln();
        let (_, g) = volume_and_gradient(&xs);
        for a in 0..8 {
            assert!((r.force[a] - g[a] * p).norm() <= 1e-12 * p.abs());
        }
    }

    #[test]
    fn pressure_force_is_minus_energy_gradient() {
        let x = distorted();
        let v_ref = 1.05;
        let energy = |x: &[Vec3; 8]| v_ref * stored_energy_density(MAT.bulk_modulus_pa, volume_and_gradient(x).0 / v_ref);
        let r = element_response(&x, &[Vec3::zeros(); 8], v_ref, &MAT);
        let h = 1e-6;
        for a in 0..8 {
            for i in 0..3 {
                let mut xp = x;
                xp[a][i] += h;
                let mut xm = x;
                xm[a][i] -= h;
                let fd = -(energy(&xp) - energy(&xm)) / (2.0 * h);
                assert!(
                    (fd - r.force[a][i]).abs() < 1e-6 * MAT.bulk_modulus_pa * 1e-3,
                    "{fd} vs {}",
                    r.force[a][i]
                );
            }
        }
    }

    #[test]
    fn fast_kernel_matches_reference() {
        let x = distorted();
        let v = x.map(|p| Vec3::new(p.y * p.z - 0.3, 0.7 * p.x * p.x, -p.y + 0.2 * p.z * p.x));
        let fast = element_response(&x, &v, 1.07, &MAT);
        let reference = element_response_reference(&x, &v, 1.07, &MAT);
        assert!((fast.volume_m3 - reference.volume_m3).abs() < 1e-15);
        assert!((fast.min_det - reference.min_det).abs() < 1e-15);
        let scale = reference.force.iter().map(|f| f.norm()).fold(0.0, f64::max);
        for a in 0..8 {
            assert!(
                (fast.force[a] - reference.force[a]).norm() < 1e-13 * scale,
                "node {a}: {} vs {}",
                fast.force[a],
                reference.force[a]
            );
        }
    }

    #[test]
    fn simple_shear_gives_viscous_traction() {
        // v = (g y, 0, 0) on a unit cube: sigma_xy = mu g; the net force on the
        // top face (y = 1) nodes is +mu g in x, on the bottom face -mu g.
        let x = cube(1.0);
        let g = 1.0e3;
        let v = x.map(|p| Vec3::new(g * p.y, 0.0, 0.0));
        let r = element_response(&x, &v, 1.0, &MAT);
        let top: f64 = (0..8).filter(|&a| x[a].y > 0.5).map(|a| r.force[a].x).sum();
        let bottom: f64 = (0..8).filter(|&a| x[a].y < 0.5).map(|a| r.force[a].x).sum();
        let want = MAT.viscosity_pa_s * g;
        assert!(
            (top + want).abs() < 1e-12 * want && (bottom - want).abs() < 1e-12 * want,
            "{top} {bottom}"
        );
    }
}
