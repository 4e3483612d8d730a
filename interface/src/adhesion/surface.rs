//! The general surface–surface traction (2.15)–(2.16) from a partner surface
//! mesh, and the unified entry point [`tractions`] for meshed and rigid
//! partners.
//!
//! # Geometry
//! The partner is a surface mesh of bilinear quads whose node order gives the
//! outward normal by the right-hand rule. Each quad is integrated as the four
//! flat triangles that fan from its centre point x(0, 0) (the mean of its
//! nodes) to its edges: the same nodes, the same straight edges (so the
//! surface stays watertight between neighbouring faces), exactly the quad when
//! it is planar and within O(h^2 curvature) of it when it is warped.
//! A planar convex quad (coplanar fan triangles) is integrated as one polygon
//! over its four boundary edges instead: the same integral, since the fan's
//! inner edges cancel pairwise, for a third of the edge integrals.
//!
//! # Semi-analytic integration over a flat triangle
//! Take the triangle's unit normal n, the target x at signed height h above
//! its plane and the foot point f = x - h n. For y in the triangle write
//! r = y - f (in the plane), rho = |r|, so s = y - x = r - h n and
//! |s|^2 = rho^2 + h^2. The contribution of the triangle to (2.15) is
//!
//! sigma = beta_k beta_l n (x) (A1 - h n A0),   A0 = \int psi da,   A1 = \int r psi da,
//!
//! and to the traction (2.16) t = sigma . n_k = beta_k beta_l n [A1 . n_k - h (n . n_k) A0].
//! Both area integrals become integrals along the three edges by the
//! divergence theorem in the plane, with the radial integrals done in closed
//! form through G(s) = \int_s^inf psi(t) t dt:
//!
//! * A1: r psi(s) is the in-plane gradient of -G(s), so
//!   A1 = -sum_edges nu_e \int_e G(s) dl (nu_e: the edge's outward in-plane normal);
//! * A0: psi(s) = div(r Q(rho) / rho^2) with Q(rho) = C - G(s), so
//!   A0 = sum_edges d_e \int_e Q(rho) / rho^2 dl, d_e = r . nu_e the (constant)
//!   distance of the foot from the edge's line. C = G(|h|) makes the field smooth at
//!   the foot (needed when the foot is inside or near the triangle: then this is the
//!   polar-coordinate integral about the foot, Q(rho) being the radial integral of
//!   psi rho from 0 to rho). When the foot is farther outside than |h|, the constant
//!   C integrates to C times the angle the polygon subtends at the foot, zero, over
//!   edge terms of size |C| each, so it costs round-off of about |h C| eps: C = 0
//!   avoids that as h -> 0, but its integrand has poles at t = +-i d, near the
//!   edge when the foot is near the edge's line, where the closed form below
//!   cancels and Gauss points are needed. So the trace (the energy density the
//!   solvers apply) keeps C = G(|h|) wherever its round-off stays well below the
//!   integrals' tolerance ([`PartnerMesh`] `smooth_from`, |h| >= 0.26 sigma at the
//!   default 1e-10: all but polygons nearly edge-on to the target), and takes C = 0
//!   only below that; the full stress, all Gauss points, takes C = 0 whenever the
//!   foot is farther outside than |h|. Both give the same integral.
//!
//! The edge integrands are rational in the position t along the edge, with poles at
//! t = +-i sqrt(d^2 + h^2) (and +-i d for C = 0): the edges are split at the foot's
//! projection and at the cutoff sphere, then graded geometrically from the foot, and each
//! piece gets the Gauss–Legendre order that the distance to those poles requires
//! (Bernstein-ellipse estimate). So a target at a 0.15 nm gap above a 0.8 nm
//! face is integrated as accurately as one above its middle: the partner's nodes
//! are not felt as bumps (a fixed 2x2 Gauss rule there is off by tens of percent).
//! With the cutoff, psi is truncated at r_c (not shifted) and G becomes
//! G(s) - G(r_c) inside r_c and 0 beyond; the piece of an edge beyond r_c only
//! contributes to A0 (C = G(|h|)), in closed form (an arctangent).
//! A triangle or quad wholly beyond r_c contributes nothing and is skipped.
//!
//! # Neighbour search and determinism
//! Faces whose bounding sphere lies beyond the cutoff are skipped; the others
//! are found with a uniform cell grid ([`Search::CellList`]) or by testing every
//! face ([`Search::AllPairs`], for checks). Either way each target sums its faces
//! in ascending face order, and targets run in parallel (rayon) with their results
//! collected in target order, so the result is bitwise identical for any thread
//! count and for either search.

use super::cell_list::CellGrid;
use super::direct::Tensor;
use super::lj::{g_reduced_inv2, LjParams};
use super::quadrature::{gauss_legendre, MAX_GAUSS_ORDER};
use super::sphere::sphere_stress_truncated;
use super::AdhesionError;
use fem::{SurfacePoint, Vec3};
use rayon::prelude::*;

/// A point of the surface that feels the traction (phase k): its position
/// `x`, m, and the unit outward normal `n` of that surface (the area `da` is
/// not used by the law).
pub type Target = SurfacePoint;

/// The partner surface (phase l) the traction comes from.
#[derive(Clone, Copy, Debug)]
pub enum Partner<'a> {
    /// A surface mesh: node positions, m, and bilinear quad faces (node
    /// indices; the right-hand rule gives the outward normal; a triangle may be
    /// given as a quad with a repeated last node).
    Mesh {
        /// Node positions, m.
        positions: &'a [Vec3],
        /// Quad faces as indices into `positions`.
        faces: &'a [[u32; 4]],
    },
    /// A rigid half space: a point of its surface, m, and its outward unit
    /// normal (towards the target side). Closed form (2.18), truncated at the cutoff.
    Plate {
        /// A point of the plate surface, m.
        point: Vec3,
        /// Outward normal of the plate (normalised internally).
        normal: Vec3,
    },
    /// A rigid sphere: centre, m, and radius, m. Closed form (2.19)–(2.21)
    /// (with the corrected (2.20)), truncated at the cutoff.
    Sphere {
        /// Centre, m.
        centre: Vec3,
        /// Radius, m.
        radius: f64,
    },
}

/// How partner faces near a target are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Search {
    /// Uniform cell grid (the default): cost grows with the interface, not its square.
    #[default]
    CellList,
    /// Test every face (for checks and benchmarks); same result, bitwise.
    AllPairs,
}

/// Options of the meshed-partner quadrature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Neighbour search.
    pub search: Search,
    /// Target relative accuracy of each edge integral (the Gauss orders are
    /// chosen for it); default 1e-10 (the traction is then within ~1e-10 of
    /// the law's largest attraction). Bounded below by 1e-15.
    pub tolerance: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            search: Search::CellList,
            tolerance: 1e-10,
        }
    }
}

/// Adhesive tractions t_k = sigma_k . n_k (2.16) at the targets from the
/// partner, Pa, in target order. Meshed partners use the cutoff of `law`;
/// rigid ones use the truncated closed forms (identical to the paper's when
/// `law.cutoff_m` is infinite).
///
/// A target lying exactly on a partner face gets a non-finite traction; a
/// target inside a rigid plate or sphere is an error.
pub fn tractions(law: &LjParams, partner: &Partner, targets: &[Target]) -> Result<Vec<Vec3>, AdhesionError> {
    tractions_with(law, partner, targets, &Options::default())
}

/// [`tractions`] with explicit [`Options`].
pub fn tractions_with(law: &LjParams, partner: &Partner, targets: &[Target], options: &Options) -> Result<Vec<Vec3>, AdhesionError> {
    law.validate()?;
    match *partner {
        Partner::Mesh { positions, faces } => {
            let mesh = PartnerMesh::with_options(law, positions, faces, options)?;
            Ok(targets.par_iter().map(|t| mesh.traction(t)).collect())
        }
        _ => {
            let stresses = rigid_stresses(law, partner, targets.iter().map(|t| t.x))?;
            Ok(stresses.iter().zip(targets).map(|(s, t)| contract(s, t.n)).collect())
        }
    }
}

/// Adhesive stress tensors sigma_k (2.15) at the points from the partner, Pa:
/// `s[i][j] = beta_k beta_l \int n_l,i s_j psi da_l`, so t = s . n_k.
pub fn stresses(law: &LjParams, partner: &Partner, points: &[Vec3]) -> Result<Vec<Tensor>, AdhesionError> {
    stresses_with(law, partner, points, &Options::default())
}

/// [`stresses`] with explicit [`Options`].
pub fn stresses_with(law: &LjParams, partner: &Partner, points: &[Vec3], options: &Options) -> Result<Vec<Tensor>, AdhesionError> {
    law.validate()?;
    match *partner {
        Partner::Mesh { positions, faces } => {
            let mesh = PartnerMesh::with_options(law, positions, faces, options)?;
            Ok(points.par_iter().map(|x| mesh.stress(*x)).collect())
        }
        _ => rigid_stresses(law, partner, points.iter().copied()),
    }
}

/// t = sigma . n: t_i = sum_j sigma_ij n_j.
fn contract(s: &Tensor, n: Vec3) -> Vec3 {
    s * n
}

pub(crate) fn rigid_stresses(law: &LjParams, partner: &Partner, points: impl Iterator<Item = Vec3>) -> Result<Vec<Tensor>, AdhesionError> {
    let mut out = Vec::new();
    match *partner {
        Partner::Plate { point, normal } => {
            let e = unit(normal).ok_or_else(|| AdhesionError::Geometry(format!("plate normal {normal:?} has no direction")))?;
            for (i, x) in points.enumerate() {
                let a = (x - point).dot(&e);
                if a.is_nan() || a <= 0.0 {
                    return Err(AdhesionError::Penetration {
                        target: i,
                        distance_m: a,
                        partner: "plate",
                    });
                }
                let zz = super::plate::plate_stress_zz_truncated(law, a);
                out.push(dyad(e, e, zz));
            }
        }
        Partner::Sphere { centre, radius } => {
            if !(radius > 0.0 && radius.is_finite()) {
                return Err(AdhesionError::Geometry(format!("sphere radius {radius} m is not finite and > 0")));
            }
            for (i, x) in points.enumerate() {
                let d = x - centre;
                let a = d.norm();
                if a.is_nan() || a <= radius {
                    return Err(AdhesionError::Penetration {
                        target: i,
                        distance_m: a - radius,
                        partner: "sphere",
                    });
                }
                let e = d * (1.0 / a);
                let [xx, zz] = sphere_stress_truncated(law, a, radius);
                // xx (I - e e) + zz e e
                out.push(dyad(e, e, zz - xx) + Tensor::identity() * xx);
            }
        }
        Partner::Mesh { .. } => unreachable!("meshed partners are handled by PartnerMesh"),
    }
    Ok(out)
}

/// k a (x) b.
fn dyad(a: Vec3, b: Vec3, k: f64) -> Tensor {
    Tensor::from_fn(|i, j| k * a[i] * b[j])
}

/// `a` scaled to unit length; `None` for a zero or non-finite vector.
fn unit(a: Vec3) -> Option<Vec3> {
    let l = a.norm();
    (l > 0.0 && l.is_finite()).then(|| a * (1.0 / l))
}

/// One straight edge of a flat triangle, in reduced lengths.
#[derive(Clone, Copy, Debug)]
struct Edge {
    /// Start point.
    a: Vec3,
    /// Unit direction.
    u: Vec3,
    /// Outward in-plane unit normal (u x n).
    nu: Vec3,
    /// Length.
    len: f64,
}

/// A flat triangle of the fan of a quad, in reduced lengths.
#[derive(Clone, Copy, Debug)]
struct Tri {
    /// A vertex (the quad's centre point).
    p: Vec3,
    /// Unit outward normal.
    n: Vec3,
    edges: [Edge; 3],
    /// The face corner its second vertex is (the third is corner k + 1).
    k: u8,
}

/// A planar convex quad face as one polygon (its four boundary edges), reduced
/// lengths: the same integral as its four coplanar fan triangles, whose shared
/// inner edges cancel, at a third of the edge integrals.
#[derive(Clone, Copy, Debug)]
struct Quad {
    /// A point of the plane (the quad's centre point).
    p: Vec3,
    /// Unit outward normal.
    n: Vec3,
    edges: [Edge; 4],
}

/// A partner face: its fan triangles and bounding sphere, reduced lengths.
#[derive(Clone, Debug)]
struct Face {
    centre: Vec3,
    radius: f64,
    /// The non-degenerate fan triangles are `tris[..n_tris]`.
    tris: [Tri; 4],
    n_tris: usize,
    /// The face as one polygon when it is planar and convex (then used instead of `tris`).
    quad: Option<Quad>,
}

impl Face {
    /// Weights on the four corners of the point `y` (reduced) of the face:
    /// barycentric on the fan triangle that holds it best (the one whose
    /// smallest barycentric coordinate is largest), the centre's share split
    /// evenly.
    fn corner_weights(&self, y: Vec3) -> [f64; 4] {
        let mut best = (f64::NEG_INFINITY, [0.25; 4]);
        for tri in &self.tris[..self.n_tris] {
            let (k, j) = (tri.k as usize, (tri.k as usize + 1) % 4);
            let (e1, e2) = (tri.edges[0].u * tri.edges[0].len, -tri.edges[2].u * tri.edges[2].len);
            // Solve y - c = l1 e1 + l2 e2 in the triangle's plane (Gram system).
            let r = y - tri.p;
            let (a, b, c) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
            let (u, v) = (r.dot(&e1), r.dot(&e2));
            let det = a * c - b * b;
            if det <= 0.0 {
                continue;
            }
            let l1 = (c * u - b * v) / det;
            let l2 = (a * v - b * u) / det;
            let lc = 1.0 - l1 - l2;
            let worst = lc.min(l1).min(l2);
            if worst > best.0 {
                let mut w = [0.25 * lc; 4];
                w[k] += l1;
                w[j] += l2;
                best = (worst, w);
            }
        }
        best.1
    }
}

thread_local! {
    /// The candidate faces of [`PartnerMesh::closest`], kept per thread (it
    /// runs for every quadrature point the target side tries).
    static CLOSEST_BUF: std::cell::RefCell<Vec<u32>> = const { std::cell::RefCell::new(Vec::new()) };
    /// The candidates with their distance bounds, sorted nearest first.
    static CLOSEST_ORDER: std::cell::RefCell<Vec<(f64, u32)>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The closest point of a partner surface to a point ([`PartnerMesh::closest`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// Signed gap, m (positive on the side the outward normals face).
    pub gap_m: f64,
    /// Unit gradient of the gap with respect to the point (away from the partner).
    pub direction: Vec3,
    /// The partner face the closest point lies on.
    pub face: usize,
    /// The closest point's weights on that face's four corners (sum 1).
    pub weights: [f64; 4],
}

/// A partner surface mesh prepared for repeated traction queries (reduced
/// geometry, face bounding spheres, cell grid). [`tractions`] builds one per
/// call; a solver that queries the same partner state several times can keep it.
#[derive(Clone, Debug)]
pub struct PartnerMesh {
    law: LjParams,
    /// 1 / sigma_0, 1/m.
    inv_sigma: f64,
    /// Reduced cutoff r_c / sigma_0 (may be infinite).
    rc: f64,
    /// G(r_c) reduced (0 without cutoff).
    g_rc: f64,
    /// Gauss order selection: the order for a Bernstein-ellipse parameter
    /// rho is the smallest n >= 2 with rho >= order_rho[n] = exp(K / n), where
    /// K = ln(1 / tolerance) / 2 + 5 (error ~ n^4 rho^-2n: the poles of G are
    /// of order 5).
    order_rho: [f64; MAX_GAUSS_ORDER + 1],
    /// Reduced heights |h| from which a polygon seen from a foot outside it
    /// still takes the smooth base C = G_c(|h|) (module docs): there the
    /// base's round-off, a few eps |h G(|h|)| with G ~ h^-10 / 90, stays
    /// below a hundredth of the tolerance; below it, C = 0.
    smooth_from: f64,
    faces: Vec<Face>,
    max_radius: f64,
    grid: Option<CellGrid>,
}

impl PartnerMesh {
    /// Prepares `faces` over `positions` (m) for the law, with the default options.
    pub fn new(law: &LjParams, positions: &[Vec3], faces: &[[u32; 4]]) -> Result<Self, AdhesionError> {
        Self::with_options(law, positions, faces, &Options::default())
    }

    /// Prepares the mesh with explicit options.
    pub fn with_options(law: &LjParams, positions: &[Vec3], faces: &[[u32; 4]], options: &Options) -> Result<Self, AdhesionError> {
        law.validate()?;
        if !(options.tolerance > 0.0 && options.tolerance < 1.0) {
            return Err(AdhesionError::Parameter {
                name: "tolerance",
                value: options.tolerance,
                range: "in (0, 1); 1e-10 by default".into(),
            });
        }
        let inv_sigma = 1.0 / law.sigma_m;
        let rc = law.cutoff_m * inv_sigma;
        let g_rc = if rc.is_finite() { g_reduced_inv2(1.0 / (rc * rc)) } else { 0.0 };
        let mut out = Vec::with_capacity(faces.len());
        let mut max_radius: f64 = 0.0;
        for (fi, face) in faces.iter().enumerate() {
            let mut p = [Vec3::zeros(); 4];
            for (k, &node) in face.iter().enumerate() {
                let x = positions.get(node as usize).ok_or(AdhesionError::FaceIndex {
                    face: fi,
                    node,
                    nodes: positions.len(),
                })?;
                if !x.iter().all(|v| v.is_finite()) {
                    return Err(AdhesionError::Geometry(format!("node {node} of face {fi} is not finite: {x:?}")));
                }
                p[k] = x * inv_sigma;
            }
            let centre = ((p[0] + p[1]) + (p[2] + p[3])) * 0.25;
            let radius = p.iter().map(|q| (q - centre).norm()).fold(0.0, f64::max);
            max_radius = max_radius.max(radius);
            let blank_edge = Edge {
                a: centre,
                u: Vec3::zeros(),
                nu: Vec3::zeros(),
                len: 0.0,
            };
            let mut tris = [Tri {
                p: centre,
                n: Vec3::zeros(),
                edges: [blank_edge; 3],
                k: 0,
            }; 4];
            let mut n_tris = 0;
            for k in 0..4 {
                let (b, c) = (p[k], p[(k + 1) % 4]);
                let nrm = (b - centre).cross(&(c - centre));
                // Skip degenerate fan triangles (a repeated node, a collapsed face).
                if nrm.norm() <= 1e-14 * radius * radius {
                    continue;
                }
                let n = unit(nrm).expect("non-degenerate triangle");
                let verts = [centre, b, c];
                let mut edges = [blank_edge; 3];
                for e in 0..3 {
                    let (a, q) = (verts[e], verts[(e + 1) % 3]);
                    let d = q - a;
                    let len = d.norm();
                    let u = d * (1.0 / len);
                    edges[e] = Edge {
                        a,
                        u,
                        nu: u.cross(&n),
                        len,
                    };
                }
                tris[n_tris] = Tri {
                    p: centre,
                    n,
                    edges,
                    k: k as u8,
                };
                n_tris += 1;
            }
            let quad = planar_convex_quad(&p, centre, &tris[..n_tris]);
            out.push(Face {
                centre,
                radius,
                tris,
                n_tris,
                quad,
            });
        }
        let grid = match options.search {
            Search::CellList if rc.is_finite() => {
                let centres: Vec<Vec3> = out.iter().map(|f| f.centre).collect();
                Some(CellGrid::new(&centres, rc + max_radius))
            }
            _ => None,
        };
        let tol = options.tolerance.max(1e-15);
        let k = 0.5 * (1.0 / tol).ln() + 5.0;
        let mut order_rho = [f64::INFINITY; MAX_GAUSS_ORDER + 1];
        for (n, r) in order_rho.iter_mut().enumerate().skip(1) {
            *r = (k / n as f64).exp();
        }
        order_rho[MAX_GAUSS_ORDER] = 0.0;
        // 256 eps |h|^-9 / 90 = tol: the base's round-off well below the tolerance.
        let smooth_from = (90.0 * tol / (256.0 * f64::EPSILON)).powf(-1.0 / 9.0);
        Ok(PartnerMesh {
            law: *law,
            inv_sigma,
            rc,
            g_rc,
            order_rho,
            smooth_from,
            faces: out,
            max_radius,
            grid,
        })
    }

    /// The law.
    pub fn law(&self) -> &LjParams {
        &self.law
    }

    /// Number of partner faces.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// The adhesive traction (2.16) at one target, Pa.
    pub fn traction(&self, target: &Target) -> Vec3 {
        let s = self.stress_reduced(target.x * self.inv_sigma);
        contract(&s, target.n) * self.law.traction_scale()
    }

    /// The interaction energy density u = -tr(sigma) at a point, J/m^3
    /// (see [`super::PreparedPartner::tractions`]).
    pub fn energy_density(&self, x: Vec3) -> f64 {
        let xr = x * self.inv_sigma;
        let mut buf = Vec::new();
        self.near_faces(xr, &mut buf);
        -self.trace_reduced(xr, &buf) * self.law.traction_scale()
    }

    /// [`Self::energy_density`] at each target's point, J/m^3, in target
    /// order, bitwise the same numbers. Consecutive targets (a face's
    /// quadrature points lie together) share one neighbour search
    /// ([`Self::energy_density_near`] of the ball holding a chunk of them).
    /// Chunks run in parallel and are gathered in order.
    pub fn energy_densities(&self, targets: &[Target]) -> Vec<f64> {
        /// Targets per shared search: a piece's points and its neighbours'.
        const CHUNK: usize = 24;
        targets
            .par_chunks(CHUNK)
            .flat_map_iter(|chunk| {
                let centre = chunk.iter().map(|t| t.x).sum::<Vec3>() / chunk.len() as f64;
                let radius = chunk.iter().map(|t| (t.x - centre).norm()).fold(0.0, f64::max);
                match self.energy_density_near(centre, radius) {
                    Some(u) => chunk.iter().map(|t| u(t.x)).collect::<Vec<_>>(),
                    // Out of every face's reach: the per-point zero, bit for bit.
                    None => chunk.iter().map(|t| self.energy_density(t.x)).collect(),
                }
            })
            .collect()
    }

    /// [`Self::energy_density`] for points within `radius` of `centre` (m),
    /// bitwise the same numbers, with one neighbour search for all of them:
    /// the faces that can reach the ball are looked up once, and each point
    /// then keeps those within its own cutoff, in the same ascending order.
    /// `None` when no face can reach the ball (the density is zero on it).
    pub fn energy_density_near(&self, centre: Vec3, radius: f64) -> Option<impl Fn(Vec3) -> f64 + '_> {
        let (c, r) = (centre * self.inv_sigma, radius * self.inv_sigma);
        let shared = (c.iter().all(|v| v.is_finite()) && r.is_finite()).then(|| {
            // Margin (units of sigma) so round-off cannot drop a face a point keeps.
            let reach = self.rc + r + 1e-9;
            let mut shared = Vec::new();
            match &self.grid {
                Some(grid) => grid.candidates(c, reach + self.max_radius, &mut shared),
                None => shared.extend(0..self.faces.len() as u32),
            }
            shared.retain(|&i| {
                let f = &self.faces[i as usize];
                let rf = reach + f.radius;
                (c - f.centre).norm_squared() < rf * rf
            });
            shared
        });
        if shared.as_ref().is_some_and(Vec::is_empty) {
            return None;
        }
        let scale = self.law.traction_scale();
        let near = std::cell::RefCell::new(Vec::new());
        Some(move |x: Vec3| {
            let xr = x * self.inv_sigma;
            let mut near = near.borrow_mut();
            match &shared {
                Some(shared) => {
                    near.clear();
                    near.extend(shared.iter().copied().filter(|&i| {
                        let f = &self.faces[i as usize];
                        let r = self.rc + f.radius;
                        (xr - f.centre).norm_squared() < r * r
                    }));
                }
                None => self.near_faces(xr, &mut near),
            }
            -self.trace_reduced(xr, &near) * scale
        })
    }

    /// The adhesive stress tensor (2.15) at a point, Pa.
    pub fn stress(&self, x: Vec3) -> Tensor {
        self.stress_reduced(x * self.inv_sigma) * self.law.traction_scale()
    }

    /// The signed distance from `x` (m) to the partner surface, m, and its
    /// gradient with respect to `x` (a unit vector pointing away from the
    /// partner), for points within the cutoff of the surface; `None` beyond
    /// it (and for a point on the surface). Positive on the side the
    /// partner's outward normals face. The surface is the same flat polygons
    /// the traction integrates over, so the distance is continuous.
    pub fn gap(&self, x: Vec3) -> Option<(f64, Vec3)> {
        self.closest(x).map(|c| (c.gap_m, c.direction))
    }

    /// The closest point of the partner surface to `x` (m) within the
    /// cutoff: the gap and its gradient as [`Self::gap`], the face it lies
    /// on and that point's weights on the face's four corners (barycentric
    /// on the fan triangle it lies in, the centre counting a quarter to each
    /// corner; they sum to 1). Moving the corners by u_a moves the closest
    /// point by Σ_a weights_a u_a, so the gap changes by -direction · that.
    pub fn closest(&self, x: Vec3) -> Option<ClosestPoint> {
        let xr = x * self.inv_sigma;
        CLOSEST_BUF.with_borrow_mut(|buf| self.closest_reduced(xr, buf))
    }

    fn closest_reduced(&self, xr: Vec3, buf: &mut Vec<u32>) -> Option<ClosestPoint> {
        match &self.grid {
            Some(grid) => grid.candidates_unsorted(xr, self.rc + self.max_radius, buf),
            None => {
                buf.clear();
                buf.extend(0..self.faces.len() as u32);
            }
        }
        // The faces within reach, nearest bounding sphere first: no point of
        // a face is nearer than |x - centre| - radius, so once that bound
        // exceeds the best distance so far (by a margin, in units of sigma,
        // that keeps round-off from changing the result) no later face can
        // win, and the rest are skipped. Among equally near faces the lowest
        // index wins, as if all were visited in ascending order.
        CLOSEST_ORDER.with_borrow_mut(|order| {
            order.clear();
            order.extend(buf.iter().filter_map(|&fi| {
                let face = &self.faces[fi as usize];
                let r = self.rc + face.radius;
                let c2 = (xr - face.centre).norm_squared();
                (c2 < r * r).then(|| (c2.sqrt() - face.radius, fi))
            }));
            order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            // (distance, closest point, normal of the polygon it lies on, face), reduced.
            let mut best: Option<(f64, Vec3, Vec3, u32)> = None;
            for &(bound, fi) in order.iter() {
                if best.is_some_and(|b| bound >= b.0 + 1e-9) {
                    break;
                }
                let face = &self.faces[fi as usize];
                let mut offer = |p: Vec3, n: Vec3, edges: &[Edge]| {
                    let (d, y) = closest_on_polygon(p, n, edges, xr);
                    if best.is_none_or(|b| d < b.0 || (d == b.0 && fi < b.3)) {
                        best = Some((d, y, n, fi));
                    }
                };
                match &face.quad {
                    Some(q) => offer(q.p, q.n, &q.edges),
                    None => {
                        for tri in &face.tris[..face.n_tris] {
                            offer(tri.p, tri.n, &tri.edges);
                        }
                    }
                }
            }
            self.closest_result(xr, best)
        })
    }

    /// The [`ClosestPoint`] of the search's best (distance, point, polygon
    /// normal, face), reduced; `None` beyond the cutoff.
    fn closest_result(&self, xr: Vec3, best: Option<(f64, Vec3, Vec3, u32)>) -> Option<ClosestPoint> {
        let (d, y, n, fi) = best?;
        if !(d > 0.0 && d < self.rc) {
            return None;
        }
        let dir = (xr - y) / d;
        let sign = if dir.dot(&n) >= 0.0 { 1.0 } else { -1.0 };
        Some(ClosestPoint {
            gap_m: sign * d * self.law.sigma_m,
            direction: dir * sign,
            face: fi as usize,
            weights: self.faces[fi as usize].corner_weights(y),
        })
    }

    /// The mean plane of the partner faces within the cutoff of any of
    /// `points` (m): the mean of their centres, m, and their mean unit normal.
    pub fn plane_near(&self, points: &[Vec3]) -> Option<(Vec3, Vec3)> {
        let mut ids = std::collections::BTreeSet::new();
        let mut buf = Vec::new();
        for x in points {
            self.near_faces(x * self.inv_sigma, &mut buf);
            ids.extend(buf.iter().copied());
        }
        if ids.is_empty() {
            return None;
        }
        let (mut c, mut n) = (Vec3::zeros(), Vec3::zeros());
        for &i in &ids {
            let f = &self.faces[i as usize];
            c += f.centre;
            n += match &f.quad {
                Some(q) => q.n,
                None => f.tris[..f.n_tris].iter().map(|t| t.n).sum(),
            };
        }
        let n = n.try_normalize(0.0)?;
        Some((c * (self.law.sigma_m / ids.len() as f64), n))
    }

    /// Whether any point within `radius` of `centre` (m) may lie within the
    /// cutoff of a partner face (bounding spheres).
    pub fn reaches(&self, centre: Vec3, radius: f64) -> bool {
        let x = centre * self.inv_sigma;
        let reach = self.rc + radius * self.inv_sigma;
        let within = |f: &Face| {
            let r = reach + f.radius;
            (x - f.centre).norm_squared() < r * r
        };
        match &self.grid {
            Some(grid) => {
                let mut buf = Vec::new();
                grid.candidates(x, reach + self.max_radius, &mut buf);
                buf.iter().any(|&i| within(&self.faces[i as usize]))
            }
            None => self.faces.iter().any(within),
        }
    }

    /// Indices of the faces that can reach `x` (reduced): bounding sphere
    /// within the cutoff, ascending.
    fn near_faces(&self, x: Vec3, buf: &mut Vec<u32>) {
        let within = |f: &Face| {
            let r = self.rc + f.radius;
            (x - f.centre).norm_squared() < r * r
        };
        match &self.grid {
            Some(grid) => {
                grid.candidates(x, self.rc + self.max_radius, buf);
                buf.retain(|&i| within(&self.faces[i as usize]));
            }
            None => {
                buf.clear();
                buf.extend((0..self.faces.len() as u32).filter(|&i| within(&self.faces[i as usize])));
            }
        }
    }

    /// tr(sigma) at `x` (reduced) from the faces `near` (ascending).
    fn trace_reduced(&self, x: Vec3, near: &[u32]) -> f64 {
        let mut acc = 0.0;
        for &fi in near {
            let face = &self.faces[fi as usize];
            match &face.quad {
                Some(q) => acc += self.polygon_trace(q.p, q.n, &q.edges, x),
                None => {
                    for tri in &face.tris[..face.n_tris] {
                        acc += self.polygon_trace(tri.p, tri.n, &tri.edges, x);
                    }
                }
            }
        }
        acc
    }

    fn stress_reduced(&self, x: Vec3) -> Tensor {
        let mut buf = Vec::new();
        self.near_faces(x, &mut buf);
        let mut acc = Tensor::zeros();
        for &fi in &buf {
            let face = &self.faces[fi as usize];
            match &face.quad {
                Some(q) => self.add_polygon(q.p, q.n, &q.edges, x, &mut acc),
                None => {
                    for tri in &face.tris[..face.n_tris] {
                        self.add_polygon(tri.p, tri.n, &tri.edges, x, &mut acc);
                    }
                }
            }
        }
        acc
    }

    /// Adds n (x) (A1 - h n A0) of one flat convex polygon (a fan triangle or
    /// a planar quad, at most 4 edges; reduced units) through the point `p`
    /// with unit normal `n`.
    fn add_polygon(&self, p: Vec3, n: Vec3, edges: &[Edge], x: Vec3, acc: &mut Tensor) {
        // Its graded edge rules gain nothing from the wider smooth base.
        let Some(f) = self.frame(p, n, edges, x, false) else {
            return;
        };
        let mut a0 = 0.0;
        let mut a1 = Vec3::zeros();
        for (e, edge) in edges.iter().enumerate() {
            let (ig, iq) = self.edge_integrals(f.ta[e], f.ta[e] + edge.len, f.d[e], f.h, f.smooth_base);
            a0 += f.d[e] * iq;
            a1 -= edge.nu * ig;
        }
        // sigma += n (x) (A1 - h n A0)
        let v = a1 - n * (f.h * a0);
        *acc += n * v.transpose();
    }

    /// The trace of one flat convex polygon's n (x) (A1 - h n A0), that is
    /// -h A0 (A1 lies in the polygon's plane), reduced units: all the
    /// energy density needs, with A0's edge integrals in closed form
    /// ([`Self::edge_q`]).
    fn polygon_trace(&self, p: Vec3, n: Vec3, edges: &[Edge], x: Vec3) -> f64 {
        let Some(f) = self.frame(p, n, edges, x, true) else {
            return 0.0;
        };
        let mut a0 = 0.0;
        for (e, edge) in edges.iter().enumerate() {
            a0 += f.d[e] * self.edge_q(f.ta[e], f.ta[e] + edge.len, f.d[e], f.h, f.smooth_base);
        }
        -f.h * a0
    }

    /// Where the target `x` stands against one flat polygon (reduced):
    /// `None` when the polygon lies wholly beyond the cutoff. With
    /// `wide_smooth` the smooth base is taken from `smooth_from` on too,
    /// where the closed-form edge integrals of the trace then replace
    /// Gauss points; else only with the foot within |h| of the polygon.
    fn frame(&self, p: Vec3, n: Vec3, edges: &[Edge], x: Vec3, wide_smooth: bool) -> Option<Frame> {
        let h = (x - p).dot(&n);
        // Per edge: signed distance of the foot from the edge line (> 0 inside)
        // and the foot's coordinate along the edge.
        let mut d = [0.0; 4];
        let mut ta = [0.0; 4];
        let mut inside = true;
        for (e, edge) in edges.iter().enumerate() {
            let r = edge.a - x;
            d[e] = r.dot(&edge.nu);
            ta[e] = r.dot(&edge.u);
            inside &= d[e] >= 0.0;
        }
        // In-plane distance of the foot from the polygon.
        let delta = if inside {
            0.0
        } else {
            (0..edges.len())
                .map(|e| {
                    let (a, b) = (ta[e], ta[e] + edges[e].len);
                    let t_out = if a > 0.0 {
                        a
                    } else if b < 0.0 {
                        -b
                    } else {
                        0.0
                    };
                    (d[e] * d[e] + t_out * t_out).sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        };
        // Wholly beyond the cutoff: psi_c vanishes on all of it.
        if delta * delta + h * h >= self.rc * self.rc {
            return None;
        }
        Some(Frame {
            h,
            d,
            ta,
            smooth_base: delta < h.abs() || (wide_smooth && h.abs() >= self.smooth_from),
        })
    }

    /// \int Q(rho)/rho^2 dt over t in [t0, t1] (the A0 part of
    /// [`Self::edge_integrals`], the same integral), in closed form: with
    /// s^2 = t^2 + D^2, D^2 = d^2 + h^2 and G = s^-10/90 - s^-4/6,
    ///
    /// (h^-2k - s^-2k) / rho^2 = sum_{j<k} h^-2(j+1) s^-2(k-j),
    ///
    /// so the smooth base C = G(|h|) integrates to
    /// P_5 / 90 - P_2 / 6 with P_k = sum_{j<k} h^-2(j+1) J_{k-j} and
    /// J_m = \int s^-2m dt (a recurrence from an arctangent). Every term is
    /// positive: no cancellation. For C = 0, -G_c(s) / rho^2 =
    /// -(h^-10 L - P_5) / 90 + (h^-4 L - P_2) / 6 + G(r_c) L with
    /// L = \int dt / rho^2; its terms cancel by up to (D / h)^10, so it is
    /// used only where |d| <= 2 |h| (at most 5^5 times round-off). The graded
    /// Gauss rule takes the rest, and the pieces that start beyond 2 D (see
    /// the comment in the body).
    fn edge_q(&self, t0: f64, t1: f64, d: f64, h: f64, smooth_base: bool) -> f64 {
        if d == 0.0 {
            // Multiplied by d = 0: the edge's line passes through the foot.
            return 0.0;
        }
        let span = self.edge_span(t0, t1, d, h, smooth_base);
        let EdgeSpan { d2, h2, big_d2, g_h, .. } = span;
        let exact_base = smooth_base || d.abs() <= 2.0 * h.abs();
        let big_d = big_d2.sqrt();
        let pole = if smooth_base { big_d } else { d.abs() };
        let closed = |a: f64, b: f64| {
            let j = power_integrals(a, b, big_d2);
            let hi2 = 1.0 / h2;
            let (h2p, h4p, h6p, h8p, h10p) = (hi2, hi2 * hi2, hi2 * hi2 * hi2, hi2 * hi2 * hi2 * hi2, hi2 * hi2 * hi2 * hi2 * hi2);
            let p5 = h2p * j[4] + h4p * j[3] + h6p * j[2] + h8p * j[1] + h10p * j[0];
            let p2 = h2p * j[1] + h4p * j[0];
            if smooth_base {
                p5 / 90.0 - p2 / 6.0
            } else {
                let ad = d.abs();
                let l = libm::atan2((b - a) * ad, d2 + a * b) / ad;
                -(h10p * l - p5) / 90.0 + (h4p * l - p2) / 6.0 + self.g_rc * l
            }
        };
        let mut iq = span.outside_q;
        if exact_base && span.n == 2 {
            // Across the foot's projection: the two pieces (0, -lo) and
            // (0, hi) are the one interval (lo, hi) of t, whose closed form
            // has no cancellation either (its bracket terms add) and takes
            // one arctangent instead of two.
            let (lo, hi) = (-span.pieces[0].1, span.pieces[1].1);
            return iq + closed(lo, hi);
        }
        for &(a, b) in &span.pieces[..span.n] {
            // The recurrence for J_m cancels by (a / D)^2 per order on a
            // piece that starts far from the foot's projection: such pieces
            // (smooth there) go to the Gauss rule.
            iq += if exact_base && a <= 2.0 * big_d {
                closed(a, b)
            } else {
                self.graded(a, b, pole, d2, h2, g_h, smooth_base, true).1
            };
        }
        iq
    }

    /// What both edge integrals share for an edge over t in [t0, t1] at
    /// in-plane distance `d` from the foot of a plane at height `h`: the
    /// squares, the base G_c(|h|) (`smooth_base`; 0 beyond the cutoff), the
    /// part of the Q integral beyond the cutoff sphere (there only Q =
    /// G_c(|h|) remains: \int dt / (d^2 + t^2) in closed form), and the
    /// pieces inside it, over |t| (the integrands depend on t^2 only), split
    /// at the foot's projection.
    fn edge_span(&self, t0: f64, t1: f64, d: f64, h: f64, smooth_base: bool) -> EdgeSpan {
        let d2 = d * d;
        let h2 = h * h;
        let big_d2 = d2 + h2;
        let g_h = if smooth_base && h2 < self.rc * self.rc {
            g_reduced_inv2(1.0 / h2) - self.g_rc
        } else {
            0.0
        };
        // Half-length of the chord of the cutoff sphere along the edge line.
        let tc = if self.rc.is_finite() {
            (self.rc * self.rc - big_d2).max(0.0).sqrt()
        } else {
            f64::INFINITY
        };
        let mut outside_q = 0.0;
        if g_h != 0.0 && d != 0.0 {
            // atan(b / d) - atan(a / d) as one arctangent (a and b on one
            // side of 0, so d^2 + a b > 0).
            let outside = |a: f64, b: f64| if b > a { libm::atan2((b - a) * d, d * d + a * b) } else { 0.0 };
            // (t0, t1) minus (-tc, tc).
            let w = outside(t0, t1.min(-tc)) + outside(t0.max(tc), t1);
            outside_q = g_h * w / d;
        }
        let (lo, hi) = (t0.max(-tc), t1.min(tc));
        let (pieces, n) = if hi.is_nan() || lo.is_nan() || hi <= lo {
            ([(0.0, 0.0); 2], 0)
        } else if lo < 0.0 && hi > 0.0 {
            ([(0.0, -lo), (0.0, hi)], 2)
        } else if hi <= 0.0 {
            ([(-hi, -lo), (0.0, 0.0)], 1)
        } else {
            ([(lo, hi), (0.0, 0.0)], 1)
        };
        EdgeSpan {
            d2,
            h2,
            big_d2,
            g_h,
            outside_q,
            pieces,
            n,
        }
    }

    /// The edge integrals \int G_c(s) dt and \int Q(rho)/rho^2 dt over
    /// t in [t0, t1], for an edge at in-plane distance `d` from the foot and a
    /// plane at height `h`; `smooth_base` selects C = G_c(|h|) (else C = 0).
    fn edge_integrals(&self, t0: f64, t1: f64, d: f64, h: f64, smooth_base: bool) -> (f64, f64) {
        let span = self.edge_span(t0, t1, d, h, smooth_base);
        let EdgeSpan { d2, h2, big_d2, g_h, .. } = span;
        let want_q = d != 0.0;
        // Distance of the integrand's poles from the real axis.
        let pole = if smooth_base || !want_q { big_d2.sqrt() } else { d.abs() };
        let (mut ig, mut iq) = (0.0, span.outside_q);
        for &(a, b) in &span.pieces[..span.n] {
            let (ga, gq) = self.graded(a, b, pole, d2, h2, g_h, smooth_base, want_q);
            ig += ga;
            iq += gq;
        }
        (ig, iq)
    }

    /// Integrates over t between `start` and `end` (same sign,
    /// |start| <= |end|) in pieces graded geometrically away from t = 0, each
    /// with the Gauss order its distance to the poles at +-i `pole` needs. The
    /// integrands depend on t^2 only, so the pieces run over |t|, and the
    /// result is the integral from the smaller to the larger t.
    #[allow(clippy::too_many_arguments)]
    fn graded(&self, start: f64, end: f64, pole: f64, d2: f64, h2: f64, g_h: f64, smooth_base: bool, want_q: bool) -> (f64, f64) {
        const GROWTH: f64 = 1.5;
        let (mut tau, tau_end) = (start.abs(), end.abs());
        let (mut ig, mut iq) = (0.0, 0.0);
        let p2 = pole * pole;
        let hi2 = 1.0 / h2;
        while tau < tau_end {
            let next = (tau + GROWTH * (tau * tau + p2).sqrt()).min(tau_end);
            // Bernstein ellipse through the pole for the interval [tau, next].
            let ell = ((next * next + p2).sqrt() + (tau * tau + p2).sqrt()) / (next - tau);
            let rho = ell + (ell * ell - 1.0).max(0.0).sqrt();
            let mut order = 2;
            while rho < self.order_rho[order] {
                order += 1;
            }
            let (xs, ws) = gauss_legendre(order);
            let (mid, half) = (0.5 * (tau + next), 0.5 * (next - tau));
            for (xi, wi) in xs.iter().zip(ws) {
                let t = mid + half * xi;
                let rho2 = d2 + t * t;
                let i2 = 1.0 / (rho2 + h2);
                let g = g_reduced_inv2(i2) - self.g_rc;
                ig += wi * half * g;
                if want_q {
                    let q = if smooth_base {
                        q_smooth(h2, hi2, i2, rho2, g_h, g)
                    } else {
                        -g / rho2
                    };
                    iq += wi * half * q;
                }
            }
            tau = next;
        }
        (ig, iq)
    }
}

/// Where a target stands against one flat polygon, reduced lengths.
#[derive(Clone, Copy, Debug)]
struct Frame {
    /// Signed height of the target above the polygon's plane.
    h: f64,
    /// Per edge: signed in-plane distance of the foot from the edge line (> 0 inside).
    d: [f64; 4],
    /// Per edge: the foot's coordinate along the edge, measured from its start.
    ta: [f64; 4],
    /// C = G_c(|h|) (foot within |h| of the polygon, or for the trace |h|
    /// at least `smooth_from`), else C = 0.
    smooth_base: bool,
}

/// An edge against one target ([`PartnerMesh::edge_span`]), reduced lengths.
#[derive(Clone, Copy, Debug)]
struct EdgeSpan {
    /// d^2: the foot's in-plane distance from the edge line, squared.
    d2: f64,
    /// h^2: the target's height above the plane, squared.
    h2: f64,
    /// D^2 = d^2 + h^2.
    big_d2: f64,
    /// G_c(|h|) for the smooth base, else 0.
    g_h: f64,
    /// The Q integral over the edge's part beyond the cutoff sphere.
    outside_q: f64,
    /// The edge's part inside the cutoff sphere as `n` pieces (a, b) of |t|, a < b.
    pieces: [(f64, f64); 2],
    n: usize,
}

/// J_m = \int_a^b (t^2 + D^2)^-m dt for m = 1..=5 (a <= b with 0 <= a, or
/// a < 0 < b, where the bracket's two terms add; `dd` = D^2 > 0):
/// J_1 = (atan(b / D) - atan(a / D)) / D, taken as one arctangent (the
/// `libm` crate's, faster than the C library's, which took a quarter of
/// a spreading run's time), and
/// J_{m+1} = [t / (t^2 + D^2)^m]_a^b / (2 m D^2) + (2m - 1) / (2 m D^2) J_m.
#[inline]
fn power_integrals(a: f64, b: f64, dd: f64) -> [f64; 5] {
    let big_d = dd.sqrt();
    let mut j = [0.0; 5];
    j[0] = libm::atan2((b - a) * big_d, dd + a * b) / big_d;
    let (ia, ib) = (1.0 / (a * a + dd), 1.0 / (b * b + dd));
    let (mut pa, mut pb) = (a * ia, b * ib);
    let inv_dd = 1.0 / dd;
    for m in 1..5 {
        let mf = m as f64;
        j[m] = ((pb - pa) + (2.0 * mf - 1.0) * j[m - 1]) * (inv_dd / (2.0 * mf));
        pa *= ia;
        pb *= ib;
    }
    j
}

/// The distance from `x` to the flat convex polygon through `p` with unit
/// normal `n` and `edges`, and the closest point of the polygon.
fn closest_on_polygon(p: Vec3, n: Vec3, edges: &[Edge], x: Vec3) -> (f64, Vec3) {
    let h = (x - p).dot(&n);
    let foot = x - n * h;
    // Inside when the foot lies on the inner side of every edge (as in add_polygon).
    if edges.iter().all(|e| (e.a - foot).dot(&e.nu) >= 0.0) {
        return (h.abs(), foot);
    }
    let mut best = (f64::INFINITY, foot);
    for e in edges {
        let t = (x - e.a).dot(&e.u).clamp(0.0, e.len);
        let y = e.a + e.u * t;
        let d = (x - y).norm();
        if d < best.0 {
            best = (d, y);
        }
    }
    best
}

/// The face `p` (reduced corner points, `centre` their mean) as one polygon
/// when its fan triangles `tris` are all four present and coplanar (normals
/// equal to 1e-14) and the quad is strictly convex, else `None`.
fn planar_convex_quad(p: &[Vec3; 4], centre: Vec3, tris: &[Tri]) -> Option<Quad> {
    if tris.len() != 4 {
        return None;
    }
    let n = tris[0].n;
    if tris.iter().any(|t| (0..3).any(|k| (t.n[k] - n[k]).abs() > 1e-14)) {
        return None;
    }
    let mut edges = [tris[0].edges[0]; 4];
    for k in 0..4 {
        let (a, b, c) = (p[k], p[(k + 1) % 4], p[(k + 2) % 4]);
        if (b - a).cross(&(c - b)).dot(&n) <= 0.0 {
            return None;
        }
        let dv = b - a;
        let len = dv.norm();
        let u = dv * (1.0 / len);
        edges[k] = Edge {
            a,
            u,
            nu: u.cross(&n),
            len,
        };
    }
    Some(Quad { p: centre, n, edges })
}

/// Q(rho)/rho^2 with Q = G(|h|) - G(s) inside the cutoff, without the
/// cancellation of the difference when rho << |h|:
/// (h^-2k - s^-2k) / rho^2 = sum_{j<k} h^-2(j+1) s^-2(k-j).
#[inline]
fn q_smooth(h2: f64, hi2: f64, i2: f64, rho2: f64, g_h: f64, g: f64) -> f64 {
    if rho2 > h2 {
        // No cancellation to fear: the plain difference.
        return (g_h - g) / rho2;
    }
    // k = 5 and k = 2 terms of G = s^-10/90 - s^-4/6.
    let (h1, h2p, h3, h4, h5) = (hi2, hi2 * hi2, hi2 * hi2 * hi2, hi2 * hi2 * hi2 * hi2, hi2 * hi2 * hi2 * hi2 * hi2);
    let (s1, s2, s3, s4, s5) = (i2, i2 * i2, i2 * i2 * i2, i2 * i2 * i2 * i2, i2 * i2 * i2 * i2 * i2);
    let k5 = h1 * s5 + h2p * s4 + h3 * s3 + h4 * s2 + h5 * s1;
    let k2 = h1 * s2 + h2p * s1;
    k5 / 90.0 - k2 / 6.0
}
