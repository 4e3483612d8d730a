//! Lumped (row-sum) mass.
//!
//! The consistent mass matrix M_ab = ∫ rho N_a N_b dV is lumped by row sums:
//! m_a = ∑_b M_ab = ∫ rho N_a dV (partition of unity), integrated with the
//! 2x2x2 Gauss rule in the reference configuration. The nodal masses of an
//! element sum to rho times its volume exactly, and the mesh total is rho
//! times the mesh volume.

use crate::{hex8, quadrature, HexMesh, MeshError, Vec3};

/// Row-sum lumped masses (kg) of one element with nodal coordinates `x`
/// (m) and density `density_kg_m3`. Errors if det(dx/dxi) is not positive at
/// a Gauss point.
pub fn element_lumped_mass(x: &[Vec3; 8], density_kg_m3: f64) -> Result<[f64; 8], f64> {
    let mut m = [0.0; 8];
    for q in quadrature::hex_2x2x2() {
        let det = hex8::jacobian(x, &hex8::shape_gradients(q.xi)).determinant();
        if det.is_nan() || det <= 0.0 {
            return Err(det);
        }
        let n = hex8::shape(q.xi);
        for a in 0..8 {
            m[a] += density_kg_m3 * q.weight * det * n[a];
        }
    }
    Ok(m)
}

/// Row-sum lumped nodal masses (kg) of the whole mesh for a uniform density
/// (kg/m^3), assembled in element order (deterministic). Their sum equals
/// `density_kg_m3 * quality::mesh_volume(mesh)` to rounding.
pub fn lumped_mass(mesh: &HexMesh, density_kg_m3: f64) -> Result<Vec<f64>, MeshError> {
    lumped_mass_per_element(mesh, |_| density_kg_m3)
}

/// Row-sum lumped nodal masses (kg) with a density (kg/m^3) per element,
/// given as a function of the element index.
pub fn lumped_mass_per_element(mesh: &HexMesh, density_kg_m3: impl Fn(usize) -> f64) -> Result<Vec<f64>, MeshError> {
    let shares = (0..mesh.n_elements())
        .map(|e| {
            element_lumped_mass(&mesh.element_coords(e), density_kg_m3(e))
                .map_err(|jacobian| MeshError::InvertedAtGaussPoint { element: e, jacobian })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(assemble_lumped_mass(&mesh.elements, &shares, mesh.n_nodes()))
}

/// Nodal masses (kg) from each element's lumped shares at its eight nodes
/// (`shares[e][a]` at node `elements[e][a]`), summed in element order: the
/// same floating-point sum for any caller, so masses assembled from stored
/// shares equal [`lumped_mass`] bit for bit.
pub fn assemble_lumped_mass(elements: &[[usize; 8]], shares: &[[f64; 8]], n_nodes: usize) -> Vec<f64> {
    let mut mass = vec![0.0; n_nodes];
    for (conn, me) in elements.iter().zip(shares) {
        for a in 0..8 {
            mass[conn[a]] += me[a];
        }
    }
    mass
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{generators, quality};

    #[test]
    fn total_mass_is_density_times_volume() {
        let rho = 1000.0;
        let m = generators::cube_sphere(5e-9, 4, 2);
        let mass = lumped_mass(&m, rho).unwrap();
        let total: f64 = mass.iter().sum();
        let want = rho * quality::mesh_volume(&m);
        assert!((total / want - 1.0).abs() < 1e-12, "{total} vs {want}");
        assert!(mass.iter().all(|&v| v > 0.0));
    }

    #[test]
    fn uniform_box_corner_edge_interior_masses() {
        // 2x2x2 unit cells: corner nodes get 1/8 of one cell, centre 8/8.
        let m = generators::box_mesh(2.0, 2.0, 2.0, 2, 2, 2);
        let mass = lumped_mass(&m, 8.0).unwrap();
        assert!((mass[0] - 1.0).abs() < 1e-14);
        assert!((mass[13] - 8.0).abs() < 1e-14);
        assert!((mass.iter().sum::<f64>() - 64.0).abs() < 1e-12);
    }

    #[test]
    fn inverted_element_is_reported() {
        let mut m = generators::box_mesh(1.0, 1.0, 1.0, 1, 1, 1);
        m.elements[0].swap(1, 3);
        m.elements[0].swap(5, 7);
        let err = lumped_mass(&m, 1.0).unwrap_err();
        assert!(err.to_string().contains("element 0"), "{err}");
    }
}
