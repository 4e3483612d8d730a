//! The explicit Lagrangian liquid solver: lumped mass, central differences.
//!
//! ## Time integration
//! Central differences in leapfrog form (Belytschko, Liu & Moran, box 6.1):
//! the state holds positions `x^n` and mid-step velocities `v^{n-1/2}`; one
//! [`LiquidSolver::step`] evaluates the nodal forces
//! `F^n = F_int(x^n, v^{n-1/2}) + F_cap(x^n) + F_ext` and advances
//!
//! ```text
//! v^{n+1/2} = v^{n-1/2} + dt M^-1 F^n,      x^{n+1} = x^n + dt v^{n+1/2},
//! ```
//!
//! with a half kick on the very first step (`v^{1/2} = v^0 + dt/2 M^-1 F^0`).
//! When the step changes (a coupler may choose a new dt each step) the kick
//! spans the mean of the old and new step, `(dt_old + dt_new) / 2`, the
//! variable-step central difference; with `dt_old = 0` this is the first
//! step's half kick.
//! The viscous stress uses the lagged velocity `v^{n-1/2}` (standard for
//! explicit codes; the stable step below accounts for it). Because every
//! force here is the divergence of a symmetric stress or the gradient of a
//! rigid-motion invariant energy, linear momentum `Σ m v` and angular momentum
//! `Σ m x^n × v^{n-1/2}` are conserved to round-off.
//!
//! ## Determinism
//! The element and face loops run in parallel (rayon) into per-element
//! buffers; each node then sums its contributions in ascending element (face)
//! order through a fixed adjacency list. That is the same floating-point sum a
//! serial scatter in element order performs, so results are bitwise identical
//! for any number of threads. Scalar diagnostics are summed serially.
//!
//! ## Model, state, loads and scratch
//! [`LiquidModel`] is what never changes (mesh, adjacency, material);
//! [`LiquidState`] is everything a step or a rezone changes (positions,
//! velocities, and the [`MassMetric`]: reference element volumes and lumped
//! masses, which only a rezone, [`crate::rezone`], changes), so a checkpoint is a copy of
//! it ([`LiquidSolver::checkpoint`], [`LiquidSolver::restore`]); the loads in
//! force (external nodal forces, face wetting weights) are inputs a coupler
//! sets before each step through [`LiquidSolver::set_external_forces`] or
//! [`LiquidSolver::add_surface_tractions`] (tractions at the points of
//! [`LiquidSolver::surface_points`], Pa); the scratch buffers only hold the
//! latest force evaluation. Quantities that need forces (energies, pressures,
//! the velocity at the current time) are read from an [`Evaluation`], which
//! [`LiquidSolver::evaluate`] computes from the current state: there is no
//! cached result that could be stale.

use crate::capillarity::{self, FaceWetting};
use crate::config::{LiquidConfig, TimeStepChoice};
use crate::element::{self, ElementResponse, KernelMaterial};
use crate::error::LiquidError;
use crate::Vec3;
use fem::{HexMesh, Quad, SurfacePoint, SurfaceQuadrature};
use interface::adhesion::WettedAreaRule;
use interface::exchange::LengthMismatch;
use interface::guard::{Cause, Instability, COLLAPSED_STEP_FRACTION};
use rayon::prelude::*;
use std::sync::Arc;

/// Elements per rayon task; small enough to balance two threads on mesh 1.
const ELEMENT_CHUNK: usize = 64;
/// Nodes per rayon task in the gather.
const NODE_CHUNK: usize = 256;
/// Highest frequency of the mean-dilatation hex8 grid, in units of c / h (see [`StableTimeStep`]).
pub const C_WAVE: f64 = 2.5;
/// Highest viscous damping rate of the hex8 grid, in units of nu_L / h² (see [`StableTimeStep`]).
pub const C_VISCOUS: f64 = 4.4;

/// The checkpointable state of the liquid: everything that changes in a step.
#[derive(Clone, Debug, PartialEq)]
pub struct LiquidState {
    /// Number of steps taken.
    pub step: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// Nodal positions x^n, m.
    pub positions_m: Vec<Vec3>,
    /// Nodal velocities: v^0 before the first step, v^{n-1/2} after, m/s.
    pub velocities_m_per_s: Vec<Vec3>,
    /// Work done on the liquid by external forces so far, J.
    pub external_work_j: f64,
    /// The previous step's dt, s (0 before the first step).
    pub previous_dt_s: f64,
    /// The mass distribution over the mesh: fixed by the steps, changed by a
    /// rezone ([`LiquidSolver::rezone`]), so part of a checkpoint (shared,
    /// a checkpoint copies a pointer).
    pub metric: Arc<MassMetric>,
}

/// How the liquid's mass is spread over its mesh: the reference element
/// volumes and the lumped nodal masses. Built from the mesh's reference
/// configuration; a rezone remaps it onto the relocated nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct MassMetric {
    /// Reference element volumes V_e (where p = 0; J̄_e = v_e / V_e), m³.
    /// Element `e` holds the mass rho_0 V_e.
    pub ref_volume: Vec<f64>,
    /// Each element's row-sum lumped mass at its eight nodes, kg
    /// (they sum to rho_0 V_e).
    pub element_mass: Vec<[f64; 8]>,
    /// Lumped nodal masses `m_a = Σ_e m_{e,a}`, summed in element order, kg.
    pub mass: Vec<f64>,
    /// 1 / m_a, 1/kg.
    pub inv_mass: Vec<f64>,
}

impl MassMetric {
    /// Assembles the nodal masses from per-element shares
    /// ([`fem::mass::assemble_lumped_mass`]: the sum `fem::mass::lumped_mass`
    /// forms, bit for bit).
    pub fn assemble(elements: &[[usize; 8]], ref_volume: Vec<f64>, element_mass: Vec<[f64; 8]>, n_nodes: usize) -> Self {
        let mass = fem::mass::assemble_lumped_mass(elements, &element_mass, n_nodes);
        let inv_mass = mass.iter().map(|m| 1.0 / m).collect();
        Self {
            ref_volume,
            element_mass,
            mass,
            inv_mass,
        }
    }
}

/// Which bound limits the stable time step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepLimit {
    /// The damped dilatational wave in the bulk.
    Bulk,
    /// Capillary waves on the free surface.
    Capillary,
}

/// Stable time step estimate for explicit central differences.
///
/// Per element, with the characteristic length `h = min_d h_d`, the least
/// of the thicknesses `h_d = v_e / A_d` across its three pairs of opposite
/// faces (`A_d` the pair's mean area; `h` is the edge for a cube, and a thin
/// element is limited by its thin direction alone: on the flattened cells
/// under a spread drop, 0.105 x 0.90 x 0.90 nm, the viscous rate is
/// 3.1 nu_L / h_z^2 by power iteration, where the mean of 1/h_d^2 would
/// give 1.5 and a step twice the stable one), dilatational wave
/// speed `c = sqrt(kappa / rho)` and longitudinal kinematic viscosity
/// `nu_L = 2 mu / rho` (eq. 2.3 gives `mu (L + L^T)`: shear viscosity mu and
/// bulk viscosity 2 mu / 3, so `4/3 mu + 2/3 mu = 2 mu`):
///
/// * per element, highest frequency `omega_e = C_WAVE c / h` and highest
///   viscous damping rate `lambda_e = C_VISCOUS nu_L / h^2`;
/// * per node (a nodal time step: a small element next to large ones
///   shares the node's mass with them), the mass-weighted means
///   `omega_a^2 = Σ_e m_e omega_e^2 / m_a` and `lambda_a = Σ_e m_e lambda_e / m_a`
///   over the node's elements, `m_e = rho V_e / 8`;
/// * undamped bound `wave = 2 / omega_a`, purely viscous bound `viscous = 2 / lambda_a`;
/// * both together, for the lagged viscous velocity of the leapfrog scheme
///   (the same bound as for a damped oscillator, damping ratio
///   `xi = lambda / (2 omega)`): `bulk = (2 / omega)(sqrt(1 + xi^2) - xi)`;
/// * capillary waves on a surface face of size `h_s = sqrt(A_f)`:
///   `capillary = sqrt(rho h_s^3 / (2 pi gamma))`.
///
/// `dt_s = min(bulk, capillary)`; the run uses it times the safety factor.
/// The constants are the spectral radii of the assembled operators
/// (`M^-1 K` and `M^-1 C`, by power iteration) on a uniform grid of cubes,
/// 2.35 c/h and 4.0 nu_L/h^2, rounded up by 6 % and 10 %. On the distorted
/// cells of a cube-sphere the estimate stays below the true bounds (test
/// `stable_step_bounds_the_spectrum`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StableTimeStep {
    /// The stable step, min over nodes of the bulk bound and the capillary bound, s.
    pub dt_s: f64,
    /// Smallest undamped wave bound `2 / omega_a`, s.
    pub wave_s: f64,
    /// Smallest purely viscous bound `2 / lambda_a`, s (inf without viscosity).
    pub viscous_s: f64,
    /// Capillary-wave bound, s (inf without surface tension).
    pub capillary_s: f64,
    /// The node with the smallest bulk bound.
    pub node: usize,
    /// The smallest element at that node.
    pub element: usize,
    /// That element's characteristic length h, m.
    pub length_m: f64,
    /// Which bound is the limit.
    pub limit: StepLimit,
}

/// Node-to-contribution adjacency (compressed rows), ascending in element order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Adjacency {
    offsets: Vec<usize>,
    /// Flat slots `owner * width + local`.
    slots: Vec<u32>,
}

impl Adjacency {
    fn build(n_nodes: usize, conn: impl Iterator<Item = impl AsRef<[usize]>>, width: usize) -> Self {
        let mut rows: Vec<Vec<u32>> = vec![Vec::new(); n_nodes];
        for (owner, c) in conn.enumerate() {
            for (local, &n) in c.as_ref().iter().enumerate() {
                rows[n].push((owner * width + local) as u32);
            }
        }
        let mut offsets = Vec::with_capacity(n_nodes + 1);
        let mut slots = Vec::new();
        offsets.push(0);
        for r in rows {
            slots.extend_from_slice(&r);
            offsets.push(slots.len());
        }
        Self { offsets, slots }
    }

    #[inline]
    pub(crate) fn row(&self, n: usize) -> &[u32] {
        &self.slots[self.offsets[n]..self.offsets[n + 1]]
    }
}

/// Wall time spent in each phase of the steps so far (for the benchmark).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Element kernel (pressure and viscous forces), s.
    pub elements_s: f64,
    /// Surface faces (capillary forces), s.
    pub faces_s: f64,
    /// Gather of nodal forces in element order, s.
    pub gather_s: f64,
    /// Guards, kick, drift and energy checks, s.
    pub update_s: f64,
    /// Force evaluations counted.
    pub evaluations: u64,
}

/// Per-face result of one force evaluation.
#[derive(Clone, Copy, Debug, Default)]
struct FaceResponse {
    area_m2: f64,
    energy_j: f64,
    force: [Vec3; 4],
}

/// What never changes during a run: the mesh (connectivity and the
/// reference configuration a rezone displaces from), its adjacency and the
/// material.
#[derive(Clone, Debug)]
pub struct LiquidModel {
    pub(crate) config: LiquidConfig,
    kernel: KernelMaterial,
    pub(crate) mesh: HexMesh,
    pub(crate) faces: Vec<Quad>,
    pub(crate) node_elements: Adjacency,
    pub(crate) node_faces: Adjacency,
}

/// The loads in force: set before a step, held until changed.
#[derive(Clone, Debug)]
pub(crate) struct Loads {
    external_force: Vec<Vec3>,
    pub(crate) wetting: Vec<FaceWetting>,
    /// How the faces' wetted area is integrated (`wetting`'s points).
    pub(crate) wetting_rule: WettedAreaRule,
}

/// Buffers of one force evaluation (per element, per face, per node).
#[derive(Clone, Debug)]
struct Scratch {
    elem: Vec<ElementResponse>,
    face: Vec<FaceResponse>,
    internal_force: Vec<Vec3>,
    surface_force: Vec<Vec3>,
}

/// The liquid droplet solver. See the module docs.
#[derive(Clone, Debug)]
pub struct LiquidSolver {
    pub(crate) model: LiquidModel,
    pub(crate) state: LiquidState,
    pub(crate) loads: Loads,
    scratch: Scratch,
    dt: f64,
    initial_stable: StableTimeStep,
    initial_energy_j: f64,
    times: PhaseTimes,
}

/// The energies of a liquid state, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// Kinetic energy of the stored velocities, J.
    pub kinetic_j: f64,
    /// Stored volumetric energy (2.3), J.
    pub stored_j: f64,
    /// Surface energy Σ_f gamma_f A_f, J.
    pub surface_j: f64,
}

/// The forces of one state and what follows from them. Borrowed from the
/// solver that computed it ([`LiquidSolver::evaluate`]), so it is always the
/// evaluation of the current state.
#[derive(Clone, Copy)]
pub struct Evaluation<'a> {
    model: &'a LiquidModel,
    state: &'a LiquidState,
    loads: &'a Loads,
    scratch: &'a Scratch,
}

impl LiquidModel {
    /// Nodal stable time step bounds at positions `x` (see [`StableTimeStep`]).
    pub fn stable_time_step(&self, x: &[Vec3], metric: &MassMetric) -> StableTimeStep {
        let m = &self.config.material;
        let rho = m.density_kg_per_m3;
        let c = m.wave_speed_m_per_s();
        let nu_l = 2.0 * m.viscosity_pa_s / rho;
        // Per element: h, omega_e^2 and lambda_e, weighted by the element's
        // mass share rho V_e / 8 at each of its nodes.
        let n_nodes = x.len();
        let mut omega2_m = vec![0.0; n_nodes];
        let mut lambda_m = vec![0.0; n_nodes];
        // 1 / h_e^2 per element in parallel, then scattered to the nodes in
        // element order (deterministic).
        let inv_h2_elem: Vec<f64> = self
            .mesh
            .elements
            .par_iter()
            .with_min_len(ELEMENT_CHUNK)
            .map(|conn| {
                let xe = conn.map(|n| x[n]);
                let vol = element::volume_and_gradient(&xe).0;
                // Thickness across each pair of opposite faces, h_d = v_e / mean area.
                let area = |f: usize| capillarity::quad_area(&fem::hex8::FACES[f].map(|a| xe[a]));
                (0..3)
                    .map(|d| ((0.5 * (area(2 * d) + area(2 * d + 1))) / vol).powi(2))
                    .fold(0.0, f64::max)
            })
            .collect();
        let mut h_elem = Vec::with_capacity(self.mesh.elements.len());
        for (e, (conn, &inv_h2)) in self.mesh.elements.iter().zip(&inv_h2_elem).enumerate() {
            h_elem.push(1.0 / inv_h2.sqrt());
            let share = rho * metric.ref_volume[e] / 8.0;
            for &n in conn {
                omega2_m[n] += share * (C_WAVE * c).powi(2) * inv_h2;
                lambda_m[n] += share * C_VISCOUS * nu_l * inv_h2;
            }
        }
        let mut best = (f64::INFINITY, 0usize);
        let mut wave = f64::INFINITY;
        let mut viscous = f64::INFINITY;
        for n in 0..n_nodes {
            let omega = (omega2_m[n] / metric.mass[n]).sqrt();
            let lambda = lambda_m[n] / metric.mass[n];
            let xi = lambda / (2.0 * omega);
            let bulk = (2.0 / omega) * ((1.0 + xi * xi).sqrt() - xi);
            wave = wave.min(2.0 / omega);
            if lambda > 0.0 {
                viscous = viscous.min(2.0 / lambda);
            }
            if bulk < best.0 || bulk.is_nan() {
                best = (bulk, n);
            }
        }
        let node = best.1;
        let element = self
            .node_elements
            .row(node)
            .iter()
            .map(|&s| s as usize / 8)
            .min_by(|&a, &b| h_elem[a].total_cmp(&h_elem[b]))
            .unwrap_or(0);
        let gamma = self
            .config
            .capillarity
            .gamma_gl_n_per_m
            .max(self.config.capillarity.gamma_w_n_per_m.abs());
        let capillary = if gamma > 0.0 {
            self.faces
                .iter()
                .map(|q| {
                    let hs = capillarity::quad_area(&q.nodes.map(|n| x[n])).max(0.0).sqrt();
                    (rho * hs.powi(3) / (2.0 * std::f64::consts::PI * gamma)).sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        } else {
            f64::INFINITY
        };
        let (dt_s, limit) = if capillary < best.0 {
            (capillary, StepLimit::Capillary)
        } else {
            (best.0, StepLimit::Bulk)
        };
        StableTimeStep {
            dt_s,
            wave_s: wave,
            viscous_s: viscous,
            capillary_s: capillary,
            node,
            element,
            length_m: h_elem[element],
            limit,
        }
    }

    /// The force evaluation of `state` under `loads` into `scratch`.
    fn evaluate(&self, state: &LiquidState, loads: &Loads, scratch: &mut Scratch, times: &mut PhaseTimes) {
        let t0 = std::time::Instant::now();
        let x = &state.positions_m;
        let v = &state.velocities_m_per_s;
        let elements = &self.mesh.elements;
        let ref_volume = &state.metric.ref_volume;
        let kernel = self.kernel;
        scratch
            .elem
            .par_iter_mut()
            .with_min_len(ELEMENT_CHUNK)
            .enumerate()
            .for_each(|(e, out)| {
                let conn = &elements[e];
                let xe = conn.map(|n| x[n]);
                let ve = conn.map(|n| v[n]);
                *out = element::element_response(&xe, &ve, ref_volume[e], &kernel);
            });
        let t1 = std::time::Instant::now();
        let cap = self.config.capillarity;
        let faces = &self.faces;
        let (wetting, rule) = (&loads.wetting, &loads.wetting_rule);
        scratch
            .face
            .par_iter_mut()
            .with_min_len(ELEMENT_CHUNK)
            .enumerate()
            .for_each(|(f, out)| {
                let xf = faces[f].nodes.map(|n| x[n]);
                let (area_m2, energy_j, force) =
                    capillarity::face_response_wetted(&xf, cap.gamma_gl_n_per_m, cap.gamma_w_n_per_m, &wetting[f], rule);
                *out = FaceResponse { area_m2, energy_j, force };
            });
        let t2 = std::time::Instant::now();
        let elem = &scratch.elem;
        let node_elements = &self.node_elements;
        scratch
            .internal_force
            .par_iter_mut()
            .with_min_len(NODE_CHUNK)
            .enumerate()
            .for_each(|(n, f)| {
                let mut s = Vec3::zeros();
                for &slot in node_elements.row(n) {
                    let slot = slot as usize;
                    s += elem[slot / 8].force[slot % 8];
                }
                *f = s;
            });
        let face = &scratch.face;
        let node_faces = &self.node_faces;
        scratch
            .surface_force
            .par_iter_mut()
            .with_min_len(NODE_CHUNK)
            .enumerate()
            .for_each(|(n, f)| {
                let mut s = Vec3::zeros();
                for &slot in node_faces.row(n) {
                    let slot = slot as usize;
                    s += face[slot / 4].force[slot % 4];
                }
                *f = s;
            });
        let t3 = std::time::Instant::now();
        times.elements_s += (t1 - t0).as_secs_f64();
        times.faces_s += (t2 - t1).as_secs_f64();
        times.gather_s += (t3 - t2).as_secs_f64();
        times.evaluations += 1;
    }
}

impl LiquidSolver {
    /// Builds the solver on `mesh` (its nodes are the reference configuration,
    /// where p = 0) with every boundary face free (weight 0).
    ///
    /// # Panics
    /// On a configuration that breaks its documented ranges (a programming
    /// error: scenes are validated before they reach the solver).
    pub fn new(mesh: HexMesh, config: LiquidConfig) -> Result<Self, LiquidError> {
        config.assert_valid();
        let wetting_rule = WettedAreaRule::new(config.capillarity.wetted_area_points);
        if mesh.elements.is_empty() {
            return Err(LiquidError::Mesh("the mesh has no elements".into()));
        }
        mesh.check_orientation().map_err(|e| LiquidError::Mesh(e.to_string()))?;
        let rho = config.material.density_kg_per_m3;
        let n_nodes = mesh.nodes.len();
        // Row-sum lumped mass m_a = rho ∫ N_a dV in the reference configuration.
        let mut ref_volume = Vec::with_capacity(mesh.elements.len());
        let mut element_mass = Vec::with_capacity(mesh.elements.len());
        for e in 0..mesh.elements.len() {
            let xe = mesh.element_coords(e);
            let vol = element::volume_and_gradient(&xe).0;
            if vol.is_nan() || vol <= 0.0 {
                return Err(LiquidError::Mesh(format!("element {e} has non-positive volume {vol:e} m^3")));
            }
            ref_volume.push(vol);
            element_mass.push(
                fem::mass::element_lumped_mass(&xe, rho)
                    .map_err(|det| LiquidError::Mesh(format!("element {e} is inverted at a Gauss point (det {det:e})")))?,
            );
        }
        let metric = MassMetric::assemble(&mesh.elements, ref_volume, element_mass, n_nodes);
        if let Some(n) = metric.mass.iter().position(|&m| m.is_nan() || m <= 0.0) {
            return Err(LiquidError::Mesh(format!("node {n} belongs to no element (zero lumped mass)")));
        }
        let faces = mesh.boundary_quads();
        if faces.is_empty() {
            return Err(LiquidError::Mesh("the mesh has no boundary faces".into()));
        }
        let node_elements = Adjacency::build(n_nodes, mesh.elements.iter(), 8);
        let node_faces = Adjacency::build(n_nodes, faces.iter().map(|q| q.nodes), 4);
        let kernel = KernelMaterial {
            bulk_modulus_pa: config.material.bulk_modulus_pa,
            viscosity_pa_s: config.material.viscosity_pa_s,
        };
        let state = LiquidState {
            step: 0,
            time_s: 0.0,
            positions_m: mesh.nodes.clone(),
            velocities_m_per_s: vec![config.initial_velocity_m_per_s; n_nodes],
            external_work_j: 0.0,
            previous_dt_s: 0.0,
            metric: Arc::new(metric),
        };
        let n_faces = faces.len();
        let n_elements = mesh.elements.len();
        let model = LiquidModel {
            config,
            kernel,
            mesh,
            faces,
            node_elements,
            node_faces,
        };
        let initial_stable = model.stable_time_step(&state.positions_m, &state.metric);
        let dt = match model.config.time_step {
            TimeStepChoice::Auto { safety_factor } => safety_factor * initial_stable.dt_s,
            TimeStepChoice::Fixed { dt_s } => {
                if dt_s > initial_stable.dt_s {
                    tracing::warn!(
                        dt_s,
                        stable_dt_s = initial_stable.dt_s,
                        "fixed liquid time step exceeds the stable estimate"
                    );
                }
                dt_s
            }
        };
        let mut solver = Self {
            loads: Loads {
                external_force: vec![Vec3::zeros(); n_nodes],
                wetting: vec![FaceWetting::default(); n_faces],
                wetting_rule,
            },
            scratch: Scratch {
                elem: vec![
                    ElementResponse {
                        force: [Vec3::zeros(); 8],
                        volume_m3: 0.0,
                        min_det: 0.0
                    };
                    n_elements
                ],
                face: vec![FaceResponse::default(); n_faces],
                internal_force: vec![Vec3::zeros(); n_nodes],
                surface_force: vec![Vec3::zeros(); n_nodes],
            },
            model,
            state,
            dt,
            initial_stable,
            initial_energy_j: 0.0,
            times: PhaseTimes::default(),
        };
        let energy = {
            let e = solver.evaluate()?;
            e.kinetic_energy_j() + e.stored_energy_j() + e.surface_energy_j()
        };
        solver.initial_energy_j = energy;
        Ok(solver)
    }

    /// The model: mesh, adjacency, material; what never changes.
    pub fn model(&self) -> &LiquidModel {
        &self.model
    }

    /// The configuration in use.
    pub fn config(&self) -> &LiquidConfig {
        &self.model.config
    }

    /// The mesh: connectivity, sets and the reference node positions, m.
    pub fn mesh(&self) -> &HexMesh {
        &self.model.mesh
    }

    /// The smallest scaled Jacobian of any element at the current positions
    /// (`fem::quality::scaled_jacobian`: 1 for a brick however flat, falling
    /// as its corners shear, 0 for a collapsed corner, negative inverted).
    pub fn min_scaled_jacobian(&self) -> f64 {
        self.min_scaled_jacobian_at(&self.state.positions_m)
    }

    /// The smallest scaled Jacobian of the mesh with its nodes at `x` (m),
    /// as [`Self::min_scaled_jacobian`].
    pub fn min_scaled_jacobian_at(&self, x: &[Vec3]) -> f64 {
        self.scaled_jacobians_at(x).fold(f64::INFINITY, f64::min)
    }

    /// Each element's smallest corner scaled Jacobian with its nodes at `x`, in element order.
    fn scaled_jacobians_at<'a>(&'a self, x: &'a [Vec3]) -> impl Iterator<Item = f64> + 'a {
        self.model
            .mesh
            .elements
            .iter()
            .map(|e| fem::quality::scaled_jacobian(&e.map(|n| x[n])))
    }

    /// The element with the smallest scaled Jacobian at the current
    /// positions and that value (the lowest index among equals); `None`
    /// for a mesh without elements.
    pub fn worst_element(&self) -> Option<(usize, f64)> {
        self.scaled_jacobians_at(&self.state.positions_m)
            .enumerate()
            .fold(None, |best: Option<(usize, f64)>, (i, q)| match best {
                Some((_, b)) if q >= b || q.is_nan() => best,
                _ => Some((i, q)),
            })
    }

    /// Guard against a collapsing element ([`COLLAPSED_STEP_FRACTION`]):
    /// [`LiquidError::Unstable`] when `substep_s`, the substep a coupled
    /// step would take, has fallen below that fraction of the stable step
    /// at the start. The report names the node that sets the bulk step and
    /// its element, the two steps and the mesh's smallest corner scaled
    /// Jacobian (where the fold is).
    pub fn check_step_collapse(&self, substep_s: f64) -> Result<(), LiquidError> {
        let start = self.initial_stable.dt_s;
        // Not below (a NaN or infinite substep is not a collapse).
        let collapsed = substep_s < COLLAPSED_STEP_FRACTION * start;
        if !collapsed {
            return Ok(());
        }
        let now = self.stable_time_step();
        let fold = match self.worst_element() {
            Some((e, q)) => format!("; the mesh's smallest corner scaled Jacobian is {q:.3}, element {e}"),
            None => String::new(),
        };
        let mut error = self.instability(
            Cause::StepCollapsed {
                measure: format!(
                    "substep {substep_s:.3e} s against {start:.3e} s at the start, set at node {} of element {}{fold}: \
                     an element is being crushed, and each coupling step would take ever more substeps; \
                     liquid.stop_when_folded = true stops at a fold, liquid.rezone_below_quality may keep the \
                     mesh from folding",
                    now.node, now.element
                ),
            },
            Some(now.element),
            Some(now.node),
        );
        // The step it would take is the substep: no advice to lower dt.
        if let LiquidError::Unstable(i) = &mut error {
            i.dt_s = substep_s;
        }
        Err(error)
    }

    /// Guard for `liquid.stop_when_folded`: [`LiquidError::Unstable`] when an
    /// element's corner has folded (scaled Jacobian below zero) while its
    /// Gauss points may still be positive, which the step's own inversion
    /// guard does not catch. The report names the element, its centroid
    /// and the value; the state is left as it is.
    pub fn check_folded(&self) -> Result<(), LiquidError> {
        match self.worst_element() {
            Some((e, q)) if q < 0.0 => Err(self.instability(
                Cause::Folded {
                    measure: format!(
                        "smallest corner scaled Jacobian {q:.3}: its map is no longer one-to-one; in a scene \
                         with a substrate a rezone (liquid.rezone_below_quality) may keep the mesh from \
                         folding, a free drop may need a finer mesh or more viscosity; or leave \
                         liquid.stop_when_folded unset to run on with the fold"
                    ),
                },
                Some(e),
                None,
            )),
            _ => Ok(()),
        }
    }

    /// The liquid's boundary faces (outward oriented), in the order of
    /// [`fem::HexMesh::boundary_quads`]; per-face data is indexed alike.
    pub fn surface_faces(&self) -> &[Quad] {
        &self.model.faces
    }

    /// Lumped nodal masses, kg.
    pub fn masses(&self) -> &[f64] {
        &self.state.metric.mass
    }

    /// Reference element volumes V_e (where p = 0), m³; a rezone remaps them.
    pub fn reference_volumes(&self) -> &[f64] {
        &self.state.metric.ref_volume
    }

    /// The time step in use, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Sets the time step, s (e.g. the coupler's common step).
    ///
    /// # Panics
    /// If `dt_s` is not finite and positive (the coupler validates its step).
    pub fn set_dt(&mut self, dt_s: f64) {
        assert!(
            dt_s.is_finite() && dt_s > 0.0,
            "liquid time step must be finite and > 0 s, got {dt_s:e}"
        );
        self.dt = dt_s;
    }

    /// The stable step estimated when the solver was built, s.
    pub fn initial_stable_time_step(&self) -> StableTimeStep {
        self.initial_stable
    }

    /// Stable time step estimate at the current positions (see [`StableTimeStep`]).
    pub fn stable_time_step(&self) -> StableTimeStep {
        self.model.stable_time_step(&self.state.positions_m, &self.state.metric)
    }

    /// The current state (read-only).
    pub fn state(&self) -> &LiquidState {
        &self.state
    }

    /// A copy of the current state, to [`restore`](Self::restore) later.
    pub fn checkpoint(&self) -> LiquidState {
        self.state.clone()
    }

    /// Returns to a saved state. The loads and dt are not part of the state:
    /// set them again if they changed.
    pub fn restore(&mut self, state: LiquidState) -> Result<(), LiquidError> {
        let n = self.model.mesh.nodes.len();
        let n_elements = self.model.mesh.elements.len();
        for (what, got, expected) in [
            ("checkpoint positions", state.positions_m.len(), n),
            ("checkpoint velocities", state.velocities_m_per_s.len(), n),
            ("checkpoint nodal masses", state.metric.mass.len(), n),
            ("checkpoint reference volumes", state.metric.ref_volume.len(), n_elements),
        ] {
            if got != expected {
                return Err(LengthMismatch { what, got, expected }.into());
            }
        }
        self.state = state;
        Ok(())
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.state.time_s
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.state.step
    }

    /// Current nodal positions, m.
    pub fn positions(&self) -> &[Vec3] {
        &self.state.positions_m
    }

    /// Stored nodal velocities (v^{n-1/2} after the first step), m/s.
    pub fn velocities(&self) -> &[Vec3] {
        &self.state.velocities_m_per_s
    }

    /// External nodal forces applied every step until changed, N.
    pub fn external_forces(&self) -> &[Vec3] {
        &self.loads.external_force
    }

    /// Mutable external nodal forces, N (applied from the next step on).
    pub fn external_forces_mut(&mut self) -> &mut [Vec3] {
        &mut self.loads.external_force
    }

    /// Replaces the external nodal forces, N (one per node).
    pub fn set_external_forces(&mut self, forces_n: &[Vec3]) -> Result<(), LiquidError> {
        LengthMismatch::check("external nodal forces", forces_n.len(), self.loads.external_force.len())?;
        self.loads.external_force.copy_from_slice(forces_n);
        Ok(())
    }

    /// Removes every external force.
    pub fn clear_external_forces(&mut self) {
        self.loads.external_force.iter_mut().for_each(|f| *f = Vec3::zeros());
    }

    /// The 2x2 Gauss points of every surface face in the current
    /// configuration, face-major (four per face, in [`surface_faces`](Self::surface_faces) order).
    pub fn surface_points(&self) -> Vec<SurfacePoint> {
        fem::surface::gauss_points(&self.state.positions_m, &self.model.faces)
    }

    /// The points of `rule` (made for [`surface_faces`](Self::surface_faces))
    /// in the current configuration.
    pub fn surface_points_with(&self, rule: &SurfaceQuadrature) -> Vec<SurfacePoint> {
        rule.points(&self.state.positions_m, &self.model.faces)
    }

    /// Adds surface tractions, Pa, given at the points of
    /// [`surface_points`](Self::surface_points) (same order), to the external
    /// forces as consistent nodal forces `F_a = Σ_q N_a(q) t_q da_q`.
    pub fn add_surface_tractions(&mut self, tractions_pa: &[Vec3]) -> Result<(), LiquidError> {
        LengthMismatch::check("surface tractions", tractions_pa.len(), 4 * self.model.faces.len())?;
        fem::surface::add_traction_forces(
            &self.state.positions_m,
            &self.model.faces,
            tractions_pa,
            &mut self.loads.external_force,
        );
        Ok(())
    }

    /// Adds surface tractions, Pa, given at `points` (the points of `rule`
    /// now, [`surface_points_with`](Self::surface_points_with), same order), to
    /// the external forces as the rule's consistent nodal forces.
    pub fn add_surface_tractions_with(
        &mut self,
        rule: &SurfaceQuadrature,
        points: &[SurfacePoint],
        tractions_pa: &[Vec3],
    ) -> Result<(), LiquidError> {
        LengthMismatch::check("surface quadrature faces", rule.face_count(), self.model.faces.len())?;
        LengthMismatch::check("surface points", points.len(), rule.point_count())?;
        LengthMismatch::check("surface tractions", tractions_pa.len(), rule.point_count())?;
        rule.add_forces(&self.model.faces, points, tractions_pa, &mut self.loads.external_force);
        Ok(())
    }

    /// The wetting of each surface face in force (dry by default).
    pub fn face_wetting(&self) -> &[FaceWetting] {
        &self.loads.wetting
    }

    /// The resultant of the capillary forces that come from the wetted
    /// fractions' dependence on the gap, N: `-(gamma_w - gamma_GL) Σ_f
    /// ∂A_w,f/∂(gap points)` ([`FaceWetting::wetted_area_pull`]; the rest
    /// of the capillary forces has no resultant). It is an interaction with
    /// the solid: the solid feels its opposite.
    pub fn wetting_force(&self) -> Vec3 {
        self.wetting_force_of(self.loads.wetting.iter())
    }

    /// The same resultant for given wettings (in face order) at the current
    /// positions, N. With several solids it gives one solid's share (its
    /// part of the chain rule of the combined fraction,
    /// [`FaceWetting::share_beside`]).
    pub fn wetting_force_of<'a>(&self, wetting: impl Iterator<Item = &'a FaceWetting>) -> Vec3 {
        let cap = self.model.config.capillarity;
        let dg = cap.gamma_w_n_per_m - cap.gamma_gl_n_per_m;
        let x = &self.state.positions_m;
        let rule = &self.loads.wetting_rule;
        self.model
            .faces
            .iter()
            .zip(wetting)
            .filter(|(_, w)| w.dw_dc != Vec3::zeros() || !w.points.is_empty())
            .map(|(f, w)| -w.wetted_area_pull(&f.nodes.map(|n| x[n]), rule, dg))
            .sum()
    }

    /// How the faces' wetted area is integrated (the centroid by default).
    pub fn wetted_area_rule(&self) -> &WettedAreaRule {
        &self.loads.wetting_rule
    }

    /// Sets the wetting of each surface face (its wetted fraction w_f in
    /// [0, 1] and dw_f/dc) for the surface energy
    /// `Σ_f A_f [gamma_GL (1 - w_f) + gamma_w w_f]` and its exact gradient.
    pub fn set_face_wetting(&mut self, wetting: &[FaceWetting]) -> Result<(), LiquidError> {
        LengthMismatch::check("face wetting", wetting.len(), self.model.faces.len())?;
        if let Some((i, w)) = wetting.iter().enumerate().find(|(_, w)| !(0.0..=1.0).contains(&w.w)) {
            return Err(LiquidError::Input(format!("face {i}: wetted fraction {} outside [0, 1]", w.w)));
        }
        let points = self.loads.wetting_rule.points().len();
        if let Some((i, w)) = wetting
            .iter()
            .enumerate()
            .find(|(_, w)| !w.points.is_empty() && w.points.len() != points)
        {
            return Err(LiquidError::Input(format!(
                "face {i}: {} wetting points against the rule's {points}",
                w.points.len()
            )));
        }
        self.loads.wetting.clone_from_slice(wetting);
        Ok(())
    }

    /// Computes the forces of the current state and checks the element guard
    /// (no inverted element); the result is read through the [`Evaluation`].
    pub fn evaluate(&mut self) -> Result<Evaluation<'_>, LiquidError> {
        self.model.evaluate(&self.state, &self.loads, &mut self.scratch, &mut self.times);
        let t = std::time::Instant::now();
        let checked = self.check_elements();
        self.times.update_s += t.elapsed().as_secs_f64();
        checked?;
        Ok(self.evaluation())
    }

    /// Computes the forces of the current state without the guards, e.g. to
    /// write out the state a guard stopped at.
    pub fn evaluate_unchecked(&mut self) -> Evaluation<'_> {
        self.model.evaluate(&self.state, &self.loads, &mut self.scratch, &mut self.times);
        self.evaluation()
    }

    fn evaluation(&self) -> Evaluation<'_> {
        Evaluation {
            model: &self.model,
            state: &self.state,
            loads: &self.loads,
            scratch: &self.scratch,
        }
    }

    /// Kinetic, stored and surface energy of the current state, J, from a
    /// force evaluation into buffers of its own (so it needs no `&mut`, for
    /// observers between steps).
    pub fn energies(&self) -> Energies {
        let mut scratch = self.scratch.clone();
        self.model
            .evaluate(&self.state, &self.loads, &mut scratch, &mut PhaseTimes::default());
        let e = Evaluation {
            model: &self.model,
            state: &self.state,
            loads: &self.loads,
            scratch: &scratch,
        };
        Energies {
            kinetic_j: e.kinetic_energy_j(),
            stored_j: e.stored_energy_j(),
            surface_j: e.surface_energy_j(),
        }
    }

    /// Wall time per phase accumulated so far.
    pub fn phase_times(&self) -> PhaseTimes {
        self.times
    }

    /// Resets the accumulated phase times.
    pub fn reset_phase_times(&mut self) {
        self.times = PhaseTimes::default();
    }

    /// Guard: the first (lowest-index) inverted element.
    fn check_elements(&self) -> Result<(), LiquidError> {
        for (e, r) in self.scratch.elem.iter().enumerate() {
            if r.min_det.is_nan() || r.min_det <= 0.0 || !r.volume_m3.is_finite() {
                let cause = Cause::Inverted {
                    measure: format!(
                        "min det J = {:.3e} m^3, J-bar = {:.4}",
                        r.min_det,
                        r.volume_m3 / self.state.metric.ref_volume[e]
                    ),
                };
                return Err(self.instability(cause, Some(e), None));
            }
        }
        Ok(())
    }

    /// Guard: a non-finite total nodal force (internal, capillary or external).
    fn check_forces(&self) -> Result<(), LiquidError> {
        for n in 0..self.state.metric.mass.len() {
            let f = self.total_force(n);
            if !f.iter().all(|c| c.is_finite()) {
                let what = if !self.loads.external_force[n].iter().all(|c| c.is_finite()) {
                    "external force"
                } else if !self.scratch.surface_force[n].iter().all(|c| c.is_finite()) {
                    "surface force"
                } else {
                    "internal force"
                };
                let e = self.model.node_elements.row(n).first().map(|&s| s as usize / 8);
                return Err(self.instability(Cause::NonFinite { what }, e, Some(n)));
            }
        }
        Ok(())
    }

    fn instability(&self, cause: Cause, element: Option<usize>, node: Option<usize>) -> LiquidError {
        let x = &self.state.positions_m;
        let p = match (element, node) {
            (_, Some(n)) => x[n],
            (Some(e), None) => self.model.mesh.elements[e].iter().map(|&n| x[n]).sum::<Vec3>() / 8.0,
            (None, None) => self.centre_of_mass(),
        };
        let stable = if p.iter().all(|c| c.is_finite()) {
            self.stable_time_step().dt_s
        } else {
            self.initial_stable.dt_s
        };
        LiquidError::Unstable(Box::new(Instability {
            solver: "liquid",
            step: self.state.step,
            time_s: self.state.time_s,
            cause,
            element,
            node,
            position_m: p,
            stable_dt_s: stable,
            dt_s: self.dt,
        }))
    }

    #[inline]
    fn total_force(&self, n: usize) -> Vec3 {
        self.scratch.internal_force[n] + self.scratch.surface_force[n] + self.loads.external_force[n]
    }

    /// Advances one step of `dt` (see the module docs). On a guard failure
    /// the state is left at the failing step (still readable for output) and
    /// [`LiquidError::Unstable`] names the step, element, position and stable dt.
    pub fn step(&mut self) -> Result<(), LiquidError> {
        self.evaluate()?;
        let t_update = std::time::Instant::now();
        self.check_forces()?;
        let dt = self.dt;
        let kick = 0.5 * (self.state.previous_dt_s + dt);
        let mut ext_work = 0.0;
        let n_nodes = self.state.metric.mass.len();
        for n in 0..n_nodes {
            let f = self.total_force(n);
            let v = self.state.velocities_m_per_s[n] + f * (kick * self.state.metric.inv_mass[n]);
            self.state.velocities_m_per_s[n] = v;
            self.state.positions_m[n] += v * dt;
            ext_work += self.loads.external_force[n].dot(&v) * dt;
        }
        self.state.external_work_j += ext_work;
        // Guards on the new state.
        for n in 0..n_nodes {
            let ok_x = self.state.positions_m[n].iter().all(|c| c.is_finite());
            let ok_v = self.state.velocities_m_per_s[n].iter().all(|c| c.is_finite());
            if !(ok_x && ok_v) {
                let what = if ok_x { "velocity" } else { "position" };
                let e = self.model.node_elements.row(n).first().map(|&s| s as usize / 8);
                return Err(self.instability(Cause::NonFinite { what }, e, Some(n)));
            }
        }
        let kinetic = self.kinetic_energy_j();
        let available = self.initial_energy_j + self.state.external_work_j.max(0.0);
        let m = &self.model.config.material;
        let floor = 1e-9 * self.total_mass_kg() * m.bulk_modulus_pa / m.density_kg_per_m3;
        if kinetic > self.model.config.runaway_energy_factor * available.max(floor) {
            // Name the node with the largest kinetic energy.
            let (n, _) = (0..n_nodes)
                .map(|n| (n, self.state.metric.mass[n] * self.state.velocities_m_per_s[n].norm_squared()))
                .fold((0, -1.0), |b, c| if c.1 > b.1 { c } else { b });
            let e = self.model.node_elements.row(n).first().map(|&s| s as usize / 8);
            return Err(self.instability(
                Cause::RunawayEnergy {
                    kinetic_j: kinetic,
                    available_j: available,
                },
                e,
                Some(n),
            ));
        }
        self.state.step += 1;
        self.state.time_s += dt;
        self.state.previous_dt_s = dt;
        self.times.update_s += t_update.elapsed().as_secs_f64();
        Ok(())
    }

    /// Steps until the simulated time reaches `t_end_s` (within dt/2).
    pub fn advance_to(&mut self, t_end_s: f64) -> Result<(), LiquidError> {
        while self.state.time_s + 0.5 * self.dt < t_end_s {
            self.step()?;
        }
        Ok(())
    }

    /// Kinetic energy of the stored velocities `Σ m v^2 / 2`, J.
    pub fn kinetic_energy_j(&self) -> f64 {
        kinetic_energy_j(&self.state.metric.mass, &self.state.velocities_m_per_s)
    }

    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.state.metric.mass.iter().sum()
    }

    /// Centre of mass `Σ m x / Σ m`, m.
    pub fn centre_of_mass(&self) -> Vec3 {
        let m: f64 = self.total_mass_kg();
        self.state
            .metric
            .mass
            .iter()
            .zip(&self.state.positions_m)
            .map(|(mi, x)| x * *mi)
            .sum::<Vec3>()
            / m
    }

    /// Linear momentum of the stored velocities `Σ m v`, kg m/s.
    pub fn linear_momentum(&self) -> Vec3 {
        self.state
            .metric
            .mass
            .iter()
            .zip(&self.state.velocities_m_per_s)
            .map(|(m, v)| v * *m)
            .sum()
    }

    /// Angular momentum about the origin `Σ m x^n × v^{n-1/2}`, kg m²/s
    /// (the quantity the leapfrog scheme conserves exactly).
    pub fn angular_momentum(&self) -> Vec3 {
        (0..self.state.metric.mass.len())
            .map(|n| self.state.positions_m[n].cross(&self.state.velocities_m_per_s[n]) * self.state.metric.mass[n])
            .sum()
    }

    /// Total mechanical energy at build time (kinetic + stored + surface), J.
    pub fn initial_energy_j(&self) -> f64 {
        self.initial_energy_j
    }
}

/// Kinetic energy `Σ m v^2 / 2` of nodal masses `mass` (kg) at velocities `v` (m/s), J.
fn kinetic_energy_j(mass: &[f64], v: &[Vec3]) -> f64 {
    mass.iter().zip(v).map(|(m, v)| 0.5 * m * v.norm_squared()).sum()
}

impl Evaluation<'_> {
    /// The positions the forces were evaluated at, m.
    pub fn positions(&self) -> &[Vec3] {
        &self.state.positions_m
    }

    /// The mesh (connectivity and reference positions).
    pub fn mesh(&self) -> &HexMesh {
        &self.model.mesh
    }

    /// The evaluated state.
    pub fn state(&self) -> &LiquidState {
        self.state
    }

    /// Lumped nodal masses, kg.
    pub fn masses(&self) -> &[f64] {
        &self.state.metric.mass
    }

    /// The boundary faces.
    pub fn surface_faces(&self) -> &[Quad] {
        &self.model.faces
    }

    /// Kinetic energy of the stored velocities, J.
    pub fn kinetic_energy_j(&self) -> f64 {
        kinetic_energy_j(&self.state.metric.mass, &self.state.velocities_m_per_s)
    }

    /// Stored volumetric energy `Σ_e V_e W(J̄_e)` (see
    /// [`element::stored_energy_density`]), J.
    pub fn stored_energy_j(&self) -> f64 {
        let kappa = self.model.config.material.bulk_modulus_pa;
        self.scratch
            .elem
            .iter()
            .zip(&self.state.metric.ref_volume)
            .map(|(r, v0)| v0 * element::stored_energy_density(kappa, r.volume_m3 / v0))
            .sum()
    }

    /// Surface energy `Σ_f gamma_f A_f`, J.
    pub fn surface_energy_j(&self) -> f64 {
        self.scratch.face.iter().map(|f| f.energy_j).sum()
    }

    /// Discrete surface area `Σ_f A_f`, m².
    pub fn surface_area_m2(&self) -> f64 {
        self.scratch.face.iter().map(|f| f.area_m2).sum()
    }

    /// Per-face discrete areas, m².
    pub fn face_areas(&self) -> Vec<f64> {
        self.scratch.face.iter().map(|f| f.area_m2).collect()
    }

    /// Current volume `Σ_e v_e`, m³.
    pub fn volume_m3(&self) -> f64 {
        self.scratch.elem.iter().map(|r| r.volume_m3).sum()
    }

    /// Current element volumes v_e, m³.
    pub fn element_volumes(&self) -> Vec<f64> {
        self.scratch.elem.iter().map(|r| r.volume_m3).collect()
    }

    /// Mean-dilatation J̄_e = v_e / V_e per element.
    pub fn element_j(&self) -> Vec<f64> {
        self.scratch
            .elem
            .iter()
            .zip(&self.state.metric.ref_volume)
            .map(|(r, v0)| r.volume_m3 / v0)
            .collect()
    }

    /// Element pressures p_e = -kappa ln J̄_e (eq. 2.3), Pa.
    pub fn element_pressures(&self) -> Vec<f64> {
        let kappa = self.model.config.material.bulk_modulus_pa;
        self.scratch
            .elem
            .iter()
            .zip(&self.state.metric.ref_volume)
            .map(|(r, v0)| element::pressure(kappa, r.volume_m3 / v0))
            .collect()
    }

    /// Nodal capillary forces `-∂E/∂x`, N.
    pub fn surface_forces(&self) -> &[Vec3] {
        &self.scratch.surface_force
    }

    /// Nodal internal (pressure plus viscous) forces, N.
    pub fn internal_forces(&self) -> &[Vec3] {
        &self.scratch.internal_force
    }

    /// Velocities at the current time `v^n = v^{n-1/2} + dt_old/2 M^-1 F^n`
    /// (the stored velocity before the first step), m/s.
    pub fn velocities_at_time(&self) -> Vec<Vec3> {
        let h = 0.5 * self.state.previous_dt_s;
        let s = self.scratch;
        (0..self.state.metric.mass.len())
            .map(|n| {
                let f = s.internal_force[n] + s.surface_force[n] + self.loads.external_force[n];
                self.state.velocities_m_per_s[n] + f * (h * self.state.metric.inv_mass[n])
            })
            .collect()
    }
}
