//! Handing the contact line on to the next row of surface nodes, so that it
//! moves through the surface mesh (`liquid.rezone_contact_line = "relay"`).
//!
//! A Lagrangian drop spreads by stretching its wetted base: the LJ traction
//! is normal to the solid, so the base slides on it, and on the default
//! spreading drop the same 24 faces are wetted from 10 ps to 300 ps while
//! they stretch from 14 to 197 nm² (README *The contact line does not cross
//! the mesh*). The contact line, the edge of those faces, is a staircase on
//! the cube-sphere's grid, and its elements are the worst of the mesh.
//!
//! A relay re-lays the surface so that the base is a whole number of the
//! cube-sphere's rows: the bottom face of the cube and `k` rows of the side
//! faces above it, whose top row is a closed loop of `4 n` regular nodes
//! (each with one neighbour inside the base, one outside). The geometry
//! stays where the flow put it:
//! * the contact line's curve is the old line's nodes, their distance from
//!   the base's centre fitted in the base plane by a Fourier series in the
//!   azimuth up to [`LINE_FOURIER_MODES`]; the loop's nodes go onto it at
//!   their reference azimuths (the equiangular cube-sphere spaces a side
//!   row evenly in azimuth);
//! * the base's other nodes fill the disc inside it, Laplacian-smoothed in
//!   the plane (the bottom face's corners, the cube-sphere's valence-3
//!   nodes, stay inside the base), at the old base's height there;
//! * the free surface's nodes slide over the old free surface (its faces
//!   as four triangles each), Laplacian-smoothed with the loop held; the
//!   enclosed volume is then restored on the nodes far from the solid, as a
//!   rezone does;
//! * the interior follows by the scene's smoothing with the surface held;
//!   the cube-sphere's shell columns are then laid evenly between their
//!   ends (`crate::rezone::ShellColumns`), where that mesh is fair and gives
//!   a longer stable step: smoothing alone thins the layers under the base
//!   (on the flattened test drop the step falls from 41 to 1.6 fs, laid to
//!   32 fs, and on mesh 2 every relay was refused);
//! * the state is remapped as by a rezone (`crate::rezone`); where that
//!   interior would invert an element (on the 90 degree drop the bottom
//!   layer has thinned to a hundredth of a nanometre, less than the base's
//!   shift in the plane), it is carried instead with the surface's
//!   displacement, harmonically extended over the current mesh, which keeps
//!   the thin layer under the base it lies on.
//!
//! The number of rows follows the base's share of the surface area: `k`
//! makes the base's share of the faces, `(n² + 4 n k) / 6 n²`, the nearest
//! to its share of the area, so that base and free faces are about as
//! large ([`CubeSphereRows::rows_for_share`]). A relay only adds rows (a
//! receding line is not handed back) and needs at least one, so that the
//! loop lies on the side faces and not on the bottom face's square rings,
//! whose corners would be straight angles on a round line (the ring relay
//! below, for a base that never reaches a side row, lays them out).
//!
//! A hydrophobic drop's base stays within the bottom face (at 120 degrees the
//! cap's base is 0.2 of its surface, the bottom face 1/6 of the faces) and
//! never asks for a side row; its contact line crosses the face's grid as a
//! diamond (the wetted nodes reach further along the face's axes than along
//! its diagonals) and the elements on the staircase fold (the 120 degree
//! drop on the plate by 95 ps). Where a rezone leaves such a mesh below the
//! tangling warning, the line is handed instead to one of the bottom face's
//! square rings, `ring` (`ring²` faces inside, the face's edge at `n`), laid
//! on the fitted line as a side row is
//! ([`LiquidSolver::relay_contact_line_to_ring`]) and taken only where it
//! raises the smallest scaled Jacobian. Its corners are the price: on a ring
//! of `4 ring` nodes laid round, the face inside each corner opens to about
//! `180 - 90 / ring` degrees, and a hexahedron's corner scaled Jacobian is
//! at most the sine of its face's angle (0.195 at ring 8, 0.156 at ring 10).
//! So each corner goes out from the line along the bisector of its two
//! neighbours on it until that face's angle is [`RING_CORNER_ANGLE_DEG`]
//! (rings of 4 and more: ring 2 opens them to 135 degrees only):
//! four bumps of a few per cent of the radius on the line, which the flow
//! then rounds. Laid round, the rings held the mesh below the tangling
//! warning they were laid to lift (the 120 degree drop's at 0.1-0.2) or
//! inverted an element (the 5 µm drop's ring 8).
//!
//! A relayed base's mesh tangles too, where its line's nodes have drifted
//! off the round line (the 120 degree drop on the plate, one side row, by
//! 220 ps). Where a rezone leaves it below the warning, the same rows are
//! relayed again ([`LiquidSolver::relay_contact_line_again`]), taken only
//! where that is fairer.
//!
//! On the default spreading drop (README *Relaying the contact line*) the
//! base is then laid with faces of the free surface's size (0.7-0.8 nm²
//! against 5-7 nm² stretched) and the mesh stays fairer (smallest scaled
//! Jacobian 0.26 at 200 ps against 0.10) on the same spreading curve to
//! 1 %. Before the columns were laid, the bulk substeps were 2-3 times
//! shorter, as the rows handed to the base turn the sphere's radial shell
//! layers upright. The
//! 5 µm drop tangles before its base holds the first row; its base, within
//! the bottom face, is relayed to a ring.

use crate::rezone::{
    surface_neighbours, volume_neighbours, Motion, OldSurface, RezoneReport, RezoneSmoothing, ShellColumns, SWEEP_TOLERANCE,
};
use crate::solver::LiquidSolver;
use crate::Vec3;
use fem::{HexMesh, Quad};
use std::f64::consts::FRAC_PI_4;

/// Fourier modes of the contact line's radius against azimuth kept in the
/// fit (0 to 4: the mean, a shift, an ellipse, and the cube-sphere's own
/// four-fold pattern).
pub const LINE_FOURIER_MODES: usize = 4;

/// A face is on the base when it is at least this wetted (the contact
/// line's rule, `crate::contact`).
pub const BASE_WETTED_FRACTION: f64 = 0.5;

/// A ring relay lays the ring's corners out from the round line until the
/// face inside each corner opens to this, degrees, where laid on the line
/// it would be `180 - 90 / ring` (a hexahedron's corner scaled Jacobian is
/// at most the sine of its face's angle: 0.195 at ring 8 on the line, 0.5
/// here).
pub const RING_CORNER_ANGLE_DEG: f64 = 150.0;

/// The free surface's sweeps put nodes back onto the old surface every
/// this many sweeps (in between they slide in their tangent planes).
const PROJECT_EVERY: usize = 10;

/// The surface rows of a cube-sphere drop: each surface node's lattice
/// coordinates in its `(n + 1)³` block, recovered from the reference mesh
/// (the equiangular map puts a surface node at `tan(pi xi / 4)` on the
/// cube, `fem::generators::cube_sphere`).
#[derive(Clone, Debug)]
pub struct CubeSphereRows {
    n: i64,
    /// Lattice coordinates of the surface nodes; None inside the body.
    lattice: Vec<Option<[i64; 3]>>,
    /// The reference mesh's centre, m.
    centre: Vec3,
}

/// Which face of the cube the drop rests on: the axis and whether it is the
/// negative side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BottomFace {
    axis: usize,
    negative: bool,
}

impl CubeSphereRows {
    /// The rows of `mesh` (reference positions), a cube-sphere with `n`
    /// inner divisions; an error if a surface node is not where that mesh
    /// puts it (a mesh file, an ellipsoid or a perturbed drop).
    pub fn of(mesh: &HexMesh, faces: &[Quad], n: usize) -> Result<Self, String> {
        let mut on_surface = vec![false; mesh.nodes.len()];
        for f in faces {
            for &a in &f.nodes {
                on_surface[a] = true;
            }
        }
        let count = on_surface.iter().filter(|&&s| s).count();
        if count == 0 {
            return Err("the mesh has no surface".into());
        }
        let centre = (0..mesh.nodes.len())
            .filter(|&a| on_surface[a])
            .map(|a| mesh.nodes[a])
            .sum::<Vec3>()
            / count as f64;
        let half = n as f64 / 2.0;
        let mut lattice = vec![None; mesh.nodes.len()];
        for a in (0..mesh.nodes.len()).filter(|&a| on_surface[a]) {
            let d = mesh.nodes[a] - centre;
            let big = d.amax();
            let mut l = [0i64; 3];
            for i in 0..3 {
                let xi = (d[i] / big).atan() / FRAC_PI_4;
                let g = (xi + 1.0) * half;
                if (g - g.round()).abs() > 1e-6 {
                    return Err(format!(
                        "surface node {a} is not on a cube-sphere's lattice of {n} divisions (coordinate {g:.6})"
                    ));
                }
                l[i] = g.round() as i64;
            }
            lattice[a] = Some(l);
        }
        Ok(Self {
            n: n as i64,
            lattice,
            centre,
        })
    }

    /// The cube face that most of the `base` faces lie on (their nodes'
    /// lattice coordinates); None without any.
    pub fn bottom(&self, faces: &[Quad], base: &[bool]) -> Option<BottomFace> {
        let mut votes = [0usize; 6];
        for (f, _) in faces.iter().zip(base).filter(|(_, &b)| b) {
            for (axis, pair) in votes.chunks_mut(2).enumerate() {
                let l = f.nodes.map(|a| self.lattice[a].map_or(-1, |l| l[axis]));
                if l.iter().all(|&c| c == 0) {
                    pair[0] += 1;
                } else if l.iter().all(|&c| c == self.n) {
                    pair[1] += 1;
                }
            }
        }
        let (best, &most) = votes.iter().enumerate().max_by_key(|&(i, v)| (*v, usize::MAX - i))?;
        (most > 0).then_some(BottomFace {
            axis: best / 2,
            negative: best % 2 == 0,
        })
    }

    /// Twice each surface node's row above `bottom` (None inside the body):
    /// from `-n` at the bottom face's centre through 0 on its edge, `2 u` on
    /// the side faces' row `u`, to `3 n` at the top face's centre. A loop
    /// of constant level on the side faces is one row of `4 n` nodes.
    pub fn levels(&self, bottom: BottomFace) -> Vec<Option<i64>> {
        let n = self.n;
        let (t1, t2) = ((bottom.axis + 1) % 3, (bottom.axis + 2) % 3);
        self.lattice
            .iter()
            .map(|l| {
                l.map(|l| {
                    let u = if bottom.negative { l[bottom.axis] } else { n - l[bottom.axis] };
                    let ring = (2 * l[t1] - n).abs().max((2 * l[t2] - n).abs());
                    if u == 0 {
                        ring - n
                    } else if u == n {
                        3 * n - ring
                    } else {
                        2 * u
                    }
                })
            })
            .collect()
    }

    /// Whether surface node `a` is a corner of one of `bottom`'s square
    /// rings (both of its coordinates across the face as far from the
    /// face's centre; not the centre itself).
    pub fn is_ring_corner(&self, a: usize, bottom: BottomFace) -> bool {
        let (t1, t2) = ((bottom.axis + 1) % 3, (bottom.axis + 2) % 3);
        self.lattice[a].is_some_and(|l| {
            let u = if bottom.negative { l[bottom.axis] } else { self.n - l[bottom.axis] };
            let (d1, d2) = ((2 * l[t1] - self.n).abs(), (2 * l[t2] - self.n).abs());
            u == 0 && d1 == d2 && d1 > 0
        })
    }

    /// The reference azimuth of each node about `bottom`'s axis, rad, in
    /// the frame of the cube's other two axes (0 for the axis itself).
    fn azimuths(&self, xr: &[Vec3], bottom: BottomFace) -> Vec<f64> {
        let (t1, t2) = ((bottom.axis + 1) % 3, (bottom.axis + 2) % 3);
        xr.iter()
            .map(|x| {
                let d = x - self.centre;
                if d[t1] == 0.0 && d[t2] == 0.0 {
                    0.0
                } else {
                    d[t2].atan2(d[t1])
                }
            })
            .collect()
    }

    /// The rows `k` whose base holds the share of the faces, `(n² + 4 n k)
    /// / 6 n²`, nearest to `area_share` (the base's share of the surface
    /// area), within 0 to `n - 1`.
    pub fn rows_for_share(&self, area_share: f64) -> usize {
        let n = self.n as f64;
        let k = (area_share * 6.0 * n * n - n * n) / (4.0 * n);
        k.round().clamp(0.0, n - 1.0) as usize
    }

    /// The cube-sphere's inner divisions `n`.
    pub fn divisions(&self) -> usize {
        self.n as usize
    }

    /// The outermost square ring of the bottom face that `base` reaches
    /// (its faces' nodes' largest level plus `n`: from 0 at the centre to
    /// `n` on the face's edge, beyond it on the side rows); None without a
    /// base.
    pub fn ring_reached(&self, faces: &[Quad], base: &[bool]) -> Option<i64> {
        self.level_reached(faces, base).map(|l| l.saturating_add(self.n))
    }

    /// The square ring of the bottom face (of `n`'s parity, 0 to `n`: the
    /// face's edge) whose `ring²` faces' share of the surface's `6 n²` is
    /// the nearest to `area_share` (the base's share of the surface area),
    /// nearest in the ring's size; at least the smallest ring.
    pub fn ring_for_share(&self, area_share: f64) -> usize {
        let n = self.n as f64;
        let size = (area_share * 6.0 * n * n).max(0.0).sqrt();
        let parity = (self.n % 2) as f64;
        let smallest = 2.0 - parity;
        let ring = parity + 2.0 * ((size - parity) / 2.0).round();
        ring.clamp(smallest, n) as usize
    }

    /// The highest row that `base` reaches (faces whose nodes all lie at or
    /// below it), in rows above the bottom face; negative while it lies on
    /// the bottom face; None without a base.
    pub fn rows_reached(&self, faces: &[Quad], base: &[bool]) -> Option<i64> {
        self.level_reached(faces, base).map(|l| l.div_euclid(2))
    }

    /// The highest level ([`Self::levels`]) of the `base` faces' nodes;
    /// None without a base.
    fn level_reached(&self, faces: &[Quad], base: &[bool]) -> Option<i64> {
        let levels = self.levels(self.bottom(faces, base)?);
        faces
            .iter()
            .zip(base)
            .filter(|(_, &b)| b)
            .map(|(f, _)| f.nodes.iter().map(|&a| levels[a].unwrap_or(i64::MAX)).max().unwrap_or(0))
            .max()
    }
}

/// The radius of a closed curve about a centre against azimuth: a least
/// squares Fourier series through `(azimuth, radius)` samples.
struct LineFit {
    coefficients: Vec<f64>,
}

impl LineFit {
    fn through(samples: &[(f64, f64)]) -> Option<Self> {
        // Four samples or more per coefficient pair: a staircase of eight
        // nodes is fitted by a circle and its shift only.
        let modes = LINE_FOURIER_MODES.min(samples.len() / 8);
        let columns = 1 + 2 * modes;
        let basis = |phi: f64| {
            let mut b = vec![1.0];
            for m in 1..=modes {
                b.push((m as f64 * phi).cos());
                b.push((m as f64 * phi).sin());
            }
            b
        };
        let a = nalgebra::DMatrix::from_fn(samples.len(), columns, |i, j| basis(samples[i].0)[j]);
        let r = nalgebra::DVector::from_iterator(samples.len(), samples.iter().map(|s| s.1));
        let normal = a.transpose() * &a;
        let c = normal.cholesky()?.solve(&(a.transpose() * r));
        Some(Self {
            coefficients: c.iter().copied().collect(),
        })
    }

    fn radius(&self, phi: f64) -> f64 {
        let mut r = self.coefficients[0];
        for m in 1..=(self.coefficients.len() - 1) / 2 {
            r += self.coefficients[2 * m - 1] * (m as f64 * phi).cos() + self.coefficients[2 * m] * (m as f64 * phi).sin();
        }
        r
    }
}

/// The plane of the wetted base: a point, the unit normal towards the
/// solid, and in-plane axes.
struct BasePlane {
    origin: Vec3,
    normal: Vec3,
    e1: Vec3,
    e2: Vec3,
}

impl BasePlane {
    fn coords(&self, p: Vec3) -> (f64, f64, f64) {
        let d = p - self.origin;
        (d.dot(&self.e1), d.dot(&self.e2), d.dot(&self.normal))
    }

    fn point(&self, u: f64, v: f64, h: f64) -> Vec3 {
        self.origin + self.e1 * u + self.e2 * v + self.normal * h
    }
}

impl LiquidSolver {
    /// Re-lays the surface so that the base is the bottom face and `rows`
    /// side rows of the cube-sphere (module docs), with the interior placed
    /// by `smoothing` and the state remapped; refused (state unchanged) if
    /// the wetted faces reach beyond those rows, `rows` is 0, or the new
    /// mesh would invert an element.
    pub fn relay_contact_line(&mut self, cube: &CubeSphereRows, rows: usize, smoothing: RezoneSmoothing) -> RezoneReport {
        self.relay_to_level(cube, (rows > 0).then_some(2 * rows as i64), smoothing, false, rows)
    }

    /// Re-lays the surface of a drop whose base lies within the bottom face
    /// (a hydrophobic drop, which never asks for a side row) so that its
    /// contact line is the bottom face's square ring `ring` (module docs):
    /// the ring holds `ring²` of the face's `n²` faces, `ring` of `n`'s
    /// parity and at most `n` (the face's edge); its corners are laid out
    /// from the line to [`RING_CORNER_ANGLE_DEG`]. Taken only where it raises
    /// the smallest scaled Jacobian, else refused as [`Self::relay_contact_line`].
    pub fn relay_contact_line_to_ring(&mut self, cube: &CubeSphereRows, ring: usize, smoothing: RezoneSmoothing) -> RezoneReport {
        let n = cube.divisions();
        let edge = (ring > 0 && ring <= n && (n - ring).is_multiple_of(2)).then(|| ring as i64 - n as i64);
        self.relay_to_level(cube, edge, smoothing, true, 0)
    }

    /// Re-lays the surface on the `rows` side rows the base already holds
    /// (a relay to the same rows: the line's nodes back onto the fitted
    /// line, the base and free surface smoothed), taken only where it raises
    /// the smallest scaled Jacobian.
    pub fn relay_contact_line_again(&mut self, cube: &CubeSphereRows, rows: usize, smoothing: RezoneSmoothing) -> RezoneReport {
        self.relay_to_level(cube, (rows > 0).then_some(2 * rows as i64), smoothing, true, rows)
    }

    /// The relay whose contact line is the surface level `edge`
    /// ([`CubeSphereRows::levels`]; None: refused), taken where the new mesh
    /// inverts nothing and, with `must_improve`, raises the smallest scaled
    /// Jacobian; `rows` is what the report names.
    fn relay_to_level(
        &mut self,
        cube: &CubeSphereRows,
        edge: Option<i64>,
        smoothing: RezoneSmoothing,
        must_improve: bool,
        rows: usize,
    ) -> RezoneReport {
        let quality_before = self.min_scaled_jacobian();
        let accept = |after: f64| !must_improve || after > quality_before;
        let refused = RezoneReport {
            quality_before,
            quality_after: quality_before,
            ..Default::default()
        };
        let Some((y, motion)) = edge.and_then(|edge| self.relayed_surface(cube, edge)) else {
            return refused;
        };
        let mut y = y;
        // The free surface's volume, then the interior with the surface held.
        self.restore_enclosed_volume(&mut y, &motion);
        let interior: Vec<Motion> = motion
            .iter()
            .map(|m| if matches!(m, Motion::Free) { Motion::Free } else { Motion::Held })
            .collect();
        let surface = y.clone();
        let (y, sweeps) = self.smoothed_positions_from(y, &interior, smoothing);
        // The base's rows came from the sphere's side: smoothing turns their
        // shell layers upright and thins them under the base, where laying
        // the columns evenly keeps them as thick as the shell allows.
        let y = ShellColumns::of(&self.model.mesh)
            .and_then(|columns| self.laid_offer(&columns, &y))
            .unwrap_or(y);
        let report = self.take_positions(y, &motion, quality_before, sweeps, accept);
        if report.accepted {
            return RezoneReport {
                relay_rows: rows,
                ..report
            };
        }
        // Where the flattened drop's bottom layer has thinned below the
        // base's shift in the plane, the smoothed interior crosses it; the
        // interior carried with the surface's displacement keeps it.
        let (y, sweeps) = self.carried_interior(surface, &interior);
        RezoneReport {
            relay_rows: rows,
            ..self.take_positions(y, &motion, quality_before, sweeps, accept)
        }
    }

    /// The interior nodes (`Free` in `motion`) displaced by the discrete
    /// harmonic extension, over the current mesh's edges, of the displacement
    /// that `y` gives the other nodes, and the sweeps taken.
    fn carried_interior(&self, mut y: Vec<Vec3>, motion: &[Motion]) -> (Vec<Vec3>, usize) {
        let x = &self.state.positions_m;
        let nb = volume_neighbours(x.len(), &self.model.mesh.elements);
        let tolerance = SWEEP_TOLERANCE * self.shortest_reference_edge();
        for sweep in 1..=crate::rezone::MAX_SWEEPS {
            let mut change: f64 = 0.0;
            for a in (0..x.len()).filter(|&a| matches!(motion[a], Motion::Free) && !nb[a].is_empty()) {
                let mean = nb[a].iter().map(|&b| y[b] - x[b]).sum::<Vec3>() / nb[a].len() as f64;
                let new = x[a] + mean;
                change = change.max((new - y[a]).norm());
                y[a] = new;
            }
            if change <= tolerance {
                return (y, sweep);
            }
        }
        (y, crate::rezone::MAX_SWEEPS)
    }

    /// The surface positions of a relay whose line is the level `edge` and each node's motion
    /// (`Surface` on the free surface, `Held` on the base and the loop,
    /// `Free` inside); None where the relay is refused.
    fn relayed_surface(&self, cube: &CubeSphereRows, edge: i64) -> Option<(Vec<Vec3>, Vec<Motion>)> {
        let x = &self.state.positions_m;
        let faces = &self.model.faces;
        let base = self.base_faces();
        let bottom = cube.bottom(faces, &base)?;
        let level = cube.levels(bottom);
        if faces
            .iter()
            .zip(&base)
            .any(|(f, &b)| b && f.nodes.iter().any(|&a| level[a].is_none_or(|l| l > edge)))
        {
            return None;
        }
        // The base plane: the wetted faces' area-weighted centroid and mean normal.
        let (mut area_vector, mut centroid, mut area) = (Vec3::zeros(), Vec3::zeros(), 0.0);
        for f in faces.iter().zip(&base).filter(|(_, &b)| b).map(|(f, _)| f) {
            let q = f.nodes.map(|a| x[a]);
            let av = (q[2] - q[0]).cross(&(q[3] - q[1])) * 0.5;
            area_vector += av;
            centroid += q.iter().sum::<Vec3>() / 4.0 * av.norm();
            area += av.norm();
        }
        let normal = area_vector.try_normalize(0.0)?;
        let (t1, t2) = ((bottom.axis + 1) % 3, (bottom.axis + 2) % 3);
        let e1 = (Vec3::ith(t1, 1.0) - normal * normal[t1]).try_normalize(1e-6)?;
        let e2 = (Vec3::ith(t2, 1.0) - normal * normal[t2] - e1 * e1[t2]).try_normalize(1e-6)?;
        let plane = BasePlane {
            origin: centroid / area,
            normal,
            e1,
            e2,
        };
        // The contact line: nodes of both a base face and a free one.
        let n = x.len();
        let (mut on_base, mut on_free) = (vec![false; n], vec![false; n]);
        for (f, &b) in faces.iter().zip(&base) {
            for &a in &f.nodes {
                if b {
                    on_base[a] = true;
                } else {
                    on_free[a] = true;
                }
            }
        }
        let samples: Vec<(f64, f64)> = (0..n)
            .filter(|&a| on_base[a] && on_free[a])
            .map(|a| {
                let (u, v, _) = plane.coords(x[a]);
                (v.atan2(u), u.hypot(v))
            })
            .collect();
        let line = LineFit::through(&samples)?;
        let azimuth = cube.azimuths(&self.model.mesh.nodes, bottom);
        let surface_nb = surface_neighbours(n, faces);
        let shortest = self.shortest_reference_edge();
        let tolerance = SWEEP_TOLERANCE * shortest;

        // The base in the plane: the loop on the line, the rest inside by
        // level (a first guess), then Laplacian sweeps in the plane.
        let mut uv: Vec<[f64; 2]> = vec![[0.0; 2]; n];
        let in_base = |a: usize| level[a].is_some_and(|l| l <= edge);
        for a in (0..n).filter(|&a| in_base(a)) {
            let l = level[a].expect("a base node is on the surface");
            let r = line.radius(azimuth[a]) * (l + cube.n) as f64 / (edge + cube.n) as f64;
            uv[a] = [r * azimuth[a].cos(), r * azimuth[a].sin()];
        }
        // A square ring laid round opens the face inside each of its corners
        // to nearly a straight angle: the corner goes out along the bisector
        // of its two neighbours on the line until that angle is
        // RING_CORNER_ANGLE_DEG, never in.
        if edge <= 0 {
            let half = (RING_CORNER_ANGLE_DEG.to_radians() / 2.0).tan();
            for a in (0..n).filter(|&a| level[a] == Some(edge) && cube.is_ring_corner(a, bottom)) {
                let ends: Vec<usize> = surface_nb[a].iter().copied().filter(|&b| level[b] == Some(edge)).collect();
                if let [p, q] = ends[..] {
                    let mid = [(uv[p][0] + uv[q][0]) / 2.0, (uv[p][1] + uv[q][1]) / 2.0];
                    let chord = (uv[p][0] - uv[q][0]).hypot(uv[p][1] - uv[q][1]) / 2.0;
                    let out = mid[0].hypot(mid[1]);
                    let r = out + chord / half;
                    if out > 0.0 && r > uv[a][0].hypot(uv[a][1]) {
                        uv[a] = [mid[0] / out * r, mid[1] / out * r];
                    }
                }
            }
        }
        for _ in 0..crate::rezone::MAX_SWEEPS {
            let mut change: f64 = 0.0;
            for a in (0..n).filter(|&a| in_base(a) && level[a] != Some(edge)) {
                let nb = &surface_nb[a];
                let mean = nb.iter().fold([0.0; 2], |s, &b| [s[0] + uv[b][0], s[1] + uv[b][1]]);
                let new = [mean[0] / nb.len() as f64, mean[1] / nb.len() as f64];
                change = change.max((new[0] - uv[a][0]).hypot(new[1] - uv[a][1]));
                uv[a] = new;
            }
            if change <= tolerance {
                break;
            }
        }
        // Heights from the old base (its faces as triangles over the plane).
        let old_base: Vec<[[f64; 3]; 3]> = faces
            .iter()
            .zip(&base)
            .filter(|(_, &b)| b)
            .flat_map(|(f, _)| {
                let q = f.nodes.map(|a| x[a]);
                let c = q.iter().sum::<Vec3>() / 4.0;
                (0..4).map(move |i| [c, q[i], q[(i + 1) % 4]])
            })
            .map(|t| {
                t.map(|p| {
                    let (u, v, h) = plane.coords(p);
                    [u, v, h]
                })
            })
            .collect();
        let mut y = x.clone();
        let mut motion = vec![Motion::Free; n];
        for a in (0..n).filter(|&a| in_base(a)) {
            y[a] = plane.point(uv[a][0], uv[a][1], height_over(&old_base, uv[a]));
            motion[a] = Motion::Held;
        }

        // The free surface: slide over the old free faces with the loop held.
        let free_faces: Vec<Quad> = faces.iter().zip(&base).filter(|(_, &b)| !b).map(|(f, _)| *f).collect();
        let old_free = OldSurface::new(x, &free_faces);
        let free: Vec<usize> = (0..n).filter(|&a| level[a].is_some_and(|l| l > edge)).collect();
        let mut normal_at: Vec<Vec3> = vec![Vec3::zeros(); n];
        let project = |y: &mut [Vec3], normal_at: &mut [Vec3]| {
            for &a in &free {
                let (p, nrm) = old_free.closest_with_normal(y[a]);
                y[a] = p;
                normal_at[a] = nrm;
            }
        };
        project(&mut y, &mut normal_at);
        for sweep in 1..=crate::rezone::MAX_SWEEPS {
            let mut change: f64 = 0.0;
            for &a in &free {
                let nb = &surface_nb[a];
                let mean = nb.iter().map(|&b| y[b]).sum::<Vec3>() / nb.len() as f64;
                let d = mean - y[a];
                let new = y[a] + d - normal_at[a] * normal_at[a].dot(&d);
                change = change.max((new - y[a]).norm());
                y[a] = new;
            }
            if sweep % PROJECT_EVERY == 0 || change <= tolerance {
                project(&mut y, &mut normal_at);
            }
            if change <= tolerance {
                break;
            }
        }
        for &a in &free {
            motion[a] = Motion::Surface(normal_at[a]);
        }
        Some((y, motion))
    }

    /// Which surface faces are on the base ([`BASE_WETTED_FRACTION`]), in face order.
    pub fn base_faces(&self) -> Vec<bool> {
        self.loads.wetting.iter().map(|w| w.w >= BASE_WETTED_FRACTION).collect()
    }

    /// The share of the surface area of the faces marked in `base` (in face
    /// order, as [`Self::base_faces`] gives them; 0 for an empty surface).
    pub fn base_area_share(&self, base: &[bool]) -> f64 {
        let x = &self.state.positions_m;
        let (mut base_area, mut all) = (0.0, 0.0);
        for (f, &b) in self.model.faces.iter().zip(base) {
            let q = f.nodes.map(|a| x[a]);
            let area = (q[2] - q[0]).cross(&(q[3] - q[1])).norm() * 0.5;
            all += area;
            if b {
                base_area += area;
            }
        }
        if all > 0.0 {
            base_area / all
        } else {
            0.0
        }
    }
}

/// The height of the surface of `triangles` (plane coordinates `[u, v, h]`)
/// over the in-plane point `p`: that of the triangle containing it, or
/// outside them all that of the nearest point of their edges (a base is
/// not extrapolated beyond its faces).
fn height_over(triangles: &[[[f64; 3]; 3]], p: [f64; 2]) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    for t in triangles {
        let [a, b, c] = *t;
        let det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
        if det.abs() > f64::MIN_POSITIVE {
            let l1 = ((p[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (p[1] - a[1])) / det;
            let l2 = ((b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1])) / det;
            let l0 = 1.0 - l1 - l2;
            if l0.min(l1).min(l2) >= 0.0 {
                return l0 * a[2] + l1 * b[2] + l2 * c[2];
            }
        }
        for (q, r) in [(a, b), (b, c), (c, a)] {
            let (du, dv) = (r[0] - q[0], r[1] - q[1]);
            let len2 = du * du + dv * dv;
            let s = if len2 > 0.0 {
                (((p[0] - q[0]) * du + (p[1] - q[1]) * dv) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = (q[0] + s * du - p[0]).hypot(q[1] + s * dv - p[1]);
            if d < best.0 {
                best = (d, q[2] + s * (r[2] - q[2]));
            }
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use fem::generators::cube_sphere;

    /// The levels are the cube-sphere's rows: `4 n` nodes on each side row,
    /// square rings on the bottom and top faces, whichever face is the bottom.
    #[test]
    fn the_levels_are_the_cube_spheres_rows() {
        let n = 6;
        let mesh = cube_sphere(5e-9, n, 2);
        let faces = mesh.boundary_quads();
        let cube = CubeSphereRows::of(&mesh, &faces, n).unwrap();
        for (axis, negative) in [(2, true), (0, false)] {
            let levels = cube.levels(BottomFace { axis, negative });
            let at = |l: i64| levels.iter().filter(|&&x| x == Some(l)).count();
            assert_eq!(at(-(n as i64)), 1, "the bottom face's centre");
            for u in 0..=n as i64 {
                assert_eq!(at(2 * u), 4 * n, "side row {u}");
            }
            assert_eq!(at(-2), 4 * (n - 2), "the bottom face's second ring");
            assert_eq!(at(3 * n as i64), 1, "the top face's centre");
            assert_eq!(levels.iter().flatten().count(), 6 * n * n + 2);
        }
        // The bottom is the face the base lies on.
        let base: Vec<bool> = faces.iter().map(|f| f.nodes.iter().all(|&a| mesh.nodes[a].x > 4.0e-9)).collect();
        assert!(base.iter().any(|&b| b));
        assert_eq!(cube.bottom(&faces, &base), Some(BottomFace { axis: 0, negative: false }));
        assert!(
            cube.rows_reached(&faces, &base).is_some_and(|r| r < 0),
            "a cap within the bottom face"
        );
        // A base of the bottom face and two rows holds (n² + 8 n) / 6 n² of the faces.
        let share = (n * n + 8 * n) as f64 / (6 * n * n) as f64;
        assert_eq!(cube.rows_for_share(share), 2);
        assert_eq!(cube.rows_for_share(0.0), 0);
        assert_eq!(cube.rows_for_share(1.0), n - 1);
        // The cap lies within the bottom face, out to one of its square
        // rings; the rings follow the share of the faces they hold, ring²
        // of 6 n², and keep n's parity.
        let ring = cube.ring_reached(&faces, &base).unwrap();
        assert!(ring > 0 && ring < n as i64 && ring % 2 == 0, "{ring}");
        assert_eq!(cube.ring_for_share(16.0 / (6 * n * n) as f64), 4);
        assert_eq!(cube.ring_for_share(0.0), 2);
        assert_eq!(cube.ring_for_share(1.0), n);
        let odd = cube_sphere(5e-9, 5, 2);
        let odd_faces = odd.boundary_quads();
        let odd_cube = CubeSphereRows::of(&odd, &odd_faces, 5).unwrap();
        assert_eq!(odd_cube.ring_for_share(9.0 / 150.0), 3);
        assert_eq!(odd_cube.ring_for_share(0.0), 1);
        assert_eq!(odd_cube.ring_for_share(1.0), 5);
        // A mesh that is not a cube-sphere of n divisions is refused.
        assert!(CubeSphereRows::of(&mesh, &faces, n + 1).is_err());
    }

    /// The carried interior (the relay's fallback) follows the surface's
    /// displacement: a surface moved rigidly carries every interior node
    /// the same way, and a surface left in place moves nothing.
    #[test]
    fn the_carried_interior_follows_the_surface() {
        let mesh = cube_sphere(5e-9, 4, 2);
        let s = LiquidSolver::new(mesh, crate::LiquidConfig::water()).unwrap();
        let x = s.positions().to_vec();
        let mut motion = vec![Motion::Free; x.len()];
        for f in s.surface_faces() {
            for &a in &f.nodes {
                motion[a] = Motion::Held;
            }
        }
        let shift = Vec3::new(0.3e-9, -0.2e-9, 0.1e-9);
        let moved: Vec<Vec3> = x
            .iter()
            .zip(&motion)
            .map(|(p, m)| if *m == Motion::Held { p + shift } else { *p })
            .collect();
        let (y, _) = s.carried_interior(moved, &motion);
        let off = y.iter().zip(&x).map(|(p, q)| (p - q - shift).norm()).fold(0.0, f64::max);
        // Measured: 1.7e-5 of the shift (the sweeps stop at 1e-6 of the
        // shortest edge a sweep).
        assert!(off < 1e-4 * shift.norm(), "interior off the rigid shift by {off:e} m");
        let (still, _) = s.carried_interior(x.clone(), &motion);
        assert_eq!(still, x);
    }
}
