//! Unstructured hexahedral mesh with boundary quads and named sets.

use crate::{hex8, quality, Vec3};
use std::collections::{BTreeMap, HashMap};

/// A boundary face: four node indices ordered so that the right-hand rule
/// gives the outward normal, and the element and local face it belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Quad {
    /// Global node indices, counter-clockwise seen from outside.
    pub nodes: [usize; 4],
    /// Index of the owning element.
    pub element: usize,
    /// Local face index in [`hex8::FACES`].
    pub local_face: usize,
}

/// Errors from mesh construction and checks.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// An element references a node that does not exist.
    #[error("element {element} references node {node}, but the mesh has {n_nodes} nodes")]
    NodeOutOfRange {
        /// Element index.
        element: usize,
        /// Offending node index.
        node: usize,
        /// Number of nodes.
        n_nodes: usize,
    },
    /// An element is inverted or degenerate in the reference configuration.
    #[error("element {element} has non-positive Jacobian {jacobian:e} at its centre")]
    Inverted {
        /// Element index.
        element: usize,
        /// det(dx/dxi) at the centre.
        jacobian: f64,
    },
    /// An element's Jacobian is not positive at a Gauss point.
    #[error("element {element} has non-positive Jacobian {jacobian:e} at a Gauss point (inverted or degenerate)")]
    InvertedAtGaussPoint {
        /// Element index.
        element: usize,
        /// det(dx/dxi) at the offending Gauss point.
        jacobian: f64,
    },
    /// A node coordinate that is not finite or not below
    /// [`HexMesh::MAX_ABS_COORDINATE`] in magnitude.
    #[error("node {node} has coordinate {axis} = {value:e}: node coordinates must be finite and below {max} in magnitude (the meshes are nanometre to micrometre bodies; is the mesh in the wrong unit or corrupt?)", max = HexMesh::MAX_ABS_COORDINATE)]
    BadCoordinate {
        /// Node index.
        node: usize,
        /// "x", "y" or "z".
        axis: &'static str,
        /// The coordinate (length unit).
        value: f64,
    },
    /// An element whose scaled Jacobian is not positive at one of its
    /// corners: inverted, tangled (self-intersecting) or degenerate.
    #[error("element {element} is inverted, tangled or degenerate: scaled Jacobian {scaled_jacobian:.3} at its corner node {node} (local corner {corner}); it must be positive at all 8 corners")]
    NotPositive {
        /// Element index.
        element: usize,
        /// Local corner, 0..8, in [`hex8`] node order.
        corner: usize,
        /// Global index of the node at that corner.
        node: usize,
        /// Scaled Jacobian at that corner, in [-1, 1] (NaN for non-finite coordinates).
        scaled_jacobian: f64,
    },
}

/// A mesh of trilinear hexahedra (node order as in [`hex8`]).
#[derive(Clone, Debug, Default)]
pub struct HexMesh {
    /// Node coordinates in the reference configuration.
    pub nodes: Vec<Vec3>,
    /// Element connectivity, eight node indices each.
    pub elements: Vec<[usize; 8]>,
    /// Named node sets (e.g. "base", "top").
    pub node_sets: BTreeMap<String, Vec<usize>>,
    /// Named face sets (e.g. "top", "surface").
    pub face_sets: BTreeMap<String, Vec<Quad>>,
}

impl HexMesh {
    /// Largest accepted magnitude of a node coordinate (length unit; metres in
    /// the solvers). The bodies are nanometres to micrometres (the scenes allow
    /// lengths up to 1e-4 m), so anything beyond 10 m is a unit mistake or a
    /// corrupt file; the bound still admits unit-length test meshes, and it
    /// keeps products of coordinates (areas, volumes, Jacobians) far from
    /// overflow.
    pub const MAX_ABS_COORDINATE: f64 = 10.0;

    /// A mesh from nodes and connectivity, checked for index range.
    pub fn new(nodes: Vec<Vec3>, elements: Vec<[usize; 8]>) -> Result<Self, MeshError> {
        for (e, conn) in elements.iter().enumerate() {
            for &n in conn {
                if n >= nodes.len() {
                    return Err(MeshError::NodeOutOfRange {
                        element: e,
                        node: n,
                        n_nodes: nodes.len(),
                    });
                }
            }
        }
        Ok(Self {
            nodes,
            elements,
            node_sets: BTreeMap::new(),
            face_sets: BTreeMap::new(),
        })
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.elements.len()
    }

    /// Nodal coordinates of element `e`.
    pub fn element_coords(&self, e: usize) -> [Vec3; 8] {
        self.elements[e].map(|n| self.nodes[n])
    }

    /// Faces that belong to exactly one element, outward oriented, sorted by
    /// (element, local face) so the order is deterministic.
    pub fn boundary_quads(&self) -> Vec<Quad> {
        let mut seen: HashMap<[usize; 4], (usize, usize, u32)> = HashMap::new();
        for (e, conn) in self.elements.iter().enumerate() {
            for (f, local) in hex8::FACES.iter().enumerate() {
                let mut key = local.map(|a| conn[a]);
                key.sort_unstable();
                seen.entry(key).and_modify(|v| v.2 += 1).or_insert((e, f, 1));
            }
        }
        let mut out: Vec<Quad> = seen
            .into_values()
            .filter(|v| v.2 == 1)
            .map(|(e, f, _)| Quad {
                nodes: hex8::FACES[f].map(|a| self.elements[e][a]),
                element: e,
                local_face: f,
            })
            .collect();
        out.sort_unstable_by_key(|q| (q.element, q.local_face));
        out
    }

    /// Checks that every element has a positive Jacobian at its centre.
    pub fn check_orientation(&self) -> Result<(), MeshError> {
        for e in 0..self.elements.len() {
            let x = self.element_coords(e);
            let det = hex8::jacobian(&x, &hex8::shape_gradients([0.0; 3])).determinant();
            if det.is_nan() || det <= 0.0 {
                return Err(MeshError::Inverted { element: e, jacobian: det });
            }
        }
        Ok(())
    }

    /// Checks that every node coordinate is finite and below
    /// [`Self::MAX_ABS_COORDINATE`] in magnitude; the error names the first
    /// offending node.
    pub fn check_coordinates(&self) -> Result<(), MeshError> {
        for (node, p) in self.nodes.iter().enumerate() {
            for (value, axis) in p.iter().zip(["x", "y", "z"]) {
                if value.is_nan() || value.abs() >= Self::MAX_ABS_COORDINATE {
                    return Err(MeshError::BadCoordinate { node, axis, value: *value });
                }
            }
        }
        Ok(())
    }

    /// Checks that the mesh is usable by the solvers: sane node coordinates
    /// ([`Self::check_coordinates`]) and every element positively oriented
    /// with a positive scaled Jacobian at all 8 corners (see [`quality`]).
    /// A positive Jacobian at the centre alone lets tangled elements through,
    /// which then fail mid-run. The error names the first offending node or
    /// element and the value.
    pub fn check_valid(&self) -> Result<(), MeshError> {
        self.check_coordinates()?;
        for element in 0..self.elements.len() {
            let sj = quality::corner_scaled_jacobians(&self.element_coords(element));
            if let Some(corner) = (0..8).find(|&a| sj[a].is_nan() || sj[a] <= 0.0) {
                return Err(MeshError::NotPositive {
                    element,
                    corner,
                    node: self.elements[element][corner],
                    scaled_jacobian: sj[corner],
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two unit cubes side by side along x.
    fn two_cubes() -> HexMesh {
        let mut nodes = Vec::new();
        for z in 0..2 {
            for y in 0..2 {
                for x in 0..3 {
                    nodes.push(Vec3::new(x as f64, y as f64, z as f64));
                }
            }
        }
        let id = |x: usize, y: usize, z: usize| x + 3 * y + 6 * z;
        let el = |i: usize| {
            [
                id(i, 0, 0),
                id(i + 1, 0, 0),
                id(i + 1, 1, 0),
                id(i, 1, 0),
                id(i, 0, 1),
                id(i + 1, 0, 1),
                id(i + 1, 1, 1),
                id(i, 1, 1),
            ]
        };
        HexMesh::new(nodes, vec![el(0), el(1)]).unwrap()
    }

    #[test]
    fn boundary_of_two_cubes_has_ten_faces() {
        let m = two_cubes();
        m.check_orientation().unwrap();
        let b = m.boundary_quads();
        assert_eq!(b.len(), 10);
        // Outward: each face normal points away from its element centre.
        for q in b {
            let p = q.nodes.map(|n| m.nodes[n]);
            let n = (p[2] - p[0]).cross(&(p[3] - p[1]));
            let c: Vec3 = m.element_coords(q.element).iter().sum::<Vec3>() / 8.0;
            assert!(n.dot(&((p[0] + p[2]) / 2.0 - c)) > 0.0);
        }
    }

    #[test]
    fn valid_mesh_passes_the_checks() {
        two_cubes().check_valid().unwrap();
    }

    #[test]
    fn far_or_non_finite_node_is_rejected() {
        for bad in [1e300, f64::INFINITY, f64::NAN, -20.0] {
            let mut m = two_cubes();
            m.nodes[7].y = bad;
            let e = m.check_valid().unwrap_err().to_string();
            assert!(e.starts_with("node 7 has coordinate y = "), "{e}");
            assert!(e.contains(&format!("{bad:e}")), "{e}");
        }
    }

    #[test]
    fn tangled_element_is_rejected_with_its_corner() {
        let mut m = two_cubes();
        // Swap two top nodes of element 1: a twisted (bow-tie) top face whose
        // Jacobian is still positive at the centre.
        let e1 = &mut m.elements[1];
        e1.swap(6, 7);
        m.check_orientation().unwrap();
        let e = m.check_valid().unwrap_err();
        let MeshError::NotPositive {
            element, scaled_jacobian, ..
        } = e
        else {
            panic!("{e}")
        };
        assert_eq!(element, 1);
        assert!(scaled_jacobian <= 0.0);
        assert!(e.to_string().starts_with("element 1 is inverted, tangled or degenerate"), "{e}");
        // A collapsed edge (zero length) is degenerate.
        let mut m = two_cubes();
        m.nodes[1] = m.nodes[0];
        let e = m.check_valid().unwrap_err().to_string();
        assert!(e.starts_with("element 0 ") && e.contains("0.000"), "{e}");
    }

    #[test]
    fn bad_index_is_rejected() {
        let err = HexMesh::new(vec![Vec3::zeros(); 3], vec![[0, 1, 2, 3, 0, 1, 2, 3]]).unwrap_err();
        assert!(err.to_string().contains("node 3"));
    }
}
