//! The liquid as a coupling [`Participant`]: the droplet's whole outer
//! surface is its interface.
//!
//! Each coupling step, with the partner frozen (unilateral traction
//! approximation, seed eq. (3.31)), the partner is prepared once
//! ([`PreparedPartner`]; law with beta_k = liquid, beta_l = solid) and the
//! partner's tractions are taken on the liquid surface's target-side
//! quadrature ([`PreparedPartner::target_loads`]: the faces' fan triangles,
//! refined where the traction changes across a face). Faces that cannot
//! reach the partner stay dry and get no points.
//!
//! # Multiple time steps: the adhesion integral once per coupling step
//! The adhesion is the costly force (a surface integral over the partner at
//! every point), and the bulk's explicit limit is viscous, h^2 / nu (25 fs
//! on mesh 1, against 140 fs for its pressure waves and 120 fs for the
//! copper). So the integral is taken once per coupling step, at the step's
//! start: the traction -u n at the rule's points as consistent nodal forces
//! and, for every face, the wetted fraction of its centroid's gap and its
//! gradient (`interface::adhesion::WettingSwitch`), or of each point of the
//! face's wetted-area rule (`interface::adhesion::WettedAreaRule`), which
//! the capillary energy and its exact gradient use. The bulk then takes as many substeps
//! as its own stable step and the LJ wall's stiffness ask for, and before
//! each the adhesion force of every node within the cutoff is its linear
//! model about the step's start (`WallModel`: the force there plus the
//! plate law's normal stiffness at the node's gap), so the stiff wall (a
//! surface node's vibration period against it is about 0.15 ps) is
//! resolved by the cheap substeps and does not limit the coupling step.
//! The wetting stays as it was at the step's start. Measured on the default
//! spreading scene over 3 ps: at the automatic step (up to the copper's
//! 119 fs) against the seed's 5 fs, the contact radius agrees to 0.06 % and
//! the wetted area to 2 %, for an eighth of the wall time. The
//! price is energy: the model misses how the force changes along the
//! surface within a step (see the README's *Time step*).
//!
//! # The integral held over several steps
//! With `adhesion.refresh_gap_fraction` against a meshed partner the
//! integral's rule and energy densities are held from step to step, each
//! density moved by the plate law's expansion to second order for its
//! point's change of gap, until a point of the rule or a watched partner
//! node has moved that fraction of the equilibrium gap ([`HeldAdhesion`];
//! points where the expansion cannot hold take their density afresh);
//! the wetting, the wall model and the substeps are as always. An
//! integral is held only where the next step's moves, from the two
//! bodies' speeds, may stay within that distance
//! ([`HeldAdhesion::may_hold`]), and while its force and the copper's
//! reported one stay as balanced as at the integral
//! ([`HeldAdhesion::balanced`]). The observables take the held loads at
//! the recorded positions where they hold (the integral otherwise), as the
//! solid reports the loads it applied, so the recorded imbalance compares
//! what the two bodies feel.
//!
//! # Several partners
//! A rigid sphere may come with a support plate (the §4(c) probe tip over
//! a film, `InterfaceState::partners`). Each partner is prepared and gets
//! its own target-side rule; their tractions are applied and summed in the
//! partner order, the wall model has one entry per partner and node, and a
//! face's wetted fraction is that of either, w = 1 - (1 - w_1)(1 - w_2).
//! The coupling step is also held to the approach limit
//! ([`APPROACH_GAP_FRACTION`]). Against the sphere the observables add the
//! meniscus on it, the sphere's shares of the adhesion and wetting forces,
//! the probe force (minus their sum) and its impulse since the start.
//!
//! Reported per interface node: position, the solver's stored velocity
//! (v^{n-1/2}) and the applied traction, as the area-weighted mean of the
//! face-mean tractions of the faces around the node (Pa). `force` is the
//! exact quadrature sum of the applied traction (N). The observables add
//! the adhesion and wetting forces at the current positions against the
//! last partner (what a serial solid step evaluates too, so the two sides
//! compare action with reaction), the contact measures of
//! [`crate::contact`] against the liquid's base (the solid's plane lifted
//! by the equilibrium gap), the stable step and, for a rigid plate, the
//! energy ledger (kinetic, bulk, surface, adhesion).

use crate::build::LiquidBuild;
use crate::capillarity::{FaceWetting, PointWetting};
use crate::contact::{measure, meniscus, SurfaceEdges, CAP_FIT_HEIGHT_M};
use crate::error::LiquidError;
use crate::relay::CubeSphereRows;
use crate::rezone::{RezoneReport, RezoneSmoothing, LAID_MIN_QUALITY};
use crate::solver::{LiquidSolver, LiquidState};
use crate::Vec3;
use fem::{SurfaceMesh, SurfacePoint};
use interface::adhesion::{
    equilibrium_gap_truncated, plate_energy_truncated, HeldAdhesion, HoldCounts, LinearWall, LjParams, PreparedPartner, TargetLoads,
    WettedAreaRule, WettingSwitch,
};
use interface::exchange::{nodal_tractions, Face, Geometry, InterfaceDescription, InterfaceState, Observables, Role, StepReport};
use interface::guard::substeps;
#[cfg(test)]
use interface::guard::COLLAPSED_STEP_FRACTION;
use interface::participant::{Participant, ParticipantError};
use interface::scene::{Bodies, LiquidBody, LiquidPlan, Plan, RezoneContactLine, SceneError, SubstratePlan};
use std::sync::Arc;

/// The solid the liquid meets, as the scene describes it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum SolidShape {
    /// No substrate.
    None,
    /// A deformable solid whose top starts as the plane through the point
    /// with the normal (the plane near the drop is measured each step).
    Plane(Vec3, Vec3),
    /// A rigid plate: point, unit normal.
    RigidPlate(Vec3, Vec3),
    /// A rigid sphere (no plane), and the rigid support plate under the
    /// liquid beside it (point, unit normal), if any: the probe tip. The
    /// height of the liquid's initial top is kept for the meniscus.
    Sphere {
        /// The support plate.
        support: Option<(Vec3, Vec3)>,
        /// The highest surface node at the start, m (the undisturbed film's top).
        initial_top_z_m: f64,
    },
}

/// The LJ wall's linear model over one coupling step
/// ([`interface::adhesion::LinearWall`]): the adhesion force of a surface
/// node as its value at the step's start plus the normal stiffness of the
/// plate law at the node's gap, F(x) = F(x0) - k e (e . (x - x0)). The
/// integral over the partner (the costly part) is taken once per step, the
/// model at every bulk substep, so the stiff wall is resolved by the
/// substeps while the coupling step is not bound to it.
#[derive(Clone, Debug)]
struct WallModel {
    wall: LinearWall,
    /// Adhesion force at the step's start, N, per spring of `wall`.
    f0: Vec<Vec3>,
    /// The substep the model's stiffness allows ([`LinearWall::stable_dt_s`]), s.
    stable_dt_s: f64,
    /// The springs' forces at the latest positions, N, per spring (kept
    /// between substeps: no allocation per substep).
    forces: Vec<Vec3>,
}

impl WallModel {
    /// No partner: no forces, no limit.
    fn none() -> Self {
        Self::new(LinearWall::none(), Vec::new(), f64::INFINITY)
    }

    fn new(wall: LinearWall, f0: Vec<Vec3>, stable_dt_s: f64) -> Self {
        let forces = vec![Vec3::zeros(); f0.len()];
        WallModel {
            wall,
            f0,
            stable_dt_s,
            forces,
        }
    }

    /// Writes the model's forces at the solver's positions into its
    /// external forces. A node near several partners has one spring per
    /// partner (partner order, same `x0` and `f0`): the first sets its
    /// force, the others subtract their spring forces.
    fn apply(&mut self, solver: &mut LiquidSolver) {
        self.wall.spring_forces_into(solver.positions(), &mut self.forces);
        let external = solver.external_forces_mut();
        for (w, f0) in self.wall.springs().iter().zip(&self.f0) {
            external[w.node] = *f0;
        }
        for (w, f) in self.wall.springs().iter().zip(&self.forces) {
            external[w.node] -= *f;
        }
    }
}

/// The liquid's step limits ([`LiquidParticipant::step_limits`]), s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLimits {
    /// The bulk's undamped wave bound 2 / omega_max, s.
    pub wave_s: f64,
    /// The approach limit ([`APPROACH_GAP_FRACTION`]), s.
    pub approach_s: f64,
    /// The bulk substep, s.
    pub bulk_substep_s: f64,
}

/// The liquid solver behind the coupling interface.
pub struct LiquidParticipant {
    solver: LiquidSolver,
    law: Option<LjParams>,
    switch: Option<WettingSwitch>,
    /// Surface edges, for the contact line.
    edges: SurfaceEdges,
    /// The partners as prepared for the last step (for the observables), in
    /// the order the solid presents them (`InterfaceState::partners`: the
    /// body, then its support plate); every sum over partners runs in it.
    partners: Vec<PreparedPartner>,
    /// Each partner's tractions at the step's start and the surface
    /// quadrature they are integrated with (refined where they change across
    /// a face; [`PreparedPartner::target_loads`]).
    loads: Vec<TargetLoads>,
    /// Σ_q |t_q| da_q of the last substep's adhesion, N: the scale the
    /// balance of the two sides' forces is judged against.
    force_abs_n: f64,
    /// What the solid is, for the observables (known from the scene before
    /// the first step, so every recorded step has the same observables).
    solid: SolidShape,
    /// The interface: surface nodes (ascending global index) and faces over them.
    surface: SurfaceMesh,
    faces: Arc<[Face]>,
    state: InterfaceState,
    checkpoint: Option<Checkpoint>,
    pool: Option<rayon::ThreadPool>,
    /// Stable coupling step at the current state, s (module docs). A full
    /// element pass, so it is computed once per step (after it) and read
    /// from here, in one process or over IPC alike.
    stable_dt_s: f64,
    /// Stable bulk substep at the current state, s.
    bulk_dt_s: f64,
    /// The bulk substep of the last coupling step (the bulk's and the LJ
    /// wall's limits together), s; the bulk's stable step before the first.
    substep_dt_s: f64,
    /// The approach limit at the current state, s (`approach_dt`; infinite
    /// when no node within the cutoff closes in on a partner).
    approach_dt_s: f64,
    /// The velocity of each partner of the last step (partner order; zero
    /// for a mesh and a fixed plate), m/s.
    partner_velocities: Vec<Vec3>,
    /// The probe tip: the impulse the liquid received from the sphere since
    /// t = 0, Σ_steps (F_adhesion + F_wetting) dt with the forces at each
    /// coupling step's start, N s (zero for the other solids). Differences
    /// of it give the mean force over any span of recorded steps, which
    /// single samples do not: the surface nodes ring in the LJ well.
    sphere_impulse: Vec3,
    /// The axis of an l = 2 shape perturbation, for the axial deformation
    /// observable (the oscillating drop's signal); None for an unperturbed drop.
    deformation_axis: Option<Vec3>,
    /// Only surface nodes this far above the liquid's base enter the cap
    /// fit, m ([`CAP_FIT_HEIGHT_M`] times the coarse-graining factor).
    cap_fit_height_m: f64,
    /// When to rezone the mesh (`liquid.rezone_below_quality`); None: never.
    rezone: Option<RezonePolicy>,
    /// The drop's cube-sphere rows, for relaying its contact line
    /// (`liquid.rezone_contact_line = "relay"`); None otherwise.
    cube_rows: Option<Arc<CubeSphereRows>>,
    /// Refuse to step a mesh with a folded corner (`liquid.stop_when_folded`;
    /// [`LiquidSolver::check_folded`] before each coupling step).
    stop_when_folded: bool,
    /// How far a node the adhesion reaches may move before the integral is
    /// taken again, m (`adhesion.refresh_gap_fraction`; 0: every step).
    refresh_m: f64,
    /// The last integral, held while its points and the partner's nodes
    /// stay within `refresh_m` (a meshed partner only; [`HeldAdhesion`]).
    held: Option<HeldAdhesion>,
    /// Integrals taken and points taken afresh on held steps.
    integrals: HoldCounts,
    /// The partner's interface nodes at the last step where it was held
    /// against, m (empty otherwise): what the observables' held loads are
    /// checked against, as the last step's `partners` are.
    held_partner_x: Vec<Vec3>,
    /// The adhesion force the partner reported at that step, N (what the
    /// held loads' balance is judged against, [`HeldAdhesion::balanced`]).
    held_partner_force: Vec3,
}

/// When the liquid rezones its mesh ([`crate::rezone`]) and what the
/// rezones did so far. Checked after each coupling step: below the
/// threshold the mesh is rezoned. A rezone that leaves it below (or is
/// refused) is not tried again until the quality has fallen by another
/// [`REZONE_RETRY_DROP`], so a mesh that cannot be improved is not rezoned
/// every step. With the relay, a rezone that leaves the mesh below
/// [`LAID_MIN_QUALITY`] is followed by a relay to a ring of the bottom face
/// or to the rows the base holds, taken where fairer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RezonePolicy {
    /// Rezone when the smallest scaled Jacobian falls below this.
    pub below_quality: f64,
    /// Where a rezone puts the nodes (`liquid.rezone_smoothing`).
    pub smoothing: RezoneSmoothing,
    /// Rezone only below this (the threshold, or the last result less
    /// [`REZONE_RETRY_DROP`]).
    next_below: f64,
    /// Rezones taken.
    pub count: u32,
    /// The energy the rezones added (kinetic and stored; negative: removed), J.
    pub energy_change_j: f64,
    /// Against a rigid plate: the change of the whole energy ledger (kinetic,
    /// stored, surface and adhesion) over the rezones and relays taken, J.
    pub ledger_change_j: f64,
    /// With `liquid.rezone_contact_line = "relay"`: the side rows the base
    /// holds since the last relay (0 before the first).
    pub relay_rows: Option<usize>,
    /// Relays taken: to more side rows, to a ring of the bottom face, and
    /// of a tangling mesh to the rows it holds.
    pub relays: u32,
    /// A refused relay is tried again only once the base's share of the
    /// surface area has passed this.
    relay_after_share: f64,
}

/// A refused relay is tried again once the base's share of the surface area
/// has grown by this much.
pub const RELAY_RETRY_SHARE: f64 = 0.01;

/// See [`RezonePolicy`].
pub const REZONE_RETRY_DROP: f64 = 0.05;

impl RezonePolicy {
    /// Rezone below `below_quality` (a scaled Jacobian in (0, 1)) with `smoothing`.
    pub fn new(below_quality: f64, smoothing: RezoneSmoothing) -> Self {
        Self {
            below_quality,
            smoothing,
            next_below: below_quality,
            count: 0,
            energy_change_j: 0.0,
            ledger_change_j: 0.0,
            relay_rows: None,
            relays: 0,
            relay_after_share: 0.0,
        }
    }

    /// The policy with the contact line relayed as the base grows
    /// ([`crate::relay`]).
    pub fn relaying(self) -> Self {
        Self {
            relay_rows: Some(0),
            ..self
        }
    }

    /// Rezones `solver` if its mesh is below the policy's threshold; the
    /// report of a rezone tried. `before` sees the solver once, before the
    /// first rezone or relay is tried on it.
    pub fn apply(
        &mut self,
        solver: &mut LiquidSolver,
        cube: Option<&CubeSphereRows>,
        before: impl FnOnce(&LiquidSolver),
    ) -> Option<RezoneReport> {
        if let (Some(rows_now), Some(cube)) = (self.relay_rows, cube) {
            let base = solver.base_faces();
            let share = solver.base_area_share(&base);
            let faces = solver.surface_faces();
            let reached = cube.rows_reached(faces, &base).unwrap_or(0).max(0) as usize;
            let rows = cube.rows_for_share(share).max(reached);
            if rows >= 1 && rows > rows_now && share >= self.relay_after_share {
                before(solver);
                let r = solver.relay_contact_line(cube, rows, self.smoothing);
                if r.accepted {
                    self.relay_rows = Some(rows);
                    self.relays += 1;
                    self.energy_change_j += r.kinetic_energy_change_j + r.stored_energy_change_j;
                } else {
                    self.relay_after_share = share + RELAY_RETRY_SHARE;
                }
                return Some(r);
            }
        }
        let q = solver.min_scaled_jacobian();
        // A NaN quality (a broken state) is not rezoned: the guards report it.
        if q.is_nan() || q >= self.next_below {
            return None;
        }
        before(solver);
        // With the relay, the shell's columns are laid as well (they keep the
        // layers under the base from thinning; `LiquidSolver::rezone_laid`).
        let r = if self.relay_rows.is_some() {
            solver.rezone_laid(self.smoothing)
        } else {
            solver.rezone_with(self.smoothing)
        };
        if r.accepted {
            self.count += 1;
            self.energy_change_j += r.kinetic_energy_change_j + r.stored_energy_change_j;
        }
        let mut reached = if r.accepted { r.quality_after } else { q };
        let mut report = r;
        // Where the rezone leaves the mesh tangling, the line is laid again:
        // a base within the bottom face (a hydrophobic drop, which never
        // asks for a side row) on one of the face's square rings, a relayed
        // one on its rows (`crate::relay`); taken where the mesh is fairer.
        if let (Some(rows_now), Some(cube)) = (self.relay_rows, cube) {
            if reached < LAID_MIN_QUALITY {
                let (relaid, ring) = if rows_now == 0 {
                    let ring = Self::ring_to_lay(solver, cube);
                    (solver.relay_contact_line_to_ring(cube, ring, self.smoothing), ring)
                } else {
                    (solver.relay_contact_line_again(cube, rows_now, self.smoothing), 0)
                };
                // Why a tangling mesh stays as it is, or what lifted it.
                tracing::info!(
                    t_ps = solver.time_s() * 1e12,
                    rows = rows_now,
                    ring,
                    accepted = relaid.accepted,
                    quality_before = relaid.quality_before,
                    quality_after = relaid.quality_after,
                    "relay of a tangling mesh's contact line (rows: the side rows laid again, 0 for a ring relay; ring: the bottom face's ring laid, 0 where the base reaches beyond the face, which refuses it)"
                );
                if relaid.accepted {
                    self.relays += 1;
                    self.energy_change_j += relaid.kinetic_energy_change_j + relaid.stored_energy_change_j;
                    reached = relaid.quality_after;
                    report = relaid;
                }
            }
        }
        self.next_below = if reached >= self.below_quality {
            self.below_quality
        } else {
            reached - REZONE_RETRY_DROP
        };
        Some(report)
    }

    /// The bottom face's square ring a ring relay lays the line on: the one
    /// whose faces' share is nearest to the base's area share, and at least
    /// the outermost ring the base reaches (0 where it reaches beyond the
    /// face: the relay is then refused).
    fn ring_to_lay(solver: &LiquidSolver, cube: &CubeSphereRows) -> usize {
        let base = solver.base_faces();
        let faces = solver.surface_faces();
        let by_share = cube.ring_for_share(solver.base_area_share(&base));
        match cube.ring_reached(faces, &base) {
            Some(reached) if reached <= cube.divisions() as i64 => by_share.max(reached.max(0) as usize),
            _ => 0,
        }
    }
}

/// What a checkpoint holds besides the solver: the interface, the step
/// limits (stable, bulk, substep, approach), the sphere's impulse, the
/// rezone policy, the held adhesion integral and its counts.
type Checkpoint = (
    LiquidState,
    InterfaceState,
    [f64; 4],
    Vec3,
    Option<RezonePolicy>,
    Option<HeldAdhesion>,
    HoldCounts,
);

pub use interface::guard::APPROACH_GAP_FRACTION;

/// Nodes nearer a meshed partner or a plate than this many equilibrium gaps
/// are in its well: there the wall's linear model (the plate law's own
/// linearisation) holds them over the substeps, and their own velocity
/// (they ring in the well) does not limit the coupling step. Counting their
/// ringing cut the default spreading scene's step on the elastic copper
/// from 60 fs (the automatic step at the safety factor 0.5 of the time) to
/// 12-37 fs, where the automatic step follows the 5 fs run to 8.4e-4 in
/// contact radius with them left out; on a rigid plate it held the
/// automatic step at 21.6 fs against the liquid's 139.5 fs wave bound. A
/// sphere keeps counting them (its well is not the plate law's: off by
/// O(gap / R)): on the probe tip, leaving them out moved the mean probe
/// force after the stop from -1.63 nN to -0.13 nN against -1.41 nN at a
/// fixed 10 fs.
pub const APPROACH_WELL_GAPS: f64 = 2.0;

fn participant_error(e: LiquidError) -> ParticipantError {
    match e {
        LiquidError::Unstable(_) => ParticipantError::Unstable(e.to_string()),
        LiquidError::Adhesion(_) => ParticipantError::Partner(e.to_string()),
        e => ParticipantError::Other(e.to_string()),
    }
}

impl LiquidParticipant {
    /// Builds the liquid of a scene plan ([`LiquidBuild`]) and its adhesion
    /// law (beta_k = liquid, beta_l = solid; none without a substrate).
    pub fn from_plan(plan: &Plan) -> Result<Self, LiquidError> {
        let build = LiquidBuild::from_plan(plan)?;
        let solver = build.solver()?;
        let initial_top_z_m = solver.positions().iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
        let (law, solid) = match &plan.bodies {
            Bodies::Wetting { adhesion, substrate, .. } => {
                let top = |z: f64| SolidShape::Plane(Vec3::new(0.0, 0.0, z), Vec3::z());
                let solid = match substrate {
                    SubstratePlan::Elastic(e) => top(e.top_z_m),
                    SubstratePlan::RigidPlate { top_z_m } => SolidShape::RigidPlate(Vec3::new(0.0, 0.0, *top_z_m), Vec3::z()),
                    SubstratePlan::RigidSphere(sp) => SolidShape::Sphere {
                        support: sp.support_plate_top_z_m.map(|z| (Vec3::new(0.0, 0.0, z), Vec3::z())),
                        initial_top_z_m,
                    },
                };
                (Some(adhesion.law(Role::Liquid)), solid)
            }
            _ => (None, SolidShape::None),
        };
        let mut p = Self::new(solver, law);
        p.solid = solid;
        if let Bodies::Wetting { adhesion, .. } = &plan.bodies {
            // The cap fit stays as far from the contact zone, measured in the
            // coarse-grained law's own lengths.
            p.cap_fit_height_m = CAP_FIT_HEIGHT_M * adhesion.coarse_graining_eta;
            p.refresh_m = adhesion.refresh_distance_m(Role::Liquid);
        }
        p.deformation_axis = (build.l2_perturbation != 0.0).then_some(build.perturbation_axis);
        let liquid = match &plan.bodies {
            Bodies::FreeLiquid { liquid } | Bodies::Wetting { liquid, .. } => Some(liquid),
            Bodies::LoadedSubstrate { .. } => None,
        };
        p.rezone = liquid.and_then(|l| l.rezone_below_quality.map(|q| RezonePolicy::new(q, l.rezone_smoothing)));
        p.stop_when_folded = liquid.is_some_and(|l| l.stop_when_folded);
        if let Some(LiquidPlan {
            body: LiquidBody::Sphere { divisions: (n, _), .. },
            rezone_contact_line: RezoneContactLine::Relay,
            ..
        }) = liquid
        {
            let cube = CubeSphereRows::of(p.solver.mesh(), p.solver.surface_faces(), *n).map_err(|why| SceneError::NotApplicable {
                key: "liquid.rezone_contact_line".into(),
                why,
            })?;
            p.cube_rows = Some(Arc::new(cube));
            p.rezone = p.rezone.map(RezonePolicy::relaying);
        }
        // A rigid plate (and a sphere with its support plate) is known
        // before the first step: its wetting and energy ledger hold from
        // step 0 on.
        use interface::adhesion::Partner;
        let known: Vec<Partner> = match (p.solid, &plan.bodies) {
            (SolidShape::RigidPlate(point, normal), _) => vec![Partner::Plate { point, normal }],
            (
                SolidShape::Sphere { support, .. },
                Bodies::Wetting {
                    substrate: SubstratePlan::RigidSphere(sp),
                    ..
                },
            ) => {
                let mut v = vec![Partner::Sphere {
                    centre: Vec3::from(sp.path[0].1),
                    radius: sp.radius_m,
                }];
                // The path's first segment: the sphere's velocity at the start.
                if let [(t0, a), (t1, b), ..] = sp.path[..] {
                    p.partner_velocities = vec![(Vec3::from(b) - Vec3::from(a)) / (t1 - t0), Vec3::zeros()];
                }
                v.extend(support.map(|(point, normal)| Partner::Plate { point, normal }));
                v
            }
            _ => Vec::new(),
        };
        if let (false, Some(law), Some(switch)) = (known.is_empty(), &p.law, &p.switch) {
            let prepared = known.iter().map(|k| PreparedPartner::new(law, k)).collect::<Result<Vec<_>, _>>()?;
            let wetting = p.combined_wetting(&prepared, switch);
            p.solver.set_face_wetting(&wetting)?;
            p.partners = prepared;
            p.update_stable_dt();
        }
        Ok(p)
    }

    /// Wraps a solver; `law` is the adhesion law (None: no adhesion), which
    /// also sets the wetting switch.
    pub fn new(solver: LiquidSolver, law: Option<LjParams>) -> Self {
        let surface = SurfaceMesh::from_faces(solver.surface_faces());
        let edges = SurfaceEdges::new(solver.surface_faces());
        let faces: Arc<[Face]> = surface.faces.iter().map(|f| f.map(|n| n as u32)).collect::<Vec<_>>().into();
        let positions = surface.gather(solver.positions());
        let velocities = surface.gather(solver.velocities());
        let stable = solver.stable_time_step().dt_s;
        let mut p = Self {
            loads: Vec::new(),
            state: InterfaceState::mesh(solver.time_s(), faces.clone(), positions, velocities),
            stable_dt_s: stable,
            bulk_dt_s: stable,
            substep_dt_s: stable,
            approach_dt_s: f64::INFINITY,
            partner_velocities: Vec::new(),
            sphere_impulse: Vec3::zeros(),
            solver,
            switch: law.as_ref().map(WettingSwitch::new),
            law,
            edges,
            partners: Vec::new(),
            force_abs_n: 0.0,
            solid: SolidShape::None,
            surface,
            faces,
            checkpoint: None,
            pool: None,
            deformation_axis: None,
            cap_fit_height_m: CAP_FIT_HEIGHT_M,
            rezone: None,
            stop_when_folded: false,
            cube_rows: None,
            refresh_m: 0.0,
            held: None,
            integrals: HoldCounts::default(),
            held_partner_x: Vec::new(),
            held_partner_force: Vec3::zeros(),
        };
        p.gather();
        p
    }

    /// The solver.
    pub fn solver(&self) -> &LiquidSolver {
        &self.solver
    }

    fn gather(&mut self) {
        let (x, v) = (self.solver.positions(), self.solver.velocities());
        for (i, &g) in self.surface.nodes.iter().enumerate() {
            self.state.positions[i] = x[g];
            self.state.velocities[i] = v[g];
        }
        self.state.time = self.solver.time_s();
    }

    /// The wetting of every face from its gaps to `partner` under the
    /// solver's wetted-area rule (`interface::adhesion::WettedAreaRule`):
    /// the centroid's, one closest-point query per face; with a rule of
    /// several points, one per point of each face that can reach the
    /// partner's cutoff (the others are dry). Once per coupling step, the
    /// faces in parallel (collected in face order: the same for any thread
    /// count).
    fn face_wetting(&self, partner: &PreparedPartner, switch: &WettingSwitch) -> Vec<FaceWetting> {
        use rayon::prelude::*;
        let x = self.solver.positions();
        let rule = self.solver.wetted_area_rule();
        let at = |p: Vec3| match partner.gap(p) {
            Some((g, grad)) => {
                let (w, dw) = switch.fraction(g);
                (w, grad * dw)
            }
            None => (0.0, Vec3::zeros()),
        };
        self.solver
            .surface_faces()
            .par_iter()
            .map(|q| {
                let corners = q.nodes.map(|n| x[n]);
                if rule.is_centroid() {
                    let (w, dw_dc) = at(WettedAreaRule::centroid(&corners));
                    return FaceWetting {
                        w,
                        dw_dc,
                        points: Vec::new(),
                    };
                }
                let (c, radius) = WettedAreaRule::reach(&corners);
                if !partner.reaches(c, radius) {
                    return FaceWetting::default();
                }
                let points = rule
                    .points()
                    .iter()
                    .map(|point| {
                        let (p, area_m2) = WettedAreaRule::place(point, &corners);
                        let (w, dw_dx) = at(p);
                        PointWetting { w, dw_dx, area_m2 }
                    })
                    .collect();
                FaceWetting::from_points(points)
            })
            .collect()
    }

    /// The wetting of every face against several partners together: each
    /// partner's fraction w_k from [`Self::face_wetting`], combined in
    /// partner order as the fraction wetted by any, w = 1 - Π_k (1 - w_k)
    /// (smooth, w_k itself for one partner), with its exact gradient.
    fn combined_wetting(&self, partners: &[PreparedPartner], switch: &WettingSwitch) -> Vec<FaceWetting> {
        let mut parts = partners.iter().map(|p| self.face_wetting(p, switch));
        let Some(mut out) = parts.next() else {
            return vec![FaceWetting::default(); self.solver.surface_faces().len()];
        };
        for part in parts {
            for (a, b) in out.iter_mut().zip(&part) {
                *a = a.or(b);
            }
        }
        out
    }

    /// The partners' loads at the current positions, for a whole coupling
    /// step: the traction -u n of each partner at its rule's points as
    /// consistent nodal forces (the solver's external forces, summed in
    /// partner order), and each face's wetting.
    fn apply_partner_loads(&mut self, partners: &[PreparedPartner]) -> Result<(), LiquidError> {
        self.solver.clear_external_forces();
        let mut sums = vec![(Vec3::zeros(), 0.0); self.faces.len()];
        self.force_abs_n = 0.0;
        for load in &self.loads {
            let TargetLoads {
                rule,
                points,
                tractions: t,
            } = load;
            self.solver.add_surface_tractions_with(rule, points, t)?;
            if partners.len() == 1 {
                sums = rule.face_sums(t, points);
            } else {
                for (s, (f, a)) in sums.iter_mut().zip(rule.face_sums(t, points)) {
                    // The face's area once (the rules share the faces), its force from each.
                    *s = (s.0 + f, s.1.max(a));
                }
            }
            self.force_abs_n += load.force_abs_n();
        }
        (self.state.tractions, self.state.force) = nodal_tractions(&self.faces, self.surface.nodes.len(), &sums);
        if let Some(switch) = &self.switch {
            let wetting = self.combined_wetting(partners, switch);
            self.solver.set_face_wetting(&wetting)?;
        }
        Ok(())
    }

    /// One coupling step `dt` against `partner` (module docs): the loads at
    /// the step's start, then bulk substeps with the wall's linear model
    /// updated before each. Returns the number of substeps.
    fn take_step(&mut self, dt: f64, partners: &[PreparedPartner]) -> Result<u32, LiquidError> {
        let mut model = if partners.is_empty() {
            WallModel::none()
        } else {
            self.apply_partner_loads(partners)?;
            self.wall_model(partners)
        };
        if let (SolidShape::Sphere { .. }, Some(sphere), Some(switch)) = (self.solid, self.loads.first(), &self.switch) {
            self.sphere_impulse += (sphere.force() + self.sphere_wetting_force(partners, switch)) * dt;
        }
        let stable = 1.0 / (self.bulk_dt_s.powi(-2) + model.stable_dt_s.powi(-2)).sqrt();
        self.solver.check_step_collapse(stable)?;
        let n = substeps(dt, stable);
        self.substep_dt_s = dt / n as f64;
        self.solver.set_dt(self.substep_dt_s);
        for _ in 0..n {
            model.apply(&mut self.solver);
            self.solver.step()?;
        }
        Ok(n)
    }

    /// The stable coupling step and bulk substep at the current state. The
    /// bulk substep is the solver's own estimate. The wall's stiffness is
    /// resolved by the substeps through its linear model, so it limits them
    /// (see `WallModel`), not the coupling step; that stays below the
    /// bulk's undamped wave bound 2 / omega_max, within which the model's
    /// error (what the partner's frozen field and the linearisation miss) is
    /// small. Without a partner both are the bulk step.
    ///
    /// With partners, the coupling step is also held to the approach limit
    /// ([`APPROACH_GAP_FRACTION`] of the equilibrium gap over the fastest
    /// closing speed of a surface node within the cutoff of a partner,
    /// relative to that partner's velocity; for a node in a meshed partner's or a plate's
    /// well, [`APPROACH_WELL_GAPS`], the partner's own approach alone).
    fn update_stable_dt(&mut self) {
        let bulk = self.solver.stable_time_step();
        self.bulk_dt_s = bulk.dt_s;
        self.approach_dt_s = self.approach_dt();
        self.stable_dt_s = if self.partners.is_empty() {
            bulk.dt_s
        } else {
            bulk.wave_s.min(self.approach_dt_s)
        };
    }

    /// What limits the coupling step at the current state, s: the bulk's
    /// undamped wave bound, the approach limit (infinite when nothing closes
    /// in on a partner) and the bulk substep (the solver's own estimate,
    /// viscous or pressure waves). [`Participant::stable_dt`] is the
    /// smaller of the first two with a partner, the substep without.
    pub fn step_limits(&self) -> StepLimits {
        StepLimits {
            wave_s: self.solver.stable_time_step().wave_s,
            approach_s: self.approach_dt_s,
            bulk_substep_s: self.bulk_dt_s,
        }
    }

    /// The approach limit at the current state, s (see [`Self::update_stable_dt`]).
    fn approach_dt(&self) -> f64 {
        let (x, v) = (self.solver.positions(), self.solver.velocities());
        let mut limit = f64::INFINITY;
        for (k, partner) in self.partners.iter().enumerate() {
            let law = partner.law();
            let (gap_eq, cutoff) = (equilibrium_gap_truncated(law), law.cutoff_m);
            let vp = self.partner_velocities.get(k).copied().unwrap_or_else(Vec3::zeros);
            let held = !matches!(partner, PreparedPartner::Sphere { .. });
            let closing = self
                .surface
                .nodes
                .iter()
                .filter_map(|&n| {
                    let (g, e) = partner.gap(x[n])?;
                    if g >= cutoff {
                        None
                    } else if held && g < APPROACH_WELL_GAPS * gap_eq {
                        Some(vp.dot(&e))
                    } else {
                        Some(-(v[n] - vp).dot(&e))
                    }
                })
                .fold(0.0, f64::max);
            if closing > 0.0 {
                limit = limit.min(APPROACH_GAP_FRACTION * gap_eq / closing);
            }
        }
        limit
    }

    /// The LJ wall's linear model at the current positions, around the
    /// adhesion forces just applied (the solver's external forces): for each
    /// surface node a within the cutoff, with gap g and gap direction e, the
    /// wall stiffness k = -|A_a . e| dp_c/dg (A_a = ∫ N_a n da the node's area
    /// vector, so A_a . e its area facing the partner; dp_c/dg at no less than
    /// half the equilibrium gap), as the plate law would give it over that area.
    /// Several partners give a node one entry each, in partner order; its
    /// stable substep takes the sum of their positive stiffnesses (a bound
    /// on the largest eigenvalue of the summed rank-one stiffnesses).
    fn wall_model(&self, partners: &[PreparedPartner]) -> WallModel {
        let x = self.solver.positions();
        let area = fem::surface::nodal_area_vectors(x, self.solver.surface_faces());
        let mut wall = LinearWall::none();
        for partner in partners {
            wall.add_partner(partner, x, &area, &self.surface.nodes);
        }
        let f = self.solver.external_forces();
        let f0 = wall.springs().iter().map(|w| f[w.node]).collect();
        let stable_dt_s = wall.stable_dt_s(self.solver.masses());
        WallModel::new(wall, f0, stable_dt_s)
    }

    /// The solid's plane near the wetted faces (or near the whole drop
    /// before anything is wetted), from the partner of the last step.
    fn plane(&self) -> Option<(Vec3, Vec3)> {
        let nominal = match self.solid {
            SolidShape::Plane(p0, e) | SolidShape::RigidPlate(p0, e) => Some((p0, e)),
            SolidShape::Sphere { .. } | SolidShape::None => return None,
        };
        let Some(p) = self.partners.first() else {
            return nominal;
        };
        let x = self.solver.positions();
        let faces = self.solver.surface_faces();
        let centroid = |q: &fem::Quad| q.nodes.iter().map(|&n| x[n]).sum::<Vec3>() * 0.25;
        let wetted: Vec<Vec3> = faces
            .iter()
            .zip(self.solver.face_wetting())
            .filter(|(_, w)| w.w >= 0.5)
            .map(|(q, _)| centroid(q))
            .collect();
        let near = if wetted.is_empty() {
            p.plane(&faces.iter().map(centroid).collect::<Vec<_>>())
        } else {
            p.plane(&wetted)
        };
        near.or(nominal)
    }

    /// The plane of the liquid's base, where the contact is measured: the
    /// solid's plane ([`Self::plane`]) lifted by the truncated plate law's
    /// equilibrium gap a0, at which a wetted face rests (0.19 nm for the
    /// scenes' law). The drop's volume lies above it, so the cap fitted to
    /// its free surface is compared with the cap of its volume on it; the
    /// solid's own plane would tilt a sphere of radius R by about
    /// a0 / (R sin(theta)) (1.2 degrees on the 5 nm drop at 50 degrees).
    fn base_plane(&self) -> Option<(Vec3, Vec3)> {
        let (p0, e) = self.plane()?;
        let a0 = self.switch.as_ref().map_or(0.0, WettingSwitch::equilibrium_gap_m);
        Some((p0 + e * a0, e))
    }

    /// The probe tip's figures (the first partner is the sphere, a second
    /// its support plate): the sphere's share of the adhesion
    /// (`sphere_force`, N, on the liquid at the current positions) and of
    /// the wetting forces (its part of the chain rule of the combined
    /// fraction), the probe force the liquid exerts on the sphere (minus
    /// their sum), and the meniscus on the sphere ([`crate::contact::meniscus`]:
    /// the contact line's mean height, absolute and above the film's initial
    /// top `initial_top_z_m`, and the wetted area).
    fn tip_observables(&self, o: &mut Observables, sphere_force: Vec3, switch: &WettingSwitch, initial_top_z_m: f64) {
        let (x, faces) = (self.solver.positions(), self.solver.surface_faces());
        let on_sphere = self.face_wetting(&self.partners[0], switch);
        let wetting = self.sphere_wetting_force(&self.partners, switch);
        let probe = -(sphere_force + wetting);
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            o.insert(format!("sphere_adhesion_force_{axis}_n"), sphere_force[k]);
            o.insert(format!("sphere_wetting_force_{axis}_n"), wetting[k]);
            o.insert(format!("probe_force_{axis}_n"), probe[k]);
        }
        let m = meniscus(x, faces, &self.edges, &on_sphere, self.solver.face_wetting(), Vec3::z());
        o.insert("probe_impulse_z_n_s".into(), -self.sphere_impulse.z);
        o.insert("meniscus_z_m".into(), m.contact_line_height_m);
        o.insert("meniscus_height_m".into(), m.contact_line_height_m - initial_top_z_m);
        o.insert("meniscus_z_min_m".into(), m.contact_line_range_m[0]);
        o.insert("meniscus_z_max_m".into(), m.contact_line_range_m[1]);
        o.insert("sphere_wetted_area_m2".into(), m.wetted_area_m2);
        o.insert("sphere_contact_line_edges".into(), m.contact_line_edges as f64);
    }

    /// The sphere's share of the wetting forces on the liquid at the current
    /// positions (the first partner; its part of the chain rule of the
    /// combined fraction, [`Self::combined_wetting`]), N.
    fn sphere_wetting_force(&self, partners: &[PreparedPartner], switch: &WettingSwitch) -> Vec3 {
        let on_sphere = self.face_wetting(&partners[0], switch);
        let others = self.combined_wetting(&partners[1..], switch);
        let share: Vec<FaceWetting> = on_sphere.iter().zip(&others).map(|(s, p)| s.share_beside(p)).collect();
        self.solver.wetting_force_of(share.iter())
    }

    /// The energy ledger's total against a rigid plate (kinetic, stored,
    /// surface and adhesion energy, as `observables` reports it) at the
    /// solver's state, J; the faces' wetting is set for that state.
    fn plate_ledger_j(&mut self) -> Result<f64, ParticipantError> {
        let (SolidShape::RigidPlate(point, normal), Some(law), [partner]) = (self.solid, &self.law, &self.partners[..]) else {
            return Ok(0.0);
        };
        if let Some(switch) = &self.switch {
            let wetting = self.combined_wetting(&self.partners, switch);
            self.solver.set_face_wetting(&wetting).map_err(participant_error)?;
        }
        let loads = partner
            .target_loads(self.solver.positions(), self.solver.surface_faces())
            .map_err(|e| ParticipantError::Other(e.to_string()))?;
        let e = self.solver.energies();
        Ok(e.kinetic_j + e.stored_j + e.surface_j + Self::plate_adhesion_energy(law, point, normal, &loads.points))
    }

    /// How much a rezone or relay that took the solver from `old` to its
    /// state now changed the plate's energy ledger, J.
    fn ledger_change_j(&mut self, old: LiquidState) -> Result<f64, ParticipantError> {
        let after = self.plate_ledger_j()?;
        let new = self.solver.checkpoint();
        self.solver.restore(old).map_err(participant_error)?;
        let before = self.plate_ledger_j()?;
        self.solver.restore(new).map_err(participant_error)?;
        Ok(after - before)
    }

    /// The adhesion energy of the liquid against a rigid plate,
    /// `-Σ_q Phi(a_q) (n_q . e) da_q` over the adhesion's surface points
    /// `points` (the divergence form of the volume integral of the
    /// half-space's energy density over the liquid; its gradient is minus
    /// the adhesion forces), J.
    fn plate_adhesion_energy(law: &LjParams, point: Vec3, normal: Vec3, points: &[SurfacePoint]) -> f64 {
        points
            .iter()
            .map(|q| -plate_energy_truncated(law, (q.x - point).dot(&normal)) * q.n.dot(&normal) * q.da)
            .sum()
    }
}

impl Participant for LiquidParticipant {
    fn describe(&self) -> InterfaceDescription {
        InterfaceDescription {
            role: Role::Liquid,
            name: format!("liquid hex8, {} surface nodes", self.surface.nodes.len()),
            geometry: Geometry::Mesh,
            node_count: self.surface.nodes.len(),
            faces: self.faces.clone(),
        }
    }

    fn stable_dt(&self) -> f64 {
        self.stable_dt_s
    }

    fn state(&self) -> &InterfaceState {
        &self.state
    }

    fn advance(&mut self, dt: f64, partner: &InterfaceState) -> Result<StepReport, ParticipantError> {
        // The state this step starts from is the last step's, rezoned: a
        // fold the rezone could not lift stops the run before it is stepped.
        if self.stop_when_folded {
            self.solver.check_folded().map_err(participant_error)?;
        }
        let pool = self.pool.take();
        let prepared = match &self.law {
            Some(law) => partner
                .partners()
                .iter()
                .map(|p| PreparedPartner::new(law, p))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| ParticipantError::from_adhesion(&e, dt))?,
            None => Vec::new(),
        };
        let (x, faces) = (self.solver.positions(), self.solver.surface_faces());
        // The last integral is held while none of its points and no partner
        // node it watches has moved far (a meshed partner only: the rigid
        // bodies' closed forms are cheap).
        let holdable = self.refresh_m > 0.0 && matches!(prepared[..], [PreparedPartner::Mesh(_)]);
        self.held_partner_x.clear();
        if holdable {
            self.held_partner_x.extend_from_slice(&partner.positions);
        }
        self.held_partner_force = partner.force;
        let held = match (&self.held, holdable) {
            (Some(h), true) => h.balanced_loads(x, faces, (&prepared[0], &partner.positions, partner.force), self.refresh_m),
            _ => None,
        };
        if !prepared.is_empty() {
            self.integrals.count(held.as_ref().map(|h| h.afresh));
        }
        match held {
            Some(h) => self.loads = vec![h.loads],
            None => {
                self.loads = prepared
                    .iter()
                    .map(|p| p.target_loads(x, faces))
                    .collect::<Result<_, _>>()
                    .map_err(|e| ParticipantError::from_adhesion(&e, dt))?;
                let partner_vt = (&partner.velocities[..], &partner.tractions[..], &partner.faces[..]);
                let worth =
                    holdable && HeldAdhesion::may_hold(&self.loads[0], self.solver.velocities(), faces, partner_vt, dt, self.refresh_m);
                self.held = worth.then(|| {
                    HeldAdhesion::new(
                        &self.loads[0],
                        &prepared[0],
                        (&partner.positions, &partner.faces),
                        &partner.tractions,
                        partner.force,
                    )
                });
            }
        }
        let r = match &pool {
            Some(p) => p.install(|| self.take_step(dt, &prepared)),
            None => self.take_step(dt, &prepared),
        };
        self.pool = pool;
        self.partners = prepared;
        self.partner_velocities.clear();
        self.partner_velocities.push(partner.rigid.velocity);
        self.partner_velocities.resize(self.partners.len(), Vec3::zeros());
        let n = r.map_err(participant_error)?;
        // On a rigid plate the energy ledger is closed: the state before a
        // rezone is kept to tell its whole change, surface and adhesion
        // energy included.
        let mut before = None;
        let ledger = matches!(self.solid, SolidShape::RigidPlate(..));
        if let Some(r) = self.rezone.as_mut().and_then(|p| {
            p.apply(&mut self.solver, self.cube_rows.as_deref(), |s| {
                if ledger {
                    before = Some(s.checkpoint());
                }
            })
        }) {
            let t_ps = self.solver.time_s() * 1e12;
            let ledger_change_j = match before.take() {
                Some(old) if r.accepted => self.ledger_change_j(old)?,
                _ => 0.0,
            };
            if let Some(p) = self.rezone.as_mut() {
                p.ledger_change_j += ledger_change_j;
            }
            // relay_rows: 0 for a rezone, the base's side rows for a relay.
            if r.accepted {
                tracing::info!(
                    t_ps,
                    ledger_change_j,
                    relay_rows = r.relay_rows,
                    quality_before = r.quality_before,
                    quality_after = r.quality_after,
                    moved_nodes = r.moved_nodes,
                    moved_surface_nodes = r.moved_surface_nodes,
                    largest_shift_m = r.largest_shift_m,
                    sweeps = r.sweeps,
                    energy_change_j = r.kinetic_energy_change_j + r.stored_energy_change_j,
                    "rezoned the liquid mesh"
                );
            } else {
                tracing::info!(
                    t_ps,
                    relay_rows = r.relay_rows,
                    quality_before = r.quality_before,
                    quality_after = r.quality_after,
                    moved_surface_nodes = r.moved_surface_nodes,
                    "a rezone of the liquid mesh would not improve it or would invert an element; kept the mesh"
                );
            }
        }
        // The wetting of the final positions against this step's partners:
        // what the energy of this state and its observables use.
        if let (false, Some(switch)) = (self.partners.is_empty(), &self.switch) {
            let wetting = self.combined_wetting(&self.partners, switch);
            self.solver.set_face_wetting(&wetting).map_err(participant_error)?;
        }
        self.gather();
        self.update_stable_dt();
        Ok(StepReport { substeps: n })
    }

    fn save_checkpoint(&mut self) {
        self.checkpoint = Some((
            self.solver.checkpoint(),
            self.state.clone(),
            [self.stable_dt_s, self.bulk_dt_s, self.substep_dt_s, self.approach_dt_s],
            self.sphere_impulse,
            self.rezone,
            self.held.clone(),
            self.integrals,
        ));
    }

    fn restore_checkpoint(&mut self) {
        let (s, i, dt, impulse, rezone, held, integrals) = self.checkpoint.as_ref().expect("restore_checkpoint without save_checkpoint");
        self.sphere_impulse = *impulse;
        self.rezone = *rezone;
        self.held = held.clone();
        self.integrals = *integrals;
        self.solver.restore(s.clone()).expect("checkpoint of this solver");
        self.state.assign(i);
        [self.stable_dt_s, self.bulk_dt_s, self.substep_dt_s, self.approach_dt_s] = *dt;
    }

    fn observables(&self) -> Observables {
        let mut o = Observables::new();
        // From the current positions: the same functions `scene check` uses
        // on the mesh before the run.
        let (x, faces) = (self.solver.positions(), self.solver.surface_faces());
        o.insert("volume_m3".into(), fem::surface::enclosed_volume(x, faces));
        o.insert("kinetic_energy_j".into(), self.solver.kinetic_energy_j());
        // Nothing holds a drop on a rigid plate sideways (the plate law is
        // a function of height alone), so it drifts on the lateral force its
        // adhesion quadrature leaves (within the rule's tolerance); whether
        // it rests is read in the frame of its centre of mass.
        let (mass, momentum) = (self.solver.total_mass_kg(), self.solver.linear_momentum());
        o.insert("drift_speed_m_per_s".into(), momentum.norm() / mass);
        o.insert(
            "internal_kinetic_energy_j".into(),
            self.solver.kinetic_energy_j() - momentum.norm_squared() / (2.0 * mass),
        );
        o.insert("surface_area_m2".into(), fem::surface::total_area(x, faces));
        o.insert("min_scaled_jacobian".into(), self.solver.min_scaled_jacobian());
        if let Some(p) = &self.rezone {
            o.insert("rezones".into(), p.count as f64);
            o.insert("rezone_energy_change_j".into(), p.energy_change_j);
            if matches!(self.solid, SolidShape::RigidPlate(..)) {
                o.insert("rezone_ledger_change_j".into(), p.ledger_change_j);
            }
            if let Some(rows) = p.relay_rows {
                o.insert("relays".into(), p.relays as f64);
                o.insert("relay_rows".into(), rows as f64);
            }
        }
        // The adhesion at the current positions against the partner of the
        // last step: the configuration a serial solid step evaluates too, so
        // the two sides' forces compare action with reaction.
        // Per partner (partner order): its points, force and Σ|t| da. Where
        // the integral is held, the held loads at these positions (what the
        // next step would apply while they hold), not an integral that
        // holding saves.
        let held_now = match (&self.held, &self.partners[..]) {
            (Some(h), [p]) => h.balanced_loads(x, faces, (p, &self.held_partner_x, self.held_partner_force), self.refresh_m),
            _ => None,
        };
        let per_partner: Option<Vec<(Vec<SurfacePoint>, Vec3, f64)>> = match held_now {
            Some(h) => {
                let (f, a) = (h.loads.force(), h.loads.force_abs_n());
                Some(vec![(h.loads.points, f, a)])
            }
            None => self
                .partners
                .iter()
                .map(|p| {
                    let loads = p.target_loads(x, faces).ok()?;
                    let (f, a) = (loads.force(), loads.force_abs_n());
                    Some((loads.points, f, a))
                })
                .collect(),
        };
        let per_partner = per_partner.filter(|v| !v.is_empty());
        let (force, force_abs) = match &per_partner {
            Some(v) if v.len() == 1 => (v[0].1, v[0].2),
            Some(v) => v.iter().fold((Vec3::zeros(), 0.0), |(f, a), p| (f + p.1, a + p.2)),
            None => (self.state.force, self.force_abs_n),
        };
        let points = per_partner.as_ref().map(|v| &v[0].0);
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            o.insert(format!("adhesion_force_{axis}_n"), force[k]);
        }
        o.insert("adhesion_force_abs_n".into(), force_abs);
        if self.refresh_m > 0.0 {
            self.integrals.insert_into(&mut o);
        }
        let wf = self.solver.wetting_force();
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            o.insert(format!("wetting_force_{axis}_n"), wf[k]);
        }
        let zmin = self.state.positions.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        o.insert("lowest_z_m".into(), zmin);
        o.insert("stable_dt_s".into(), self.stable_dt_s);
        o.insert("substep_dt_s".into(), self.substep_dt_s);
        if let Some(axis) = &self.deformation_axis {
            // The standalone run's oscillation signal (`crate::run`).
            let (v, _, m) = crate::diagnostics::volume_moments(x, &self.solver.mesh().elements);
            o.insert("axial_deformation_m".into(), crate::diagnostics::axial_deformation(&m, v, axis));
        }
        if let Some((p0, e)) = self.base_plane() {
            let m = measure(x, faces, &self.edges, self.solver.face_wetting(), p0, e, self.cap_fit_height_m);
            o.insert("contact_angle_deg".into(), m.contact_angle_deg);
            o.insert("tilt_angle_deg".into(), m.tilt_angle_deg);
            o.insert("contact_radius_m".into(), m.contact_radius_m);
            o.insert("wetted_area_m2".into(), m.wetted_area_m2);
            o.insert("apex_height_m".into(), m.apex_height_m);
            o.insert("cap_radius_m".into(), m.cap_radius_m);
            o.insert("base_radius_m".into(), m.cap_base_radius_m);
            o.insert("contact_line_edges".into(), m.contact_line_edges as f64);
        }
        if let (SolidShape::Sphere { initial_top_z_m, .. }, Some(v), Some(switch)) = (self.solid, &per_partner, &self.switch) {
            self.tip_observables(&mut o, v[0].1, switch, initial_top_z_m);
        }
        if let (SolidShape::RigidPlate(point, normal), Some(law), Some(points)) = (self.solid, &self.law, points) {
            let e = self.solver.energies();
            let adhesion = Self::plate_adhesion_energy(law, point, normal, points);
            o.insert("bulk_energy_j".into(), e.stored_j);
            o.insert("surface_energy_j".into(), e.surface_j);
            o.insert("adhesion_energy_j".into(), adhesion);
            o.insert("total_energy_j".into(), e.kinetic_j + e.stored_j + e.surface_j + adhesion);
        }
        o
    }

    fn set_threads(&mut self, threads: usize) {
        self.pool = if threads == 0 {
            None
        } else {
            rayon::ThreadPoolBuilder::new().num_threads(threads).build().ok()
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// A 3 nm drop (cube-sphere (4, 2)) 0.25 nm above a rigid plate, the
    /// integration tests' drop.
    const SCENE: &str = include_str!("../tests/drop-above-plate.toml");

    /// An element crushed to a sliver (as a folded mesh crushes one) stops
    /// the coupled step with the collapse named, instead of taking ever
    /// more substeps; the same element at a tenth of its thickness, whose
    /// substep stays above the guard's fraction, steps on.
    #[test]
    fn a_crushed_element_stops_the_step_instead_of_subcycling_without_end() {
        let plan = Plan::from_toml_str(SCENE, "drop-above-plate", Path::new(".")).unwrap();
        let plate = InterfaceState::plate(0.0, Vec3::zeros(), Vec3::z(), Vec3::zeros());
        let crushed = |thickness: f64| {
            let mut p = LiquidParticipant::from_plan(&plan).unwrap();
            // Element 0 lies inside the inner cube: its top corners (4..8)
            // move onto its bottom ones (0..4) but for `thickness` of the gap.
            let mut state = p.solver.checkpoint();
            let el = p.solver.mesh().elements[0];
            for k in 0..4 {
                let (bottom, top) = (state.positions_m[el[k]], state.positions_m[el[k + 4]]);
                state.positions_m[el[k + 4]] = bottom + (top - bottom) * thickness;
            }
            p.solver.restore(state).unwrap();
            p.update_stable_dt();
            let dt = p.stable_dt();
            let result = p.advance(dt, &plate);
            (result, p.substep_dt_s, p.solver.initial_stable_time_step().dt_s)
        };
        let (stopped, _, _) = crushed(1e-3);
        let message = match stopped {
            Err(ParticipantError::Unstable(m)) => m,
            other => panic!("a crushed element should stop the step, got {:?}", other.map(|r| r.substeps)),
        };
        for want in ["collapsed stable step", "of element 0", "liquid.stop_when_folded"] {
            assert!(message.contains(want), "`{want}` missing from: {message}");
        }
        // The substep is the step it would take: no advice to lower dt.
        assert!(!message.contains("lower time.dt_s"), "{message}");
        // A tenth of the thickness: the substep falls to a twentieth of the
        // start (measured: 4.1 fs against 79 fs), and the step goes on.
        let (stepped, substep, start) = crushed(0.1);
        stepped.expect("a tenth of the thickness steps on");
        assert!(
            substep < start / 10.0 && substep > COLLAPSED_STEP_FRACTION * start,
            "substep {substep:e} s, start {start:e} s"
        );
    }
}
