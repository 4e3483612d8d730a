//! The solver's own plain configuration, and the one adapter that builds it
//! from a scene plan ([`SolidConfig::from_plan`]). Library users and tests can
//! build a [`SolidConfig`] by hand; nothing else reads the scene, and the
//! substrate mesh is built only by [`CylinderGeometry::mesh`].

use crate::elastic::ElasticConfig;
use crate::load::{LoadShape, SurfaceLoad};
use crate::material::SvkMaterial;
use crate::rigid::MotionPath;
use crate::surface::SurfaceParams;
use crate::{SolidError, Vec3};
use fem::HexMesh;
use interface::scene::{Bodies, ElasticPlan, Plan, SubstratePlan, TimeStep};

/// The substrate cylinder (an O-grid, axis z, top face at `top_z_m`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CylinderGeometry {
    /// Radius, m.
    pub radius_m: f64,
    /// Height, m.
    pub height_m: f64,
    /// Height of the top face, m.
    pub top_z_m: f64,
    /// [inner square divisions, radial divisions, layers].
    pub divisions: [usize; 3],
}

impl CylinderGeometry {
    /// The paper's substrate (seed §4(b)): H x R = 4.5 x 20 nm, 4036 nodes and
    /// 2916 elements ([18, 9, 3]), top at z = 0.
    pub fn paper() -> Self {
        Self {
            radius_m: 20e-9,
            height_m: 4.5e-9,
            top_z_m: 0.0,
            divisions: [18, 9, 3],
        }
    }

    /// The geometry of a scene's elastic substrate.
    pub fn of(plan: &ElasticPlan) -> Self {
        Self {
            radius_m: plan.radius_m,
            height_m: plan.height_m,
            top_z_m: plan.top_z_m,
            divisions: plan.divisions,
        }
    }

    /// The mesh, with sets "top", "base" and "side".
    pub fn mesh(&self) -> HexMesh {
        let [n, r, l] = self.divisions;
        let mut m = fem::generators::o_grid_cylinder(self.radius_m, self.height_m, n, r, l);
        if self.top_z_m != 0.0 {
            for p in &mut m.nodes {
                p.z += self.top_z_m;
            }
        }
        m
    }
}

/// Which substrate, with what it needs.
#[derive(Clone, Debug, PartialEq)]
pub enum SubstrateConfig {
    /// The elastic cylinder.
    Elastic {
        /// Geometry and mesh resolution.
        geometry: CylinderGeometry,
        /// Material, surface, boundary conditions, damping.
        elastic: ElasticConfig,
    },
    /// A rigid half-space z <= `top_z_m`.
    RigidPlate {
        /// Height of the plate surface, m.
        top_z_m: f64,
    },
    /// A rigid sphere on a path.
    RigidSphere {
        /// Radius, m.
        radius_m: f64,
        /// Path of the centre.
        path: MotionPath,
        /// Top of a rigid support plate (normal +z) the liquid also
        /// feels, served beside the sphere, m.
        support_plate_top_z_m: Option<f64>,
    },
    /// No substrate.
    None,
}

/// Everything a standalone solid run needs.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidConfig {
    /// Run name (output file names).
    pub name: String,
    /// The substrate.
    pub substrate: SubstrateConfig,
    /// Prescribed surface load (elastic standalone runs).
    pub load: Option<SurfaceLoad>,
    /// Fixed time step, s; `None` for the stable step times `safety_factor`.
    pub dt_s: Option<f64>,
    /// Fraction of the stable step used when `dt_s` is `None`.
    pub safety_factor: f64,
    /// End time, s.
    pub end_time_s: f64,
    /// Interval between VTK frames and CSV rows, s (0: first and last only).
    pub output_every_s: f64,
    /// Write VTK frames.
    pub vtk: bool,
}

impl SolidConfig {
    /// Builds the configuration from a scene plan: the only place the solid
    /// solver reads scene values (already validated by the plan).
    pub fn from_plan(plan: &Plan) -> Result<Self, SolidError> {
        let (substrate, load) = match &plan.bodies {
            Bodies::FreeLiquid { .. } => (SubstrateConfig::None, None),
            Bodies::Wetting { substrate, .. } => (substrate_config(substrate)?, None),
            Bodies::LoadedSubstrate { substrate, load } => {
                let load = SurfaceLoad {
                    shape: LoadShape::Pressure {
                        pressure_pa: load.pressure_pa,
                        patch_radius_m: load.patch_radius_m,
                    },
                    centre: Vec3::new(0.0, 0.0, substrate.top_z_m),
                    ramp_s: load.ramp_s,
                };
                load.validate()?;
                (elastic(substrate)?, Some(load))
            }
        };
        Ok(Self {
            name: plan.name.clone(),
            substrate,
            load,
            dt_s: match plan.time.dt_s {
                TimeStep::Auto => None,
                TimeStep::Fixed(dt) => Some(dt),
            },
            safety_factor: plan.time.safety_factor,
            end_time_s: plan.time.end_time_s,
            output_every_s: plan.output.frames.interval_s(),
            vtk: plan.output.vtk,
        })
    }
}

fn elastic(e: &ElasticPlan) -> Result<SubstrateConfig, SolidError> {
    let material = SvkMaterial::from_youngs(e.density_kg_per_m3, e.youngs_modulus_pa, e.poisson_ratio)?;
    let surface = SurfaceParams {
        gamma_s_n_per_m: e.surface.gamma_s_n_per_m,
        lambda_s_n_per_m: e.surface.lambda_s_n_per_m,
        mu_s_n_per_m: e.surface.mu_s_n_per_m,
    };
    let mut elastic = ElasticConfig::new(material, surface);
    if e.roller_sides {
        elastic.roller_face_sets = vec!["side".into()];
    }
    elastic.damping_per_s = e.damping_per_s;
    Ok(SubstrateConfig::Elastic {
        geometry: CylinderGeometry::of(e),
        elastic,
    })
}

fn substrate_config(s: &SubstratePlan) -> Result<SubstrateConfig, SolidError> {
    Ok(match s {
        SubstratePlan::Elastic(e) => elastic(e)?,
        SubstratePlan::RigidPlate { top_z_m } => SubstrateConfig::RigidPlate { top_z_m: *top_z_m },
        SubstratePlan::RigidSphere(sp) => SubstrateConfig::RigidSphere {
            radius_m: sp.radius_m,
            path: MotionPath::new(sp.path.iter().map(|(t, p)| (*t, Vec3::from(*p))).collect())?,
            support_plate_top_z_m: sp.support_plate_top_z_m,
        },
    })
}
