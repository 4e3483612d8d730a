//! Structured hexahedral mesh generators for the paper's geometries.
//!
//! * [`cube_sphere`] / [`ellipsoid`]: the 7-block droplet mesh (an inner cube
//!   and six radial blocks that map the cube surface onto the sphere), with
//!   the paper's three resolutions as [`DropletMesh`] presets.
//! * [`o_grid_cylinder`]: the substrate, an O-grid cylinder (inner square and
//!   a radial ring) extruded along z, top face at z = 0.
//! * [`disc_film`] and [`box_film`]: a liquid film resting on z = 0.
//! * [`box_mesh`]: a rectangular box with its corner at the origin.
//!
//! Every generator merges shared nodes by construction (one node per lattice
//! point), orders nodes and elements deterministically and produces
//! positively oriented elements (node order of [`crate::hex8`]).
//!
//! ## The cube-to-ball map
//! A lattice point with reference coordinates xi in [-1, 1]^D (D = 2 or 3)
//! inside the inner block is placed at `R a xi (1 - b s (1 - s/|xi|))`, with
//! `s = max_i |xi_i|`: a cube of half-width `a R` whose faces are bulged by
//! the fraction `b` towards the sphere of radius `a R` (`b = 0` flat,
//! `b = 1` spherical). The blend grows linearly from the centre, so the
//! central elements stay undistorted. Radial layer `l` of `m` places the
//! point of the cube surface xi at `(1 - t) P_in(xi) + t R q/|q|` with
//! `t = l/m` and `q_i = tan(pi xi_i / 4)` (the equiangular cube-sphere
//! projection, so outer faces have nearly equal areas). The outermost layer
//! therefore lies exactly on the sphere.

use crate::{HexMesh, Quad, Vec3};
use std::f64::consts::FRAC_PI_4;

/// Shape parameters of the cube-to-ball map (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallShape {
    /// Half-width of the inner cube (or square) as a fraction of the radius,
    /// in (0, 1).
    pub inner_ratio: f64,
    /// Bulge of the inner cube's faces towards a sphere, in [0, 1].
    pub bulge: f64,
}

impl BallShape {
    /// The default shape for `n` inner divisions and `m` radial layers in 3-D:
    /// the inner ratio balances the radial layer thickness against the
    /// tangential element size, clamped to [0.35, 0.6] (above 0.6 the
    /// corners of a bulged inner cube approach the sphere).
    pub fn sphere_default(n: usize, m: usize) -> Self {
        Self {
            inner_ratio: default_ratio(n, m),
            bulge: 0.6,
        }
    }

    /// The default shape for the 2-D O-grid disc (cylinder cross-section).
    pub fn disc_default(n: usize, m: usize) -> Self {
        Self {
            inner_ratio: default_ratio(n, m),
            bulge: 0.5,
        }
    }

    /// Reference coordinates `xi` in the inner block (components in [-1, 1])
    /// to a point of the unit ball.
    fn inner<const D: usize>(&self, xi: [f64; D]) -> [f64; D] {
        let s = xi.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let r = xi.iter().map(|v| v * v).sum::<f64>().sqrt();
        let f = if r > 0.0 { 1.0 - self.bulge * s * (1.0 - s / r) } else { 1.0 };
        xi.map(|v| self.inner_ratio * v * f)
    }

    /// A point of the cube surface (max |xi_i| = 1) at radial fraction `t`
    /// (0 = inner block surface, 1 = unit sphere).
    fn shell<const D: usize>(&self, xi: [f64; D], t: f64) -> [f64; D] {
        let p = self.inner(xi);
        let q = xi.map(|v| (FRAC_PI_4 * v).tan());
        let qn = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut out = [0.0; D];
        for i in 0..D {
            out[i] = (1.0 - t) * p[i] + t * q[i] / qn;
        }
        out
    }
}

fn default_ratio(n: usize, m: usize) -> f64 {
    // Inner cell 2a/n, outer tangential cell ~ (pi/2)/n, radial (1-a)/m:
    // equate the radial size with the mean tangential size.
    let (n, m) = (n as f64, m as f64);
    ((n - m * FRAC_PI_4) / (n + m)).clamp(0.35, 0.6)
}

/// Lattice helper for a `(n+1)^D` block and its surface points.
struct Lattice<const D: usize> {
    n: usize,
    /// Lattice index -> position among the surface points, or `usize::MAX`.
    surface_index: Vec<usize>,
    /// Number of surface points (6n^2+2 in 3-D, 4n in 2-D).
    n_surface: usize,
}

impl<const D: usize> Lattice<D> {
    fn new(n: usize) -> Self {
        let total = (n + 1).pow(D as u32);
        let mut surface_index = vec![usize::MAX; total];
        let mut n_surface = 0;
        for (id, slot) in surface_index.iter_mut().enumerate() {
            if Self::unflatten(n, id).iter().any(|&c| c == 0 || c == n) {
                *slot = n_surface;
                n_surface += 1;
            }
        }
        Self {
            n,
            surface_index,
            n_surface,
        }
    }

    fn unflatten(n: usize, mut id: usize) -> [usize; D] {
        let mut c = [0; D];
        for v in c.iter_mut() {
            *v = id % (n + 1);
            id /= n + 1;
        }
        c
    }

    fn flatten(&self, c: [usize; D]) -> usize {
        c.iter().rev().fold(0, |acc, &v| acc * (self.n + 1) + v)
    }

    fn n_inner(&self) -> usize {
        self.surface_index.len()
    }

    fn xi(&self, c: [usize; D]) -> [f64; D] {
        c.map(|v| 2.0 * v as f64 / self.n as f64 - 1.0)
    }

    /// Global node id of lattice point `c` at radial layer `l` (0 = inner block).
    fn node(&self, c: [usize; D], l: usize) -> usize {
        let id = self.flatten(c);
        if l == 0 {
            id
        } else {
            let s = self.surface_index[id];
            debug_assert!(s != usize::MAX, "interior lattice point in a radial layer");
            self.n_inner() + (l - 1) * self.n_surface + s
        }
    }
}

fn v3(p: [f64; 3], scale: f64) -> Vec3 {
    Vec3::new(p[0] * scale, p[1] * scale, p[2] * scale)
}

/// Boundary quads whose four nodes all satisfy `pred`, in the deterministic
/// order of [`HexMesh::boundary_quads`].
pub fn boundary_faces_where(mesh: &HexMesh, pred: impl Fn(&Vec3) -> bool) -> Vec<Quad> {
    mesh.boundary_quads()
        .into_iter()
        .filter(|q| q.nodes.iter().all(|&n| pred(&mesh.nodes[n])))
        .collect()
}

/// Sorted, de-duplicated node indices of a set of faces.
pub fn face_nodes(faces: &[Quad]) -> Vec<usize> {
    let mut v: Vec<usize> = faces.iter().flat_map(|q| q.nodes).collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Index of the node nearest to `p` (the lowest index on ties).
pub fn nearest_node(mesh: &HexMesh, p: Vec3) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, x) in mesh.nodes.iter().enumerate() {
        let d = (x - p).norm_squared();
        if best.is_none_or(|(_, b)| d < b) {
            best = Some((i, d));
        }
    }
    best.map(|(i, _)| i)
}

/// The 7-block cube-sphere ball of radius `radius_m` (metres) centred at the
/// origin: an inner cube of `n^3` elements (`n = inner_divisions`) and six
/// radial blocks of `n x n x m` elements (`m = radial_layers`), with the
/// default [`BallShape`].
///
/// Counts: `(n+1)^3 + m (6 n^2 + 2)` nodes and `n^3 + 6 n^2 m` elements
/// (n = 10, m = 5: the paper's 4341 nodes and 4000 elements). The outer
/// boundary is `6 n^2` quads whose nodes lie exactly on the sphere.
///
/// Sets: node set `"center"` (the node nearest the centre; exactly at the
/// centre for even `n`), node set `"surface"` and face set `"surface"` (the
/// whole outer boundary, outward oriented).
///
/// # Panics
/// If `inner_divisions` or `radial_layers` is zero.
pub fn cube_sphere(radius_m: f64, inner_divisions: usize, radial_layers: usize) -> HexMesh {
    cube_sphere_with(
        radius_m,
        inner_divisions,
        radial_layers,
        BallShape::sphere_default(inner_divisions, radial_layers),
    )
}

/// [`cube_sphere`] with an explicit shape of the cube-to-ball map.
///
/// # Panics
/// If `inner_divisions` or `radial_layers` is zero or the shape parameters
/// are outside their ranges.
pub fn cube_sphere_with(radius_m: f64, inner_divisions: usize, radial_layers: usize, shape: BallShape) -> HexMesh {
    let (n, m) = (inner_divisions, radial_layers);
    assert!(
        n > 0 && m > 0,
        "cube_sphere needs inner_divisions > 0 and radial_layers > 0, got {n} and {m}"
    );
    assert!(
        shape.inner_ratio > 0.0 && shape.inner_ratio < 1.0,
        "inner_ratio must be in (0, 1), got {}",
        shape.inner_ratio
    );
    assert!((0.0..=1.0).contains(&shape.bulge), "bulge must be in [0, 1], got {}", shape.bulge);
    let lat = Lattice::<3>::new(n);
    let n_nodes = lat.n_inner() + m * lat.n_surface;
    let mut nodes = Vec::with_capacity(n_nodes);
    for id in 0..lat.n_inner() {
        nodes.push(v3(shape.inner(lat.xi(Lattice::<3>::unflatten(n, id))), radius_m));
    }
    let surface: Vec<[usize; 3]> = (0..lat.n_inner())
        .filter(|&id| lat.surface_index[id] != usize::MAX)
        .map(|id| Lattice::<3>::unflatten(n, id))
        .collect();
    for l in 1..=m {
        let t = l as f64 / m as f64;
        for &c in &surface {
            nodes.push(v3(shape.shell(lat.xi(c), t), radius_m));
        }
    }
    debug_assert_eq!(nodes.len(), n_nodes);

    let mut elements = Vec::with_capacity(n * n * n + 6 * n * n * m);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = |di: usize, dj: usize, dk: usize| lat.node([i + di, j + dj, k + dk], 0);
                elements.push([
                    p(0, 0, 0),
                    p(1, 0, 0),
                    p(1, 1, 0),
                    p(0, 1, 0),
                    p(0, 0, 1),
                    p(1, 0, 1),
                    p(1, 1, 1),
                    p(0, 1, 1),
                ]);
            }
        }
    }
    // Six faces: normal axis d at lattice coordinate 0 (negative) or n
    // (positive). Tangent axes (d1, d2) are cyclic so e_d1 x e_d2 = e_d; the
    // base quad is counter-clockwise seen from outside.
    for d in 0..3 {
        let (d1, d2) = ((d + 1) % 3, (d + 2) % 3);
        for positive in [false, true] {
            let corners: [[usize; 2]; 4] = if positive {
                [[0, 0], [1, 0], [1, 1], [0, 1]]
            } else {
                [[0, 0], [0, 1], [1, 1], [1, 0]]
            };
            for l in 1..=m {
                for v in 0..n {
                    for u in 0..n {
                        let q = corners.map(|[a, b]| {
                            let mut c = [0; 3];
                            c[d] = if positive { n } else { 0 };
                            c[d1] = u + a;
                            c[d2] = v + b;
                            c
                        });
                        let lo = q.map(|c| lat.node(c, l - 1));
                        let hi = q.map(|c| lat.node(c, l));
                        elements.push([lo[0], lo[1], lo[2], lo[3], hi[0], hi[1], hi[2], hi[3]]);
                    }
                }
            }
        }
    }
    let mut mesh = HexMesh::new(nodes, elements).expect("cube_sphere connectivity is in range");
    let surface_faces = mesh.boundary_quads();
    mesh.node_sets.insert("surface".into(), face_nodes(&surface_faces));
    mesh.face_sets.insert("surface".into(), surface_faces);
    let c = nearest_node(&mesh, Vec3::zeros()).expect("mesh has nodes");
    mesh.node_sets.insert("center".into(), vec![c]);
    mesh
}

/// An ellipsoid with semi-axes `semi_axes_m` (metres, along x, y, z) centred
/// at the origin: the unit [`cube_sphere`] scaled per axis. Same counts and
/// sets as [`cube_sphere`]; the surface nodes lie exactly on the ellipsoid.
///
/// # Panics
/// As [`cube_sphere`], or if a semi-axis is not positive.
pub fn ellipsoid(semi_axes_m: [f64; 3], inner_divisions: usize, radial_layers: usize) -> HexMesh {
    assert!(
        semi_axes_m.iter().all(|&a| a > 0.0),
        "ellipsoid semi-axes must be positive, got {semi_axes_m:?}"
    );
    let mut mesh = cube_sphere(1.0, inner_divisions, radial_layers);
    for p in &mut mesh.nodes {
        p.x *= semi_axes_m[0];
        p.y *= semi_axes_m[1];
        p.z *= semi_axes_m[2];
    }
    mesh
}

/// The droplet meshes of the paper's §4(b) as cube-sphere resolutions.
///
/// The paper gives node and element counts only. Mesh 1 is reproduced
/// exactly. Meshes 2 and 3 cannot be: a cube-sphere has `(n+1)^3 + m(6n^2+2)`
/// nodes and `n^3 + 6n^2 m` elements, so its node surplus `N - E =
/// 3n^2 + 3n + 1 + 2m` is tied to its element count, and the paper's surplus
/// (1765 and 1953) would need an inner cube of about 24^3 with almost no
/// radial layer (the exact minimisers, (22, 1) and (25, 1), are a single
/// stretched layer of poor quality). The presets below are the closest
/// counts among cube-spheres whose radial and tangential element sizes stay
/// within a factor 1.3 of each other (with the default [`BallShape`]):
///
/// | preset | (n, m) | nodes | elements | paper nodes | paper elements | min scaled Jacobian |
/// |---|---|---|---|---|---|---|
/// | Mesh1 | (10, 5) | 4341 | 4000 | 4341 | 4000 | 0.751 |
/// | Mesh2 | (14, 10) | 15155 (-3.2 %) | 14504 (+4.4 %) | 15657 | 13892 | 0.753 |
/// | Mesh3 | (19, 6) | 21008 (-1.2 %) | 19855 (+2.9 %) | 21253 | 19300 | 0.754 |
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DropletMesh {
    /// Paper mesh 1: 4341 nodes, 4000 elements (exact).
    Mesh1,
    /// Paper mesh 2 (15657 nodes, 13892 elements): 15155 nodes, 14504 elements.
    Mesh2,
    /// Paper mesh 3 (21253 nodes, 19300 elements): 21008 nodes, 19855 elements.
    Mesh3,
}

impl DropletMesh {
    /// All presets, coarse to fine.
    pub const ALL: [DropletMesh; 3] = [DropletMesh::Mesh1, DropletMesh::Mesh2, DropletMesh::Mesh3];

    /// (inner divisions n, radial layers m) of the cube-sphere.
    pub fn divisions(self) -> (usize, usize) {
        match self {
            DropletMesh::Mesh1 => (10, 5),
            DropletMesh::Mesh2 => (14, 10),
            DropletMesh::Mesh3 => (19, 6),
        }
    }

    /// (nodes, elements) reported in the paper.
    pub fn paper_counts(self) -> (usize, usize) {
        match self {
            DropletMesh::Mesh1 => (4341, 4000),
            DropletMesh::Mesh2 => (15657, 13892),
            DropletMesh::Mesh3 => (21253, 19300),
        }
    }

    /// (nodes, elements) this generator produces for the preset.
    pub fn counts(self) -> (usize, usize) {
        let (n, m) = self.divisions();
        cube_sphere_counts(n, m)
    }

    /// The sphere of radius `radius_m` (metres) at this resolution.
    pub fn sphere(self, radius_m: f64) -> HexMesh {
        let (n, m) = self.divisions();
        cube_sphere(radius_m, n, m)
    }

    /// The ellipsoid with `semi_axes_m` (metres) at this resolution.
    pub fn ellipsoid(self, semi_axes_m: [f64; 3]) -> HexMesh {
        let (n, m) = self.divisions();
        ellipsoid(semi_axes_m, n, m)
    }
}

/// The radial columns of [`cube_sphere`] with `n` inner divisions and `m`
/// radial layers: for each surface point, its `m + 1` node ids from the
/// inner block's surface (layer 0) out to the sphere (layer `m`). The
/// generator puts layer `l` of a column at `l / m` of the straight segment
/// between its ends.
pub fn cube_sphere_columns(n: usize, m: usize) -> Vec<Vec<usize>> {
    let lat = Lattice::<3>::new(n);
    (0..lat.n_inner())
        .filter(|&id| lat.surface_index[id] != usize::MAX)
        .map(|id| (0..=m).map(|l| lat.node(Lattice::<3>::unflatten(n, id), l)).collect())
        .collect()
}

/// (nodes, elements) of [`cube_sphere`] with `n` inner divisions and `m`
/// radial layers.
pub fn cube_sphere_counts(n: usize, m: usize) -> (usize, usize) {
    ((n + 1).pow(3) + m * (6 * n * n + 2), n.pow(3) + 6 * n * n * m)
}

/// The 2-D O-grid disc: node positions (unit radius) and counter-clockwise
/// quads, plus the index of the first node of the outermost ring.
fn o_grid_disc(n: usize, m: usize, shape: BallShape) -> (Vec<[f64; 2]>, Vec<[usize; 4]>, usize) {
    let lat = Lattice::<2>::new(n);
    let mut pts = Vec::with_capacity(lat.n_inner() + m * lat.n_surface);
    for id in 0..lat.n_inner() {
        pts.push(shape.inner(lat.xi(Lattice::<2>::unflatten(n, id))));
    }
    let ring: Vec<[usize; 2]> = (0..lat.n_inner())
        .filter(|&id| lat.surface_index[id] != usize::MAX)
        .map(|id| Lattice::<2>::unflatten(n, id))
        .collect();
    for l in 1..=m {
        let t = l as f64 / m as f64;
        for &c in &ring {
            pts.push(shape.shell(lat.xi(c), t));
        }
    }
    let mut quads = Vec::with_capacity(n * n + 4 * n * m);
    for j in 0..n {
        for i in 0..n {
            let p = |di: usize, dj: usize| lat.node([i + di, j + dj], 0);
            quads.push([p(0, 0), p(1, 0), p(1, 1), p(0, 1)]);
        }
    }
    // Each side's boundary edges q0 -> q1 run counter-clockwise around the
    // square, so [in(q0), out(q0), out(q1), in(q1)] is counter-clockwise.
    let edges = |side: usize, s: usize| -> ([usize; 2], [usize; 2]) {
        match side {
            0 => ([s, 0], [s + 1, 0]), // y = -1, increasing x
            1 => ([n, s], [n, s + 1]), // x = +1, increasing y
            2 => ([s + 1, n], [s, n]), // y = +1, decreasing x
            _ => ([0, s + 1], [0, s]), // x = -1, decreasing y
        }
    };
    for side in 0..4 {
        for l in 1..=m {
            for s in 0..n {
                let (q0, q1) = edges(side, s);
                quads.push([lat.node(q0, l - 1), lat.node(q0, l), lat.node(q1, l), lat.node(q1, l - 1)]);
            }
        }
    }
    let first_outer = lat.n_inner() + (m - 1) * lat.n_surface;
    (pts, quads, first_outer)
}

/// Extrudes a counter-clockwise 2-D quad mesh along z through `z_levels`
/// (increasing). Node id = level * n2 + 2-D id.
fn extrude(pts: &[[f64; 2]], quads: &[[usize; 4]], scale: f64, z_levels: &[f64]) -> HexMesh {
    let n2 = pts.len();
    let mut nodes = Vec::with_capacity(n2 * z_levels.len());
    for &z in z_levels {
        nodes.extend(pts.iter().map(|p| Vec3::new(p[0] * scale, p[1] * scale, z)));
    }
    let mut elements = Vec::with_capacity(quads.len() * (z_levels.len() - 1));
    for k in 0..z_levels.len() - 1 {
        for q in quads {
            let lo = q.map(|a| k * n2 + a);
            let hi = q.map(|a| (k + 1) * n2 + a);
            elements.push([lo[0], lo[1], lo[2], lo[3], hi[0], hi[1], hi[2], hi[3]]);
        }
    }
    HexMesh::new(nodes, elements).expect("extruded connectivity is in range")
}

fn z_levels(z0: f64, z1: f64, layers: usize) -> Vec<f64> {
    (0..=layers)
        .map(|k| {
            if k == layers {
                z1
            } else {
                z0 + (z1 - z0) * k as f64 / layers as f64
            }
        })
        .collect()
}

/// Adds node and face sets "top" (z = z_top), `bottom_name` (z = z_bottom)
/// and "side" (every other boundary face) to an extruded mesh.
fn add_extrusion_sets(mesh: &mut HexMesh, z_bottom: f64, z_top: f64, bottom_name: &str) {
    let all = mesh.boundary_quads();
    let (mut top, mut bottom, mut side) = (Vec::new(), Vec::new(), Vec::new());
    for q in all {
        let zs = q.nodes.map(|n| mesh.nodes[n].z);
        if zs.iter().all(|&z| z == z_top) {
            top.push(q);
        } else if zs.iter().all(|&z| z == z_bottom) {
            bottom.push(q);
        } else {
            side.push(q);
        }
    }
    for (name, faces) in [("top", top), (bottom_name, bottom), ("side", side)] {
        mesh.node_sets.insert(name.into(), face_nodes(&faces));
        mesh.face_sets.insert(name.into(), faces);
    }
}

fn n_disc(n: usize, m: usize) -> (usize, usize) {
    ((n + 1).pow(2) + 4 * n * m, n * n + 4 * n * m)
}

/// The substrate: an O-grid cylinder of radius `radius_m` and height
/// `height_m` (metres) whose axis is z and whose top face is at z = 0, so the
/// solid occupies -height_m <= z <= 0. The cross-section is an inner square
/// of `inner_divisions^2` quads and a ring of `radial_divisions` quads across
/// (`4 inner_divisions` around); `layers` elements through the height.
///
/// Counts: `(layers+1) ((n+1)^2 + 4 n r)` nodes and `layers (n^2 + 4 n r)`
/// elements (n = 18, r = 9, 3 layers: the paper's 4036 nodes and 2916
/// elements).
///
/// Sets (node and face sets of the same name): `"top"` (z = 0, the wetted
/// side, outward normal +z), `"base"` (z = -height_m, to be fixed) and
/// `"side"` (the lateral surface, including its rim nodes).
///
/// # Panics
/// If a division count is zero or a length is not positive.
pub fn o_grid_cylinder(radius_m: f64, height_m: f64, inner_divisions: usize, radial_divisions: usize, layers: usize) -> HexMesh {
    let (n, r) = (inner_divisions, radial_divisions);
    assert!(
        n > 0 && r > 0 && layers > 0,
        "o_grid_cylinder divisions must be positive, got {n}, {r}, {layers}"
    );
    assert!(
        radius_m > 0.0 && height_m > 0.0,
        "o_grid_cylinder needs positive radius and height, got {radius_m}, {height_m}"
    );
    let (pts, quads, _) = o_grid_disc(n, r, BallShape::disc_default(n, r));
    let mut mesh = extrude(&pts, &quads, radius_m, &z_levels(-height_m, 0.0, layers));
    debug_assert_eq!(mesh.n_nodes(), (layers + 1) * n_disc(n, r).0);
    add_extrusion_sets(&mut mesh, -height_m, 0.0, "base");
    mesh
}

/// A disc-shaped liquid film of radius `radius_m` and thickness
/// `thickness_m` (metres) resting on z = 0 (it occupies 0 <= z <=
/// thickness_m), meshed like [`o_grid_cylinder`]. Sets (node and face):
/// `"top"` (z = thickness_m), `"bottom"` (z = 0, facing the substrate) and
/// `"side"`. See [`FILM_PAPER`] for the §4(c) resolution.
///
/// # Panics
/// If a division count is zero or a length is not positive.
pub fn disc_film(radius_m: f64, thickness_m: f64, inner_divisions: usize, radial_divisions: usize, layers: usize) -> HexMesh {
    let (n, r) = (inner_divisions, radial_divisions);
    assert!(
        n > 0 && r > 0 && layers > 0,
        "disc_film divisions must be positive, got {n}, {r}, {layers}"
    );
    assert!(
        radius_m > 0.0 && thickness_m > 0.0,
        "disc_film needs positive radius and thickness, got {radius_m}, {thickness_m}"
    );
    let (pts, quads, _) = o_grid_disc(n, r, BallShape::disc_default(n, r));
    let mut mesh = extrude(&pts, &quads, radius_m, &z_levels(0.0, thickness_m, layers));
    add_extrusion_sets(&mut mesh, 0.0, thickness_m, "bottom");
    mesh
}

/// Resolution of the §4(c) water film (inner divisions, radial divisions,
/// layers) for [`disc_film`]: 5842 nodes and 2880 elements against the
/// paper's 5812 and 2904.
///
/// The paper's counts satisfy nodes = 2 (elements + 2), the signature of a
/// single layer extruded from a closed quad surface (2904 = 6 x 22^2, a
/// cube-sphere surface); no flat box or disc mesh has it, so a one-layer
/// disc is the closest flat film (a one-layer film has twice as many nodes
/// as quads in its cross-section, plus the boundary). One element through
/// 4.5 nm is coarse for the capillary rise: for physics rather than the
/// paper's counts use several layers, e.g. `disc_film(r, h, 16, 8, 4)`.
pub const FILM_PAPER: (usize, usize, usize) = (20, 31, 1);

/// A rectangular liquid film `lx` x `ly` x `lz` (metres), centred on the z
/// axis and resting on z = 0 (it occupies |x| <= lx/2, |y| <= ly/2,
/// 0 <= z <= lz), with `nx x ny x nz` elements. Sets (node and face): `"top"`
/// (z = lz), `"bottom"` (z = 0) and `"side"` (the four lateral faces).
///
/// # Panics
/// If a division count is zero or a length is not positive.
pub fn box_film(lx: f64, ly: f64, lz: f64, nx: usize, ny: usize, nz: usize) -> HexMesh {
    let mut mesh = box_mesh(lx, ly, lz, nx, ny, nz);
    for p in &mut mesh.nodes {
        p.x -= 0.5 * lx;
        p.y -= 0.5 * ly;
    }
    let mut faces = std::mem::take(&mut mesh.face_sets);
    mesh.node_sets.clear();
    let mut side: Vec<Quad> = ["xmin", "xmax", "ymin", "ymax"]
        .iter()
        .flat_map(|k| faces.remove(*k).unwrap_or_default())
        .collect();
    side.sort_unstable_by_key(|q| (q.element, q.local_face));
    let top = faces.remove("zmax").unwrap_or_default();
    let bottom = faces.remove("zmin").unwrap_or_default();
    for (name, f) in [("top", top), ("bottom", bottom), ("side", side)] {
        mesh.node_sets.insert(name.into(), face_nodes(&f));
        mesh.face_sets.insert(name.into(), f);
    }
    mesh
}

/// A box `[0, lx] x [0, ly] x [0, lz]` (metres; corner at the origin) with
/// `nx x ny x nz` equal elements. Node `(i, j, k)` has index
/// `i + (nx+1) (j + (ny+1) k)`; elements are ordered x fastest.
///
/// Sets (node and face sets of the same name): `"xmin"`, `"xmax"`, `"ymin"`,
/// `"ymax"`, `"zmin"`, `"zmax"` (the six sides; edge and corner nodes belong
/// to every side they touch).
///
/// # Panics
/// If a division count is zero or a length is not positive.
pub fn box_mesh(lx: f64, ly: f64, lz: f64, nx: usize, ny: usize, nz: usize) -> HexMesh {
    assert!(
        nx > 0 && ny > 0 && nz > 0,
        "box_mesh divisions must be positive, got {nx}, {ny}, {nz}"
    );
    assert!(
        lx > 0.0 && ly > 0.0 && lz > 0.0,
        "box_mesh lengths must be positive, got {lx}, {ly}, {lz}"
    );
    let coord = |i: usize, n: usize, l: f64| if i == n { l } else { l * i as f64 / n as f64 };
    let id = |i: usize, j: usize, k: usize| i + (nx + 1) * (j + (ny + 1) * k);
    let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push(Vec3::new(coord(i, nx, lx), coord(j, ny, ly), coord(k, nz, lz)));
            }
        }
    }
    let mut elements = Vec::with_capacity(nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                elements.push([
                    id(i, j, k),
                    id(i + 1, j, k),
                    id(i + 1, j + 1, k),
                    id(i, j + 1, k),
                    id(i, j, k + 1),
                    id(i + 1, j, k + 1),
                    id(i + 1, j + 1, k + 1),
                    id(i, j + 1, k + 1),
                ]);
            }
        }
    }
    let mut mesh = HexMesh::new(nodes, elements).expect("box connectivity is in range");
    let mut sets: [(&str, Vec<Quad>); 6] = Default::default();
    let names = ["xmin", "xmax", "ymin", "ymax", "zmin", "zmax"];
    for (s, name) in sets.iter_mut().zip(names) {
        s.0 = name;
    }
    for q in mesh.boundary_quads() {
        // Local faces of hex8::FACES: 0 zeta-, 1 zeta+, 2 eta-, 3 eta+, 4 xi-, 5 xi+.
        let slot = match q.local_face {
            4 => 0,
            5 => 1,
            2 => 2,
            3 => 3,
            0 => 4,
            _ => 5,
        };
        sets[slot].1.push(q);
    }
    for (name, faces) in sets {
        mesh.node_sets.insert(name.into(), face_nodes(&faces));
        mesh.face_sets.insert(name.into(), faces);
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality;
    use std::collections::HashSet;

    /// Minimum distance between any two nodes (grid hashing, exact).
    fn has_duplicates(mesh: &HexMesh, tol: f64) -> bool {
        let key = |p: &Vec3| [(p.x / tol).round() as i64, (p.y / tol).round() as i64, (p.z / tol).round() as i64];
        let mut seen = HashSet::new();
        for p in &mesh.nodes {
            let k = key(p);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if seen.contains(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                            return true;
                        }
                    }
                }
            }
            seen.insert(k);
        }
        false
    }

    fn all_nodes_used(mesh: &HexMesh) -> bool {
        let mut used = vec![false; mesh.n_nodes()];
        for e in &mesh.elements {
            for &n in e {
                used[n] = true;
            }
        }
        used.into_iter().all(|u| u)
    }

    /// Each edge of a closed quad surface is shared by exactly two faces.
    fn is_closed(faces: &[Quad]) -> bool {
        let mut count = std::collections::HashMap::new();
        for q in faces {
            for i in 0..4 {
                let (a, b) = (q.nodes[i], q.nodes[(i + 1) % 4]);
                *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        count.values().all(|&c| c == 2)
    }

    #[test]
    fn the_columns_run_straight_from_the_inner_block_to_the_sphere() {
        let (n, m, r) = (4, 3, 2.0);
        let mesh = cube_sphere(r, n, m);
        let columns = cube_sphere_columns(n, m);
        assert_eq!(columns.len(), 6 * n * n + 2);
        let mut seen = vec![0usize; mesh.nodes.len()];
        for col in &columns {
            assert_eq!(col.len(), m + 1);
            let (a, b) = (mesh.nodes[col[0]], mesh.nodes[col[m]]);
            assert!((b.norm() - r).abs() < 1e-12, "ends on the sphere");
            for (l, &id) in col.iter().enumerate() {
                seen[id] += 1;
                let on_segment = a + (b - a) * (l as f64 / m as f64);
                assert!((mesh.nodes[id] - on_segment).norm() < 1e-12 * r, "layer {l}");
            }
        }
        // Every node outside the inner block is in exactly one column, and so
        // is every node on the block's surface.
        let (n_nodes, _) = cube_sphere_counts(n, m);
        let inner = (n + 1).pow(3);
        assert!(seen[inner..n_nodes].iter().all(|&c| c == 1));
        assert_eq!(seen[..inner].iter().filter(|&&c| c == 1).count(), 6 * n * n + 2);
        assert!(seen[..inner].iter().all(|&c| c <= 1));
    }

    #[test]
    fn mesh1_counts_and_quality() {
        let r = 5e-9;
        let m = cube_sphere(r, 10, 5);
        assert_eq!((m.n_nodes(), m.n_elements()), (4341, 4000));
        assert_eq!(DropletMesh::Mesh1.counts(), (4341, 4000));
        m.check_orientation().unwrap();
        assert!(!has_duplicates(&m, 1e-3 * r / 10.0));
        assert!(all_nodes_used(&m));
        let sj = quality::min_scaled_jacobian(&m);
        eprintln!("mesh 1 min scaled Jacobian {sj:.4}");
        assert!(sj > 0.75, "min scaled Jacobian {sj}");
        let surf = &m.face_sets["surface"];
        assert_eq!(surf.len(), 600);
        assert!(is_closed(surf));
        for &n in &m.node_sets["surface"] {
            assert!((m.nodes[n].norm() / r - 1.0).abs() < 1e-14);
        }
        assert_eq!(m.node_sets["surface"].len(), 602);
        let c = m.node_sets["center"][0];
        assert!(m.nodes[c].norm() < 1e-12 * r);
        // Outward: normals point away from the centre.
        for q in surf {
            let p = q.nodes.map(|n| m.nodes[n]);
            let nrm = (p[2] - p[0]).cross(&(p[3] - p[1]));
            assert!(nrm.dot(&(p[0] + p[1] + p[2] + p[3])) > 0.0);
        }
    }

    #[test]
    fn counts_match_formula_for_small_cases() {
        for (n, l) in [(1, 1), (2, 1), (3, 2), (4, 3)] {
            let m = cube_sphere(1.0, n, l);
            assert_eq!((m.n_nodes(), m.n_elements()), cube_sphere_counts(n, l));
            m.check_orientation().unwrap();
            assert!(quality::min_scaled_jacobian(&m) > 0.0);
            assert!(!has_duplicates(&m, 1e-4 / n as f64));
            assert!(all_nodes_used(&m));
            assert_eq!(m.boundary_quads().len(), 6 * n * n);
            assert!(is_closed(&m.face_sets["surface"]));
        }
    }

    #[test]
    fn presets_report_their_counts() {
        for p in DropletMesh::ALL {
            let (n, l) = p.divisions();
            let mesh = cube_sphere(1.0, n, l);
            assert_eq!((mesh.n_nodes(), mesh.n_elements()), p.counts());
            let sj = quality::min_scaled_jacobian(&mesh);
            let (pn, pe) = p.paper_counts();
            eprintln!(
                "{p:?}: ({n}, {l}) {} nodes, {} elements (paper {pn}, {pe}); min scaled Jacobian {sj:.4}",
                mesh.n_nodes(),
                mesh.n_elements()
            );
            assert!(sj > 0.74);
            assert!((mesh.n_nodes() as f64 / pn as f64 - 1.0).abs() < 0.05);
            assert!((mesh.n_elements() as f64 / pe as f64 - 1.0).abs() < 0.05);
        }
    }

    #[test]
    fn sphere_volume_converges() {
        let exact = 4.0 / 3.0 * std::f64::consts::PI;
        let mut prev = f64::INFINITY;
        for (n, l) in [(4, 2), (8, 4), (16, 8)] {
            let err = (quality::mesh_volume(&cube_sphere(1.0, n, l)) / exact - 1.0).abs();
            eprintln!("cube sphere ({n}, {l}): volume error {err:.3e}");
            assert!(err < prev / 3.0, "no second-order convergence: {err} after {prev}");
            prev = err;
        }
        assert!(prev < 5e-3);
    }

    #[test]
    fn ellipsoid_surface_on_ellipsoid() {
        let a = [5e-9, 7.5e-9, 5e-9];
        let m = ellipsoid(a, 10, 5);
        assert_eq!((m.n_nodes(), m.n_elements()), (4341, 4000));
        m.check_orientation().unwrap();
        for &n in &m.node_sets["surface"] {
            let p = m.nodes[n];
            let s = (p.x / a[0]).powi(2) + (p.y / a[1]).powi(2) + (p.z / a[2]).powi(2);
            assert!((s - 1.0).abs() < 1e-13);
        }
    }

    #[test]
    fn substrate_counts_and_sets() {
        let (r, h) = (20e-9, 4.5e-9);
        let m = o_grid_cylinder(r, h, 18, 9, 3);
        assert_eq!((m.n_nodes(), m.n_elements()), (4036, 2916));
        m.check_orientation().unwrap();
        assert!(!has_duplicates(&m, 1e-4 * r / 18.0));
        assert!(all_nodes_used(&m));
        let sj = quality::min_scaled_jacobian(&m);
        eprintln!("substrate min scaled Jacobian {sj:.4}");
        assert!(sj > 0.85);
        let top = &m.face_sets["top"];
        assert_eq!(top.len(), 972);
        for q in top {
            let p = q.nodes.map(|n| m.nodes[n]);
            let nrm = (p[2] - p[0]).cross(&(p[3] - p[1]));
            assert!(nrm.z > 0.0 && nrm.x.abs() < 1e-12 * nrm.z && nrm.y.abs() < 1e-12 * nrm.z);
        }
        assert_eq!(m.face_sets["base"].len(), 972);
        assert_eq!(m.face_sets["side"].len(), 72 * 3);
        assert_eq!(m.node_sets["base"].len(), 1009);
        assert!(m.node_sets["base"].iter().all(|&n| m.nodes[n].z == -h));
        assert!(m.node_sets["top"].iter().all(|&n| m.nodes[n].z == 0.0));
        assert_eq!(m.node_sets["side"].len(), 72 * 4);
        for &n in &m.node_sets["side"] {
            let p = m.nodes[n];
            assert!(((p.x * p.x + p.y * p.y).sqrt() / r - 1.0).abs() < 1e-14);
        }
        let vol = quality::mesh_volume(&m);
        let exact = std::f64::consts::PI * r * r * h;
        assert!((vol / exact - 1.0).abs() < 2e-3, "{vol} vs {exact}");
    }

    #[test]
    fn films() {
        let (n, r, l) = FILM_PAPER;
        let f = disc_film(20e-9, 4.5e-9, n, r, l);
        assert_eq!((f.n_nodes(), f.n_elements()), (5842, 2880));
        f.check_orientation().unwrap();
        assert!(quality::min_scaled_jacobian(&f) > 0.3);
        assert!(f.node_sets["bottom"].iter().all(|&i| f.nodes[i].z == 0.0));
        assert!(f.node_sets["top"].iter().all(|&i| f.nodes[i].z == 4.5e-9));
        let b = box_film(40e-9, 30e-9, 4.5e-9, 8, 6, 2);
        assert_eq!((b.n_nodes(), b.n_elements()), (9 * 7 * 3, 96));
        assert_eq!(b.face_sets["side"].len(), 2 * (8 + 6) * 2);
        assert_eq!(b.face_sets["top"].len(), 48);
        assert!(b.nodes.iter().all(|p| p.z >= 0.0 && p.x.abs() <= 20e-9 * (1.0 + 1e-15)));
        assert!((quality::mesh_volume(&b) / (40e-9 * 30e-9 * 4.5e-9) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn box_mesh_sets() {
        let m = box_mesh(1.0, 2.0, 3.0, 2, 3, 4);
        assert_eq!((m.n_nodes(), m.n_elements()), (60, 24));
        m.check_orientation().unwrap();
        assert!((quality::min_scaled_jacobian(&m) - 1.0).abs() < 1e-14);
        assert_eq!(m.face_sets["zmax"].len(), 6);
        assert_eq!(m.node_sets["xmin"].len(), 20);
        assert!(m.node_sets["ymax"].iter().all(|&n| m.nodes[n].y == 2.0));
        let total: usize = m.face_sets.values().map(Vec::len).sum();
        assert_eq!(total, m.boundary_quads().len());
    }
}

#[cfg(test)]
mod tuning {
    use super::*;
    use crate::quality;

    /// Scan of the map parameters (run with --ignored --nocapture).
    #[test]
    #[ignore]
    fn scan_shape() {
        for (n, m) in [(10, 5), (14, 10), (15, 8), (19, 6), (18, 7), (4, 2), (16, 8), (18, 9), (20, 31)] {
            let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
            for ia in 0..=0 {
                let a = default_ratio(n, m) + 0.02 * ia as f64;
                for ib in 0..=20 {
                    let b = 0.05 * ib as f64;
                    let sh = BallShape { inner_ratio: a, bulge: b };
                    let sj = quality::min_scaled_jacobian(&cube_sphere_with(1.0, n, m, sh));
                    if sj > best.0 {
                        best = (sj, a, b);
                    }
                }
            }
            let d = quality::min_scaled_jacobian(&cube_sphere(1.0, n, m));
            for ib in 0..=20 {
                let b = 0.05 * ib as f64;
                let (pts, quads, _) = o_grid_disc(
                    n,
                    m,
                    BallShape {
                        inner_ratio: default_ratio(n, m),
                        bulge: b,
                    },
                );
                let cyl = extrude(&pts, &quads, 1.0, &[0.0, 0.1]);
                eprintln!("  disc ({n},{m}) b {b:.2}: {:.4}", quality::min_scaled_jacobian(&cyl));
            }
            eprintln!(
                "({n},{m}): best sj {:.4} at a {:.2} b {:.1}; default {d:.4} (a {:.3})",
                best.0,
                best.1,
                best.2,
                default_ratio(n, m)
            );
        }
    }
}
