//! The liquid as a coupling [`Participant`]: the droplet's whole outer
//! surface is its interface.
//!
//! Each coupling step, with the partner frozen (unilateral traction
//! approximation, seed eq. (3.31)): the adhesive traction of the partner
//! surface is evaluated at the 2x2 Gauss points of every liquid surface face
//! (`interface::adhesion::tractions`, law with beta_k = liquid, beta_l =
//! solid) and applied as consistent nodal forces; then the solver steps,
//! subcycling when the coupling step exceeds its stable step.
//!
//! Reported per interface node: position, the solver's stored velocity
//! (v^{n-1/2}) and the applied traction, as the area-weighted mean of the
//! face-mean tractions of the faces around the node (Pa). `force` is the
//! exact quadrature sum of the applied traction (N).

use crate::build::LiquidBuild;
use crate::error::LiquidError;
use crate::solver::{LiquidSolver, LiquidState};
use fem::SurfaceMesh;
use interface::adhesion::{tractions, LjParams};
use interface::exchange::{nodal_tractions, Face, Geometry, InterfaceDescription, InterfaceState, Observables, Role, StepReport};
use interface::guard::substeps;
use interface::participant::{Participant, ParticipantError};
use interface::scene::{Bodies, Plan};
use std::sync::Arc;

/// The liquid solver behind the coupling interface.
pub struct LiquidParticipant {
    solver: LiquidSolver,
    law: Option<LjParams>,
    /// The interface: surface nodes (ascending global index) and faces over them.
    surface: SurfaceMesh,
    faces: Arc<[Face]>,
    state: InterfaceState,
    checkpoint: Option<(LiquidState, InterfaceState, f64)>,
    pool: Option<rayon::ThreadPool>,
    /// Stable dt at the current state, s. A full element pass, so it is
    /// computed once per step (after it) and read from here, in one process
    /// or over IPC alike.
    stable_dt_s: f64,
}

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
        let law = match &plan.bodies {
            Bodies::Wetting { adhesion, .. } => Some(adhesion.law(Role::Liquid)),
            _ => None,
        };
        Ok(Self::new(build.solver()?, law))
    }

    /// Wraps a solver; `law` is the adhesion law (None: no adhesion).
    pub fn new(solver: LiquidSolver, law: Option<LjParams>) -> Self {
        let surface = SurfaceMesh::from_faces(solver.surface_faces());
        let faces: Arc<[Face]> = surface.faces.iter().map(|f| f.map(|n| n as u32)).collect::<Vec<_>>().into();
        let positions = surface.gather(solver.positions());
        let velocities = surface.gather(solver.velocities());
        let mut p = Self {
            state: InterfaceState::mesh(solver.time_s(), faces.clone(), positions, velocities),
            stable_dt_s: solver.stable_time_step().dt_s,
            solver,
            law,
            surface,
            faces,
            checkpoint: None,
            pool: None,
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

    fn step_once(&mut self, dt: f64, partner: &InterfaceState) -> Result<(), LiquidError> {
        self.solver.clear_external_forces();
        if let (Some(p), Some(law)) = (partner.as_partner(), &self.law) {
            let points = self.solver.surface_points();
            let t = tractions(law, &p, &points)?;
            self.solver.add_surface_tractions(&t)?;
            (self.state.tractions, self.state.force) = nodal_tractions(&self.faces, self.surface.nodes.len(), &t, &points);
        }
        self.solver.set_dt(dt);
        self.solver.step()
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
        let n = substeps(dt, self.stable_dt_s);
        let sub = dt / n as f64;
        let pool = self.pool.take();
        let r = match &pool {
            Some(p) => p.install(|| (0..n).try_for_each(|_| self.step_once(sub, partner))),
            None => (0..n).try_for_each(|_| self.step_once(sub, partner)),
        };
        self.pool = pool;
        r.map_err(participant_error)?;
        self.gather();
        self.stable_dt_s = self.solver.stable_time_step().dt_s;
        Ok(StepReport { substeps: n })
    }

    fn save_checkpoint(&mut self) {
        self.checkpoint = Some((self.solver.checkpoint(), self.state.clone(), self.stable_dt_s));
    }

    fn restore_checkpoint(&mut self) {
        let (s, i, dt) = self.checkpoint.as_ref().expect("restore_checkpoint without save_checkpoint");
        self.solver.restore(s.clone()).expect("checkpoint of this solver");
        self.state.assign(i);
        self.stable_dt_s = *dt;
    }

    fn observables(&self) -> Observables {
        let mut o = Observables::new();
        // From the current positions: the same functions `scene check` uses
        // on the mesh before the run.
        let (x, faces) = (self.solver.positions(), self.solver.surface_faces());
        o.insert("volume_m3".into(), fem::surface::enclosed_volume(x, faces));
        o.insert("kinetic_energy_j".into(), self.solver.kinetic_energy_j());
        o.insert("surface_area_m2".into(), fem::surface::total_area(x, faces));
        o.insert("adhesion_force_z_n".into(), self.state.force[2]);
        let zmin = self.state.positions.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        o.insert("lowest_z_m".into(), zmin);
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
