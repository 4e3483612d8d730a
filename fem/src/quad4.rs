//! The bilinear four-node quadrilateral: shape functions, their reference
//! gradients, and both tabulated at the points of the 2x2 Gauss rule.
//!
//! Node order is counter-clockwise seen from outside (the right-hand rule
//! gives the outward normal), reference coordinates [`NODE_XI`]:
//!
//! N_a(xi, eta) = (1 + xi_a xi)(1 + eta_a eta) / 4.
//!
//! Every surface kernel of the solvers (capillarity, the Gurtin–Murdoch
//! membrane, surface quadrature, consistent traction loads) uses these.

use crate::quadrature::GAUSS2;
use crate::Vec3;

/// Reference coordinates (xi, eta) of the four nodes.
pub const NODE_XI: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// The points of the 2x2 Gauss rule, in the order of
/// [`crate::quadrature::quad_2x2`] (weights all 1).
pub const GAUSS_XI: [[f64; 2]; 4] = [[-GAUSS2, -GAUSS2], [GAUSS2, -GAUSS2], [GAUSS2, GAUSS2], [-GAUSS2, GAUSS2]];

/// Shape function values at the 2x2 Gauss points, `N_GAUSS[q][a]`.
pub const N_GAUSS: [[f64; 4]; 4] = [shape(GAUSS_XI[0]), shape(GAUSS_XI[1]), shape(GAUSS_XI[2]), shape(GAUSS_XI[3])];

/// Reference gradients at the 2x2 Gauss points, `DN_GAUSS[q][alpha][a]` =
/// dN_a/dxi_alpha at point q.
pub const DN_GAUSS: [[[f64; 4]; 2]; 4] = [
    shape_gradients(GAUSS_XI[0]),
    shape_gradients(GAUSS_XI[1]),
    shape_gradients(GAUSS_XI[2]),
    shape_gradients(GAUSS_XI[3]),
];

/// Shape function values N_a at (xi, eta).
pub const fn shape(xi: [f64; 2]) -> [f64; 4] {
    let mut n = [0.0; 4];
    let mut a = 0;
    while a < 4 {
        let r = NODE_XI[a];
        n[a] = 0.25 * (1.0 + r[0] * xi[0]) * (1.0 + r[1] * xi[1]);
        a += 1;
    }
    n
}

/// Reference gradients dN_a/dxi_alpha at (xi, eta), indexed `[alpha][a]`.
pub const fn shape_gradients(xi: [f64; 2]) -> [[f64; 4]; 2] {
    let mut d = [[0.0; 4]; 2];
    let mut a = 0;
    while a < 4 {
        let r = NODE_XI[a];
        d[0][a] = 0.25 * r[0] * (1.0 + r[1] * xi[1]);
        d[1][a] = 0.25 * (1.0 + r[0] * xi[0]) * r[1];
        a += 1;
    }
    d
}

/// Covariant tangents (dx/dxi, dx/deta) = Σ_a dN_a/dxi_alpha x_a for the
/// gradients `dn` (e.g. a row of [`DN_GAUSS`]).
#[inline]
pub fn tangents(dn: &[[f64; 4]; 2], x: &[Vec3; 4]) -> [Vec3; 2] {
    let mut g = [Vec3::zeros(); 2];
    for a in 0..4 {
        g[0] += x[a] * dn[0][a];
        g[1] += x[a] * dn[1][a];
    }
    g
}

/// Position Σ_a N_a x_a for the shape values `n` (e.g. a row of [`N_GAUSS`]).
#[inline]
pub fn interpolate(n: &[f64; 4], x: &[Vec3; 4]) -> Vec3 {
    x[0] * n[0] + x[1] * n[1] + x[2] * n[2] + x[3] * n[3]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::quad_2x2;

    #[test]
    fn tables_match_the_rule_and_the_functions() {
        for (q, p) in quad_2x2().iter().enumerate() {
            assert_eq!(p.xi, GAUSS_XI[q]);
            assert_eq!(N_GAUSS[q], shape(p.xi));
            assert!((N_GAUSS[q].iter().sum::<f64>() - 1.0).abs() < 1e-15);
            for al in 0..2 {
                assert!(DN_GAUSS[q][al].iter().sum::<f64>().abs() < 1e-15);
            }
        }
        for a in 0..4 {
            let n = shape(NODE_XI[a]);
            for b in 0..4 {
                assert_eq!(n[b], if a == b { 1.0 } else { 0.0 });
            }
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let xi = [0.3, -0.6];
        let g = shape_gradients(xi);
        let h = 1e-7;
        for al in 0..2 {
            let (mut p, mut m) = (xi, xi);
            p[al] += h;
            m[al] -= h;
            let (np, nm) = (shape(p), shape(m));
            for a in 0..4 {
                assert!(((np[a] - nm[a]) / (2.0 * h) - g[al][a]).abs() < 1e-9);
            }
        }
    }
}
