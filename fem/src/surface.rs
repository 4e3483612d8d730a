//! Geometry of bilinear quadrilateral surface faces.
//!
//! A face with corners p0..p3 (counter-clockwise seen from outside, as in
//! [`crate::Quad`]) is the bilinear patch x(xi, eta) = sum_a N_a p_a on
//! [-1, 1]^2 with N_a = (1 + xi_a xi)(1 + eta_a eta)/4. Its area element is
//! da = |x_xi x x_eta| dxi deta and its outward normal n = x_xi x x_eta / |.|.
//!
//! The vector quantities below are integrated exactly: x_xi x x_eta is
//! bilinear, so ∫ n da = (p2 - p0) x (p3 - p1) / 2 and the nodal area vectors
//! ∫ N_a n da (the consistent load of a unit pressure) are integrated exactly
//! by the 2x2 Gauss rule. Scalar areas and centroids use the same rule, which
//! is exact for planar faces.

use crate::quad4::{self, DN_GAUSS, N_GAUSS};
use crate::{Quad, Vec3};

/// Tangents (dx/dxi, dx/deta) of the bilinear patch at (xi, eta).
pub fn quad_tangents(p: &[Vec3; 4], xi: [f64; 2]) -> (Vec3, Vec3) {
    let [a, b] = quad4::tangents(&quad4::shape_gradients(xi), p);
    (a, b)
}

/// The four corner nodes of a surface face, whatever index type it uses.
pub trait FaceNodes {
    /// Node indices, counter-clockwise seen from outside.
    fn corners(&self) -> [usize; 4];
}

impl FaceNodes for [usize; 4] {
    fn corners(&self) -> [usize; 4] {
        *self
    }
}

impl FaceNodes for [u32; 4] {
    fn corners(&self) -> [usize; 4] {
        self.map(|n| n as usize)
    }
}

impl FaceNodes for Quad {
    fn corners(&self) -> [usize; 4] {
        self.nodes
    }
}

/// A surface quadrature point in the current configuration: where a
/// traction is evaluated and applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// Position, m.
    pub x: Vec3,
    /// Outward unit normal (zero on a degenerate face).
    pub n: Vec3,
    /// Area the point stands for (Gauss weight times the area Jacobian), m²:
    /// ∫ f da ≈ Σ f(x_q) da_q.
    pub da: f64,
}

/// The 2x2 Gauss points of every face at node positions `x`, face-major
/// (point `4 f + q` is point q of face f), into `out` (cleared first).
pub fn gauss_points_into<F: FaceNodes>(x: &[Vec3], faces: &[F], out: &mut Vec<SurfacePoint>) {
    out.clear();
    out.reserve(4 * faces.len());
    for face in faces {
        let xf = face.corners().map(|n| x[n]);
        for q in 0..4 {
            let [a, b] = quad4::tangents(&DN_GAUSS[q], &xf);
            let c = a.cross(&b);
            let j = c.norm();
            out.push(SurfacePoint {
                x: quad4::interpolate(&N_GAUSS[q], &xf),
                n: if j > 0.0 { c / j } else { Vec3::zeros() },
                da: j,
            });
        }
    }
}

/// [`gauss_points_into`] into a new vector.
pub fn gauss_points<F: FaceNodes>(x: &[Vec3], faces: &[F]) -> Vec<SurfacePoint> {
    let mut out = Vec::new();
    gauss_points_into(x, faces, &mut out);
    out
}

/// Adds the consistent nodal forces F_a = Σ_q N_a(q) t_q da_q of tractions
/// `t` (Pa, per current area, one per Gauss point as in [`gauss_points`])
/// over `faces` at positions `x` into `f` (N), in face order. Exact for a
/// traction that is bilinear over the face.
pub fn add_traction_forces<F: FaceNodes>(x: &[Vec3], faces: &[F], t: &[Vec3], f: &mut [Vec3]) {
    for (k, face) in faces.iter().enumerate() {
        let nodes = face.corners();
        let xf = nodes.map(|n| x[n]);
        for q in 0..4 {
            let tq = t[4 * k + q];
            if tq == Vec3::zeros() {
                continue;
            }
            let [a, b] = quad4::tangents(&DN_GAUSS[q], &xf);
            let da = a.cross(&b).norm();
            for i in 0..4 {
                f[nodes[i]] += tq * (N_GAUSS[q][i] * da);
            }
        }
    }
}

/// Area vector ∫ n da of a face (length unit squared): outward, with the
/// face area as its length for a planar face. Exact.
pub fn quad_vector_area(p: &[Vec3; 4]) -> Vec3 {
    0.5 * (p[2] - p[0]).cross(&(p[3] - p[1]))
}

/// Area ∫ da of a face by the 2x2 Gauss rule (length unit squared): exact
/// for a planar face; on a warped one it is the discrete area whose exact
/// gradient the liquid's capillary forces are.
pub fn quad_area(p: &[Vec3; 4]) -> f64 {
    (0..4)
        .map(|q| {
            let [a, b] = quad4::tangents(&DN_GAUSS[q], p);
            a.cross(&b).norm()
        })
        .sum()
}

/// Geometry of one face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceGeometry {
    /// Area ∫ da (length unit squared), 2x2 Gauss (exact if planar).
    pub area: f64,
    /// Area-weighted centroid ∫ x da / ∫ da.
    pub centroid: Vec3,
    /// Unit outward normal of the area vector (zero for a degenerate face).
    pub normal: Vec3,
    /// Area vector ∫ n da (exact).
    pub vector_area: Vec3,
}

/// Area, centroid and normal of the face with corners `p`.
pub fn quad_geometry(p: &[Vec3; 4]) -> FaceGeometry {
    let mut area = 0.0;
    let mut moment = Vec3::zeros();
    for q in 0..4 {
        let [a, b] = quad4::tangents(&DN_GAUSS[q], p);
        let da = a.cross(&b).norm();
        area += da;
        moment += quad4::interpolate(&N_GAUSS[q], p) * da;
    }
    let vector_area = quad_vector_area(p);
    let len = vector_area.norm();
    let normal = if len > 0.0 { vector_area / len } else { Vec3::zeros() };
    let centroid = if area > 0.0 {
        moment / area
    } else {
        (p[0] + p[1] + p[2] + p[3]) / 4.0
    };
    FaceGeometry {
        area,
        centroid,
        normal,
        vector_area,
    }
}

/// Nodal area vectors ∫ N_a n da (length unit squared) of one face, in
/// corner order; they sum to [`quad_vector_area`]. Exact (2x2 Gauss).
pub fn quad_nodal_area_vectors(p: &[Vec3; 4]) -> [Vec3; 4] {
    let mut out = [Vec3::zeros(); 4];
    for q in 0..4 {
        let [a, b] = quad4::tangents(&DN_GAUSS[q], p);
        let nda = a.cross(&b);
        for k in 0..4 {
            out[k] += nda * N_GAUSS[q][k];
        }
    }
    out
}

/// Geometry of every face in `faces` with node positions `x`.
pub fn face_geometries(x: &[Vec3], faces: &[Quad]) -> Vec<FaceGeometry> {
    faces.iter().map(|q| quad_geometry(&q.nodes.map(|n| x[n]))).collect()
}

/// Area-weighted outward normals per node: entry i is ∑ over faces of
/// ∫ N_i n da (length unit squared) for the nodes of `faces`, zero for every
/// other node; `x.len()` entries. Accumulated in face order (deterministic).
/// On a closed surface the entries sum to zero.
pub fn nodal_area_vectors(x: &[Vec3], faces: &[Quad]) -> Vec<Vec3> {
    let mut out = vec![Vec3::zeros(); x.len()];
    for q in faces {
        let v = quad_nodal_area_vectors(&q.nodes.map(|n| x[n]));
        for k in 0..4 {
            out[q.nodes[k]] += v[k];
        }
    }
    out
}

/// Unit outward node normals: the normalised [`nodal_area_vectors`]
/// (zero for nodes not on `faces`).
pub fn nodal_normals(x: &[Vec3], faces: &[Quad]) -> Vec<Vec3> {
    nodal_area_vectors(x, faces)
        .into_iter()
        .map(|v| v.try_normalize(0.0).unwrap_or_else(Vec3::zeros))
        .collect()
}

/// Total area of `faces` (length unit squared).
pub fn total_area(x: &[Vec3], faces: &[Quad]) -> f64 {
    faces.iter().map(|q| quad_geometry(&q.nodes.map(|n| x[n])).area).sum()
}

/// Volume enclosed by a closed, outward-oriented surface (length unit
/// cubed): (1/3) ∮ x · n da, exact for bilinear faces. Equals the volume of
/// the hexahedral mesh it bounds.
pub fn enclosed_volume(x: &[Vec3], faces: &[Quad]) -> f64 {
    let mut v = 0.0;
    for q in faces {
        let p = q.nodes.map(|n| x[n]);
        for q in 0..4 {
            let [a, b] = quad4::tangents(&DN_GAUSS[q], &p);
            v += quad4::interpolate(&N_GAUSS[q], &p).dot(&a.cross(&b));
        }
    }
    v / 3.0
}

/// A compact surface: the distinct nodes of a face set and the faces
/// re-indexed into them. This is the form partners exchange at the interface.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SurfaceMesh {
    /// Global (volume-mesh) node index of each surface node, ascending.
    pub nodes: Vec<usize>,
    /// Faces as indices into [`SurfaceMesh::nodes`], outward oriented.
    pub faces: Vec<[usize; 4]>,
}

impl SurfaceMesh {
    /// The surface of `faces` (node indices ascending, faces in input order).
    pub fn from_faces(faces: &[Quad]) -> Self {
        Self::from_corner_faces(faces)
    }

    /// The surface of faces given by their corners, in any index form.
    pub fn from_corner_faces<F: FaceNodes>(faces: &[F]) -> Self {
        let mut nodes: Vec<usize> = faces.iter().flat_map(|f| f.corners()).collect();
        nodes.sort_unstable();
        nodes.dedup();
        let local = |g: usize| nodes.binary_search(&g).expect("face node is in the node list");
        let faces = faces.iter().map(|f| f.corners().map(local)).collect();
        Self { nodes, faces }
    }

    /// Positions of the surface nodes picked from all node positions `x`.
    pub fn gather(&self, x: &[Vec3]) -> Vec<Vec3> {
        self.nodes.iter().map(|&g| x[g]).collect()
    }

    /// Nodal area vectors per surface node for surface positions `xs`
    /// (as [`nodal_area_vectors`], length unit squared).
    pub fn nodal_area_vectors(&self, xs: &[Vec3]) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); self.nodes.len()];
        for f in &self.faces {
            let v = quad_nodal_area_vectors(&f.map(|n| xs[n]));
            for k in 0..4 {
                out[f[k]] += v[k];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{generators, quality};

    #[test]
    fn planar_square_geometry() {
        let p = [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(2.0, 0.0, 1.0),
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(0.0, 1.0, 1.0),
        ];
        let g = quad_geometry(&p);
        assert!((g.area - 2.0).abs() < 1e-15);
        assert!((g.centroid - Vec3::new(1.0, 0.5, 1.0)).norm() < 1e-15);
        assert!((g.normal - Vec3::z()).norm() < 1e-15);
        for v in quad_nodal_area_vectors(&p) {
            assert!((v - Vec3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
        }
    }

    #[test]
    fn trapezoid_centroid_and_nodal_shares() {
        let p = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(3.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ];
        let g = quad_geometry(&p);
        assert!((g.area - 3.0).abs() < 1e-14);
        // Centroid height of a trapezoid (base a = 4, top b = 2): h (a + 2b) / (3 (a + b)) = 8/18.
        assert!((g.centroid.y - 8.0 / 18.0).abs() < 1e-14);
        let v = quad_nodal_area_vectors(&p);
        let s: Vec3 = v.iter().sum();
        assert!((s - g.vector_area).norm() < 1e-14);
        assert!(v[0].z > v[3].z);
    }

    #[test]
    fn sphere_surface_closed_and_consistent() {
        let m = generators::cube_sphere(2.0, 6, 3);
        let faces = &m.face_sets["surface"];
        let av = nodal_area_vectors(&m.nodes, faces);
        let sum: Vec3 = av.iter().sum();
        assert!(sum.norm() < 1e-12, "{sum}");
        let v_surf = enclosed_volume(&m.nodes, faces);
        let v_mesh = quality::mesh_volume(&m);
        assert!((v_surf / v_mesh - 1.0).abs() < 1e-13, "{v_surf} vs {v_mesh}");
        let normals = nodal_normals(&m.nodes, faces);
        for &n in &m.node_sets["surface"] {
            let radial = m.nodes[n].normalize();
            assert!(normals[n].dot(&radial) > 0.99);
        }
        let area = total_area(&m.nodes, faces);
        assert!((area / (16.0 * std::f64::consts::PI) - 1.0).abs() < 0.03);
        let s = SurfaceMesh::from_faces(faces);
        assert_eq!(s.nodes.len(), 6 * 36 + 2);
        let compact = s.nodal_area_vectors(&s.gather(&m.nodes));
        for (k, &g) in s.nodes.iter().enumerate() {
            assert_eq!(compact[k], av[g]);
        }
    }
}
