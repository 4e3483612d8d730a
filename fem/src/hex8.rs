//! Trilinear eight-node hexahedron.
//!
//! Node numbering follows VTK_HEXAHEDRON (and Gmsh): nodes 0-3 are the bottom
//! face (zeta = -1) counter-clockwise seen from above, nodes 4-7 the top face
//! above them. Reference coordinates of node a are [`NODE_XI`]`[a]`.
//!
//! N_a(xi, eta, zeta) = (1 + xi_a xi)(1 + eta_a eta)(1 + zeta_a zeta) / 8.

use crate::quadrature::GAUSS2;
use crate::{Mat3, Vec3};
use nalgebra::SMatrix;

/// Reference coordinates of the eight nodes.
pub const NODE_XI: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

/// The six faces as local node indices, ordered so that the right-hand rule
/// gives the outward normal of a positively oriented (J > 0) element.
pub const FACES: [[usize; 4]; 6] = [
    [0, 3, 2, 1], // zeta = -1
    [4, 5, 6, 7], // zeta = +1
    [0, 1, 5, 4], // eta = -1
    [2, 3, 7, 6], // eta = +1
    [0, 4, 7, 3], // xi = -1
    [1, 2, 6, 5], // xi = +1
];

/// The twelve edges as local node pairs.
pub const EDGES: [[usize; 2]; 12] = [
    [0, 1],
    [1, 2],
    [2, 3],
    [3, 0],
    [4, 5],
    [5, 6],
    [6, 7],
    [7, 4],
    [0, 4],
    [1, 5],
    [2, 6],
    [3, 7],
];

/// Reference gradients `dN_a/dxi_j` at the eight points of the 2x2x2 Gauss
/// rule, `DN_GAUSS[q][j][a]`, in the point order of
/// [`crate::quadrature::hex_2x2x2`] (xi fastest, then eta, then zeta); the
/// weights are all 1.
pub const DN_GAUSS: [[[f64; 8]; 3]; 8] = gauss_gradients();

const fn gauss_gradients() -> [[[f64; 8]; 3]; 8] {
    let g = GAUSS2;
    let mut out = [[[0.0; 8]; 3]; 8];
    let mut q = 0;
    while q < 8 {
        let xi = [
            if q & 1 == 0 { -g } else { g },
            if q & 2 == 0 { -g } else { g },
            if q & 4 == 0 { -g } else { g },
        ];
        let mut a = 0;
        while a < 8 {
            let r = NODE_XI[a];
            let fx = 1.0 + r[0] * xi[0];
            let fy = 1.0 + r[1] * xi[1];
            let fz = 1.0 + r[2] * xi[2];
            out[q][0][a] = 0.125 * r[0] * fy * fz;
            out[q][1][a] = 0.125 * fx * r[1] * fz;
            out[q][2][a] = 0.125 * fx * fy * r[2];
            a += 1;
        }
        q += 1;
    }
    out
}

/// Shape function values N_a at reference point `xi`.
pub fn shape(xi: [f64; 3]) -> [f64; 8] {
    let mut n = [0.0; 8];
    for a in 0..8 {
        let r = NODE_XI[a];
        n[a] = 0.125 * (1.0 + r[0] * xi[0]) * (1.0 + r[1] * xi[1]) * (1.0 + r[2] * xi[2]);
    }
    n
}

/// Reference gradients dN_a/dxi_j as a 3x8 matrix (row j, column a).
pub fn shape_gradients(xi: [f64; 3]) -> SMatrix<f64, 3, 8> {
    let mut g = SMatrix::<f64, 3, 8>::zeros();
    for a in 0..8 {
        let r = NODE_XI[a];
        let fx = 1.0 + r[0] * xi[0];
        let fy = 1.0 + r[1] * xi[1];
        let fz = 1.0 + r[2] * xi[2];
        g[(0, a)] = 0.125 * r[0] * fy * fz;
        g[(1, a)] = 0.125 * fx * r[1] * fz;
        g[(2, a)] = 0.125 * fx * fy * r[2];
    }
    g
}

/// Jacobian dx/dxi (column j = dx/dxi_j) of the map from the reference cube
/// to the element with nodal coordinates `x`.
pub fn jacobian(x: &[Vec3; 8], dn_dxi: &SMatrix<f64, 3, 8>) -> Mat3 {
    let mut j = Mat3::zeros();
    for a in 0..8 {
        j += x[a] * dn_dxi.column(a).transpose();
    }
    j
}

/// Spatial gradients dN_a/dx (3x8) and det(dx/dxi) at a reference point.
/// Returns `None` when the Jacobian is singular.
pub fn spatial_gradients(x: &[Vec3; 8], xi: [f64; 3]) -> Option<(SMatrix<f64, 3, 8>, f64)> {
    let dn = shape_gradients(xi);
    let j = jacobian(x, &dn);
    let det = j.determinant();
    let jinv_t = j.try_inverse()?.transpose();
    Some((jinv_t * dn, det))
}

/// The reference point xi whose image in the element with nodes `x` is `p`
/// (the inverse of the trilinear map), by Newton's method from the centre.
/// Returns `None` if the Jacobian turns singular or Newton does not reach
/// `1e-12` of the element's size in 20 iterations. A point outside the
/// element gives |xi_j| > 1 (the map extended beyond the cube).
pub fn reference_coords(x: &[Vec3; 8], p: Vec3) -> Option<[f64; 3]> {
    let size = (x[6] - x[0]).norm().max((x[7] - x[1]).norm());
    let mut xi = [0.0; 3];
    for _ in 0..20 {
        let n = shape(xi);
        let image: Vec3 = (0..8).map(|a| x[a] * n[a]).sum();
        let r = p - image;
        if r.norm() <= 1e-12 * size {
            return Some(xi);
        }
        let d = jacobian(x, &shape_gradients(xi)).try_inverse()? * r;
        for j in 0..3 {
            // A step past the cube's double is no use to a point near the
            // element; the cap keeps Newton from running off.
            xi[j] = (xi[j] + d[j]).clamp(-3.0, 3.0);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_coords_invert_the_map() {
        let mut x = unit_cube();
        x[6] += Vec3::new(0.2, 0.1, 0.3);
        x[1] += Vec3::new(0.05, -0.1, 0.0);
        for xi in [[0.3, -0.7, 0.1], [1.0, 1.0, 1.0], [-0.9, 0.2, 0.95], [1.2, 0.0, -0.3]] {
            let n = shape(xi);
            let p: Vec3 = (0..8).map(|a| x[a] * n[a]).sum();
            let back = reference_coords(&x, p).unwrap();
            for j in 0..3 {
                assert!((back[j] - xi[j]).abs() < 1e-10, "{back:?} against {xi:?}");
            }
        }
    }

    fn unit_cube() -> [Vec3; 8] {
        NODE_XI.map(|r| Vec3::new(0.5 * (r[0] + 1.0), 0.5 * (r[1] + 1.0), 0.5 * (r[2] + 1.0)))
    }

    #[test]
    fn partition_of_unity_and_kronecker() {
        let n = shape([0.3, -0.2, 0.7]);
        assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        for a in 0..8 {
            let na = shape(NODE_XI[a]);
            for b in 0..8 {
                assert_eq!(na[b], if a == b { 1.0 } else { 0.0 });
            }
        }
    }

    #[test]
    fn gradients_reproduce_linear_field() {
        let x = unit_cube();
        let (g, det) = spatial_gradients(&x, [0.1, 0.2, -0.4]).unwrap();
        assert!((det - 0.125).abs() < 1e-15);
        // u = 2x - y + 3z has gradient (2, -1, 3).
        let u: Vec<f64> = x.iter().map(|p| 2.0 * p.x - p.y + 3.0 * p.z).collect();
        for (i, want) in [2.0, -1.0, 3.0].iter().enumerate() {
            let got: f64 = (0..8).map(|a| g[(i, a)] * u[a]).sum();
            assert!((got - want).abs() < 1e-13);
        }
    }

    #[test]
    fn gauss_table_matches_the_rule() {
        for (q, qp) in crate::quadrature::hex_2x2x2().iter().enumerate() {
            let g = shape_gradients(qp.xi);
            for j in 0..3 {
                for a in 0..8 {
                    assert_eq!(DN_GAUSS[q][j][a], g[(j, a)]);
                }
            }
        }
    }

    #[test]
    fn faces_point_outward() {
        let x = unit_cube();
        let c = Vec3::new(0.5, 0.5, 0.5);
        for f in FACES {
            let p = f.map(|a| x[a]);
            let n = (p[2] - p[0]).cross(&(p[3] - p[1]));
            let fc = (p[0] + p[1] + p[2] + p[3]) / 4.0;
            assert!(n.dot(&(fc - c)) > 0.0);
        }
    }
}
