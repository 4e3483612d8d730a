//! The elastic substrate: explicit total-Lagrangian St. Venant–Kirchhoff
//! hexahedra (seed eq. (2.4)) with a Gurtin–Murdoch membrane on the wetted
//! face (eq. (3.18), see [`crate::surface`]), lumped mass and central
//! differences.
//!
//! # Time integration
//!
//! Central differences in velocity-Verlet form, with optional
//! mass-proportional damping `alpha` (rate, 1/s) treated at the half step:
//!
//! v_{n+1/2} = (v_n + dt/2 a_n) / (1 + alpha dt/2),   x_{n+1} = x_n + dt v_{n+1/2},
//! v_{n+1}   = (v_{n+1/2} + dt/2 a_{n+1}) / (1 + alpha dt/2),
//!
//! a = P M^-1 (f_int + f_ext), with P the constraint projectors. External
//! loads set before a step act at its start (they give a_n) and are held to
//! its end (a_{n+1}); with loads that do not change this is the plain
//! leapfrog. In a coupled run the adhesion's nodal forces come with their
//! linear model about the positions they were taken at
//! ([`interface::adhesion::LinearWall`], set by [`ElasticSubstrate::set_wall`]),
//! so f_ext at x_{n+1} includes the gap stiffness's response to the step's
//! own motion. Without damping the scheme is symplectic: the total energy
//! oscillates with an amplitude of order dt^2 and does not drift.
//!
//! # Determinism
//!
//! The element loop runs on rayon, each element writing its own force array;
//! the arrays are then added to the nodes serially, in element order. No
//! shared sums, no atomics: results are bitwise identical for any number of
//! threads.
//!
//! # Stable time step
//!
//! [`ElasticSubstrate::stable_dt`] is the smaller of the wave estimate
//! min_e L_e / c_d (c_d the dilatational wave speed, L_e = V_e / A_max the
//! element's characteristic length) and the element eigenvalue bound
//! min_e 2 / omega_max,e of the lumped element (bulk plus attached membrane),
//! which bounds the global highest frequency from above, so dt <= stable_dt
//! is stable on the reference mesh. Use it times a safety factor.

use crate::constraints::{self, NodeConstraint};
use crate::material::{green_strain, SvkMaterial};
use crate::surface::{InterfaceSurface, MembraneOut, MembraneQuad, SurfaceParams};
use crate::{Mat3, SolidError, Vec3};
use fem::{HexMesh, SurfacePoint};
use interface::adhesion::LinearWall;
use interface::exchange::LengthMismatch;
use interface::guard::{Cause, Instability};
use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;
use std::sync::Arc;

/// Plain configuration of an elastic substrate (built from a scene by
/// [`crate::config`], or by hand in tests).
#[derive(Clone, Debug, PartialEq)]
pub struct ElasticConfig {
    /// Bulk material (2.4).
    pub material: SvkMaterial,
    /// Gurtin–Murdoch surface parameters (3.18) of the membrane faces; all
    /// zero for no membrane.
    pub surface: SurfaceParams,
    /// Face sets that carry the membrane (default: `["top"]`).
    pub membrane_face_sets: Vec<String>,
    /// Face set that receives external tractions: the interface (default `"top"`).
    pub interface_face_set: String,
    /// Node sets that are fixed (default: `["base"]`).
    pub fixed_node_sets: Vec<String>,
    /// Face sets on rollers (zero normal displacement), e.g. `["side"]`.
    pub roller_face_sets: Vec<String>,
    /// Mass-proportional damping rate alpha, 1/s (0: none).
    pub damping_per_s: f64,
    /// Runaway guard: a nodal speed above this fraction of the dilatational
    /// wave speed stops the run.
    pub runaway_speed_fraction: f64,
}

impl ElasticConfig {
    /// Defaults: membrane and interface on "top", "base" fixed, free sides,
    /// no damping, runaway at half the wave speed.
    pub fn new(material: SvkMaterial, surface: SurfaceParams) -> Self {
        Self {
            material,
            surface,
            membrane_face_sets: vec!["top".into()],
            interface_face_set: "top".into(),
            fixed_node_sets: vec!["base".into()],
            roller_face_sets: Vec::new(),
            damping_per_s: 0.0,
            runaway_speed_fraction: 0.5,
        }
    }
}

/// Reference geometry of one hexahedron at its 2x2x2 Gauss points.
#[derive(Clone, Debug)]
struct ElementGeom {
    /// dN_a/dX_j at each Gauss point: [gp][a] = gradient.
    grad: [[Vec3; 8]; 8],
    /// Gauss weight times det(dX/dxi): reference volume of the point, m³.
    dv: [f64; 8],
}

/// Per-element result of the force loop.
#[derive(Clone, Copy, Debug)]
struct ElementOut {
    f: [Vec3; 8],
    energy: f64,
    min_det: f64,
}

impl Default for ElementOut {
    fn default() -> Self {
        Self {
            f: [Vec3::zeros(); 8],
            energy: 0.0,
            min_det: 1.0,
        }
    }
}

/// The stable time step of the reference mesh and how it was found.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StableDt {
    /// Wave estimate min_e L_e / c_d, s.
    pub wave_estimate_s: f64,
    /// Element eigenvalue bound min_e 2 / omega_max,e (bulk + membrane), s.
    pub eigen_bound_s: f64,
    /// The stable step: the smaller of the two, s.
    pub stable_s: f64,
    /// Smallest characteristic element length V_e / A_max, m.
    pub min_element_length_m: f64,
    /// Dilatational wave speed c_d, m/s.
    pub wave_speed_m_per_s: f64,
    /// Element that limits the step.
    pub limiting_element: usize,
}

/// Energies of the current state, J.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Energies {
    /// Kinetic energy 1/2 sum m v^2, J.
    pub kinetic_j: f64,
    /// Bulk strain energy (2.4), J.
    pub strain_j: f64,
    /// Surface energy of the membrane (including gamma_S A), J.
    pub surface_j: f64,
    /// Work done by external loads since t = 0, J.
    pub external_work_j: f64,
    /// Energy removed by damping since t = 0, J.
    pub damping_loss_j: f64,
}

impl Energies {
    /// kinetic + strain + surface - external work + damping loss: constant
    /// up to the integrator's error, J.
    pub fn total_j(&self) -> f64 {
        self.kinetic_j + self.strain_j + self.surface_j - self.external_work_j + self.damping_loss_j
    }
}

/// Everything that changes during a run: clone it to checkpoint, hand it to
/// [`ElasticSubstrate::restore`] to go back bitwise.
#[derive(Clone, Debug, PartialEq)]
pub struct ElasticState {
    /// Simulated time, s.
    pub time_s: f64,
    /// Steps taken.
    pub step: u64,
    /// Node positions, m.
    pub positions: Vec<Vec3>,
    /// Node velocities, m/s.
    pub velocities: Vec<Vec3>,
    /// Internal (bulk + membrane) nodal forces at `positions`, N.
    internal: Vec<Vec3>,
    /// External nodal forces at the end of the last step, N.
    external: Vec<Vec3>,
    /// Energies at this state.
    energies: Energies,
    /// External point tractions in force (Pa), per interface quadrature point.
    point_tractions: Vec<Vec3>,
    /// Extra external nodal forces in force, N.
    nodal_forces: Vec<Vec3>,
    /// The adhesion's linear model about the positions at which the nodal
    /// forces were taken (none outside a coupled run): its spring forces
    /// are subtracted from them wherever the nodes have moved since.
    wall: LinearWall,
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Time at the end of the step, s.
    pub time_s: f64,
    /// Largest nodal speed at the end of the step, m/s.
    pub max_speed_m_per_s: f64,
}

/// Work vectors of a step (not part of the state).
#[derive(Clone, Debug, Default)]
struct Scratch {
    f_int: Vec<Vec3>,
    fext0: Vec<Vec3>,
    fext1: Vec<Vec3>,
    a: Vec<Vec3>,
    vh: Vec<Vec3>,
    x1: Vec<Vec3>,
    v1: Vec<Vec3>,
}

impl Scratch {
    fn resize(&mut self, n: usize) {
        for v in [
            &mut self.f_int,
            &mut self.fext0,
            &mut self.fext1,
            &mut self.a,
            &mut self.vh,
            &mut self.x1,
            &mut self.v1,
        ] {
            v.resize(n, Vec3::zeros());
        }
    }
}

/// What never changes during a run: the mesh and everything derived from
/// its reference configuration. Shared (not copied) by clones of a substrate.
#[derive(Debug)]
struct ElasticModel {
    mesh: HexMesh,
    cfg: ElasticConfig,
    geom: Vec<ElementGeom>,
    membranes: Vec<MembraneQuad>,
    interface: InterfaceSurface,
    constraints: Vec<NodeConstraint>,
    fixed_nodes: Vec<usize>,
    mass: Vec<f64>,
    node_element: Vec<usize>,
    stable: StableDt,
}

/// The elastic substrate: its model (shared), its state (what a checkpoint
/// copies) and scratch buffers of a step. See the module documentation.
#[derive(Clone)]
pub struct ElasticSubstrate {
    model: Arc<ElasticModel>,
    state: ElasticState,
    elem_buf: Vec<ElementOut>,
    memb_buf: Vec<MembraneOut>,
    scratch: Scratch,
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl std::fmt::Debug for ElasticSubstrate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ElasticSubstrate")
            .field("nodes", &self.model.mesh.n_nodes())
            .field("elements", &self.model.mesh.n_elements())
            .field("time_s", &self.state.time_s)
            .finish()
    }
}

/// Quads of face sets `names` in `mesh`, or an error naming the missing set.
fn face_set(mesh: &HexMesh, name: &str) -> Result<Vec<fem::Quad>, SolidError> {
    mesh.face_sets.get(name).cloned().ok_or_else(|| SolidError::MissingSet {
        what: "face",
        name: name.into(),
        available: mesh.face_sets.keys().cloned().collect::<Vec<_>>().join(", "),
    })
}

fn node_set(mesh: &HexMesh, name: &str) -> Result<Vec<usize>, SolidError> {
    mesh.node_sets.get(name).cloned().ok_or_else(|| SolidError::MissingSet {
        what: "node",
        name: name.into(),
        available: mesh.node_sets.keys().cloned().collect::<Vec<_>>().join(", "),
    })
}

/// Bulk element kernel: nodal forces -dU/dx, strain energy and min det F.
#[inline]
fn element_forces(g: &ElementGeom, x: &[Vec3; 8], mat: &SvkMaterial) -> ElementOut {
    let mut out = ElementOut {
        f: [Vec3::zeros(); 8],
        energy: 0.0,
        min_det: f64::INFINITY,
    };
    for q in 0..8 {
        // F = sum_a x_a (x) grad_X N_a.
        let mut f = Mat3::zeros();
        for a in 0..8 {
            f += x[a] * g.grad[q][a].transpose();
        }
        out.min_det = out.min_det.min(f.determinant());
        let e = green_strain(&f);
        let s = mat.pk2(&e); // (2.4)
        let p = f * s; // first Piola–Kirchhoff
        out.energy += g.dv[q] * mat.energy_density(&e);
        for a in 0..8 {
            out.f[a] -= (p * g.grad[q][a]) * g.dv[q];
        }
    }
    out
}

/// Bulk element tangent d(-f)/dx (24x24, node-major) at positions `x`:
/// K_(ai)(bk) = int [ lambda (F a)_i (F b)_k + mu ((F F^T)_ik a.b + (F b)_i (F a)_k) + delta_ik a.S.b ] dV,
/// with a = grad_X N_a, b = grad_X N_b.
fn element_tangent(g: &ElementGeom, x: &[Vec3; 8], mat: &SvkMaterial) -> SMatrix<f64, 24, 24> {
    let mut k = SMatrix::<f64, 24, 24>::zeros();
    for q in 0..8 {
        let mut f = Mat3::zeros();
        for a in 0..8 {
            f += x[a] * g.grad[q][a].transpose();
        }
        let s = mat.pk2(&green_strain(&f));
        let ff = f * f.transpose();
        let fa: [Vec3; 8] = std::array::from_fn(|a| f * g.grad[q][a]);
        for a in 0..8 {
            for b in 0..8 {
                let ab = g.grad[q][a].dot(&g.grad[q][b]);
                let asb = g.grad[q][a].dot(&(s * g.grad[q][b]));
                for i in 0..3 {
                    for kk in 0..3 {
                        let mut v = mat.lambda_pa * fa[a][i] * fa[b][kk] + mat.mu_pa * (ff[(i, kk)] * ab + fa[b][i] * fa[a][kk]);
                        if i == kk {
                            v += asb;
                        }
                        k[(3 * a + i, 3 * b + kk)] += v * g.dv[q];
                    }
                }
            }
        }
    }
    k
}

impl ElasticSubstrate {
    /// Builds the substrate on `mesh` (reference configuration, SI units).
    /// Checks the mesh orientation and the named sets.
    pub fn new(mesh: HexMesh, cfg: ElasticConfig) -> Result<Self, SolidError> {
        mesh.check_orientation()?;
        if !(cfg.damping_per_s >= 0.0 && cfg.damping_per_s.is_finite()) {
            return Err(SolidError::input(
                "substrate.damping_per_s",
                cfg.damping_per_s,
                "0 or a positive rate in 1/s",
            ));
        }
        if !(cfg.runaway_speed_fraction > 0.0) {
            return Err(SolidError::input(
                "runaway_speed_fraction",
                cfg.runaway_speed_fraction,
                "a positive fraction of the wave speed",
            ));
        }
        let rule = fem::quadrature::hex_2x2x2();
        let mut geom = Vec::with_capacity(mesh.n_elements());
        for e in 0..mesh.n_elements() {
            let x0 = mesh.element_coords(e);
            let mut g = ElementGeom {
                grad: [[Vec3::zeros(); 8]; 8],
                dv: [0.0; 8],
            };
            for (q, qp) in rule.iter().enumerate() {
                let (dn, det) = fem::hex8::spatial_gradients(&x0, qp.xi).ok_or(fem::MeshError::Inverted { element: e, jacobian: 0.0 })?;
                if !(det > 0.0) {
                    return Err(fem::MeshError::Inverted { element: e, jacobian: det }.into());
                }
                for a in 0..8 {
                    g.grad[q][a] = dn.column(a).into_owned();
                }
                g.dv[q] = qp.weight * det;
            }
            geom.push(g);
        }
        // Row-sum lumped mass m_a = int rho N_a dV (fem::mass).
        let mass = fem::mass::lumped_mass(&mesh, cfg.material.density_kg_per_m3)?;
        let mut membranes = Vec::new();
        if !cfg.surface.is_zero() {
            for name in &cfg.membrane_face_sets {
                for q in face_set(&mesh, name)? {
                    membranes.push(MembraneQuad::new(q.nodes, q.element, &q.nodes.map(|n| mesh.nodes[n])));
                }
            }
        }
        let interface = InterfaceSurface::new(face_set(&mesh, &cfg.interface_face_set)?.iter().map(|q| q.nodes).collect());
        let fixed: Vec<Vec<usize>> = cfg.fixed_node_sets.iter().map(|s| node_set(&mesh, s)).collect::<Result<_, _>>()?;
        let rollers: Vec<Vec<[usize; 4]>> = cfg
            .roller_face_sets
            .iter()
            .map(|s| face_set(&mesh, s).map(|v| v.iter().map(|q| q.nodes).collect()))
            .collect::<Result<_, _>>()?;
        let constraints = constraints::build(&mesh, &fixed, &rollers);
        let fixed_nodes: Vec<usize> = (0..mesh.n_nodes()).filter(|&i| !constraints[i].is_free()).collect();
        let mut node_element = vec![usize::MAX; mesh.n_nodes()];
        for (e, conn) in mesh.elements.iter().enumerate() {
            for &n in conn {
                if node_element[n] == usize::MAX {
                    node_element[n] = e;
                }
            }
        }
        let n = mesh.n_nodes();
        let npts = interface.n_points();
        let state = ElasticState {
            time_s: 0.0,
            step: 0,
            positions: mesh.nodes.clone(),
            velocities: vec![Vec3::zeros(); n],
            internal: vec![Vec3::zeros(); n],
            external: vec![Vec3::zeros(); n],
            energies: Energies::default(),
            point_tractions: vec![Vec3::zeros(); npts],
            nodal_forces: vec![Vec3::zeros(); n],
            wall: LinearWall::none(),
        };
        let mut s = Self {
            elem_buf: vec![ElementOut::default(); mesh.n_elements()],
            memb_buf: vec![MembraneOut::default(); membranes.len()],
            model: Arc::new(ElasticModel {
                mesh,
                cfg,
                geom,
                membranes,
                interface,
                constraints,
                fixed_nodes,
                mass,
                node_element,
                stable: StableDt {
                    wave_estimate_s: 0.0,
                    eigen_bound_s: 0.0,
                    stable_s: 0.0,
                    min_element_length_m: 0.0,
                    wave_speed_m_per_s: 0.0,
                    limiting_element: 0,
                },
            }),
            state,
            scratch: Scratch::default(),
            pool: None,
        };
        let stable = s.compute_stable_dt();
        Arc::get_mut(&mut s.model).expect("the model is not shared yet").stable = stable;
        let x = s.state.positions.clone();
        let (strain, surf) = s.internal_forces(&x).map_err(|(e, c)| s.unstable(e, c, 0.0))?;
        s.commit_internal();
        s.state.energies.strain_j = strain;
        s.state.energies.surface_j = surf;
        let ext = s.external_forces(&x);
        s.state.external = ext;
        Ok(s)
    }

    /// Runs the element loops on a pool of `threads` workers (0: rayon's
    /// global pool). Results do not depend on it.
    pub fn set_threads(&mut self, threads: usize) {
        self.pool = if threads == 0 {
            None
        } else {
            rayon::ThreadPoolBuilder::new().num_threads(threads).build().ok().map(Arc::new)
        };
    }

    /// The reference mesh (with its node and face sets).
    pub fn mesh(&self) -> &HexMesh {
        &self.model.mesh
    }

    /// The configuration.
    pub fn config(&self) -> &ElasticConfig {
        &self.model.cfg
    }

    /// The interface surface (quads, local node numbering, Gauss points).
    pub fn interface(&self) -> &InterfaceSurface {
        &self.model.interface
    }

    /// Lumped nodal masses, kg.
    pub fn masses(&self) -> &[f64] {
        &self.model.mass
    }

    /// Per-node constraints.
    pub fn constraints(&self) -> &[NodeConstraint] {
        &self.model.constraints
    }

    /// The current state (positions, velocities, time).
    pub fn state(&self) -> &ElasticState {
        &self.state
    }

    /// A checkpoint of the whole state (a clone).
    pub fn checkpoint(&self) -> ElasticState {
        self.state.clone()
    }

    /// Returns bitwise to a checkpoint taken from this substrate.
    pub fn restore(&mut self, state: &ElasticState) {
        self.state.clone_from(state);
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.state.time_s
    }

    /// Current node positions, m.
    pub fn positions(&self) -> &[Vec3] {
        &self.state.positions
    }

    /// Current node velocities, m/s.
    pub fn velocities(&self) -> &[Vec3] {
        &self.state.velocities
    }

    /// Node displacements x - X, m.
    pub fn displacements(&self) -> Vec<Vec3> {
        self.state
            .positions
            .iter()
            .zip(&self.model.mesh.nodes)
            .map(|(x, x0)| x - x0)
            .collect()
    }

    /// The stable time step of the reference mesh (before any safety factor).
    pub fn stable_dt(&self) -> StableDt {
        self.model.stable
    }

    /// Energies of the current state.
    pub fn energies(&self) -> Energies {
        let mut e = self.state.energies;
        e.kinetic_j = self.kinetic_energy();
        e
    }

    fn kinetic_energy(&self) -> f64 {
        self.state
            .velocities
            .iter()
            .zip(self.model.mass.iter())
            .map(|(v, m)| 0.5 * m * v.norm_squared())
            .sum()
    }

    /// Sets the initial positions and velocities (e.g. a perturbation);
    /// both are projected on the constraints. Resets time and energy books.
    pub fn set_initial(&mut self, positions: &[Vec3], velocities: &[Vec3]) -> Result<(), SolidError> {
        let n = self.model.mesh.n_nodes();
        LengthMismatch::check("initial positions", positions.len(), n)?;
        LengthMismatch::check("initial velocities", velocities.len(), n)?;
        let x: Vec<Vec3> = (0..n)
            .map(|i| self.model.mesh.nodes[i] + self.model.constraints[i].free * (positions[i] - self.model.mesh.nodes[i]))
            .collect();
        let v: Vec<Vec3> = (0..n).map(|i| self.model.constraints[i].free * velocities[i]).collect();
        let (strain, surf) = self.internal_forces(&x).map_err(|(e, c)| self.unstable(e, c, 0.0))?;
        self.commit_internal();
        self.state.positions = x;
        self.state.velocities = v;
        self.state.time_s = 0.0;
        self.state.step = 0;
        self.state.energies = Energies {
            strain_j: strain,
            surface_j: surf,
            ..Default::default()
        };
        let ext = self.external_forces(&self.state.positions);
        self.state.external = ext;
        Ok(())
    }

    /// Surface quadrature points of the interface at the current positions
    /// (4 per quad, quad-major): where tractions are applied.
    pub fn surface_points(&self) -> Vec<SurfacePoint> {
        self.model.interface.points(&self.state.positions)
    }

    /// Reference positions of the interface quadrature points, m.
    pub fn reference_surface_points(&self) -> Vec<SurfacePoint> {
        self.model.interface.points(&self.model.mesh.nodes)
    }

    /// Sets the external tractions (Pa, force per current area) at the
    /// interface quadrature points, quad-major as in [`Self::surface_points`].
    /// They act from the next step on until replaced.
    pub fn set_point_tractions(&mut self, t: &[Vec3]) -> Result<(), SolidError> {
        LengthMismatch::check("surface point tractions", t.len(), self.model.interface.n_points())?;
        self.state.point_tractions.copy_from_slice(t);
        Ok(())
    }

    /// Sets external tractions per interface node (local numbering of
    /// `InterfaceSurface::local`, Pa); interpolated to the quadrature points.
    pub fn set_node_tractions(&mut self, t: &[Vec3]) -> Result<(), SolidError> {
        LengthMismatch::check("interface node tractions", t.len(), self.model.interface.local.nodes.len())?;
        let p = self.model.interface.nodal_to_points(t);
        self.state.point_tractions = p;
        Ok(())
    }

    /// The point tractions in force, Pa.
    pub fn point_tractions(&self) -> &[Vec3] {
        &self.state.point_tractions
    }

    /// Sets extra external nodal forces (N, one per mesh node).
    pub fn set_nodal_forces(&mut self, f: &[Vec3]) -> Result<(), SolidError> {
        LengthMismatch::check("nodal forces", f.len(), self.model.mesh.n_nodes())?;
        self.state.nodal_forces.copy_from_slice(f);
        Ok(())
    }

    /// Sets the linear model of the adhesion that came with the nodal forces
    /// ([`LinearWall`], built about the current positions): within the
    /// steps that follow, a node's external force is its nodal force minus
    /// the model's spring force at its position, until the next call.
    pub fn set_wall(&mut self, wall: LinearWall) {
        self.state.wall = wall;
    }

    /// The adhesion's linear model in force ([`Self::set_wall`]).
    pub fn wall(&self) -> &LinearWall {
        &self.state.wall
    }

    /// The explicit step the wall's springs allow, s
    /// ([`LinearWall::stable_dt_s`]; infinite without them).
    pub fn wall_stable_dt_s(&self) -> f64 {
        self.state.wall.stable_dt_s(&self.model.mass)
    }

    /// Total external force of the tractions and nodal forces in force at the
    /// current positions, N.
    pub fn total_external_force(&self) -> Vec3 {
        self.external_forces(&self.state.positions).iter().sum()
    }

    /// The force the supports (fixed base and rollers) exert on the body,
    /// -sum (I - P)(f_int + f_ext) over constrained nodes, at the current
    /// state, N. In a static equilibrium it balances the applied loads.
    pub fn reaction_force(&self) -> Vec3 {
        self.reaction_over(&self.model.fixed_nodes)
    }

    /// The reaction of the nodes of one node set (e.g. "base"), N.
    pub fn reaction_force_on(&self, node_set: &str) -> Result<Vec3, SolidError> {
        Ok(self.reaction_over(&node_set_ref(&self.model.mesh, node_set)?))
    }

    fn reaction_over(&self, nodes: &[usize]) -> Vec3 {
        let mut r = Vec3::zeros();
        for &i in nodes {
            let c = &self.model.constraints[i];
            let f = self.state.internal[i] + self.state.external[i];
            r -= f - c.free * f;
        }
        r
    }

    /// Internal (bulk + membrane) nodal forces at the current state, N.
    pub fn internal_forces_now(&self) -> &[Vec3] {
        &self.state.internal
    }

    fn install<R: Send>(&self, op: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(p) => p.install(op),
            None => op(),
        }
    }

    /// Bulk and membrane forces at `x` into the scratch buffer (the state is
    /// untouched until [`Self::commit_internal`]); returns (strain energy,
    /// surface energy) or the first failing element.
    fn internal_forces(&mut self, x: &[Vec3]) -> Result<(f64, f64), (usize, Cause)> {
        let mesh = &self.model.mesh;
        let geom = &self.model.geom;
        let mat = self.model.cfg.material;
        let surf = self.model.cfg.surface;
        let membranes = &self.model.membranes;
        let elem_buf = &mut self.elem_buf;
        let memb_buf = &mut self.memb_buf;
        let pool = self.pool.clone();
        let mut run = move || {
            elem_buf.par_iter_mut().enumerate().with_min_len(32).for_each(|(e, out)| {
                let xe = mesh.elements[e].map(|n| x[n]);
                *out = element_forces(&geom[e], &xe, &mat);
            });
            memb_buf.par_iter_mut().enumerate().with_min_len(32).for_each(|(k, out)| {
                let m = &membranes[k];
                *out = m.forces(&m.nodes.map(|n| x[n]), &surf);
            });
        };
        match &pool {
            Some(p) => p.install(run),
            None => run(),
        }
        // Serial scatter in element order: bitwise reproducible.
        let f = &mut self.scratch.f_int;
        f.resize(self.model.mesh.n_nodes(), Vec3::zeros());
        f.iter_mut().for_each(|v| *v = Vec3::zeros());
        let mut strain = 0.0;
        for (e, out) in self.elem_buf.iter().enumerate() {
            if !(out.min_det > 0.0) {
                return Err((
                    e,
                    if out.min_det.is_finite() {
                        Cause::Inverted {
                            measure: format!("det F = {:e} <= 0", out.min_det),
                        }
                    } else {
                        Cause::NonFinite { what: "position or force" }
                    },
                ));
            }
            for a in 0..8 {
                f[self.model.mesh.elements[e][a]] += out.f[a];
            }
            strain += out.energy;
        }
        let mut surface = 0.0;
        for (k, out) in self.memb_buf.iter().enumerate() {
            let m = &self.model.membranes[k];
            if !(out.min_js > 0.0) {
                return Err((
                    m.element,
                    Cause::Inverted {
                        measure: format!("surface area ratio J_s = {:e} <= 0", out.min_js),
                    },
                ));
            }
            for a in 0..4 {
                f[m.nodes[a]] += out.f[a];
            }
            surface += out.energy;
        }
        if !(strain.is_finite() && surface.is_finite()) {
            let e = self.elem_buf.iter().position(|o| !o.energy.is_finite()).unwrap_or(0);
            return Err((e, Cause::NonFinite { what: "energy" }));
        }
        Ok((strain, surface))
    }

    /// Makes the forces of the last successful [`Self::internal_forces`] the state's.
    fn commit_internal(&mut self) {
        std::mem::swap(&mut self.state.internal, &mut self.scratch.f_int);
    }

    fn external_forces(&self, x: &[Vec3]) -> Vec<Vec3> {
        let mut f = vec![Vec3::zeros(); x.len()];
        self.external_forces_into(x, &mut f);
        f
    }

    fn external_forces_into(&self, x: &[Vec3], f: &mut [Vec3]) {
        f.copy_from_slice(&self.state.nodal_forces);
        self.state.wall.subtract_spring_forces(x, f);
        self.model.interface.add_traction_forces(x, &self.state.point_tractions, f);
    }

    /// a = P M^-1 (f_int + f_ext).
    fn accelerations(constraints: &[NodeConstraint], mass: &[f64], fint: &[Vec3], fext: &[Vec3], out: &mut [Vec3]) {
        for i in 0..out.len() {
            out[i] = constraints[i].free * ((fint[i] + fext[i]) / mass[i]);
        }
    }

    fn unstable(&self, element: usize, cause: Cause, dt: f64) -> SolidError {
        let centre: Vec3 = self.model.mesh.elements[element.min(self.model.mesh.n_elements() - 1)]
            .iter()
            .map(|&n| self.state.positions[n])
            .sum::<Vec3>()
            / 8.0;
        SolidError::Unstable(Box::new(Instability {
            solver: "solid",
            step: self.state.step,
            time_s: self.state.time_s,
            cause,
            element: Some(element),
            node: None,
            position_m: centre,
            stable_dt_s: self.model.stable.stable_s,
            dt_s: dt,
        }))
    }

    /// Advances one step of `dt` seconds (module docs). On an instability
    /// (non-finite value, inverted element, runaway speed) the state is left
    /// at the start of the step and [`SolidError::Unstable`] names the step,
    /// element, position and the stable dt.
    pub fn step(&mut self, dt: f64) -> Result<StepInfo, SolidError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SolidError::input("time.dt_s", dt, "a positive time step in s"));
        }
        let n = self.model.mesh.n_nodes();
        let mut sc = std::mem::take(&mut self.scratch);
        sc.resize(n);
        // a_n from the loads in force now, at x_n.
        self.external_forces_into(&self.state.positions, &mut sc.fext0);
        Self::accelerations(
            &self.model.constraints,
            &self.model.mass,
            &self.state.internal,
            &sc.fext0,
            &mut sc.a,
        );
        let damp = 1.0 / (1.0 + 0.5 * self.model.cfg.damping_per_s * dt);
        for i in 0..n {
            sc.vh[i] = (self.state.velocities[i] + sc.a[i] * (0.5 * dt)) * damp;
            sc.x1[i] = self.state.positions[i] + sc.vh[i] * dt;
        }
        // f_int at x_{n+1}, into the scratch force buffer.
        let f_int = std::mem::take(&mut sc.f_int);
        self.scratch.f_int = f_int;
        let forces = self.internal_forces(&sc.x1);
        let (strain, surf) = match forces {
            Ok(v) => v,
            Err((e, cause)) => {
                sc.f_int = std::mem::take(&mut self.scratch.f_int);
                self.scratch = sc;
                return Err(self.unstable(e, cause, dt));
            }
        };
        self.external_forces_into(&sc.x1, &mut sc.fext1);
        Self::accelerations(&self.model.constraints, &self.model.mass, &self.scratch.f_int, &sc.fext1, &mut sc.a);
        let mut work = 0.0;
        let mut loss = 0.0;
        let mut vmax: f64 = 0.0;
        let mut worst = usize::MAX;
        for i in 0..n {
            let v1 = (sc.vh[i] + sc.a[i] * (0.5 * dt)) * damp;
            work += 0.5 * (sc.fext0[i] + sc.fext1[i]).dot(&(sc.x1[i] - self.state.positions[i]));
            loss += self.model.cfg.damping_per_s * self.model.mass[i] * sc.vh[i].norm_squared() * dt;
            let s = v1.norm();
            if !(s.is_finite() && sc.x1[i].iter().all(|c| c.is_finite())) {
                worst = i;
                vmax = f64::NAN;
                break;
            }
            if s > vmax {
                vmax = s;
                worst = i;
            }
            sc.v1[i] = v1;
        }
        let limit = self.model.cfg.runaway_speed_fraction * self.model.cfg.material.dilatational_wave_speed();
        if !(vmax <= limit) {
            let cause = if vmax.is_nan() {
                Cause::NonFinite {
                    what: "position or velocity",
                }
            } else {
                Cause::RunawaySpeed {
                    speed_m_per_s: vmax,
                    limit_m_per_s: limit,
                }
            };
            let element = if worst == usize::MAX { 0 } else { self.model.node_element[worst] };
            sc.f_int = std::mem::take(&mut self.scratch.f_int);
            self.scratch = sc;
            return Err(self.unstable(element, cause, dt));
        }
        // Commit: the old state's vectors become next step's scratch.
        self.commit_internal();
        std::mem::swap(&mut self.state.positions, &mut sc.x1);
        std::mem::swap(&mut self.state.velocities, &mut sc.v1);
        std::mem::swap(&mut self.state.external, &mut sc.fext1);
        sc.f_int = std::mem::take(&mut self.scratch.f_int);
        self.scratch = sc;
        let e = &mut self.state.energies;
        e.strain_j = strain;
        e.surface_j = surf;
        e.external_work_j += work;
        e.damping_loss_j += loss;
        self.state.time_s += dt;
        self.state.step += 1;
        Ok(StepInfo {
            time_s: self.state.time_s,
            max_speed_m_per_s: vmax,
        })
    }

    /// The stable time step (module docs) of the reference configuration.
    fn compute_stable_dt(&self) -> StableDt {
        let mat = self.model.cfg.material;
        let c = mat.dilatational_wave_speed();
        let mesh = &self.model.mesh;
        // Membrane quads per element.
        let mut memb_of: Vec<Vec<usize>> = vec![Vec::new(); mesh.n_elements()];
        for (k, m) in self.model.membranes.iter().enumerate() {
            memb_of[m.element].push(k);
        }
        let per_elem: Vec<(f64, f64)> = self.install(|| {
            (0..mesh.n_elements())
                .into_par_iter()
                .map(|e| {
                    let x0 = mesh.element_coords(e);
                    // L_e = V_e / A_max.
                    let vol: f64 = self.model.geom[e].dv.iter().sum();
                    let amax = fem::hex8::FACES
                        .iter()
                        .map(|f| {
                            let p = f.map(|a| x0[a]);
                            0.5 * (p[2] - p[0]).cross(&(p[3] - p[1])).norm()
                        })
                        .fold(0.0, f64::max);
                    let le = vol / amax;
                    // Element lumped mass and stiffness (bulk + its membranes).
                    let m = fem::mass::element_lumped_mass(&x0, mat.density_kg_per_m3).expect("checked at construction");
                    let mut k = element_tangent(&self.model.geom[e], &x0, &mat);
                    for &mk in &memb_of[e] {
                        let mq = &self.model.membranes[mk];
                        let km = mq.tangent(&mq.nodes.map(|n| mesh.nodes[n]), &self.model.cfg.surface);
                        let local = mq
                            .nodes
                            .map(|n| mesh.elements[e].iter().position(|&g| g == n).expect("face node in element"));
                        for a in 0..4 {
                            for b in 0..4 {
                                for i in 0..3 {
                                    for j in 0..3 {
                                        k[(3 * local[a] + i, 3 * local[b] + j)] += km[(3 * a + i, 3 * b + j)];
                                    }
                                }
                            }
                        }
                    }
                    // omega^2 = eigenvalues of M^-1/2 K M^-1/2.
                    let s = SVector::<f64, 24>::from_fn(|r, _| 1.0 / m[r / 3].sqrt());
                    let a = SMatrix::<f64, 24, 24>::from_fn(|r, cc| k[(r, cc)] * s[r] * s[cc]);
                    let w2 = a.symmetric_eigenvalues().iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
                    (le, 2.0 / w2.sqrt())
                })
                .collect()
        });
        let mut out = StableDt {
            wave_estimate_s: f64::INFINITY,
            eigen_bound_s: f64::INFINITY,
            stable_s: f64::INFINITY,
            min_element_length_m: f64::INFINITY,
            wave_speed_m_per_s: c,
            limiting_element: 0,
        };
        for (e, &(le, dte)) in per_elem.iter().enumerate() {
            out.min_element_length_m = out.min_element_length_m.min(le);
            out.wave_estimate_s = out.wave_estimate_s.min(le / c);
            let dt = dte.min(le / c);
            if dt < out.stable_s {
                out.stable_s = dt;
                out.limiting_element = e;
            }
            out.eigen_bound_s = out.eigen_bound_s.min(dte);
        }
        out
    }

    /// Bulk element tangent at the current positions (for the static solver).
    pub(crate) fn element_tangent_now(&self, e: usize) -> SMatrix<f64, 24, 24> {
        let xe = self.model.mesh.elements[e].map(|n| self.state.positions[n]);
        element_tangent(&self.model.geom[e], &xe, &self.model.cfg.material)
    }

    /// Membrane quads (node indices) and their tangents at the current positions.
    pub(crate) fn membrane_tangents_now(&self) -> Vec<([usize; 4], SMatrix<f64, 12, 12>)> {
        let x = &self.state.positions;
        self.install(|| {
            self.model
                .membranes
                .par_iter()
                .map(|m| (m.nodes, m.tangent(&m.nodes.map(|n| x[n]), &self.model.cfg.surface)))
                .collect()
        })
    }

    /// Evaluates internal and external forces at `x` without stepping and
    /// stores `x` as the current state with zero velocity (static solver).
    pub(crate) fn set_static_positions(&mut self, x: Vec<Vec3>) -> Result<(), SolidError> {
        let (strain, surf) = self.internal_forces(&x).map_err(|(e, c)| self.unstable(e, c, 0.0))?;
        self.commit_internal();
        self.state.positions = x;
        self.state.velocities.iter_mut().for_each(|v| *v = Vec3::zeros());
        self.state.energies.strain_j = strain;
        self.state.energies.surface_j = surf;
        let ext = self.external_forces(&self.state.positions);
        self.state.external = ext;
        Ok(())
    }

    /// Out-of-balance force f_int + f_ext projected on the free directions, per node, N.
    pub(crate) fn residual(&self) -> Vec<Vec3> {
        (0..self.model.mesh.n_nodes())
            .map(|i| self.model.constraints[i].free * (self.state.internal[i] + self.state.external[i]))
            .collect()
    }

    /// Element of a node (the first that contains it).
    pub fn element_of_node(&self, node: usize) -> usize {
        self.model.node_element[node]
    }
}

fn node_set_ref(mesh: &HexMesh, name: &str) -> Result<Vec<usize>, SolidError> {
    node_set(mesh, name)
}
