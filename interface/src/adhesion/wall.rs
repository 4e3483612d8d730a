//! The LJ wall's linear model over a coupling step.
//!
//! A partitioned step holds the partner where it was at the step's start,
//! and the costly adhesion integral over it is taken once, there. Between
//! integrals a body's adhesion force at node a is modelled as the force at
//! the start plus the plate law's normal stiffness at the node's gap,
//!
//!   F_a(x) = F_a(x0) − k_a e_a (e_a · (x_a − x0_a)),
//!   k_a = −|A_a · e_a| dp_c/dg(max(g_a, a_c / 2)),
//!
//! e_a the unit gap direction (away from the partner), A_a = ∫ N_a n da the
//! node's area vector and a_c the truncated law's equilibrium gap (the floor
//! keeps the stiffness of a node pushed deep into the wall bounded). The
//! model is the gradient of a quadratic energy about x0, so a leapfrog step
//! with it conserves energy as it does without.
//!
//! Both solvers use it. The liquid resolves the stiff wall (a surface node
//! vibrates against it with a period of about 0.15 ps on mesh 1) with cheap
//! bulk substeps inside the coupling step. The elastic substrate applies it
//! within its step: holding the liquid's tractions fixed while its own
//! surface moves under them lets the gap stiffness (8.5e19 Pa/m across a
//! wetted base) act a step late on it, which feeds energy into the copper's
//! surface at every step; on the spreading scene with an affine rezone
//! (steps of 82 fs) the copper's top rippled up by e every 13 ps until the
//! guard stopped the run (README, *The longer steps met a coupling
//! instability*).

use super::{
    equilibrium_gap_truncated, plate_gap_curvature_truncated, plate_gap_stiffness_truncated, LjParams, PreparedPartner, TargetLoads,
};
use fem::surface::FaceNodes;
use fem::{SurfaceQuadrature, Vec3};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// One node's spring of a [`LinearWall`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSpring {
    /// The node (the body's own numbering).
    pub node: usize,
    /// Unit gap direction, away from the partner.
    pub direction: Vec3,
    /// Normal stiffness k = −|A · e| dp_c/dg, N/m (negative in the law's
    /// softening tail).
    pub stiffness: f64,
    /// The node's position at the step's start, m.
    pub x0: Vec3,
}

/// The wall's linear model for a body's nodes against one or more partners
/// (module docs). A node near several partners has one spring per partner,
/// in the order they were added.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinearWall {
    springs: Vec<WallSpring>,
}

impl LinearWall {
    /// No springs.
    pub fn none() -> Self {
        Self::default()
    }

    /// Adds a spring for each of `nodes` within the cutoff of `partner`
    /// (with a non-zero stiffness), at positions `x` (m) with area vectors
    /// `area` (m², indexed like `x`).
    pub fn add_partner(&mut self, partner: &PreparedPartner, x: &[Vec3], area: &[Vec3], nodes: &[usize]) {
        let law = *partner.law();
        let floor = 0.5 * equilibrium_gap_truncated(&law);
        self.springs.extend(nodes.iter().filter_map(|&n| {
            let (g, e) = partner.gap(x[n])?;
            let k = -area[n].dot(&e).abs() * plate_gap_stiffness_truncated(&law, g.max(floor));
            (k != 0.0).then_some(WallSpring {
                node: n,
                direction: e,
                stiffness: k,
                x0: x[n],
            })
        }));
    }

    /// The springs, in the order they were added.
    pub fn springs(&self) -> &[WallSpring] {
        &self.springs
    }

    /// The spring force k e (e · (x − x0)) of each spring at positions `x`,
    /// N, into `out` (one entry per spring; the model's force is the start
    /// force minus it).
    pub fn spring_forces_into(&self, x: &[Vec3], out: &mut [Vec3]) {
        for (w, f) in self.springs.iter().zip(out) {
            *f = w.direction * (w.stiffness * w.direction.dot(&(x[w.node] - w.x0)));
        }
    }

    /// Subtracts the spring forces at positions `x` from the nodal forces
    /// `f` (N, indexed like `x`), in spring order.
    pub fn subtract_spring_forces(&self, x: &[Vec3], f: &mut [Vec3]) {
        for w in &self.springs {
            f[w.node] -= w.direction * (w.stiffness * w.direction.dot(&(x[w.node] - w.x0)));
        }
    }

    /// The explicit step the springs allow, 2 sqrt(m / k) over the nodes
    /// with the sum of their positive stiffnesses (a bound on the largest
    /// eigenvalue of the summed rank-one stiffnesses), with `mass` the
    /// nodes' lumped masses (kg); infinite without a stiff spring.
    pub fn stable_dt_s(&self, mass: &[f64]) -> f64 {
        let mut k = BTreeMap::<usize, f64>::new();
        for w in self.springs.iter().filter(|w| w.stiffness > 0.0) {
            *k.entry(w.node).or_default() += w.stiffness;
        }
        k.iter().map(|(&n, &k)| 2.0 * (mass[n] / k).sqrt()).fold(f64::INFINITY, f64::min)
    }
}

/// A body's adhesion integral held over several coupling steps
/// (`adhesion.refresh_gap_fraction`).
///
/// Once a drop spreads slowly, its surface and the partner's move by a
/// fraction of a picometre per coupling step, while the integral over the
/// partner costs most of the step. So the target rule of the last integral
/// and its energy densities u_q are kept, each moved by the plate law's
/// Taylor expansion to second order at its point's gap for the change of
/// that gap since then (the gap to the partner as it is now, so the
/// partner's own motion is in it too), with Δg_q = g_q − g_q(ref),
///
///   u_q = u_q(ref) + p_c'(g_q(ref)) Δg_q + p_c''(g_q(ref)) Δg_q² / 2,
///   t_q = −u_q n_q,
///
/// at the rule's points on the body as it is now (p_c' and p_c'' the
/// plate law's gap stiffness and curvature; against a flat partner u is
/// the plate law's p_c of the gap, so this is its expansion). The
/// curvature term matters: near the equilibrium gap the stiffness changes
/// by a twentieth over a picometre, so the first-order model misses 4.3 %
/// of a 1 pm change over a copper patch, the second-order one 8.5e-4 (the
/// tests below). The loads are held until a point of the rule or a
/// watched partner node (one the partner's own adhesion reached, or a
/// corner of a face with such a node) has moved farther than the given
/// distance, or until the sum of its force and the force the partner
/// reports applying has drifted from that sum at the integral by
/// [`HOLD_BALANCE_DRIFT`] of the integral's Σ|t| da
/// ([`HeldAdhesion::balanced`]): then the integral is taken again.
///
/// Against a meshed partner the gap is not searched for again: each point
/// keeps the partner's closest point at the integral (its face's corners
/// and weights, [`ClosestPoint`](super::ClosestPoint)) and the gap's direction e_q there, and
/// its gap follows both bodies' moves to first order,
///
///   g_q = g_q(ref) + e_q · (Δx_q − Σ_a w_a Δy_a),
///
/// Δx_q the point's move and Δy_a the partner corners' moves since the
/// integral (the gradient of the distance to the closest point: exact
/// while the partner's face only translates, otherwise off by the order of
/// the move squared over the gap).
/// So a held step costs a few operations per point, not a closest-point
/// search (on the relayed spreading run a third of the wall time late in
/// the run), and the gap does not jump where the nearest partner face, or
/// the side of it a point is on, changes between steps near a contact line.
/// Against a rigid partner the gap is its closed form, taken again.
///
/// Some points are not expanded but take their energy density afresh
/// from the partner at each held step (one point's integral,
/// [`PreparedPartner::energy_density`]): those whose gap at the integral
/// was below half the equilibrium gap (a negative signed gap included),
/// where the plate law's derivative is a thousand times its value at
/// contact and no longer describes the density; those whose gap has
/// since changed by more than the distance (a partner node that is not
/// watched moved that far); and those that went beyond the cutoff. A
/// point beyond the cutoff at the integral keeps no adhesion while held:
/// with both bodies moved by less than the distance it lies at most that
/// far within the cutoff, where the truncated law's density vanishes.
#[derive(Clone, Debug, PartialEq)]
pub struct HeldAdhesion {
    rule: SurfaceQuadrature,
    /// The rule's points at the integral, m.
    points: Vec<Vec3>,
    /// The energy density at each point then, J/m³, and its first and
    /// second derivatives in the point's gap, J/m⁴ and J/m⁵ (0 where the
    /// point had no gap, NaN where it is taken afresh at each held step: a
    /// gap below half the equilibrium gap).
    u: Vec<f64>,
    du_dg: Vec<f64>,
    d2u_dg2: Vec<f64>,
    /// Each point's gap then, m (NaN: beyond the cutoff), and how it is
    /// followed while held.
    gaps: Vec<f64>,
    anchors: Vec<GapAnchor>,
    /// The partner's interface node positions at the integral, m, and the
    /// nodes watched ([`watched_nodes`]).
    partner: Vec<Vec3>,
    partner_watched: Vec<usize>,
    /// The two bodies' adhesion forces summed at the integral, N (the
    /// partner's as it reported it), and the integral's Σ|t| da, N: what
    /// [`Self::balanced`] measures the drift against.
    balance: Vec3,
    scale: f64,
}

/// How far the sum of the two bodies' adhesion forces may drift from its
/// value at the integral while the integral is held, relative to the
/// integral's Σ|t| da ([`HeldAdhesion::balanced`]). With the integral every
/// step the forces balance to about 5e-3 of the larger side's Σ|t| da on
/// the spreading runs, and the wetting work asks for 1e-2; the copper's
/// Σ|t| da is about half the liquid's there, so a drift within this adds
/// at most about 2.5e-3 to that balance. On the relayed spreading run to
/// 300 ps it takes 11 % more integrals on the copper than the distance
/// alone and keeps the balance after the rezone at 291 ps at 2.4e-3, as
/// with the integral every step, where the distance alone let it reach
/// 9.4e-3 (README, *Holding the adhesion integral*).
pub const HOLD_BALANCE_DRIFT: f64 = 5e-3;

/// How a held point's gap is followed ([`HeldAdhesion`]).
#[derive(Clone, Copy, Debug, PartialEq)]
enum GapAnchor {
    /// Beyond the cutoff of a meshed partner at the integral: no adhesion
    /// while held.
    Beyond,
    /// The meshed partner's closest point at the integral: the corners of
    /// its face, its weights on them (sum 1) and the gap's unit direction.
    Closest {
        corners: [u32; 4],
        weights: [f64; 4],
        direction: Vec3,
    },
    /// Queried again at each held step: a rigid partner's closed form.
    Queried,
}

impl HeldAdhesion {
    /// Holds the integral `loads` just taken against `partner`, whose
    /// interface nodes are at `partner_x` (m), its faces `partner_faces`
    /// (those `partner` was prepared with; empty for a rigid partner), with
    /// reported tractions `partner_t` (Pa) and the adhesion force it
    /// reported applying, `partner_force` (N).
    pub fn new(
        loads: &TargetLoads,
        partner: &PreparedPartner,
        (partner_x, partner_faces): (&[Vec3], &[[u32; 4]]),
        partner_t: &[Vec3],
        partner_force: Vec3,
    ) -> Self {
        let law = *partner.law();
        let floor = 0.5 * equilibrium_gap_truncated(&law);
        let (gaps, anchors): (Vec<f64>, Vec<GapAnchor>) = loads
            .points
            .par_iter()
            .map(|q| match partner {
                PreparedPartner::Mesh(mesh) => match mesh.closest(q.x) {
                    Some(c) => match partner_faces.get(c.face) {
                        Some(&corners) => (
                            c.gap_m,
                            GapAnchor::Closest {
                                corners,
                                weights: c.weights,
                                direction: c.direction,
                            },
                        ),
                        None => (c.gap_m, GapAnchor::Queried),
                    },
                    None => (f64::NAN, GapAnchor::Beyond),
                },
                _ => (partner.gap(q.x).map_or(f64::NAN, |(g, _)| g), GapAnchor::Queried),
            })
            .unzip();
        // NaN: the point takes its density afresh at each held step.
        let derivative = |d: fn(&LjParams, f64) -> f64| -> Vec<f64> {
            gaps.iter()
                .map(|&g| match g {
                    g if g >= floor => d(&law, g),
                    g if g.is_nan() => 0.0,
                    _ => f64::NAN,
                })
                .collect()
        };
        let (du_dg, d2u_dg2) = (derivative(plate_gap_stiffness_truncated), derivative(plate_gap_curvature_truncated));
        HeldAdhesion {
            rule: loads.rule.clone(),
            points: loads.points.iter().map(|q| q.x).collect(),
            u: loads.tractions.iter().zip(&loads.points).map(|(t, q)| -t.dot(&q.n)).collect(),
            du_dg,
            d2u_dg2,
            gaps,
            anchors,
            partner: partner_x.to_vec(),
            partner_watched: watched_nodes(partner_faces, partner_t),
            balance: loads.force() + partner_force,
            scale: loads.force_abs_n(),
        }
    }

    /// Whether the held loads `held` still balance the partner's reported
    /// adhesion force `partner_force` (N) as the integral did: the sum of
    /// the two forces has moved by at most [`HOLD_BALANCE_DRIFT`] of the
    /// integral's Σ|t| da since then. The gap expansion is the plate law's;
    /// where the partner is no plate within the cutoff (the wedge under a
    /// contact line) its density changes otherwise, and the partner's own
    /// integral shows it: on the relayed spreading run, in the ringing a
    /// rezone of the liquid starts, the copper's held force drifted from
    /// the integral at the same positions by 1.4e-2 of its Σ|t| da (2.9 %
    /// of the force) within one hold, while no watched node had moved the
    /// distance and the liquid's held force stayed within 3.4e-4 of its
    /// own. The partner's force is the one it applied at its last step, a
    /// step behind, so a fast change of the contact also ends a hold.
    pub fn balanced(&self, held: &HeldLoads, partner_force: Vec3) -> bool {
        let drift = held.loads.force() + partner_force - self.balance;
        drift.norm() <= HOLD_BALANCE_DRIFT * self.scale
    }

    /// The held loads a participant applies: [`Self::loads`] while they
    /// also stay [`Self::balanced`] against the partner's reported
    /// adhesion force `partner_force` (N); `None`: take the integral again.
    pub fn balanced_loads<F: FaceNodes>(
        &self,
        x: &[Vec3],
        faces: &[F],
        (partner, partner_x, partner_force): (&PreparedPartner, &[Vec3], Vec3),
        distance_m: f64,
    ) -> Option<HeldLoads> {
        self.loads(x, faces, partner, partner_x, distance_m)
            .filter(|l| self.balanced(l, partner_force))
    }

    /// Whether an integral `loads` just taken on the body with node
    /// velocities `v` (m/s) and `faces`, against a partner with node
    /// velocities `partner_v` (m/s), reported tractions `partner_t` (Pa)
    /// and faces `partner_faces` (empty for a rigid partner), may be held
    /// over the next coupling step of `dt_s`: the fastest point of its rule
    /// plus the fastest partner node it would watch, over `dt_s`, stay
    /// within `distance_m`. Where they do not, a hold would be refused at
    /// the next step, so holding is not worth the closest-point query per
    /// point that [`Self::new`] costs.
    pub fn may_hold<F: FaceNodes>(
        loads: &TargetLoads,
        v: &[Vec3],
        faces: &[F],
        (partner_v, partner_t, partner_faces): (&[Vec3], &[Vec3], &[[u32; 4]]),
        dt_s: f64,
        distance_m: f64,
    ) -> bool {
        // The rule's points placed on the velocities: each a convex
        // combination of its face's corner velocities.
        let own = loads.rule.points(v, faces).iter().map(|q| q.x.norm()).fold(0.0, f64::max);
        let partner = watched_nodes(partner_faces, partner_t)
            .into_iter()
            .map(|n| partner_v[n].norm())
            .fold(0.0, f64::max);
        (own + partner) * dt_s <= distance_m
    }

    /// The held loads on the body at node positions `x` (m) with `faces`
    /// (those of the integral) against `partner` as it is now, whose
    /// interface nodes are at `partner_x` (m); `None` once the largest move
    /// of a point plus that of a watched partner node since the integral
    /// exceeds `distance_m` (or a node count changed): then take the
    /// integral again.
    pub fn loads<F: FaceNodes>(
        &self,
        x: &[Vec3],
        faces: &[F],
        partner: &PreparedPartner,
        partner_x: &[Vec3],
        distance_m: f64,
    ) -> Option<HeldLoads> {
        if partner_x.len() != self.partner.len() || self.rule.face_count() != faces.len() {
            return None;
        }
        let partner_move = self
            .partner_watched
            .iter()
            .map(|&n| (partner_x[n] - self.partner[n]).norm())
            .fold(0.0, f64::max);
        let points = self.rule.points(x, faces);
        let own_move = points.iter().zip(&self.points).map(|(q, p)| (q.x - p).norm()).fold(0.0, f64::max);
        // A NaN move (a non-finite position) is not a hold either.
        if (own_move + partner_move).is_nan() || own_move + partner_move > distance_m {
            return None;
        }
        // Each point's density: expanded in its gap, or afresh (type docs).
        let cutoff = partner.law().cutoff_m;
        let u: Option<Vec<(f64, bool)>> = points
            .par_iter()
            .enumerate()
            .map(|(k, q)| {
                let (g0, k_g, c_g) = (self.gaps[k], self.du_dg[k], self.d2u_dg2[k]);
                let gap = match self.anchors[k] {
                    GapAnchor::Beyond => return Some((self.u[k], false)),
                    GapAnchor::Closest {
                        corners,
                        weights,
                        direction,
                    } => {
                        let partner_move: Vec3 = corners
                            .iter()
                            .zip(weights)
                            .map(|(&a, w)| (partner_x[a as usize] - self.partner[a as usize]) * w)
                            .sum();
                        let g = g0 + direction.dot(&(q.x - self.points[k] - partner_move));
                        (g < cutoff).then_some(g)
                    }
                    GapAnchor::Queried => partner.gap(q.x).map(|(g, _)| g),
                };
                match gap {
                    Some(g) if g0.is_finite() && k_g.is_finite() && (g - g0).abs() <= distance_m => {
                        let dg = g - g0;
                        Some((self.u[k] + dg * (k_g + 0.5 * c_g * dg), false))
                    }
                    None if g0.is_nan() => Some((self.u[k], false)),
                    _ => partner.energy_density(q.x).ok().map(|u| (u, true)),
                }
            })
            .collect();
        let u = u?;
        let tractions = points.iter().zip(&u).map(|(q, (u, _))| q.n * -u).collect();
        Some(HeldLoads {
            loads: TargetLoads {
                rule: self.rule.clone(),
                points,
                tractions,
            },
            afresh: u.iter().filter(|(_, afresh)| *afresh).count(),
        })
    }
}

/// The partner nodes a held integral watches, ascending: those the
/// partner's own adhesion reached (a non-zero reported traction in
/// `tractions`, Pa) and every corner of a face in `faces` with such a
/// node. The density a point feels comes from whole faces, so a face that
/// reaches into the cutoff moves the density with all its corners (the
/// free surface's corners just above the contact line lie beyond the
/// copper's reach).
fn watched_nodes(faces: &[[u32; 4]], tractions: &[Vec3]) -> Vec<usize> {
    let reached = |n: usize| tractions.get(n).is_some_and(|t| t.norm_squared() > 0.0);
    let mut watched: Vec<bool> = (0..tractions.len()).map(reached).collect();
    for face in faces {
        if face.iter().any(|&n| reached(n as usize)) {
            for &n in face {
                if let Some(w) = watched.get_mut(n as usize) {
                    *w = true;
                }
            }
        }
    }
    watched.iter().enumerate().filter(|(_, &w)| w).map(|(n, _)| n).collect()
}

/// The loads of a held integral ([`HeldAdhesion::loads`]).
#[derive(Clone, Debug)]
pub struct HeldLoads {
    /// The held rule, its points on the body as it is now and their tractions.
    pub loads: TargetLoads,
    /// How many of the points took their density afresh (type docs of
    /// [`HeldAdhesion`]).
    pub afresh: usize,
}

/// What a participant's held integral did over a run, for its
/// observables (`adhesion.refresh_gap_fraction`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HoldCounts {
    /// Coupling steps that took the adhesion integral.
    pub integrals: u64,
    /// Points of the held steps that took their density afresh
    /// ([`HeldLoads::afresh`], summed).
    pub points_afresh: u64,
}

impl HoldCounts {
    /// Counts a coupling step: the integral taken (`None`), or held loads
    /// with this many points taken afresh ([`HeldLoads::afresh`]).
    pub fn count(&mut self, held_afresh: Option<usize>) {
        match held_afresh {
            Some(n) => self.points_afresh += n as u64,
            None => self.integrals += 1,
        }
    }

    /// Writes `adhesion_integrals` and `adhesion_points_afresh` into `o`.
    pub fn insert_into(&self, o: &mut crate::exchange::Observables) {
        o.insert("adhesion_integrals".into(), self.integrals as f64);
        o.insert("adhesion_points_afresh".into(), self.points_afresh as f64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adhesion::{plate_normal_traction_truncated, Partner};

    /// Above a rigid plate the model is the plate law's linearisation: a
    /// node moved by 0.01 pm towards the plate sees the force change the
    /// plate law gives over its area, to second order in the move (3.6e-2
    /// at 1 pm, the law's curvature); a node beyond the cutoff gets no
    /// spring.
    #[test]
    fn the_springs_are_the_plate_laws_linearisation() {
        let law = LjParams::WATER_COPPER.with_cutoff(1.5e-9);
        let plate = PreparedPartner::new(
            &law,
            &Partner::Plate {
                point: Vec3::zeros(),
                normal: Vec3::z(),
            },
        )
        .unwrap();
        let a0 = equilibrium_gap_truncated(&law);
        let x = vec![Vec3::new(0.0, 0.0, 1.05 * a0), Vec3::new(1e-9, 0.0, 2.0e-9)];
        let area = vec![Vec3::new(0.0, 0.0, -0.64e-18); 2];
        let mut wall = LinearWall::none();
        wall.add_partner(&plate, &x, &area, &[0, 1]);
        assert_eq!(wall.springs().len(), 1, "the node beyond the cutoff has no spring");
        let d = 1e-14;
        let moved = vec![x[0] - Vec3::z() * d, x[1]];
        let mut f = vec![Vec3::zeros(); 2];
        wall.subtract_spring_forces(&moved, &mut f);
        let exact = 0.64e-18 * (plate_normal_traction_truncated(&law, 1.05 * a0 - d) - plate_normal_traction_truncated(&law, 1.05 * a0));
        assert!((f[0].z - exact).abs() < 1e-3 * exact.abs(), "{:e} against {exact:e}", f[0].z);
        assert_eq!((f[0].x, f[0].y, f[1]), (0.0, 0.0, Vec3::zeros()));
        let m = [3.4e-24, 1.0];
        let k = wall.springs()[0].stiffness;
        assert_eq!(wall.stable_dt_s(&m), 2.0 * (m[0] / k).sqrt());
    }

    /// A flat grid of `n` x `n` square faces of side `h` (m) at height `z`,
    /// centred on the axis, facing up or down.
    fn grid(n: usize, h: f64, z: f64, up: bool) -> (Vec<Vec3>, Vec<[u32; 4]>) {
        let half = 0.5 * h * n as f64;
        let x = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| Vec3::new(-half + h * i as f64, -half + h * j as f64, z)))
            .collect();
        let id = |i: usize, j: usize| (i + (n + 1) * j) as u32;
        let faces = (0..n * n)
            .map(|k| {
                let (i, j) = (k % n, k / n);
                let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
                if up {
                    q
                } else {
                    [q[0], q[3], q[2], q[1]]
                }
            })
            .collect();
        (x, faces)
    }

    /// The law of the tests below with its equilibrium gap (m), a 10 x 10 nm
    /// copper patch of 1 nm faces facing up at z = 0, and a 2 x 2 nm patch
    /// of 0.5 nm liquid faces facing down at `gap` equilibrium gaps above it.
    #[allow(clippy::type_complexity)]
    fn patch_over_copper(gap: f64) -> (LjParams, f64, (Vec<Vec3>, Vec<[u32; 4]>), (Vec<Vec3>, Vec<[u32; 4]>)) {
        let law = LjParams::WATER_COPPER.with_cutoff(1.5e-9);
        let a0 = equilibrium_gap_truncated(&law);
        (law, a0, grid(10, 1e-9, 0.0, true), grid(4, 0.5e-9, gap * a0, false))
    }

    /// The copper patch `px`, `pf` prepared as a meshed partner.
    fn copper(law: &LjParams, px: &[Vec3], pf: &[[u32; 4]]) -> PreparedPartner {
        PreparedPartner::new(law, &Partner::Mesh { positions: px, faces: pf }).unwrap()
    }

    /// A 2 x 2 nm patch of liquid faces above a 10 x 10 nm copper patch at
    /// 1.1 equilibrium gaps: held over a move of 1 pm towards the copper,
    /// of either body, the force changes by the plate law's expansion to
    /// second order, off the integral's change by 8.5e-4 of it (bar 5e-3;
    /// the first-order model was 4.3 % off; the change is 2.3 % of the
    /// force), the same whichever body moved; a move of both
    /// counts twice, a slide of the copper along itself changes nothing,
    /// and beyond the distance or with another node count nothing is held;
    /// a gap that changed by more than the distance is taken afresh.
    #[test]
    fn a_held_integral_follows_the_gap_of_either_body() {
        let (law, a0, (px, pf), (x, faces)) = patch_over_copper(1.1);
        let prepare = |px: &[Vec3]| copper(&law, px, &pf);
        let partner = prepare(&px);
        let loads = partner.target_loads(&x, &faces).unwrap();
        let held = HeldAdhesion::new(&loads, &partner, (&px, &pf), &vec![Vec3::z(); px.len()], -loads.force());
        let d = 1e-12;
        let down: Vec<Vec3> = x.iter().map(|p| p - Vec3::z() * d).collect();
        let up: Vec<Vec3> = px.iter().map(|p| p + Vec3::z() * d).collect();
        let same = held.loads(&x, &faces, &partner, &px, 0.0).expect("nothing moved");
        assert_eq!(same.afresh, 0, "every point expanded");
        let same = same.loads;
        assert!(same.rule == loads.rule && same.points == loads.points, "the same rule and points");
        for (a, b) in same.tractions.iter().zip(&loads.tractions) {
            assert!(
                (a - b).norm() <= 1e-12 * b.norm(),
                "held in place, the integral's tractions: {a} against {b}"
            );
        }
        assert!(held.loads(&down, &faces, &partner, &px, 0.99 * d).is_none());
        assert!(
            held.loads(&down, &faces, &prepare(&up), &up, 1.99 * d).is_none(),
            "both bodies' moves add"
        );
        assert!(held.loads(&x, &faces, &partner, &px[1..], 1.0).is_none());
        // A partner moved without a watched node: the points' gaps changed by
        // more than the distance allows, so each takes its density afresh.
        let unwatched = HeldAdhesion::new(&loads, &partner, (&px, &pf), &vec![Vec3::zeros(); px.len()], -loads.force());
        let up2: Vec<Vec3> = px.iter().map(|p| p + Vec3::z() * 2.0 * d).collect();
        let moved2 = prepare(&up2);
        let afresh = unwatched.loads(&x, &faces, &moved2, &up2, 1.5 * d).expect("held, afresh");
        assert_eq!(afresh.afresh, loads.points.len());
        for (q, t) in afresh.loads.points.iter().zip(&afresh.loads.tractions) {
            assert_eq!(*t, q.n * -moved2.energy_density(q.x).unwrap(), "the density afresh");
        }
        assert_eq!(unwatched.loads(&x, &faces, &moved2, &up2, 2.5 * d).unwrap().afresh, 0);
        let total = |l: &TargetLoads| l.force().z;
        // The own body moved, the partner as it was.
        let exact = partner.target_loads(&down, &faces).unwrap();
        let model = held.loads(&down, &faces, &partner, &px, 1.01 * d).unwrap().loads;
        let (change, held_change) = (total(&exact) - total(&loads), total(&model) - total(&loads));
        // Over the patch's 4 nm² the plate law's exact change and its
        // expansion to second order: the integral and the held loads are those.
        let g = 1.1 * a0;
        let plate = 4e-18 * (plate_normal_traction_truncated(&law, g - d) - plate_normal_traction_truncated(&law, g));
        let linear = -4e-18 * d * plate_gap_stiffness_truncated(&law, g);
        let quadratic = linear + 4e-18 * 0.5 * d * d * plate_gap_curvature_truncated(&law, g);
        println!(
            "force {:e} N; over 1 pm the integral's change {change:e} N (plate law {plate:e}), held {held_change:e} N \
             (second order {quadratic:e}, first order {linear:e}); held off by {:.2e} of the change",
            total(&loads),
            (held_change - change).abs() / change.abs()
        );
        assert!((change - plate).abs() < 1e-9 * plate.abs() && (held_change - quadratic).abs() < 1e-9 * quadratic.abs());
        assert!(
            change.abs() > 0.02 * total(&loads).abs(),
            "the move matters: {change:e} of {:e}",
            total(&loads)
        );
        assert!(
            (held_change - change).abs() < 0.005 * change.abs(),
            "held {held_change:e} against {change:e}"
        );
        // Whether holding is worth it: a point's and a watched node's speed
        // over the step, against the distance.
        let (v, pv) = (vec![Vec3::z(); x.len()], vec![Vec3::z() * 0.5; px.len()]);
        let (pt, unwatched_t) = (vec![Vec3::z(); px.len()], vec![Vec3::zeros(); px.len()]);
        assert!(HeldAdhesion::may_hold(&loads, &v, &faces, (&pv, &pt, &pf), d, 1.51 * d));
        assert!(!HeldAdhesion::may_hold(&loads, &v, &faces, (&pv, &pt, &pf), d, 1.49 * d));
        assert!(HeldAdhesion::may_hold(&loads, &v, &faces, (&pv, &unwatched_t, &pf), d, 1.01 * d));
        // The partner moved instead: the same gaps, the same forces.
        let moved = held.loads(&x, &faces, &prepare(&up), &up, 1.01 * d).unwrap().loads;
        assert!(
            (total(&moved) - total(&model)).abs() < 1e-9 * change.abs(),
            "{:e} against {:e}",
            total(&moved),
            total(&model)
        );
        // The partner slid along itself by 0.3 nm, under a third of its
        // faces: no point's gap changed, so neither did its force.
        let slid: Vec<Vec3> = px.iter().map(|p| p + Vec3::x() * 0.3e-9).collect();
        let slide = held.loads(&x, &faces, &prepare(&slid), &slid, 0.31e-9).unwrap();
        assert_eq!(slide.afresh, 0);
        assert!(
            (total(&slide.loads) - total(&loads)).abs() < 1e-9 * total(&loads).abs(),
            "{:e} against {:e}",
            total(&slide.loads),
            total(&loads)
        );
    }

    /// The balance of a held integral: the patch of
    /// `a_held_integral_follows_the_gap_of_either_body` moved 1 pm towards
    /// the copper balances a copper that reports the reaction to the
    /// integral there, not one that reports the reaction from before the
    /// move (2.3 % of the force apart), and the drift allowed is
    /// `HOLD_BALANCE_DRIFT` of the integral's Σ|t| da.
    #[test]
    fn a_held_integral_balances_while_the_partner_follows() {
        let (law, _, (px, pf), (x, faces)) = patch_over_copper(1.1);
        let partner = copper(&law, &px, &pf);
        let loads = partner.target_loads(&x, &faces).unwrap();
        let before = -loads.force();
        let held = HeldAdhesion::new(&loads, &partner, (&px, &pf), &vec![Vec3::z(); px.len()], before);
        let d = 1e-12;
        let down: Vec<Vec3> = x.iter().map(|p| p - Vec3::z() * d).collect();
        let h = held.loads(&down, &faces, &partner, &px, 1.01 * d).expect("held");
        let exact = partner.target_loads(&down, &faces).unwrap();
        assert!(held.balanced(&h, -exact.force()), "the partner followed");
        assert!(!held.balanced(&h, before), "the partner as before the move");
        let tolerance = HOLD_BALANCE_DRIFT * loads.force_abs_n();
        let off = |k: f64| -h.loads.force() + Vec3::x() * k * tolerance;
        assert!(held.balanced(&h, off(0.99)) && !held.balanced(&h, off(1.01)));
    }

    /// A partner whose adhesion reached one node (the centre of the copper
    /// patch of `a_held_integral_follows_the_gap_of_either_body`) is
    /// watched at every corner of the four faces around it: a corner of
    /// them moved beyond the distance ends the hold, and its speed is
    /// counted by `may_hold`; a node on none of them (the patch's corner, 7
    /// nm away) is not watched.
    #[test]
    fn every_corner_of_a_face_the_partner_reached_is_watched() {
        let (law, _, (px, pf), (x, faces)) = patch_over_copper(1.1);
        let partner = copper(&law, &px, &pf);
        let loads = partner.target_loads(&x, &faces).unwrap();
        let (centre, beside, far) = (5 + 11 * 5, 4 + 11 * 4, 0);
        let mut pt = vec![Vec3::zeros(); px.len()];
        pt[centre] = Vec3::z();
        let held = HeldAdhesion::new(&loads, &partner, (&px, &pf), &pt, -loads.force());
        let d = 1e-12;
        let moved = |n: usize| {
            let mut y = px.clone();
            y[n].z += 2.0 * d;
            y
        };
        let (beside_moved, far_moved) = (moved(beside), moved(far));
        let (p_beside, p_far) = (copper(&law, &beside_moved, &pf), copper(&law, &far_moved, &pf));
        assert!(
            held.loads(&x, &faces, &p_beside, &beside_moved, 1.5 * d).is_none(),
            "a watched corner moved"
        );
        assert!(
            held.loads(&x, &faces, &p_far, &far_moved, 1.5 * d).is_some(),
            "a node on no reached face"
        );
        let v = vec![Vec3::zeros(); x.len()];
        let speed = |n: usize| {
            let mut pv = vec![Vec3::zeros(); px.len()];
            pv[n] = Vec3::z();
            pv
        };
        assert!(!HeldAdhesion::may_hold(&loads, &v, &faces, (&speed(beside), &pt, &pf), d, 0.5 * d));
        assert!(HeldAdhesion::may_hold(&loads, &v, &faces, (&speed(far), &pt, &pf), d, 0.5 * d));
        assert_eq!(watched_nodes(&pf, &pt).len(), 9, "the centre and the 8 corners around it");
        assert_eq!(watched_nodes(&[], &pt), vec![centre], "no faces: the reached nodes alone");
    }

    /// Pressed to 0.4 equilibrium gaps, below half of it, where the plate
    /// law's derivative is hundreds of times its value at contact, a held
    /// patch takes each point's density afresh: over a 0.1 pm move the
    /// force is the integral's on the same rule, not the derivative's.
    #[test]
    fn a_point_pressed_below_half_the_gap_takes_its_density_afresh() {
        let (law, a0, (px, pf), (x, faces)) = patch_over_copper(0.4);
        let partner = copper(&law, &px, &pf);
        let loads = partner.target_loads(&x, &faces).unwrap();
        let held = HeldAdhesion::new(&loads, &partner, (&px, &pf), &vec![Vec3::z(); px.len()], -loads.force());
        let d = 1e-13;
        let down: Vec<Vec3> = x.iter().map(|p| p - Vec3::z() * d).collect();
        let h = held.loads(&down, &faces, &partner, &px, 2.0 * d).expect("held");
        assert_eq!(h.afresh, loads.points.len());
        let exact: Vec<Vec3> = h.loads.points.iter().map(|q| q.n * -partner.energy_density(q.x).unwrap()).collect();
        assert_eq!(h.loads.tractions, exact);
        let k = plate_gap_stiffness_truncated(&law, 0.4 * a0);
        let k0 = plate_gap_stiffness_truncated(&law, a0);
        assert!(k.abs() > 100.0 * k0.abs(), "{k:e} against {k0:e} at contact");
    }
}
