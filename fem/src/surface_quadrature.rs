//! Adaptive quadrature over the flat fan triangles of quadrilateral faces:
//! the surface one body presents to another's adhesion.
//!
//! # Geometry
//! Each face with corners p0..p3 is taken as the four flat triangles that
//! fan from its centre c = (p0 + p1 + p2 + p3) / 4 to its edges, (c, p_k,
//! p_k+1): the same surface the adhesion integrates a partner face over
//! (`interface::adhesion`), so that when two bodies each integrate the
//! other's traction over their own faces, both double integrals run over the
//! same two surfaces and action equals reaction. (A warped bilinear patch
//! and its fan differ by a fraction of the warp, and against the
//! Lennard-Jones gap stiffness, about 1e20 Pa/m, a 0.1 pm difference is
//! already 10 MPa of traction.) On a planar face the fan covers exactly the
//! bilinear patch.
//!
//! # Rule and refinement
//! Each triangle carries the 3-point rule of degree 2 (points at
//! barycentric (2/3, 1/6, 1/6) and permutations, weights 1/3). A triangle is
//! cut into four by its edge midpoints, recursively, while the rule's
//! integral of a cheap *indicator* density over it differs from the sum over
//! its four children by more than `tolerance * scale * area` (`scale` the
//! indicator's typical size). With [`SurfaceQuadrature::refined`] the
//! indicator is a cheap stand-in (against a rigid partner the adhesion uses
//! the plate law's pressure at each point's gap) and what is integrated is
//! evaluated at the resulting points afterwards; with
//! [`SurfaceQuadrature::refined_with_values`] the indicator is the density
//! itself (against a meshed partner, the traction's energy density), a
//! tested piece is replaced by its four children, and the values at the
//! kept pieces' points are returned with the rule.
//!
//! # Consistent loads
//! A point at barycentric (l_c, l_1, l_2) of the fan triangle (c, p_k,
//! p_k+1) carries the nodal weights N_a = l_c / 4 + l_1 [a = k] + l_2 [a =
//! k+1] (the centre moves with the mean of the corners), so the nodal loads
//! F_a = Σ_q N_a(x_q) t_q da_q sum to the force Σ_q t_q da_q. Everything is
//! summed piece by piece in a fixed order (deterministic).

use crate::surface::{FaceNodes, SurfacePoint};
use crate::Vec3;
use rayon::prelude::*;

/// The 3-point degree-2 rule: barycentric coordinates of the points
/// (weights 1/3 each).
const RULE: [[f64; 3]; 3] = [
    [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
    [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
    [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
];

/// Points per piece.
pub const POINTS_PER_PIECE: usize = RULE.len();

/// A triangle of a face's fan: fan triangle `tri` (c, p_tri, p_tri+1),
/// or the part of it with vertices `v` in the fan triangle's barycentric
/// coordinates (l_1, l_2) (l_c = 1 - l_1 - l_2).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    face: u32,
    tri: u8,
    v: [[f64; 2]; 3],
    /// Area fraction of the fan triangle (4^-depth).
    fraction: f64,
}

impl Piece {
    fn root(face: u32, tri: u8) -> Self {
        Piece {
            face,
            tri,
            v: [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            fraction: 1.0,
        }
    }

    fn children(&self) -> [Piece; 4] {
        let mid = |a: [f64; 2], b: [f64; 2]| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let [a, b, c] = self.v;
        let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
        [[a, ab, ca], [ab, b, bc], [ca, bc, c], [bc, ca, ab]].map(|v| Piece {
            v,
            fraction: 0.25 * self.fraction,
            ..*self
        })
    }

    /// The fan-triangle barycentrics (l_1, l_2) of point q.
    fn barycentric(&self, q: usize) -> (f64, f64) {
        let b = RULE[q];
        let l1 = b[0] * self.v[0][0] + b[1] * self.v[1][0] + b[2] * self.v[2][0];
        let l2 = b[0] * self.v[0][1] + b[1] * self.v[1][1] + b[2] * self.v[2][1];
        (l1, l2)
    }

    /// The nodal weights N_a of point q (module docs): parametric only.
    fn weights(&self, q: usize) -> [f64; 4] {
        let (l1, l2) = self.barycentric(q);
        let k = self.tri as usize;
        let mut w = [0.25 * (1.0 - l1 - l2); 4];
        w[k] += l1;
        w[(k + 1) % 4] += l2;
        w
    }

    /// The points of the piece on the face with corners `p` and their nodal
    /// weights; none for a degenerate fan triangle.
    fn surface_points(&self, p: &[Vec3; 4]) -> Option<[(SurfacePoint, [f64; 4]); POINTS_PER_PIECE]> {
        let k = self.tri as usize;
        let (i, j) = (k, (k + 1) % 4);
        let c = ((p[0] + p[1]) + (p[2] + p[3])) * 0.25;
        let (e1, e2) = (p[i] - c, p[j] - c);
        let cross = e1.cross(&e2);
        let twice_area = cross.norm();
        let size = e1.norm_squared().max(e2.norm_squared());
        // A repeated node or a collapsed face: the partner side skips it too.
        if twice_area <= 1e-14 * size {
            return None;
        }
        let n = cross / twice_area;
        let da = 0.5 * twice_area * self.fraction / RULE.len() as f64;
        Some(std::array::from_fn(|q| {
            let (l1, l2) = self.barycentric(q);
            let x = c + e1 * l1 + e2 * l2;
            (SurfacePoint { x, n, da }, self.weights(q))
        }))
    }
}

/// When to cut a triangle: see the module documentation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refinement {
    /// Relative tolerance on each piece's indicator integral (of
    /// `scale * area`).
    pub tolerance: f64,
    /// Typical size of the indicator density (its unit times area is the
    /// integral's).
    pub scale: f64,
    /// Most halvings of a fan triangle's sides (at most 4^depth pieces each).
    pub max_depth: u32,
}

/// The pieces every face is integrated over, face-major: the points of a
/// face follow one another, and a face's pieces stay in the order of their
/// fan triangles and of their recursive cutting.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceQuadrature {
    pieces: Vec<Piece>,
    /// First piece of each face, plus the total at the end.
    offsets: Vec<u32>,
}

fn fan(face: u32) -> impl Iterator<Item = Piece> {
    (0..4u8).map(move |k| Piece::root(face, k))
}

impl SurfaceQuadrature {
    /// The unrefined rule (four fan triangles per face) on `n_faces` faces.
    pub fn uniform(n_faces: usize) -> Self {
        Self {
            pieces: (0..n_faces as u32).flat_map(fan).collect(),
            offsets: (0..=n_faces as u32).map(|f| 4 * f).collect(),
        }
    }

    /// Pieces refined for `indicator` (a density per unit area at a point,
    /// in the unit of `refinement.scale`) at node positions `x`. A face for
    /// which `reaches(centre, radius)` is false (the ball around its centre
    /// that holds it cannot meet what the caller integrates) gets no pieces
    /// at all: whatever is integrated is zero there. Faces are refined in
    /// parallel and gathered in face order.
    pub fn refined<F: FaceNodes + Sync>(
        x: &[Vec3],
        faces: &[F],
        reaches: impl Fn(Vec3, f64) -> bool + Sync,
        indicator: impl Fn(Vec3) -> f64 + Sync,
        refinement: &Refinement,
    ) -> Self {
        Self::gather(x, faces, |p, c, radius, f, out| {
            if reaches(c, radius) {
                for root in fan(f) {
                    refine(root, p, &indicator, refinement, 0, None, &mut out.0);
                }
            }
        })
        .0
    }

    /// Pieces refined for the very density that is to be integrated, and
    /// that density at each of their points (in point order), so nothing
    /// is evaluated twice. `density_near(centre, radius)` prepares the
    /// density for the points of the face held by that ball (a shared
    /// neighbour search, say) and the most halvings the face may need (at
    /// most `refinement.max_depth`; 0 keeps its four fan triangles uncut and
    /// untested, where the caller knows the density is smooth and small), or
    /// answers `None` where the density is zero on the whole ball (the face
    /// gets no pieces). A piece is cut while
    /// the density's integral over it by its own 3 points differs from the
    /// sum over its four children by more than `tolerance * scale * area`;
    /// once it agrees the children are kept (their 12 values are already
    /// known and the finer), so every fan triangle that is kept has at
    /// least 4 pieces. Faces run in parallel and are gathered in face order.
    pub fn refined_with_values<F: FaceNodes + Sync, D: Fn(Vec3) -> f64>(
        x: &[Vec3],
        faces: &[F],
        density_near: impl Fn(Vec3, f64) -> Option<(D, u32)> + Sync,
        refinement: &Refinement,
    ) -> (Self, Vec<f64>) {
        Self::gather(x, faces, |p, c, radius, f, out| {
            if let Some((density, depth)) = density_near(c, radius) {
                let r = Refinement {
                    max_depth: depth.min(refinement.max_depth),
                    ..*refinement
                };
                for root in fan(f) {
                    refine_with_values(root, p, &density, &r, 0, None, out);
                }
            }
        })
    }

    /// Runs `per_face(corners, centre, radius, face, (pieces, values))` for
    /// every face in parallel and gathers the pieces and values in face order.
    fn gather<F: FaceNodes + Sync>(
        x: &[Vec3],
        faces: &[F],
        per_face: impl Fn(&[Vec3; 4], Vec3, f64, u32, &mut (Vec<Piece>, Vec<f64>)) + Sync,
    ) -> (Self, Vec<f64>) {
        let per_face: Vec<(Vec<Piece>, Vec<f64>)> = faces
            .par_iter()
            .enumerate()
            .map(|(f, face)| {
                let p = face.corners().map(|n| x[n]);
                let c = ((p[0] + p[1]) + (p[2] + p[3])) * 0.25;
                let radius = p.iter().map(|q| (q - c).norm()).fold(0.0, f64::max);
                let mut out = (Vec::new(), Vec::new());
                per_face(&p, c, radius, f as u32, &mut out);
                out
            })
            .collect();
        let n_pieces = per_face.iter().map(|v| v.0.len()).sum();
        let mut pieces = Vec::with_capacity(n_pieces);
        let mut values = Vec::with_capacity(per_face.iter().map(|v| v.1.len()).sum());
        let mut offsets = Vec::with_capacity(faces.len() + 1);
        for (p, v) in per_face {
            offsets.push(pieces.len() as u32);
            pieces.extend(p);
            values.extend(v);
        }
        offsets.push(pieces.len() as u32);
        (Self { pieces, offsets }, values)
    }

    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Number of points ([`POINTS_PER_PIECE`] per piece, degenerate fan
    /// triangles included: their points have zero area).
    pub fn point_count(&self) -> usize {
        POINTS_PER_PIECE * self.pieces.len()
    }

    /// Number of faces cut into more than their four fan triangles.
    pub fn refined_faces(&self) -> usize {
        self.offsets.windows(2).filter(|w| w[1] - w[0] > 4).count()
    }

    /// Number of faces with points (all of them for [`Self::uniform`]).
    pub fn active_faces(&self) -> usize {
        self.offsets.windows(2).filter(|w| w[1] > w[0]).count()
    }

    /// The points at node positions `x` over `faces` (the faces this rule
    /// was made for), into `out` (cleared first). A degenerate fan
    /// triangle's points sit at the face centre with zero area.
    pub fn points_into<F: FaceNodes>(&self, x: &[Vec3], faces: &[F], out: &mut Vec<SurfacePoint>) {
        out.clear();
        out.reserve(self.point_count());
        for piece in &self.pieces {
            let p = faces[piece.face as usize].corners().map(|n| x[n]);
            match piece.surface_points(&p) {
                Some(pts) => out.extend(pts.map(|(sp, _)| sp)),
                None => {
                    let c = ((p[0] + p[1]) + (p[2] + p[3])) * 0.25;
                    out.extend(
                        [SurfacePoint {
                            x: c,
                            n: Vec3::zeros(),
                            da: 0.0,
                        }; POINTS_PER_PIECE],
                    );
                }
            }
        }
    }

    /// [`Self::points_into`] into a new vector.
    pub fn points<F: FaceNodes>(&self, x: &[Vec3], faces: &[F]) -> Vec<SurfacePoint> {
        let mut out = Vec::new();
        self.points_into(x, faces, &mut out);
        out
    }

    /// Adds the consistent nodal forces F_a = Σ_q N_a(x_q) t_q da_q of the
    /// tractions `t` (Pa) at `points` (this rule's [`Self::points`] on
    /// `faces`) into `f` (N), piece by piece in order.
    pub fn add_forces<F: FaceNodes>(&self, faces: &[F], points: &[SurfacePoint], t: &[Vec3], f: &mut [Vec3]) {
        for (k, piece) in self.pieces.iter().enumerate() {
            let range = POINTS_PER_PIECE * k..POINTS_PER_PIECE * (k + 1);
            let (tq, pq) = (&t[range.clone()], &points[range]);
            if tq.iter().all(|t| *t == Vec3::zeros()) {
                continue;
            }
            let nodes = faces[piece.face as usize].corners();
            for q in 0..POINTS_PER_PIECE {
                let w = piece.weights(q);
                for a in 0..4 {
                    f[nodes[a]] += tq[q] * (w[a] * pq[q].da);
                }
            }
        }
    }

    /// Per face, the force Σ t da (N) and the area Σ da (m²) of tractions
    /// `t` at the points `points` of this rule.
    pub fn face_sums(&self, t: &[Vec3], points: &[SurfacePoint]) -> Vec<(Vec3, f64)> {
        self.offsets
            .windows(2)
            .map(|w| {
                let range = POINTS_PER_PIECE * w[0] as usize..POINTS_PER_PIECE * w[1] as usize;
                t[range.clone()]
                    .iter()
                    .zip(&points[range])
                    .fold((Vec3::zeros(), 0.0), |(f, a), (t, q)| (f + t * q.da, a + q.da))
            })
            .collect()
    }
}

/// Cuts `piece` while its indicator integral is not converged; pushes the
/// leaves in order. `known` is the piece's own integral and area when the
/// parent already computed them.
fn refine(
    piece: Piece,
    p: &[Vec3; 4],
    indicator: &impl Fn(Vec3) -> f64,
    r: &Refinement,
    depth: u32,
    known: Option<(f64, f64)>,
    out: &mut Vec<Piece>,
) {
    let integral = |pc: &Piece| match pc.surface_points(p) {
        Some(pts) => pts
            .iter()
            .fold((0.0, 0.0), |(s, a), (sp, _)| (s + indicator(sp.x) * sp.da, a + sp.da)),
        None => (0.0, 0.0),
    };
    if depth >= r.max_depth {
        out.push(piece);
        return;
    }
    let (coarse, area) = known.unwrap_or_else(|| integral(&piece));
    if area == 0.0 {
        out.push(piece);
        return;
    }
    let children = piece.children();
    let fine: [(f64, f64); 4] = std::array::from_fn(|k| integral(&children[k]));
    let sum: f64 = fine.iter().map(|c| c.0).sum();
    if (sum - coarse).abs() <= r.tolerance * r.scale * area {
        out.push(piece);
        return;
    }
    for (c, known) in children.iter().zip(fine) {
        refine(*c, p, indicator, r, depth + 1, Some(known), out);
    }
}

/// [`refine`] for [`SurfaceQuadrature::refined_with_values`]: pushes the
/// leaves and the density at their points; `known` is the piece's own
/// point values when the parent already has them.
fn refine_with_values(
    piece: Piece,
    p: &[Vec3; 4],
    density: &impl Fn(Vec3) -> f64,
    r: &Refinement,
    depth: u32,
    known: Option<[f64; POINTS_PER_PIECE]>,
    out: &mut (Vec<Piece>, Vec<f64>),
) {
    let Some(points) = piece.surface_points(p) else {
        // A degenerate fan triangle: zero-area points (see `points_into`).
        out.0.push(piece);
        out.1.extend([0.0; POINTS_PER_PIECE]);
        return;
    };
    let values = known.unwrap_or_else(|| points.map(|(q, _)| density(q.x)));
    if depth >= r.max_depth {
        out.0.push(piece);
        out.1.extend(values);
        return;
    }
    let da = points[0].0.da;
    let coarse: f64 = values.iter().sum::<f64>() * da;
    let children = piece.children();
    // Children lie in their parent's fan triangle, which is not degenerate:
    // 4 x 3 points of a quarter of the weight each.
    let fine: [[f64; POINTS_PER_PIECE]; 4] = std::array::from_fn(|k| {
        children[k]
            .surface_points(p)
            .map_or([0.0; POINTS_PER_PIECE], |pts| pts.map(|(q, _)| density(q.x)))
    });
    let sum: f64 = fine.iter().map(|v| v.iter().sum::<f64>()).sum::<f64>() * 0.25 * da;
    let area = POINTS_PER_PIECE as f64 * da;
    for (c, v) in children.into_iter().zip(fine) {
        if (sum - coarse).abs() <= r.tolerance * r.scale * area {
            out.0.push(c);
            out.1.extend(v);
        } else {
            refine_with_values(c, p, density, r, depth + 1, Some(v), out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::quad_vector_area;

    fn faces() -> (Vec<Vec3>, Vec<[usize; 4]>) {
        let x = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.1),
            Vec3::new(1.2, 1.0, 0.0),
            Vec3::new(0.0, 0.9, 0.05),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.1, 1.1, 0.0),
        ];
        (x, vec![[0, 1, 2, 3], [1, 4, 5, 2]])
    }

    #[test]
    fn the_fan_has_the_faces_vector_area_and_linear_fields_integrate_exactly() {
        let (x, f) = faces();
        let rule = SurfaceQuadrature::uniform(f.len());
        let pts = rule.points(&x, &f);
        assert_eq!(pts.len(), rule.point_count());
        // ∫ n da over the fan is the face's exact vector area (both are
        // (p2 - p0) x (p3 - p1) / 2).
        for (k, face) in f.iter().enumerate() {
            let r = 12 * k..12 * (k + 1);
            let v: Vec3 = pts[r].iter().map(|q| q.n * q.da).sum();
            let want = quad_vector_area(&face.map(|n| x[n]));
            assert!((v - want).norm() < 1e-15, "{v} vs {want}");
        }
        // A field linear in x is integrated exactly on each flat triangle:
        // the nodal loads of a constant traction sum to the force, and the
        // first moments match the refined rule's.
        let t = vec![Vec3::new(1.0, -2.0, 0.5); pts.len()];
        let mut nodal = vec![Vec3::zeros(); x.len()];
        rule.add_forces(&f, &pts, &t, &mut nodal);
        let total: Vec3 = nodal.iter().sum();
        let area: f64 = pts.iter().map(|q| q.da).sum();
        assert!((total - t[0] * area).norm() < 1e-14);
        let moment = |pts: &[SurfacePoint]| pts.iter().map(|q| q.x * q.da).sum::<Vec3>();
        let fine = SurfaceQuadrature::refined(
            &x,
            &f,
            |_, _| true,
            |_| 1.0,
            &Refinement {
                tolerance: -1.0,
                scale: 1.0,
                max_depth: 2,
            },
        );
        assert_eq!(fine.point_count(), 16 * rule.point_count());
        assert!((moment(&fine.points(&x, &f)) - moment(&pts)).norm() < 1e-14);
    }

    #[test]
    fn a_degenerate_face_contributes_nothing() {
        let x = vec![Vec3::zeros(), Vec3::x(), Vec3::y()];
        let f = [[0usize, 1, 2, 2]];
        let rule = SurfaceQuadrature::uniform(1);
        let pts = rule.points(&x, &f);
        let area: f64 = pts.iter().map(|q| q.da).sum();
        assert!((area - 0.5).abs() < 1e-15, "{area}");
        let mut nodal = vec![Vec3::zeros(); 3];
        rule.add_forces(&f, &pts, &vec![Vec3::z(); pts.len()], &mut nodal);
        assert!((nodal.iter().sum::<Vec3>() - Vec3::z() * 0.5).norm() < 1e-15);
    }

    /// A narrow ridge along x = 0.3, on the first of [`faces`].
    fn ridge(p: Vec3) -> f64 {
        (-((p.x - 0.3) / 0.02).powi(2)).exp()
    }

    const RIDGE_REFINEMENT: Refinement = Refinement {
        tolerance: 1e-5,
        scale: 1.0,
        max_depth: 7,
    };

    /// The ridge's integral over the first face on a fine uniform
    /// refinement, and that rule's point count.
    fn ridge_reference(x: &[Vec3], f: &[[usize; 4]]) -> (f64, usize) {
        let fine = Refinement {
            tolerance: -1.0,
            scale: 1.0,
            max_depth: 8,
        };
        let rule = SurfaceQuadrature::refined(x, &f[..1], |_, _| true, ridge, &fine);
        (rule.points(x, &f[..1]).iter().map(|q| ridge(q.x) * q.da).sum(), rule.point_count())
    }

    /// The area of `pts` against that of the plain fans of `f`.
    fn assert_tiles(x: &[Vec3], f: &[[usize; 4]], pts: &[SurfacePoint]) {
        let area: f64 = pts.iter().map(|q| q.da).sum();
        let plain: f64 = SurfaceQuadrature::uniform(f.len()).points(x, f).iter().map(|q| q.da).sum();
        assert!((area / plain - 1.0).abs() < 1e-12, "pieces tile the fans: {area} vs {plain}");
    }

    #[test]
    fn refinement_follows_a_sharp_indicator_and_integrates_it() {
        let (x, f) = faces();
        let r = RIDGE_REFINEMENT;
        let rule = SurfaceQuadrature::refined(&x, &f, |_, _| true, ridge, &r);
        assert_eq!(rule.face_count(), 2);
        assert_eq!(rule.refined_faces(), 1, "the second face is far from the ridge");
        let pts = rule.points(&x, &f);
        assert_tiles(&x, &f, &pts);
        let (reference, fine_points) = ridge_reference(&x, &f);
        // Each piece's error is within tolerance * scale * its area: about
        // 1e-5 in all, 3e-4 of the ridge's integral.
        let adaptive: f64 = pts.iter().map(|q| ridge(q.x) * q.da).sum();
        let coarse: f64 = SurfaceQuadrature::uniform(2).points(&x, &f).iter().map(|q| ridge(q.x) * q.da).sum();
        assert!(((adaptive - reference) / reference).abs() < 1e-3, "{adaptive} vs {reference}");
        assert!(
            ((coarse - reference) / reference).abs() > 0.1,
            "the plain rule misses the ridge: {coarse}"
        );
        assert!(rule.point_count() < fine_points / 4);
        // Faces out of reach get no points.
        let near = SurfaceQuadrature::refined(&x, &f, |c, _| c.x < 1.0, ridge, &r);
        assert_eq!((near.active_faces(), near.face_count()), (1, 2));
        assert_eq!(near.points(&x, &f), rule.points(&x, &f)[..near.point_count()].to_vec());
    }

    #[test]
    fn refinement_with_values_keeps_the_values_it_computed() {
        let (x, f) = faces();
        let r = RIDGE_REFINEMENT;
        // The first face is refined; the second is declared smooth (depth 0).
        let (rule, values) = SurfaceQuadrature::refined_with_values(&x, &f, |c, _| Some((ridge, if c.x < 1.0 { 7 } else { 0 })), &r);
        let pts = rule.points(&x, &f);
        assert_eq!(values.len(), pts.len());
        assert!(pts.iter().zip(&values).all(|(q, v)| ridge(q.x).to_bits() == v.to_bits()));
        let per_face: Vec<usize> = rule.offsets.windows(2).map(|w| (w[1] - w[0]) as usize).collect();
        assert_eq!(per_face[1], 4, "depth 0: the plain fan");
        assert!(per_face[0] > 16, "the ridge's face is cut below its children: {per_face:?}");
        assert_tiles(&x, &f, &pts);
        let (reference, _) = ridge_reference(&x, &f);
        let first = 3 * per_face[0];
        let adaptive: f64 = pts[..first].iter().zip(&values).map(|(q, v)| v * q.da).sum();
        assert!(((adaptive - reference) / reference).abs() < 1e-3, "{adaptive} vs {reference}");
        // No density on a face: no pieces.
        let (none, v) = SurfaceQuadrature::refined_with_values(&x, &f, |c, _| (c.x < 1.0).then_some((ridge, 7)), &r);
        assert_eq!((none.active_faces(), v.len()), (1, none.point_count()));
        assert_eq!(&v[..], &values[..first]);
    }
}
