//! Rezoning: moving the liquid's nodes back onto a smooth mesh and remapping
//! the state onto them, for a Lagrangian mesh that the flow has sheared.
//!
//! A spreading drop lays its free surface down onto the solid: the elements
//! of the wetted base, where the cube-sphere's block corners meet it, shear
//! until they tangle (`coupler::mesh_quality`). A rezone keeps the body's
//! shape and its contact line's nodes, and moves the other nodes over its
//! surface and inside it.
//!
//! ## Where the nodes go
//! The new positions are the reference mesh `X` displaced by the discrete
//! harmonic extension of the current displacement `u = x - X` of the nodes
//! that are held: `Σ_b (u_b - u_a) = 0` at every node that may move, `b`
//! over the nodes sharing an element edge with `a`. Gauss–Seidel sweeps in
//! node order solve it, from the current positions, until no node moves by
//! more than [`SWEEP_TOLERANCE`] of the shortest reference edge.
//! * Interior nodes move freely.
//! * A surface node whose faces are all wetted ([`SLIDING_WETTED_FRACTION`])
//!   and flat ([`SLIDING_FLATNESS_COS`]), the wetted base on a plate or on
//!   the copper, slides in its tangent plane (averaging over its surface
//!   neighbours): its normal coordinate is held, so the base stays where it
//!   is and its area does not change.
//! * A surface node none of whose faces is that wetted, the free surface
//!   down to the contact line, slides along the surface in the same way and
//!   is then put back onto the surface's old facets (the closest point of
//!   four triangles per face); the interior follows in further sweeps.
//! * The rest, nodes with a wetted face and a less wetted or tilted one
//!   (the edge of the base: the contact line), are held, so the contact
//!   line stays where the flow put it.
//!
//! An undeformed mesh is its own harmonic extension (`u = 0`), so a rezone
//! moves what the flow has sheared and leaves the rest. A rezone that would
//! not raise the smallest scaled Jacobian, or that would leave an element
//! inverted, is refused and changes nothing; so is one where no node is
//! held (a drop that touches nothing: nothing fixes the mesh in place).
//!
//! With [`RezoneSmoothing::Positions`] (`liquid.rezone_smoothing =
//! "positions"`) the sweeps solve `Σ_b (x_b - x_a) = 0` instead: Laplacian
//! smoothing of the current positions, under the same motions. The two
//! differ by the reference offset `X_a - mean_b X_b` that the first keeps at
//! every node: the sphere's layout (its radial layers, its curved shells),
//! which a drop flattened onto a solid no longer fits. Without it the
//! spreading drop's mesh stays fair for longer (README *Rezoning the liquid
//! mesh*); the price is that an undeformed mesh moves too, so a rezone is
//! only worth it once the flow has sheared the mesh (the policy's threshold).
//!
//! Plain Laplacian smoothing contracts the mesh at its irregular nodes: a
//! corner of the cube-sphere's inner cube has four edge neighbours, three of
//! them inside the cube, so each sweep pulls it inwards, and on the
//! spreading drop the elements there (the inner cube's top corners and the
//! first shell layer above them) became the thinnest of the mesh, 0.056 nm
//! across by 120 ps, and set the liquid's substep (1.2 fs). With
//! [`RezoneSmoothing::Affine`] (`"affine"`) the interior nodes solve
//! `x_a = mean_b x_b + F_a (X_a - mean_b X_b)` instead: the reference offset
//! mapped by `F_a`, the least-squares deformation gradient of the node's
//! edges at the rezone (exact for an affine deformation, so an affinely
//! deformed mesh stays where it is). The surface is smoothed as by
//! positions, the volume restored alike. An undeformed interior (`F = I`)
//! does not move.
//!
//! What limits all three is the contact line. It runs along the surface faces'
//! edges, so where it crosses the cube-sphere's grid at 45 degrees (the four
//! diagonals of the bottom block) it is a staircase: a face at each step has
//! three of its nodes on the line, which the flow rounds towards a straight
//! angle. On the default spreading drop the worst elements lie on those
//! diagonals, just above the line with one held node after a rezone by
//! positions, on the wetted base behind the line without one. The held
//! nodes keep them as they are (letting the line's nodes slide along the
//! line inverts the step faces at once). A relay of the contact line
//! (`crate::relay`, `liquid.rezone_contact_line = "relay"`) lifts it once
//! the base holds the bottom face and a side row: it re-lays the surface so
//! that the line is a whole row of the cube-sphere, and hands it on to the
//! next row as the base grows.
//!
//! Smoothing makes the angles fairer but, under a base that spreads, thins
//! the shell's layers, and the thinnest cell sets the liquid's substep. With
//! the relay, a rezone ([`LiquidSolver::rezone_laid`]) and a relay also
//! offer the smoothed mesh with the cube-sphere's shell columns laid evenly
//! on the straight line between their ends, as the generator lays them
//! ([`ShellColumns`]). A rezone takes the fairer offer among those that
//! keep [`REZONE_STEP_SHARE`] of the stable step ([`choose_rezone_offer`]);
//! on the 50 degree equilibrium drop the bulk substeps at 125-250 ps are
//! 4-6.7 fs, against 1.5-2.9 fs at 125-140 ps with the columns laid only
//! at the relays (README *Relaying the contact line*).
//!
//! ## What is remapped (first order in the node shift)
//! * The velocity of a moved node: the old trilinear field at its new
//!   position (the old element containing it, found among the elements
//!   around the node).
//! * The density of a moved element: `J̄ = v / V` of the old element
//!   containing its new centre, so its new reference volume is
//!   `V' = v' / J̄`. The moved elements' `V'` are scaled together to hold
//!   their mass, so the total mass is unchanged to rounding.
//! * The lumped masses: moved elements' shares from their new shape and
//!   density (`fem::mass::element_lumped_mass`); the others keep theirs bit
//!   for bit, so do nodes that touch no moved element.
//! * Linear momentum: restored exactly by one velocity shift over the nodes
//!   whose mass changed.
//!
//! Angular momentum and energy are not held exactly: [`RezoneReport`] says
//! by how much they moved.

use crate::element;
use crate::solver::{LiquidSolver, MassMetric};
use crate::Vec3;
use fem::hex8;
pub use interface::scene::RezoneSmoothing;
use serde::Serialize;
use std::sync::Arc;

/// A surface node slides on the base only if each of its faces is at least
/// this wetted (1 - w is the share of the face's area that is free).
pub const SLIDING_WETTED_FRACTION: f64 = 0.99;

/// ... and only if its faces' unit normals lie within this cosine of their
/// mean (about 2.6 degrees): flat to where the shift along the face leaves the
/// surface by less than a thousandth of the shift times its faces' tilt.
pub const SLIDING_FLATNESS_COS: f64 = 0.999;

/// Smoothing by positions restores the enclosed volume on the free
/// surface's nodes whose faces are all at most this wetted (0.01: about 1 nm
/// from the solid; [`LiquidSolver::rezone_with`]).
pub const VOLUME_FIX_WETTED_FRACTION: f64 = 0.01;

/// The sweeps stop when no node moves by more than this fraction of the
/// shortest edge of the reference mesh.
pub const SWEEP_TOLERANCE: f64 = 1e-6;

/// The sweeps stop here whatever the change (a mesh of 10^5 nodes needs a
/// few thousand).
pub const MAX_SWEEPS: usize = 20_000;

/// A mesh laid by its shell's columns ([`ShellColumns`]) is offered only
/// where its smallest scaled Jacobian is above this (the tangling warning).
pub const LAID_MIN_QUALITY: f64 = 0.2;

/// A rezone that lays columns may shorten the liquid's stable step to no
/// less than this share of the step before it, unless the mesh is below
/// [`LAID_MIN_QUALITY`].
pub const REZONE_STEP_SHARE: f64 = 0.8;

/// The radial columns of a cube-sphere drop's shell
/// ([`fem::generators::cube_sphere_columns`]): found from the mesh's node
/// and element counts and checked on its reference positions, so that any
/// other mesh (a file, a film) has none.
#[derive(Clone, Debug)]
pub struct ShellColumns {
    layers: usize,
    columns: Vec<Vec<usize>>,
}

impl ShellColumns {
    /// The columns of `mesh` if it is a cube-sphere whose layers lie evenly
    /// on straight columns in the reference (the generator's drops, the
    /// ellipsoid too: an affine map keeps them); None otherwise.
    pub fn of(mesh: &fem::HexMesh) -> Option<Self> {
        let (nodes, elements) = (mesh.nodes.len(), mesh.elements.len());
        let (n, m) = (1..=256usize).find_map(|n| {
            let m = nodes.checked_sub((n + 1).pow(3))? / (6 * n * n + 2);
            (m > 0 && fem::generators::cube_sphere_counts(n, m) == (nodes, elements)).then_some((n, m))
        })?;
        let columns = fem::generators::cube_sphere_columns(n, m);
        let xr = &mesh.nodes;
        let straight = columns.iter().all(|col| {
            let (a, b) = (xr[col[0]], xr[col[m]]);
            let length = (b - a).norm();
            length > 0.0
                && col
                    .iter()
                    .enumerate()
                    .all(|(l, &id)| (xr[id] - (a + (b - a) * (l as f64 / m as f64))).norm() <= 1e-9 * length)
        });
        straight.then_some(Self { layers: m, columns })
    }

    /// `y` with each column's inner nodes laid evenly on the straight segment
    /// between its ends (as the generator lays them), m.
    pub fn laid(&self, y: &[Vec3]) -> Vec<Vec3> {
        let m = self.layers;
        let mut z = y.to_vec();
        for col in &self.columns {
            let (c, t) = (y[col[0]], y[col[m]]);
            for l in 1..m {
                z[col[l]] = c + (t - c) * (l as f64 / m as f64);
            }
        }
        z
    }
}

/// Which of a rezone's offers to take, given the smallest scaled Jacobian
/// before it, the liquid's stable step before it (s) and each offer's
/// (smallest scaled Jacobian, stable step): of the offers that raise the
/// quality and keep at least [`REZONE_STEP_SHARE`] of the step (any step
/// where the mesh was below [`LAID_MIN_QUALITY`]), the fairest, the
/// earliest on a tie; None if none does.
pub fn choose_rezone_offer(quality_before: f64, step_before_s: f64, offers: &[(f64, f64)]) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (k, &(q, step)) in offers.iter().enumerate() {
        let keeps_step = quality_before < LAID_MIN_QUALITY || step >= REZONE_STEP_SHARE * step_before_s;
        if q > quality_before && keeps_step && best.is_none_or(|b| q > b.1) {
            best = Some((k, q));
        }
    }
    best.map(|b| b.0)
}

/// What a rezone did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RezoneReport {
    /// Whether the new mesh was taken (it must raise the smallest scaled
    /// Jacobian and invert nothing).
    pub accepted: bool,
    /// Smallest scaled Jacobian before.
    pub quality_before: f64,
    /// Smallest scaled Jacobian of the new mesh (taken or not).
    pub quality_after: f64,
    /// Nodes that moved, of which on the surface (sliding on the base).
    pub moved_nodes: usize,
    /// Surface nodes that moved.
    pub moved_surface_nodes: usize,
    /// Largest node shift, m.
    pub largest_shift_m: f64,
    /// Gauss–Seidel sweeps taken.
    pub sweeps: usize,
    /// Change of the kinetic energy, J.
    pub kinetic_energy_change_j: f64,
    /// Change of the stored (volumetric) energy, J.
    pub stored_energy_change_j: f64,
    /// Change of the angular momentum about the origin, |ΔL|, kg m²/s.
    pub angular_momentum_change: f64,
    /// Change of the total mass, kg (rounding).
    pub mass_change_kg: f64,
    /// For a relay of the contact line (`crate::relay`): the side rows the
    /// base was to hold; 0 for a rezone.
    pub relay_rows: usize,
}

/// How a node may move in a rezone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Motion {
    /// Where it is: the contact line and partly wetted faces.
    Held,
    /// Anywhere: an interior node.
    Free,
    /// In the plane through its position with this unit normal: the wetted base.
    Slide(Vec3),
    /// Along the free surface (its old faces), unit normal at the node: dry.
    Surface(Vec3),
}

impl LiquidSolver {
    /// Rezones the mesh with the default smoothing (the harmonic extension
    /// of the displacement, module docs) and reports what it did. A refused
    /// rezone leaves the state as it was.
    pub fn rezone(&mut self) -> RezoneReport {
        self.rezone_with(RezoneSmoothing::Displacement)
    }

    /// [`Self::rezone`] with the nodes placed by `smoothing` (module docs).
    pub fn rezone_with(&mut self, smoothing: RezoneSmoothing) -> RezoneReport {
        let (quality_before, motion) = match self.rezone_start() {
            Ok(start) => start,
            Err(refused) => return refused,
        };
        let (new_x, sweeps) = self.smoothed_positions(&motion, smoothing);
        self.take_positions(new_x, &motion, quality_before, sweeps, |after| after > quality_before)
    }

    /// [`Self::rezone_with`], offering besides the smoothed mesh the same
    /// mesh with its shell's columns laid evenly (where that mesh is above
    /// [`LAID_MIN_QUALITY`] and gives a longer step than the smoothed one; a
    /// drop without [`ShellColumns`] is rezoned as by `rezone_with`). Of
    /// the offers that raise the smallest scaled Jacobian and keep at least
    /// [`REZONE_STEP_SHARE`] of the liquid's stable step (any step below
    /// [`LAID_MIN_QUALITY`]), the fairer is taken, the laid one on a tie.
    /// Smoothing alone thins the layers under a spreading base: its fairer
    /// angles cost a shorter step.
    pub fn rezone_laid(&mut self, smoothing: RezoneSmoothing) -> RezoneReport {
        let Some(columns) = ShellColumns::of(&self.model.mesh) else {
            return self.rezone_with(smoothing);
        };
        let (quality_before, motion) = match self.rezone_start() {
            Ok(start) => start,
            Err(refused) => return refused,
        };
        let (smoothed, sweeps) = self.smoothed_positions(&motion, smoothing);
        let step_now = self.stable_step_at(&self.state.positions_m);
        let mut offers: Vec<Vec<Vec3>> = self.laid_offer(&columns, &smoothed).into_iter().chain([smoothed]).collect();
        let measures: Vec<(f64, f64)> = offers
            .iter()
            .map(|y| (self.min_scaled_jacobian_at(y), self.stable_step_at(y)))
            .collect();
        match choose_rezone_offer(quality_before, step_now, &measures) {
            Some(k) => self.take_positions(offers.swap_remove(k), &motion, quality_before, sweeps, |after| {
                after > quality_before
            }),
            None => RezoneReport {
                quality_before,
                quality_after: quality_before,
                sweeps,
                ..Default::default()
            },
        }
    }

    /// The smallest scaled Jacobian and each node's motion at the start of a
    /// rezone; the refused report where nothing holds the mesh in place (a
    /// drop touching nothing: no rezone is defined).
    fn rezone_start(&self) -> Result<(f64, Vec<Motion>), RezoneReport> {
        let quality_before = self.min_scaled_jacobian();
        let motion = self.rezone_motions();
        if motion.contains(&Motion::Held) {
            Ok((quality_before, motion))
        } else {
            Err(RezoneReport {
                quality_before,
                quality_after: quality_before,
                ..Default::default()
            })
        }
    }

    /// The smoothed positions `smoothed` with the shell's columns laid
    /// evenly, where that mesh is above [`LAID_MIN_QUALITY`] and gives the
    /// liquid a longer stable step than `smoothed`; None otherwise.
    pub(crate) fn laid_offer(&self, columns: &ShellColumns, smoothed: &[Vec3]) -> Option<Vec<Vec3>> {
        let laid = columns.laid(smoothed);
        (self.min_scaled_jacobian_at(&laid) > LAID_MIN_QUALITY && self.stable_step_at(&laid) > self.stable_step_at(smoothed))
            .then_some(laid)
    }

    /// The liquid's stable step at positions `x` with the current masses, s.
    fn stable_step_at(&self, x: &[Vec3]) -> f64 {
        self.model.stable_time_step(x, &self.state.metric).dt_s
    }

    /// Moves the nodes to `new_x` with the state remapped (module docs) if
    /// the new mesh inverts nothing and `accept` takes its smallest scaled
    /// Jacobian; the report either way (`motion` says which nodes are on the
    /// surface). A refused mesh leaves the state as it was.
    pub(crate) fn take_positions(
        &mut self,
        new_x: Vec<Vec3>,
        motion: &[Motion],
        quality_before: f64,
        sweeps: usize,
        accept: impl Fn(f64) -> bool,
    ) -> RezoneReport {
        let quality_after = self.min_scaled_jacobian_at(&new_x);
        let old_x = &self.state.positions_m;
        let moved: Vec<bool> = new_x.iter().zip(old_x).map(|(a, b)| a != b).collect();
        let mut report = RezoneReport {
            quality_before,
            quality_after,
            sweeps,
            moved_nodes: moved.iter().filter(|&&m| m).count(),
            moved_surface_nodes: (0..moved.len()).filter(|&a| moved[a] && !matches!(motion[a], Motion::Free)).count(),
            largest_shift_m: new_x.iter().zip(old_x).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max),
            ..Default::default()
        };
        if !(accept(quality_after) && quality_after > 0.0) || report.moved_nodes == 0 {
            return report;
        }
        let Some((metric, velocities)) = self.remap(&new_x, &moved) else {
            return report;
        };
        let before = (
            self.kinetic_energy_j(),
            self.evaluate_unchecked().stored_energy_j(),
            self.angular_momentum(),
            self.total_mass_kg(),
        );
        self.state.positions_m = new_x;
        self.state.velocities_m_per_s = velocities;
        self.state.metric = Arc::new(metric);
        report.accepted = true;
        report.kinetic_energy_change_j = self.kinetic_energy_j() - before.0;
        report.stored_energy_change_j = self.evaluate_unchecked().stored_energy_j() - before.1;
        report.angular_momentum_change = (self.angular_momentum() - before.2).norm();
        report.mass_change_kg = self.total_mass_kg() - before.3;
        report
    }

    /// The shortest element edge of the reference mesh, m (the sweeps'
    /// tolerance is a fraction of it).
    pub(crate) fn shortest_reference_edge(&self) -> f64 {
        let xr = &self.model.mesh.nodes;
        self.model
            .mesh
            .elements
            .iter()
            .flat_map(|e| hex8::EDGES.map(|[i, j]| (xr[e[i]] - xr[e[j]]).norm()))
            .fold(f64::INFINITY, f64::min)
    }

    /// Which nodes may move, and how (module docs).
    fn rezone_motions(&self) -> Vec<Motion> {
        let x = &self.state.positions_m;
        let faces = &self.model.faces;
        let wetting = &self.loads.wetting;
        let mut motion = vec![Motion::Free; x.len()];
        for f in faces {
            for &a in &f.nodes {
                motion[a] = Motion::Held;
            }
        }
        let normal = |f: usize| {
            let q = faces[f].nodes.map(|n| x[n]);
            (q[2] - q[0]).cross(&(q[3] - q[1])).normalize()
        };
        for (a, m) in motion.iter_mut().enumerate() {
            if *m == Motion::Free {
                continue;
            }
            let own: Vec<usize> = self.model.node_faces.row(a).iter().map(|&s| s as usize / 4).collect();
            let normals: Vec<Vec3> = own.iter().map(|&f| normal(f)).collect();
            let mean = normals.iter().sum::<Vec3>();
            if mean.norm() == 0.0 || mean.norm().is_nan() {
                continue;
            }
            let mean = mean.normalize();
            let flat = normals.iter().all(|n| n.dot(&mean) >= SLIDING_FLATNESS_COS);
            let wetted = own.iter().filter(|&&f| wetting[f].w >= SLIDING_WETTED_FRACTION).count();
            if wetted == own.len() && flat {
                *m = Motion::Slide(mean);
            } else if wetted == 0 {
                *m = Motion::Surface(mean);
            }
        }
        motion
    }

    /// The new positions by `smoothing` and the sweeps taken (module docs):
    /// the reference mesh displaced by the harmonic extension of the held
    /// nodes' displacement, or the current positions smoothed. Surface
    /// nodes average over their surface neighbours (the surface's own
    /// Laplacian), within their tangent plane; those of the free surface
    /// are then put back onto the old surface, and the interior follows.
    fn smoothed_positions(&self, motion: &[Motion], smoothing: RezoneSmoothing) -> (Vec<Vec3>, usize) {
        self.smoothed_positions_from(self.state.positions_m.clone(), motion, smoothing)
    }

    /// [`Self::smoothed_positions`] with the sweeps started from `start`
    /// instead of the current positions (held nodes stay at `start`).
    pub(crate) fn smoothed_positions_from(&self, start: Vec<Vec3>, motion: &[Motion], smoothing: RezoneSmoothing) -> (Vec<Vec3>, usize) {
        let mesh = &self.model.mesh;
        let (xr, x) = (&mesh.nodes, &self.state.positions_m);
        let n = x.len();
        let volume_nb = volume_neighbours(n, &mesh.elements);
        let surface_nb = surface_neighbours(n, &self.model.faces);
        let tolerance = SWEEP_TOLERANCE * self.shortest_reference_edge();
        let offset: Vec<Vec3> = match smoothing {
            RezoneSmoothing::Affine => (0..n)
                .map(|a| match motion[a] {
                    Motion::Free => deformed_offset(a, &volume_nb[a], xr, x),
                    _ => Vec3::zeros(),
                })
                .collect(),
            _ => Vec::new(),
        };
        let sweep = |y: &mut Vec<Vec3>, interior_only: bool| -> usize {
            for k in 1..=MAX_SWEEPS {
                let mut change: f64 = 0.0;
                for a in 0..n {
                    let (nb, plane) = match motion[a] {
                        Motion::Held => continue,
                        Motion::Free => (&volume_nb[a], None),
                        Motion::Slide(nrm) | Motion::Surface(nrm) if !interior_only => (&surface_nb[a], Some(nrm)),
                        _ => continue,
                    };
                    if nb.is_empty() {
                        continue;
                    }
                    let target = match smoothing {
                        RezoneSmoothing::Displacement => {
                            let mean_u = nb.iter().map(|&b| y[b] - xr[b]).sum::<Vec3>() / nb.len() as f64;
                            xr[a] + mean_u
                        }
                        RezoneSmoothing::Positions | RezoneSmoothing::Affine => {
                            let mean = nb.iter().map(|&b| y[b]).sum::<Vec3>() / nb.len() as f64;
                            // The affine offsets; none for smoothing by positions.
                            offset.get(a).map_or(mean, |o| mean + o)
                        }
                    };
                    let new = match plane {
                        Some(nrm) => {
                            let d = target - x[a];
                            x[a] + d - nrm * nrm.dot(&d)
                        }
                        None => target,
                    };
                    change = change.max((new - y[a]).norm());
                    y[a] = new;
                }
                if change <= tolerance {
                    return k;
                }
            }
            MAX_SWEEPS
        };
        let mut y = start;
        let mut sweeps = sweep(&mut y, false);
        if motion.iter().any(|m| matches!(m, Motion::Surface(_))) {
            let surface = OldSurface::new(x, &self.model.faces);
            for a in 0..n {
                if let Motion::Surface(_) = motion[a] {
                    y[a] = surface.closest(y[a]);
                }
            }
            if smoothing != RezoneSmoothing::Displacement {
                self.restore_enclosed_volume(&mut y, motion);
            }
            sweeps += sweep(&mut y, true);
        }
        (y, sweeps)
    }

    /// Moves the free surface's nodes (`Motion::Surface`, away from the
    /// solid: [`VOLUME_FIX_WETTED_FRACTION`]) along their area-weighted
    /// normals, all by one factor, until the surface at `y` encloses the
    /// volume it did before the rezone (three linearised steps; the unit
    /// test `smoothing_by_positions_forgets_the_reference_mesh`: 1.2e-10,
    /// bar 1e-9). Smoothing by positions slides those nodes farther than the
    /// displacement's extension does, and putting them back onto the old
    /// facets cut the curved surface's volume by up to 1.3e-2 at a rezone
    /// of the spreading drop; the mass is held, so the liquid would take it
    /// back by compression.
    pub(crate) fn restore_enclosed_volume(&self, y: &mut [Vec3], motion: &[Motion]) {
        let faces = &self.model.faces;
        let target = fem::surface::enclosed_volume(&self.state.positions_m, faces);
        // Only where the solid is far: near it a shift of the faces' gaps
        // moves their wetted fraction, and so the contact line.
        let mut dry = vec![true; y.len()];
        for (f, w) in faces.iter().zip(&self.loads.wetting) {
            if w.w > VOLUME_FIX_WETTED_FRACTION {
                for &a in &f.nodes {
                    dry[a] = false;
                }
            }
        }
        for _ in 0..3 {
            let mut normal = vec![Vec3::zeros(); y.len()];
            for f in faces {
                let q = f.nodes.map(|a| y[a]);
                let area = (q[2] - q[0]).cross(&(q[3] - q[1])) * 0.5;
                for &a in &f.nodes {
                    normal[a] += area * 0.25;
                }
            }
            let free = |a: usize| matches!(motion[a], Motion::Surface(_)) && dry[a];
            let gain: f64 = (0..y.len()).filter(|&a| free(a)).map(|a| normal[a].norm_squared()).sum();
            if gain <= 0.0 {
                return;
            }
            let s = (target - fem::surface::enclosed_volume(y, faces)) / gain;
            for a in (0..y.len()).filter(|&a| free(a)) {
                y[a] += normal[a] * s;
            }
        }
    }

    /// The element containing `p` at positions `x` and its reference point,
    /// searched from the `seeds` outwards over two rings of neighbours;
    /// where none contains it, the nearest in reference coordinates, with
    /// the point clamped into it.
    fn locate(&self, x: &[Vec3], p: Vec3, seeds: &[usize]) -> (usize, [f64; 3]) {
        let elements = &self.model.mesh.elements;
        // Membership only; the frontiers keep the order of discovery.
        let mut visited: std::collections::HashSet<usize> = seeds.iter().copied().collect();
        let mut frontier = seeds.to_vec();
        let mut best = (f64::INFINITY, seeds[0], [0.0; 3]);
        for _ring in 0..3 {
            for &e in &frontier {
                if let Some(xi) = hex8::reference_coords(&elements[e].map(|n| x[n]), p) {
                    let over = xi.iter().map(|c| c.abs()).fold(0.0, f64::max);
                    if over <= 1.0 + 1e-9 {
                        return (e, xi);
                    }
                    if over < best.0 {
                        best = (over, e, xi);
                    }
                }
            }
            let mut next = Vec::new();
            for &e in &frontier {
                for &a in &elements[e] {
                    for &slot in self.model.node_elements.row(a) {
                        let k = slot as usize / 8;
                        if visited.insert(k) {
                            next.push(k);
                        }
                    }
                }
            }
            frontier = next;
        }
        (best.1, best.2.map(|c| c.clamp(-1.0, 1.0)))
    }

    /// The mass metric and velocities on the new positions (module docs);
    /// `None` if a moved element would be inverted at a Gauss point.
    fn remap(&self, new_x: &[Vec3], moved: &[bool]) -> Option<(MassMetric, Vec<Vec3>)> {
        let elements = &self.model.mesh.elements;
        let (old_x, old_v) = (&self.state.positions_m, &self.state.velocities_m_per_s);
        let old = &*self.state.metric;
        let rho0 = self.model.config.material.density_kg_per_m3;
        let moved_elements: Vec<usize> = (0..elements.len()).filter(|&e| elements[e].iter().any(|&a| moved[a])).collect();
        let j_bar = |k: usize| element::volume_and_gradient(&elements[k].map(|n| old_x[n])).0 / old.ref_volume[k];
        let mut ref_volume = old.ref_volume.clone();
        let mut element_mass = old.element_mass.clone();
        let (mut old_total, mut new_total) = (0.0, 0.0);
        let mut new_volume = Vec::with_capacity(moved_elements.len());
        for &e in &moved_elements {
            let xe = elements[e].map(|n| new_x[n]);
            let v = element::volume_and_gradient(&xe).0;
            let centre = xe.iter().sum::<Vec3>() / 8.0;
            let (k, _) = self.locate(old_x, centre, &[e]);
            ref_volume[e] = v / j_bar(k);
            old_total += old.ref_volume[e];
            new_total += ref_volume[e];
            new_volume.push(v);
        }
        let scale = old_total / new_total;
        for (&e, &v) in moved_elements.iter().zip(&new_volume) {
            ref_volume[e] *= scale;
            let xe = elements[e].map(|n| new_x[n]);
            element_mass[e] = fem::mass::element_lumped_mass(&xe, rho0 * ref_volume[e] / v).ok()?;
        }
        let metric = MassMetric::assemble(elements, ref_volume, element_mass, new_x.len());
        let mut v = old_v.clone();
        for a in (0..new_x.len()).filter(|&a| moved[a]) {
            let seeds: Vec<usize> = self.model.node_elements.row(a).iter().map(|&s| s as usize / 8).collect();
            let (k, xi) = self.locate(old_x, new_x[a], &seeds);
            let n = hex8::shape(xi);
            v[a] = (0..8).map(|b| old_v[elements[k][b]] * n[b]).sum();
        }
        let mut affected = vec![false; new_x.len()];
        for &e in &moved_elements {
            for &a in &elements[e] {
                affected[a] = true;
            }
        }
        let momentum = |m: &[f64], v: &[Vec3]| m.iter().zip(v).map(|(m, v)| v * *m).sum::<Vec3>();
        let affected_mass: f64 = (0..new_x.len()).filter(|&a| affected[a]).map(|a| metric.mass[a]).sum();
        let shift = (momentum(&old.mass, old_v) - momentum(&metric.mass, &v)) / affected_mass;
        for a in (0..new_x.len()).filter(|&a| affected[a]) {
            v[a] += shift;
        }
        Some((metric, v))
    }
}

/// Each node's neighbours along the element edges (sorted), of `n` nodes.
pub(crate) fn volume_neighbours(n: usize, elements: &[[usize; 8]]) -> Vec<Vec<usize>> {
    let mut nb: Vec<Vec<usize>> = vec![Vec::new(); n];
    for e in elements {
        for [i, j] in hex8::EDGES {
            nb[e[i]].push(e[j]);
            nb[e[j]].push(e[i]);
        }
    }
    for row in &mut nb {
        row.sort_unstable();
        row.dedup();
    }
    nb
}

/// Each node's neighbours along the edges of the surface `faces` (sorted;
/// none for a node inside the body), of `n` nodes.
pub(crate) fn surface_neighbours(n: usize, faces: &[fem::Quad]) -> Vec<Vec<usize>> {
    let mut nb: Vec<Vec<usize>> = vec![Vec::new(); n];
    for f in faces {
        for i in 0..4 {
            let (a, b) = (f.nodes[i], f.nodes[(i + 1) % 4]);
            nb[a].push(b);
            nb[b].push(a);
        }
    }
    for row in &mut nb {
        row.sort_unstable();
        row.dedup();
    }
    nb
}

/// The surface before a rezone, as four triangles per face (two corners
/// and the face's centre), for putting moved surface nodes back onto it.
///
/// A query returns the closest point over all triangles, the first
/// triangle in order among equally close ones. The triangles are binned by
/// their first corner (the face centre) on a grid, and the search visits
/// the cells in growing shells about the point, leaving out any triangle
/// that lies farther than the best so far by its centre's distance less its
/// reach: the answer is the full scan's to the bit, at a few dozen
/// triangles a query (on mesh 2 the relay's sliding free surface had spent
/// 45 s per relay scanning every triangle).
pub(crate) struct OldSurface {
    triangles: Vec<[Vec3; 3]>,
    /// Each triangle's largest distance from its first corner to the
    /// others, m.
    reach: Vec<f64>,
    /// The largest of `reach`, m.
    max_reach: f64,
    grid: CentreGrid,
}

impl OldSurface {
    pub(crate) fn new(x: &[Vec3], faces: &[fem::Quad]) -> Self {
        let mut triangles = Vec::with_capacity(4 * faces.len());
        for f in faces {
            let q = f.nodes.map(|n| x[n]);
            let c = q.iter().sum::<Vec3>() / 4.0;
            for i in 0..4 {
                triangles.push([c, q[i], q[(i + 1) % 4]]);
            }
        }
        let reach: Vec<f64> = triangles.iter().map(|t| (t[1] - t[0]).norm().max((t[2] - t[0]).norm())).collect();
        let max_reach = reach.iter().copied().fold(0.0, f64::max);
        // Cells of twice the median reach: a few triangles each.
        let mut sorted = reach.clone();
        sorted.sort_unstable_by(f64::total_cmp);
        let cell = 2.0 * sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
        let centres: Vec<Vec3> = triangles.iter().map(|t| t[0]).collect();
        let grid = CentreGrid::new(&centres, cell);
        Self {
            triangles,
            reach,
            max_reach,
            grid,
        }
    }

    /// The closest point of the surface to `p`.
    pub(crate) fn closest(&self, p: Vec3) -> Vec3 {
        self.closest_with_normal(p).0
    }

    /// [`Self::closest`] and the unit normal of the triangle it lies on
    /// (`p` and a zero normal for an empty surface or a point that is not
    /// finite).
    pub(crate) fn closest_with_normal(&self, p: Vec3) -> (Vec3, Vec3) {
        if !p.iter().all(|c| c.is_finite()) {
            return (p, Vec3::zeros());
        }
        // (squared distance, triangle, closest point)
        let mut best: (f64, usize, Vec3) = (f64::INFINITY, usize::MAX, p);
        let start = self.grid.cell_of(p);
        let outside = self.grid.outside(p);
        for r in 0..=self.grid.largest_shell() {
            for cell in self.grid.shell(start, r) {
                for &t in &self.grid.bins[cell] {
                    let tri = &self.triangles[t];
                    // No point of the triangle is nearer than this; a
                    // triangle strictly farther than the best cannot be it.
                    let lower = (tri[0] - p).norm() - self.reach[t];
                    if lower > 0.0 && lower * lower > best.0 * (1.0 + 1e-9) {
                        continue;
                    }
                    let q = closest_on_triangle(p, tri);
                    let d = (q - p).norm_squared();
                    if d < best.0 || (d == best.0 && t < best.1) {
                        best = (d, t, q);
                    }
                }
            }
            // Centres in shell r + 1 and beyond lie at least r cells away.
            let beyond = r as f64 * self.grid.cell - outside - self.max_reach;
            if beyond > 0.0 && beyond * beyond > best.0 * (1.0 + 1e-9) {
                break;
            }
        }
        if best.1 == usize::MAX {
            return (p, Vec3::zeros());
        }
        let t = &self.triangles[best.1];
        let normal = (t[1] - t[0]).cross(&(t[2] - t[0])).try_normalize(0.0).unwrap_or_default();
        (best.2, normal)
    }
}

/// Most cells along a side of [`CentreGrid`].
const GRID_CELLS_PER_AXIS: f64 = 64.0;

/// Points binned on a grid of cubes of side `cell` (m) from the points'
/// lower corner, searched in shells of cells about a query.
struct CentreGrid {
    origin: Vec3,
    cell: f64,
    /// Cells along each axis.
    dims: [i64; 3],
    /// The points of each cell (x fastest), in index order.
    bins: Vec<Vec<usize>>,
}

impl CentreGrid {
    fn new(points: &[Vec3], cell: f64) -> Self {
        let lo = points.iter().fold(Vec3::repeat(f64::INFINITY), |m, p| m.inf(p));
        let hi = points.iter().fold(Vec3::repeat(f64::NEG_INFINITY), |m, p| m.sup(p));
        // At most GRID_CELLS_PER_AXIS cells along the longest side (any
        // side gives the same answers), and cells at all for a point-like set.
        let extent = (hi - lo).amax();
        let cell = if extent.is_finite() {
            cell.max(extent / GRID_CELLS_PER_AXIS)
        } else {
            cell
        };
        let cell = if cell > 0.0 && cell.is_finite() { cell } else { 1.0 };
        let dims = if points.is_empty() {
            [1; 3]
        } else {
            [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cell).floor() as i64 + 1).max(1))
        };
        let mut grid = Self {
            origin: if points.is_empty() { Vec3::zeros() } else { lo },
            cell,
            dims,
            bins: vec![Vec::new(); (dims[0] * dims[1] * dims[2]) as usize],
        };
        for (i, p) in points.iter().enumerate() {
            let b = grid.index(grid.cell_of(*p));
            grid.bins[b].push(i);
        }
        grid
    }

    /// The cell holding `p`, clamped into the grid.
    fn cell_of(&self, p: Vec3) -> [i64; 3] {
        [0, 1, 2].map(|k| (((p[k] - self.origin[k]) / self.cell).floor() as i64).clamp(0, self.dims[k] - 1))
    }

    fn index(&self, c: [i64; 3]) -> usize {
        ((c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]) as usize
    }

    /// How far `p` lies outside the grid's box along its worst axis, m (the
    /// clamped cell hides it).
    fn outside(&self, p: Vec3) -> f64 {
        (0..3)
            .map(|k| {
                let (lo, hi) = (self.origin[k], self.origin[k] + self.dims[k] as f64 * self.cell);
                (lo - p[k]).max(p[k] - hi).max(0.0)
            })
            .fold(0.0, f64::max)
    }

    /// The shell that holds every cell from any start.
    fn largest_shell(&self) -> i64 {
        *self.dims.iter().max().expect("three axes")
    }

    /// The bins at Chebyshev distance `r` from cell `c`, inside the grid.
    fn shell(&self, c: [i64; 3], r: i64) -> impl Iterator<Item = usize> + '_ {
        let range = move |k: usize| (c[k] - r).max(0)..=(c[k] + r).min(self.dims[k] - 1);
        range(2).flat_map(move |z| {
            range(1).flat_map(move |y| {
                range(0)
                    .filter(move |&x| (x - c[0]).abs().max((y - c[1]).abs()).max((z - c[2]).abs()) == r)
                    .map(move |x| self.index([x, y, z]))
            })
        })
    }
}

/// The reference offset of node `a` from the mean of its neighbours `nb`,
/// `X_a - mean_b X_b`, mapped by the least-squares deformation gradient of
/// its edges from the reference `xr` to the current `x`: `F = (Σ_b dx_b
/// dX_b^T) (Σ_b dX_b dX_b^T)^-1` over `dX_b = X_b - X_a`, `dx_b = x_b - x_a`
/// (exact for an affine deformation). Zero where the edges do not span
/// space.
fn deformed_offset(a: usize, nb: &[usize], xr: &[Vec3], x: &[Vec3]) -> Vec3 {
    if nb.is_empty() {
        return Vec3::zeros();
    }
    let (mut drdr, mut dxdr) = (nalgebra::Matrix3::zeros(), nalgebra::Matrix3::zeros());
    let mut mean = Vec3::zeros();
    for &b in nb {
        let (dr, dx) = (xr[b] - xr[a], x[b] - x[a]);
        dxdr += dx * dr.transpose();
        drdr += dr * dr.transpose();
        mean += xr[b];
    }
    match drdr.try_inverse() {
        Some(inv) => dxdr * inv * (xr[a] - mean / nb.len() as f64),
        None => Vec3::zeros(),
    }
}

/// The point of triangle `t` closest to `p` (Ericson, *Real-Time Collision
/// Detection*, 5.1.5: the Voronoi regions of the corners, edges and face).
fn closest_on_triangle(p: Vec3, t: &[Vec3; 3]) -> Vec3 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LiquidConfig;
    use fem::generators::cube_sphere;

    /// The offers as the equilibrium drop met them (`scenes/equilibrium-50.toml`,
    /// laid then smoothed; quality, step in fs): the fairer where both keep
    /// the step, the laid where smoothing would cut it to a quarter, none
    /// where the one that keeps the step is less fair than the mesh; below
    /// the tangling warning the step does not count.
    #[test]
    fn a_rezone_takes_the_fairest_offer_that_keeps_the_step() {
        let fs = 1e-15;
        assert_eq!(
            choose_rezone_offer(0.43, 11.93 * fs, &[(0.435, 13.35 * fs), (0.484, 9.92 * fs)]),
            Some(1)
        );
        assert_eq!(
            choose_rezone_offer(0.43, 8.36 * fs, &[(0.436, 10.27 * fs), (0.491, 2.08 * fs)]),
            Some(0)
        );
        assert_eq!(
            choose_rezone_offer(0.279, 7.87 * fs, &[(0.271, 7.38 * fs), (0.299, 1.79 * fs)]),
            None
        );
        assert_eq!(
            choose_rezone_offer(0.15, 7.87 * fs, &[(0.171, 7.38 * fs), (0.299, 1.79 * fs)]),
            Some(1)
        );
        assert_eq!(choose_rezone_offer(0.3, 5.0 * fs, &[(0.4, 5.0 * fs), (0.4, 5.0 * fs)]), Some(0));
        assert_eq!(choose_rezone_offer(0.3, 5.0 * fs, &[]), None);
    }

    /// The shell's columns are found on the generator's drops (the sphere
    /// and the ellipsoid) and nowhere else, and laying a drop's own
    /// reference positions leaves them where they are.
    #[test]
    fn the_shell_columns_are_the_generators() {
        for mesh in [cube_sphere(5e-9, 6, 3), fem::generators::ellipsoid([6e-9, 5e-9, 4e-9], 10, 5)] {
            let columns = ShellColumns::of(&mesh).expect("a cube-sphere's columns");
            let laid = columns.laid(&mesh.nodes);
            let worst = laid.iter().zip(&mesh.nodes).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
            assert!(worst < 1e-12 * 5e-9, "laid {worst:e} m from the reference");
        }
        let film = fem::generators::disc_film(5e-9, 2e-9, 4, 2, 2);
        assert!(ShellColumns::of(&film).is_none(), "a film has no shell");
        let mut bent = cube_sphere(5e-9, 6, 3);
        let outer = bent.nodes.len() - 1;
        bent.nodes[outer - 100] *= 1.01;
        assert!(ShellColumns::of(&bent).is_none(), "a column off its straight line");
    }

    /// With its surface held, an affinely deformed drop (flattened, stretched
    /// and sheared as a spreading drop is) keeps its interior under
    /// `Affine`; `Positions` contracts the inner cube's corners, the
    /// cube-sphere's irregular nodes, which is where the spreading drop's
    /// thinnest cells came from (README *Rezoning the liquid mesh*).
    #[test]
    fn affine_smoothing_keeps_an_affinely_deformed_interior() {
        let r = 5e-9;
        let (n, m) = (6, 3);
        let mut s = LiquidSolver::new(cube_sphere(r, n, m), LiquidConfig::water()).unwrap();
        let f = nalgebra::Matrix3::new(1.5, 0.0, 0.3, 0.0, 1.5, 0.0, 0.0, 0.0, 0.45);
        let deformed: Vec<Vec3> = s.model.mesh.nodes.iter().map(|x| f * x).collect();
        s.state.positions_m = deformed.clone();
        let mut motion = vec![Motion::Free; deformed.len()];
        for q in &s.model.faces {
            for &a in &q.nodes {
                motion[a] = Motion::Held;
            }
        }
        let shortest = s
            .model
            .mesh
            .elements
            .iter()
            .flat_map(|e| hex8::EDGES.map(|[i, j]| (deformed[e[i]] - deformed[e[j]]).norm()))
            .fold(f64::INFINITY, f64::min);
        let apart = |y: &[Vec3]| y.iter().zip(&deformed).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
        let (affine, _) = s.smoothed_positions(&motion, RezoneSmoothing::Affine);
        let (positions, _) = s.smoothed_positions(&motion, RezoneSmoothing::Positions);
        let (by_affine, by_positions) = (apart(&affine) / shortest, apart(&positions) / shortest);
        // Measured: 1.3e-14 and 3.0 of the shortest deformed edge.
        eprintln!("largest shift / shortest deformed edge: affine {by_affine:e}, positions {by_positions:e}");
        assert!(by_affine < 1e-10, "affine smoothing moved an affine mesh by {by_affine:e}");
        assert!(by_positions > 1.0, "positions smoothing moved it by only {by_positions:e}");
    }

    /// The grid's answer is the scan over every triangle's, to the bit:
    /// points on, inside, near and far outside a sheared drop's surface
    /// (a flattened cube-sphere, faces of unequal size).
    #[test]
    fn the_binned_surface_answers_as_the_full_scan() {
        let mesh = cube_sphere(5e-9, 6, 3);
        let x: Vec<Vec3> = mesh
            .nodes
            .iter()
            .map(|p| Vec3::new(p.x * 1.6 + 0.3 * p.z, p.y * 1.2, p.z * 0.5))
            .collect();
        let faces = mesh.boundary_quads();
        let s = OldSurface::new(&x, &faces);
        // The scan over every triangle: the first of the closest.
        let scan = |p: Vec3| {
            let mut best = (f64::INFINITY, p, Vec3::zeros());
            for t in &s.triangles {
                let q = closest_on_triangle(p, t);
                let d = (q - p).norm_squared();
                if d < best.0 {
                    best = (d, q, (t[1] - t[0]).cross(&(t[2] - t[0])).try_normalize(0.0).unwrap_or_default());
                }
            }
            (best.1, best.2)
        };
        // A fixed pseudo-random sequence (an LCG) of points about the drop.
        let mut state: u64 = 0x2545_f491_4f6c_dd1d;
        let mut unit = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut points: Vec<Vec3> = x.iter().step_by(7).copied().collect();
        for scale in [0.3e-9, 3e-9, 12e-9, 60e-9] {
            for _ in 0..200 {
                points.push(Vec3::new(unit(), unit(), unit()) * scale);
            }
        }
        for p in points {
            let (a, b) = (s.closest_with_normal(p), scan(p));
            assert!(a.0 == b.0 && a.1 == b.1, "{p:?}: grid {a:?}, scan {b:?}");
        }
    }
}
