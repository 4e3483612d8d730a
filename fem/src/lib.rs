//! Shared Lagrangian finite-element machinery for the mmcl solvers.
//!
//! Both the liquid and the solid solver build on the same element core:
//! trilinear hexahedra ([`hex8`]), bilinear quadrilaterals ([`quad4`]), Gauss rules ([`quadrature`]), the mesh type
//! with boundary quads and named sets ([`mesh`]), generators for the paper's
//! meshes ([`generators`]), lumped mass ([`mass`]), element quality
//! ([`quality`]), surface geometry ([`surface`]), Gmsh import ([`gmsh`]) and
//! VTK output ([`vtk`]).
//!
//! Units: whatever the caller uses consistently (the solvers use SI).

pub mod generators;
pub mod gmsh;
pub mod hex8;
pub mod mass;
pub mod mesh;
pub mod quad4;
pub mod quadrature;
pub mod quality;
pub mod surface;
pub mod surface_quadrature;
pub mod vtk;

pub use generators::DropletMesh;
pub use mesh::{HexMesh, MeshError, Quad};
pub use surface::{SurfaceMesh, SurfacePoint};
pub use surface_quadrature::{Refinement, SurfaceQuadrature};

/// A point or vector in 3-D space, in metres (or the caller's length unit).
pub type Vec3 = nalgebra::Vector3<f64>;
/// A 3x3 tensor (deformation gradient, stress).
pub type Mat3 = nalgebra::Matrix3<f64>;
