//! The substrate as a coupling [`Participant`]: elastic (its wetted top face
//! is the interface mesh), rigid plate or rigid sphere (they send their
//! pose), or none.
//!
//! Each coupling step, with the partner frozen (unilateral traction
//! approximation, seed eq. (3.32)): the elastic substrate evaluates the
//! partner's adhesive traction at the points of its target-side quadrature
//! ([`interface::adhesion::PreparedPartner::target_loads`]), adds the
//! reaction of the liquid's wetting energy and holds the nodal forces over
//! the step's substeps; a rigid body evaluates the closed form at the
//! partner's points to get its reaction force. Then it advances (the elastic
//! one subcycles when the coupling step exceeds its stable step).
//!
//! Reported: elastic — interface node positions, velocities and the applied
//! traction per node (area-weighted mean of the face-mean Gauss-point
//! tractions, Pa), `force` the quadrature sum (N); rigid — the pose, no node
//! tractions, `force` the reaction force (N). The observables add the
//! adhesion force and Σ|t| da and, for an elastic substrate, the wetting
//! reaction and the wetting ridge ([`crate::ridge`]: `ridge_height_m`,
//! `ridge_radius_m`, `dip_depth_m` against the static start, over the nodes
//! with an adhesion traction).

use crate::config::SolidConfig;
use crate::ridge::surface_relief;
use crate::substrate::{Holding, Substrate, SubstrateCheckpoint};
use crate::{SolidError, Vec3};
use interface::adhesion::{equilibrium_gap_truncated, HeldAdhesion, HoldCounts, LinearWall, LjParams, WettedAreaRule, WettingReaction};
use interface::exchange::{nodal_tractions, Face, Geometry, InterfaceDescription, InterfaceState, Observables, Role, StepReport};
use interface::guard::substeps;
use interface::participant::{Participant, ParticipantError};
use interface::scene::{Bodies, Plan};
use std::sync::Arc;

pub use interface::guard::APPROACH_GAP_FRACTION;

/// The substrate behind the coupling interface.
pub struct SolidParticipant {
    sub: Substrate,
    law: Option<LjParams>,
    /// The reaction of the liquid's wetting energy (elastic substrates).
    wetting: Option<WettingReaction>,
    /// Its total on the substrate over the last step, N.
    wetting_force: Vec3,
    faces: Arc<[Face]>,
    state: InterfaceState,
    checkpoint: Option<(SubstrateCheckpoint, InterfaceState, Option<HeldAdhesion>, HoldCounts)>,
    /// Σ_q |t_q| da_q of the last step's adhesion (own or partner points), N.
    force_abs_n: f64,
    /// A sphere's support plate: its share of the last step's adhesion reaction, N.
    support_force: Vec3,
    /// The interface nodes at the start (after the static start), m: what
    /// the wetting ridge is measured against.
    start_positions: Vec<Vec3>,
    /// How far a node the adhesion reaches may move before the integral is
    /// taken again, m (`adhesion.refresh_gap_fraction`; 0: every step).
    refresh_m: f64,
    /// The last integral, held while its points and the liquid's nodes
    /// stay within `refresh_m` (elastic substrates; [`HeldAdhesion`]).
    held: Option<HeldAdhesion>,
    /// Integrals taken and points taken afresh on held steps (elastic).
    integrals: HoldCounts,
}

fn participant_error(e: SolidError) -> ParticipantError {
    match e {
        SolidError::Unstable(_) => ParticipantError::Unstable(e.to_string()),
        SolidError::Adhesion(_) => ParticipantError::Partner(e.to_string()),
        e => ParticipantError::Other(e.to_string()),
    }
}

impl SolidParticipant {
    /// Builds the substrate of a scene plan and its adhesion law (beta_k =
    /// solid, beta_l = liquid; none without a substrate).
    pub fn from_plan(plan: &Plan) -> Result<Self, SolidError> {
        let cfg = SolidConfig::from_plan(plan)?;
        let sub = Substrate::build(&cfg.substrate)?;
        let refresh_m = match &plan.bodies {
            Bodies::Wetting { adhesion, .. } => adhesion.refresh_distance_m(Role::Solid),
            _ => 0.0,
        };
        let (law, wetting) = match &plan.bodies {
            Bodies::Wetting {
                adhesion, liquid, wetting, ..
            } => {
                let gamma_gl = liquid.gamma_gl_n_per_m;
                let reaction = WettingReaction {
                    switch: adhesion.switch(),
                    excess_tension_n_per_m: wetting.gamma_w_n_per_m(gamma_gl, adhesion) - gamma_gl,
                    rule: WettedAreaRule::new(liquid.wetted_area_points),
                };
                (Some(adhesion.law(Role::Solid)), Some(reaction))
            }
            _ => (None, None),
        };
        let mut p = Self::new(sub, law).with_wetting(wetting);
        p.refresh_m = refresh_m;
        Ok(p)
    }

    /// The same participant with the reaction of the liquid's wetting
    /// energy on its surface (`None`: without it), as a wetting scene's plan
    /// gives it; for participants built by hand (benchmarks, tests).
    pub fn with_wetting(mut self, wetting: Option<WettingReaction>) -> Self {
        self.wetting = wetting;
        self
    }

    /// Wraps a substrate; `law` is the adhesion law (None: no adhesion).
    pub fn new(sub: Substrate, law: Option<LjParams>) -> Self {
        let faces: Arc<[Face]> = sub.interface_faces().into();
        let mut state = InterfaceState::none();
        state.faces = faces.clone();
        sub.write_state(&mut state);
        let start_positions = if sub.geometry() == Geometry::Mesh {
            state.positions.clone()
        } else {
            Vec::new()
        };
        Self {
            start_positions,
            sub,
            law,
            wetting: None,
            wetting_force: Vec3::zeros(),
            faces,
            state,
            checkpoint: None,
            force_abs_n: 0.0,
            support_force: Vec3::zeros(),
            refresh_m: 0.0,
            held: None,
            integrals: HoldCounts::default(),
        }
    }

    /// The substrate's own stable step, s (the elastic one's; infinite for
    /// the rigid kinds).
    pub fn sub_stable_dt_s(&self) -> f64 {
        self.sub.stable_dt_s()
    }

    /// The approach limit of a moving rigid body, s: the time it takes to
    /// travel [`APPROACH_GAP_FRACTION`] of the law's equilibrium gap at its
    /// current speed (infinite at rest, without a law, or for the other kinds).
    pub fn approach_dt_s(&self) -> f64 {
        let speed = self.state.rigid.velocity.norm();
        match (&self.law, self.sub.geometry()) {
            (Some(law), Geometry::Sphere | Geometry::Plate) if speed > 0.0 => {
                APPROACH_GAP_FRACTION * equilibrium_gap_truncated(law) / speed
            }
            _ => f64::INFINITY,
        }
    }

    /// The substrate.
    pub fn substrate(&self) -> &Substrate {
        &self.sub
    }
}

impl Participant for SolidParticipant {
    fn describe(&self) -> InterfaceDescription {
        let name = match self.sub.geometry() {
            Geometry::Mesh => format!("elastic substrate, {} interface nodes", self.state.node_count()),
            Geometry::Plate => "rigid plate".to_string(),
            Geometry::Sphere => "rigid sphere".to_string(),
            Geometry::None => "no substrate".to_string(),
        };
        InterfaceDescription {
            role: Role::Solid,
            name,
            geometry: self.sub.geometry(),
            node_count: self.state.node_count(),
            faces: self.faces.clone(),
        }
    }

    fn stable_dt(&self) -> f64 {
        self.sub.stable_dt_s().min(self.approach_dt_s())
    }

    fn state(&self) -> &InterfaceState {
        &self.state
    }

    fn advance(&mut self, dt: f64, partner: &InterfaceState) -> Result<StepReport, ParticipantError> {
        let mut force = Vec3::zeros();
        match (partner.mesh_parts(), &self.law) {
            (Some((pos, faces)), Some(law)) => {
                // An elastic substrate holds its last integral while no point
                // of it and no liquid node it reached has moved far.
                let holding = (self.refresh_m > 0.0 && self.sub.geometry() == Geometry::Mesh).then(|| Holding {
                    held: self.held.as_ref(),
                    distance_m: self.refresh_m,
                    partner_tractions: &partner.tractions,
                    partner_velocities: &partner.velocities,
                    step_s: dt,
                    partner_force: partner.force,
                });
                let mut a = self
                    .sub
                    .adhesion_holding(law, pos, faces, self.wetting.as_ref(), holding)
                    .map_err(|e| match e {
                        SolidError::Adhesion(a) => ParticipantError::from_adhesion(&a, dt),
                        e => participant_error(e),
                    })?;
                force = a.force;
                self.support_force = a.support_force;
                self.wetting_force = a.wetting_force;
                self.force_abs_n = a.force_abs_n;
                if self.sub.geometry() == Geometry::Mesh {
                    self.state.tractions = nodal_tractions(&self.faces, self.state.node_count(), &a.face_sums).0;
                }
                self.integrals.count((!a.integral).then_some(a.points_afresh));
                if a.integral {
                    self.held = a.held.take();
                }
            }
            _ => {
                if let Some(e) = self.sub.as_elastic_mut() {
                    let n = e.interface().n_points();
                    e.set_point_tractions(&vec![Vec3::zeros(); n]).map_err(participant_error)?;
                    let nodes = e.mesh().n_nodes();
                    e.set_nodal_forces(&vec![Vec3::zeros(); nodes]).map_err(participant_error)?;
                    e.set_wall(LinearWall::none());
                }
            }
        }
        // The adhesion's springs stiffen the surface nodes (the model of
        // the gap stiffness, `ElasticSubstrate::set_wall`): the substeps
        // take both limits, 1 / sqrt(1 / dt_bulk^2 + 1 / dt_wall^2).
        let bulk = self.sub.stable_dt_s();
        let limit = match self.sub.as_elastic().map(|e| e.wall_stable_dt_s()) {
            Some(wall) if wall.is_finite() => 1.0 / (bulk.powi(-2) + wall.powi(-2)).sqrt(),
            _ => bulk,
        };
        let n = substeps(dt, limit);
        for _ in 0..n {
            self.sub.advance(dt / n as f64).map_err(participant_error)?;
        }
        self.state.force = force;
        self.sub.write_state(&mut self.state);
        Ok(StepReport { substeps: n })
    }

    fn save_checkpoint(&mut self) {
        self.checkpoint = Some((self.sub.checkpoint(), self.state.clone(), self.held.clone(), self.integrals));
    }

    fn restore_checkpoint(&mut self) {
        let (c, s, held, integrals) = self.checkpoint.as_ref().expect("restore_checkpoint without save_checkpoint");
        self.sub.restore(c);
        self.state.assign(s);
        self.held = held.clone();
        self.integrals = *integrals;
    }

    fn observables(&self) -> Observables {
        let mut o = Observables::new();
        let r = self.sub.reaction_force();
        o.insert("reaction_force_x_n".into(), r.x);
        o.insert("reaction_force_y_n".into(), r.y);
        o.insert("reaction_force_z_n".into(), r.z);
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            o.insert(format!("adhesion_force_{axis}_n"), self.state.force[k]);
        }
        o.insert("adhesion_force_abs_n".into(), self.force_abs_n);
        if self.refresh_m > 0.0 && self.state.geometry == Geometry::Mesh {
            self.integrals.insert_into(&mut o);
        }
        if self.state.support.is_some() {
            // The two bodies' shares of the adhesion reaction.
            let sphere = self.sub.reaction_force();
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                o.insert(format!("sphere_adhesion_force_{axis}_n"), sphere[k]);
                o.insert(format!("support_adhesion_force_{axis}_n"), self.support_force[k]);
            }
        }
        if self.wetting.is_some() && self.state.geometry == Geometry::Mesh {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                o.insert(format!("wetting_force_{axis}_n"), self.wetting_force[k]);
            }
        }
        if self.state.geometry == Geometry::Mesh {
            let top = self.state.positions.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
            o.insert("lowest_interface_z_m".into(), top);
            let reached: Vec<bool> = self.state.tractions.iter().map(|t| t.norm_squared() > 0.0).collect();
            // Zero before the liquid reaches the surface (the columns exist from the first row).
            let r = surface_relief(&self.start_positions, &self.state.positions, &reached).unwrap_or_default();
            o.insert("ridge_height_m".into(), r.ridge_height_m);
            o.insert("ridge_radius_m".into(), r.ridge_radius_m);
            o.insert("dip_depth_m".into(), r.dip_depth_m);
        }
        o
    }

    fn set_threads(&mut self, threads: usize) {
        self.sub.set_threads(threads);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// The liquid as its participant sends it: a flat 2 nm square of 0.5 nm
    /// faces at height `z` over the copper's centre, facing down, every node
    /// reached by its adhesion (a non-zero traction).
    fn liquid_patch(z: f64) -> InterfaceState {
        let (half, n) = (1e-9, 4usize);
        let mut pos = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let s = |k: usize| -half + 2.0 * half * k as f64 / n as f64;
                pos.push(Vec3::new(s(i), s(j), z));
            }
        }
        let id = |i: usize, j: usize| (i + (n + 1) * j) as u32;
        let faces: Vec<Face> = (0..n * n)
            .map(|k| {
                let (i, j) = (k % n, k / n);
                [id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)]
            })
            .collect();
        let velocities = vec![Vec3::zeros(); pos.len()];
        let mut s = InterfaceState::mesh(0.0, Arc::from(faces), pos, velocities);
        s.tractions = vec![Vec3::new(0.0, 0.0, 1e6); s.positions.len()];
        s
    }

    /// Under a liquid patch at 0.22 nm that comes down by 1 pm after two
    /// steps, the default scene's copper with `refresh_gap_fraction = 0.01`
    /// holds its first integral (nothing has moved by 1.94 pm) and its
    /// adhesion force follows the integral's change (the patch pulls 1.2 %
    /// harder) to 13 % of it (9.7 % measured, 16 % with the plate law's
    /// expansion to first order only: the patch is smaller than the
    /// cutoff, so the copper under it feels less than a plate, and its
    /// density changes less than the plate law's derivatives say; the
    /// liquid's test over a copper top, `liquid-solver/tests/participant.rs`,
    /// follows to 1.2e-5); once the patch has come down by 3 pm the
    /// integral is taken again.
    #[test]
    fn the_copper_holds_its_integral_while_the_liquid_stays_near() {
        let dt = 10e-15;
        let text = include_str!("../../scenes/droplet-spreading.toml")
            .replace("cutoff_m = 1.5e-9", "cutoff_m = 1.5e-9\nrefresh_gap_fraction = 0.01");
        let plan = Plan::from_toml_str(&text, "droplet-spreading.toml", Path::new("../scenes")).unwrap();
        let mut held = SolidParticipant::from_plan(&plan).unwrap();
        // The same copper (one static start: it is the slow part) taking its integral every step.
        let mut every = SolidParticipant::new(held.sub.clone(), held.law).with_wetting(held.wetting.clone());
        assert!(!every.observables().contains_key("adhesion_integrals"));
        let mut first = Vec3::zeros();
        for z in [0.22e-9, 0.22e-9, 0.219e-9, 0.219e-9] {
            every.advance(dt, &liquid_patch(z)).unwrap();
            // The liquid reports the reaction to the copper's integral.
            let mut patch = liquid_patch(z);
            patch.force = -every.state().force;
            held.advance(dt, &patch).unwrap();
            if first == Vec3::zeros() {
                first = every.state().force;
            }
        }
        assert_eq!(held.observables()["adhesion_integrals"], 1.0);
        let (change, off) = (
            (every.state().force - first).norm(),
            (held.state().force - every.state().force).norm(),
        );
        println!("change {change:e} N of {:e} N, held off by {off:e} N", first.norm());
        assert!(change > 0.005 * first.norm(), "the patch's move matters: {change:e} N");
        assert!(off < 0.13 * change, "{off:e} N against {change:e} N");
        every.advance(dt, &liquid_patch(0.217e-9)).unwrap();
        let mut patch = liquid_patch(0.217e-9);
        patch.force = -every.state().force;
        held.advance(dt, &patch).unwrap();
        assert_eq!(held.observables()["adhesion_integrals"], 2.0);
    }

    /// The wetting ridge counts only the nodes the liquid's adhesion
    /// reaches: a node of the rim raised as a wave would raise it is not the
    /// ridge, the nodes under a liquid patch are.
    #[test]
    fn the_ridge_is_measured_where_the_liquid_reaches() {
        let text = include_str!("../../scenes/droplet-spreading.toml");
        let plan = Plan::from_toml_str(text, "droplet-spreading.toml", Path::new("../scenes")).unwrap();
        let mut p = SolidParticipant::from_plan(&plan).unwrap();
        let o = p.observables();
        assert_eq!((o["ridge_height_m"], o["dip_depth_m"]), (0.0, 0.0), "nothing reached yet");

        let e = p.sub.as_elastic_mut().unwrap();
        let rim = *e
            .interface()
            .local
            .nodes
            .iter()
            .max_by(|&&a, &&b| e.positions()[a].xy().norm().total_cmp(&e.positions()[b].xy().norm()))
            .unwrap();
        let mut x = e.positions().to_vec();
        x[rim].z += 5e-12;
        let v = e.velocities().to_vec();
        e.set_initial(&x, &v).unwrap();

        let partner = liquid_patch(0.3e-9);
        p.advance(1e-15, &partner).unwrap();
        let o = p.observables();
        let (h, r) = (o["ridge_height_m"], o["ridge_radius_m"]);
        println!("ridge {h:e} m at {r:e} m, dip {:e} m", o["dip_depth_m"]);
        assert!(h > 0.0 && h < 1e-12, "the pulled nodes' rise after 1 fs, not the rim's 5 pm: {h:e}");
        assert!(r < 1e-9 * 2f64.sqrt() + 1.6e-9, "under the patch, not at the rim: {r:e} m");
    }
}
