//! The one builder of the liquid: every entry point (the standalone run,
//! `serve`, the coupler's in-process participant and `coupler scene check`)
//! builds the liquid of a scene plan here, so the mesh a user is shown is
//! the mesh that runs.
//!
//! Geometry (documented in the README):
//! * Cube-sphere drops are generated with their surface nodes exactly on the
//!   sphere (ellipsoid), so the polyhedral drop is short of the nominal volume
//!   by O(h²) (0.4 % on mesh 1). The mesh is scaled uniformly about its
//!   centre so the discrete drop holds the nominal volume `4/3 pi a b c`; the
//!   compressible Young–Laplace radius then refers to the same volume.
//! * `liquid.l2_perturbation = eps` deforms the drop by the l = 2 mode of the
//!   incompressible potential flow, the linear map
//!   `(x, y, z) -> ((1 - eps/2) x, (1 - eps/2) y, (1 + eps) z)` about the
//!   centre (radial displacement `eps R P2(cos theta)` to first order), before
//!   the volume scaling. The perturbation axis is z.
//! * A film's bottom face is centred at `liquid.center_m`; a mesh file is used
//!   where it lies.

use crate::config::{CapillarityConfig, LiquidConfig, TimeStepChoice};
use crate::error::LiquidError;
use crate::solver::LiquidSolver;
use crate::Vec3;
use fem::HexMesh;
use interface::scene::{Bodies, LiquidBody, LiquidPlan, Plan, SceneError, SubstratePlan, TimeStep};

/// The liquid of a scene, ready to run.
#[derive(Clone, Debug)]
pub struct LiquidBuild {
    /// Reference mesh (p = 0), m.
    pub mesh: HexMesh,
    /// Solver configuration.
    pub config: LiquidConfig,
    /// Nominal volume of the shape the scene names, m³ (None for a mesh file).
    pub nominal_volume_m3: Option<f64>,
    /// Relative amplitude of the initial l = 2 perturbation (0: none).
    pub l2_perturbation: f64,
    /// Axis of the perturbation (unit vector).
    pub perturbation_axis: Vec3,
    /// Centre of the body, m.
    pub center_m: Vec3,
}

impl LiquidBuild {
    /// The liquid of `plan`; an error naming `liquid` when the scene has none.
    pub fn from_plan(plan: &Plan) -> Result<Self, LiquidError> {
        let (liquid, gamma_w) = match &plan.bodies {
            Bodies::FreeLiquid { liquid } => (liquid, 0.0),
            Bodies::Wetting {
                liquid, wetting, adhesion, ..
            } => (liquid, wetting.gamma_w_n_per_m(liquid.gamma_gl_n_per_m, adhesion)),
            Bodies::LoadedSubstrate { .. } => {
                return Err(SceneError::Missing {
                    key: "liquid".into(),
                    why: "this command needs a liquid: add a [liquid] section".into(),
                }
                .into())
            }
        };
        let (l2_perturbation, perturbation_axis) = match liquid.body {
            LiquidBody::Sphere { l2_perturbation, .. } | LiquidBody::Ellipsoid { l2_perturbation, .. } => (l2_perturbation, Vec3::z()),
            _ => (0.0, Vec3::z()),
        };
        let mesh = liquid_mesh(liquid)?;
        if let Bodies::Wetting {
            substrate: SubstratePlan::RigidPlate { top_z_m },
            ..
        } = &plan.bodies
        {
            starts_above_the_plate(&mesh, liquid, *top_z_m)?;
        }
        Ok(Self {
            mesh,
            config: liquid_config(liquid, gamma_w, &plan.time.dt_s, plan.time.safety_factor),
            nominal_volume_m3: liquid.body.nominal_volume_m3(),
            l2_perturbation,
            perturbation_axis,
            center_m: Vec3::from(liquid.center_m),
        })
    }

    /// The solver on this mesh and configuration.
    pub fn solver(&self) -> Result<LiquidSolver, LiquidError> {
        LiquidSolver::new(self.mesh.clone(), self.config.clone())
    }
}

/// The solver configuration of a liquid, with the net wetting tension
/// `gamma_w_n_per_m` (0 for a free drop) and the scene's time step choice.
pub fn liquid_config(liquid: &LiquidPlan, gamma_w_n_per_m: f64, dt: &TimeStep, safety_factor: f64) -> LiquidConfig {
    LiquidConfig {
        material: liquid.material,
        capillarity: CapillarityConfig {
            gamma_gl_n_per_m: liquid.gamma_gl_n_per_m,
            gamma_w_n_per_m,
            wetted_area_points: liquid.wetted_area_points,
        },
        time_step: match *dt {
            TimeStep::Auto => TimeStepChoice::Auto { safety_factor },
            TimeStep::Fixed(dt_s) => TimeStepChoice::Fixed { dt_s },
        },
        initial_velocity_m_per_s: Vec3::from(liquid.initial_velocity_m_per_s),
        runaway_energy_factor: 2.0,
    }
}

/// The liquid's reference mesh, placed, perturbed and volume-scaled as the
/// module docs describe. A mesh file that does not read is a [`SceneError`]
/// naming `liquid.mesh_file`.
pub fn liquid_mesh(liquid: &LiquidPlan) -> Result<HexMesh, LiquidError> {
    use fem::generators::{box_film, cube_sphere, ellipsoid};
    let centre = Vec3::from(liquid.center_m);
    let mut mesh = match &liquid.body {
        LiquidBody::Sphere {
            radius_m,
            divisions: (n, m),
            ..
        } => cube_sphere(*radius_m, *n, *m),
        LiquidBody::Ellipsoid {
            semi_axes_m,
            divisions: (n, m),
            ..
        } => ellipsoid(*semi_axes_m, *n, *m),
        LiquidBody::Film {
            size_m: [lx, ly, lz],
            divisions: [nx, ny, nz],
        } => box_film(*lx, *ly, *lz, *nx, *ny, *nz),
        LiquidBody::File { path } => {
            return fem::gmsh::read_msh(path).map_err(|e| {
                SceneError::MeshFile {
                    key: "liquid.mesh_file".into(),
                    path: path.clone(),
                    message: e.to_string(),
                }
                .into()
            })
        }
    };
    translate(&mut mesh, centre);
    let eps = match liquid.body {
        LiquidBody::Sphere { l2_perturbation, .. } | LiquidBody::Ellipsoid { l2_perturbation, .. } => l2_perturbation,
        _ => 0.0,
    };
    if eps != 0.0 {
        let s = Vec3::new(1.0 - 0.5 * eps, 1.0 - 0.5 * eps, 1.0 + eps);
        for p in &mut mesh.nodes {
            *p = centre + (*p - centre).component_mul(&s);
        }
    }
    // Cube-sphere drops hold their nominal volume (module docs).
    if let (LiquidBody::Sphere { .. } | LiquidBody::Ellipsoid { .. }, Some(v_nom)) = (&liquid.body, liquid.body.nominal_volume_m3()) {
        let k = (v_nom / fem::quality::mesh_volume(&mesh)).cbrt();
        for p in &mut mesh.nodes {
            *p = centre + (*p - centre) * k;
        }
    }
    Ok(mesh)
}

/// A drop must start clear of a rigid plate: the adhesion law has no value
/// inside it. The volume scaling moves a sphere's surface out by (k - 1) R
/// (module docs), nanometres for a micrometre drop, so the error says where
/// the lowest node ended up and how high the centre must go.
fn starts_above_the_plate(mesh: &HexMesh, liquid: &LiquidPlan, top_z_m: f64) -> Result<(), LiquidError> {
    let lowest = mesh.nodes.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    if lowest > top_z_m {
        return Ok(());
    }
    let [x, y, z] = liquid.center_m;
    Err(SceneError::OutOfRange {
        key: "liquid.center_m".into(),
        value: format!("[{x:e}, {y:e}, {z:e}]"),
        range: format!(
            "a drop above the rigid plate at z = {top_z_m:e} m: the built drop's lowest node is at z = {lowest:e} m; raise center_m[2] by at least {:e} m",
            top_z_m - lowest
        ),
    }
    .into())
}

/// Moves every node by `offset` (m).
fn translate(mesh: &mut HexMesh, offset: Vec3) {
    if offset != Vec3::zeros() {
        for p in &mut mesh.nodes {
            *p += offset;
        }
    }
}

/// Equilibrium radius of a free compressible drop of nominal (pressure-free)
/// radius `r0_m`: the root of `2 gamma / R = -kappa ln J = 3 kappa ln(r0 / R)`
/// (eq. 2.3 with the Young–Laplace pressure 3.21/4.1), m.
pub fn compressible_laplace_radius(r0_m: f64, gamma_n_per_m: f64, kappa_pa: f64) -> f64 {
    let mut r = r0_m;
    for _ in 0..100 {
        // f(R) = 3 kappa ln(r0/R) - 2 gamma / R;  f'(R) = -3 kappa / R + 2 gamma / R^2.
        let f = 3.0 * kappa_pa * (r0_m / r).ln() - 2.0 * gamma_n_per_m / r;
        let df = -3.0 * kappa_pa / r + 2.0 * gamma_n_per_m / (r * r);
        let step = f / df;
        r -= step;
        if step.abs() < 1e-15 * r {
            break;
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn young_laplace_radius_of_the_paper_ellipsoid() {
        // Semi-axes 5, 7.5, 5 nm: r0 = (187.5)^(1/3) nm; the seed's 5.7015 nm and 25.54 MPa.
        let r0 = (5.0e-9f64 * 7.5e-9 * 5.0e-9).cbrt();
        let r = compressible_laplace_radius(r0, 0.0728, 2.2e9);
        assert!((r - 5.7015e-9).abs() < 0.0001e-9, "{r}");
        assert!((2.0 * 0.0728 / r - 25.54e6).abs() < 0.01e6);
    }

    #[test]
    fn drops_hold_their_nominal_volume_and_perturbation() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/oscillating-drop.toml")).unwrap();
        let plan = Plan::from_toml_str(&text, "test", std::path::Path::new(".")).unwrap();
        let b = LiquidBuild::from_plan(&plan).unwrap();
        let v = fem::quality::mesh_volume(&b.mesh);
        assert!((v / b.nominal_volume_m3.unwrap() - 1.0).abs() < 1e-12, "{v}");
        assert_eq!(b.l2_perturbation, 0.05);
        // The l = 2 map stretches z and shrinks x, y.
        let z = b.mesh.nodes.iter().map(|p| p.z.abs()).fold(0.0, f64::max);
        let x = b.mesh.nodes.iter().map(|p| p.x.abs()).fold(0.0, f64::max);
        assert!(z > 1.05 * x, "{z} {x}");
    }

    #[test]
    fn a_drop_scaled_into_the_plate_is_refused_with_the_height_it_needs() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/large-droplet.toml")).unwrap();
        let plan = Plan::from_toml_str(&text, "test", std::path::Path::new(".")).unwrap();
        let b = LiquidBuild::from_plan(&plan).unwrap();
        let lowest = b.mesh.nodes.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        assert!((lowest / 0.25e-6 - 1.0).abs() < 1e-3, "{lowest:e}");
        let low = text.replace("center_m = [0.0, 0.0, 5.26804e-6]", "center_m = [0.0, 0.0, 5.0006e-6]");
        let plan = Plan::from_toml_str(&low, "test", std::path::Path::new(".")).unwrap();
        let err = LiquidBuild::from_plan(&plan).unwrap_err().to_string();
        assert!(
            err.contains("liquid.center_m") && err.contains("raise center_m[2] by at least 1.7"),
            "{err}"
        );
    }
}
