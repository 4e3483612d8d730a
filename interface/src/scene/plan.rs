//! The validated scene: a plan made of sum types, each variant holding
//! exactly the values it needs, every value already checked. Nothing
//! downstream re-checks a value or unwraps an option.

use super::check::{check_range, divisions, in_range, limits, magnitudes, missing, not_applicable};
use super::file::{self, field_names, section, selector, take_fields, take_foreign_keys, SceneFile};
use super::{Coupling, SceneError, Time};
use crate::adhesion::LjParams;
use crate::exchange::Role;
use serde::Serialize;
use std::path::{Path, PathBuf};

pub use super::file::{MeshPreset, RezoneContactLine, RezoneSmoothing};

/// A validated scene. Build it with [`Plan::from_file`] (or
/// [`Plan::from_toml_str`]); see the module docs of [`crate::scene`].
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Short name: letters, digits, `-`, `_` and `.` (not leading), used in
    /// output paths.
    pub name: String,
    /// One or two sentences on what the scene shows.
    pub description: String,
    /// Which bodies the scene has.
    pub bodies: Bodies,
    /// Coupling scheme and tolerances.
    pub coupling: Coupling,
    /// Time stepping.
    pub time: Time,
    /// Output.
    pub output: Output,
    /// Keys present in the file that the chosen `substrate.kind` does not
    /// use (ignored, so a scene switches kind by one key).
    pub ignored_keys: Vec<String>,
    /// The scene text as read (recorded with a run).
    pub source: String,
}

/// The bodies of a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Bodies {
    /// A liquid alone (`substrate.kind = "none"`): no adhesion, no wetting.
    FreeLiquid {
        /// The liquid.
        liquid: LiquidPlan,
    },
    /// A liquid against a substrate, through the LJ adhesion law and the
    /// wetting tension.
    Wetting {
        /// The liquid.
        liquid: LiquidPlan,
        /// The substrate.
        substrate: SubstratePlan,
        /// The adhesion law between them.
        adhesion: AdhesionPlan,
        /// The wetting tension, given or from a target angle.
        wetting: Wetting,
    },
    /// An elastic substrate alone under a prescribed load (`solid-solver run`).
    LoadedSubstrate {
        /// The substrate.
        substrate: ElasticPlan,
        /// The load on its top face.
        load: LoadPlan,
    },
}

/// The liquid body.
#[derive(Clone, Debug, PartialEq)]
pub struct LiquidPlan {
    /// Shape and mesh.
    pub body: LiquidBody,
    /// Centre of a drop, or centre of a film's bottom face, m (a mesh file is
    /// used where it lies).
    pub center_m: [f64; 3],
    /// Material (eq. 2.3).
    pub material: LiquidMaterial,
    /// Uniform initial velocity, m/s.
    pub initial_velocity_m_per_s: [f64; 3],
    /// Liquid–gas surface tension gamma_GL, N/m.
    pub gamma_gl_n_per_m: f64,
    /// Rezone the mesh when its smallest scaled Jacobian falls below this
    /// (`liquid.rezone_below_quality`, in [`REZONE_QUALITY`]); None: never.
    pub rezone_below_quality: Option<f64>,
    /// Where a rezone puts the nodes (`liquid.rezone_smoothing`).
    pub rezone_smoothing: RezoneSmoothing,
    /// What a rezone does with the contact line (`liquid.rezone_contact_line`).
    pub rezone_contact_line: RezoneContactLine,
    /// Stop the run with the step guard's message once an element's corner
    /// has folded (smallest scaled Jacobian below zero), checked before every
    /// step (`liquid.stop_when_folded`, false by default: the run goes on,
    /// and the coupler warns and reports when the fold came).
    pub stop_when_folded: bool,
    /// Gauss points per side of each surface face's wetted-area rule
    /// (`capillarity.wetted_area_points`, 1 to
    /// [`crate::adhesion::MAX_WETTED_AREA_POINTS`]; 1, the default, is the
    /// face's centroid; see [`crate::adhesion::WettedAreaRule`]).
    pub wetted_area_points: usize,
}

/// The range of `liquid.rezone_below_quality`: a fresh cube-sphere drop
/// starts at 0.75 (mesh 1), so a threshold above 0.7 would rezone a mesh
/// the flow has not yet sheared.
pub const REZONE_QUALITY: (f64, f64) = (0.05, 0.7);

/// Material of the compressible Newtonian liquid, eq. (2.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LiquidMaterial {
    /// Mass density in the reference (pressure-free) state rho_0, kg/m³.
    pub density_kg_per_m3: f64,
    /// Dynamic viscosity mu, Pa s.
    pub viscosity_pa_s: f64,
    /// Bulk modulus kappa, Pa.
    pub bulk_modulus_pa: f64,
}

impl LiquidMaterial {
    /// The paper's water (§4): rho = 1000 kg/m³, mu = 0.6 mPa s, kappa = 2.2 GPa.
    pub const WATER: LiquidMaterial = LiquidMaterial {
        density_kg_per_m3: 1000.0,
        viscosity_pa_s: 0.6e-3,
        bulk_modulus_pa: 2.2e9,
    };

    /// Dilatational wave speed c = sqrt(kappa / rho_0), m/s.
    pub fn wave_speed_m_per_s(&self) -> f64 {
        (self.bulk_modulus_pa / self.density_kg_per_m3).sqrt()
    }

    /// Kinematic viscosity nu = mu / rho_0, m²/s.
    pub fn kinematic_viscosity_m2_per_s(&self) -> f64 {
        self.viscosity_pa_s / self.density_kg_per_m3
    }
}

/// Shape and mesh of the liquid.
#[derive(Clone, Debug, PartialEq)]
pub enum LiquidBody {
    /// A cube-sphere drop.
    Sphere {
        /// Radius, m.
        radius_m: f64,
        /// (inner cube divisions, radial layers).
        divisions: (usize, usize),
        /// Relative amplitude of an initial l = 2 perturbation, 0 for none.
        l2_perturbation: f64,
    },
    /// A cube-sphere scaled to an ellipsoid.
    Ellipsoid {
        /// Semi-axes along x, y, z, m.
        semi_axes_m: [f64; 3],
        /// (inner cube divisions, radial layers).
        divisions: (usize, usize),
        /// Relative amplitude of an initial l = 2 perturbation, 0 for none.
        l2_perturbation: f64,
    },
    /// A flat box film.
    Film {
        /// [lx, ly, thickness], m.
        size_m: [f64; 3],
        /// [nx, ny, nz].
        divisions: [usize; 3],
    },
    /// A Gmsh `.msh` hexahedral mesh.
    File {
        /// The file, resolved against the scene's directory.
        path: PathBuf,
    },
}

impl LiquidBody {
    /// The nominal volume of the shape, m³ (None for a mesh file).
    pub fn nominal_volume_m3(&self) -> Option<f64> {
        use std::f64::consts::PI;
        match self {
            LiquidBody::Sphere { radius_m, .. } => Some(4.0 / 3.0 * PI * radius_m.powi(3)),
            LiquidBody::Ellipsoid { semi_axes_m: a, .. } => Some(4.0 / 3.0 * PI * a[0] * a[1] * a[2]),
            LiquidBody::Film { size_m: s, .. } => Some(s[0] * s[1] * s[2]),
            LiquidBody::File { .. } => None,
        }
    }

    /// The typical size of a surface face, m: the square root of the
    /// nominal surface area over the number of surface faces (the bottom
    /// face's cells of a film); None for a mesh file.
    pub fn surface_face_size_m(&self) -> Option<f64> {
        use std::f64::consts::PI;
        let cube_sphere = |area: f64, n: usize| (area / (6 * n * n) as f64).sqrt();
        match self {
            LiquidBody::Sphere { radius_m, divisions, .. } => Some(cube_sphere(4.0 * PI * radius_m * radius_m, divisions.0)),
            LiquidBody::Ellipsoid {
                semi_axes_m: [a, b, c],
                divisions,
                ..
            } => {
                // Knud Thomsen's approximation of the ellipsoid's area (within 1.1 %).
                let p = 1.6075;
                let mean = (((a * b).powf(p) + (a * c).powf(p) + (b * c).powf(p)) / 3.0).powf(1.0 / p);
                Some(cube_sphere(4.0 * PI * mean, divisions.0))
            }
            LiquidBody::Film { size_m, divisions } => Some((size_m[0] / divisions[0] as f64 * size_m[1] / divisions[1] as f64).sqrt()),
            LiquidBody::File { .. } => None,
        }
    }

    /// The scene's name of the shape.
    pub fn shape_name(&self) -> &'static str {
        match self {
            LiquidBody::Sphere { .. } => "sphere",
            LiquidBody::Ellipsoid { .. } => "ellipsoid",
            LiquidBody::Film { .. } => "film",
            LiquidBody::File { .. } => "file",
        }
    }
}

/// A substrate the liquid meets.
#[derive(Clone, Debug, PartialEq)]
pub enum SubstratePlan {
    /// A St. Venant–Kirchhoff cylinder with Gurtin–Murdoch surface stress.
    Elastic(ElasticPlan),
    /// A rigid half-space below z = `top_z_m`, normal +z.
    RigidPlate {
        /// Height of the plate surface, m.
        top_z_m: f64,
    },
    /// A rigid sphere on a prescribed path.
    RigidSphere(RigidSpherePlan),
}

impl SubstratePlan {
    /// The scene's name of the kind.
    pub fn kind_name(&self) -> &'static str {
        match self {
            SubstratePlan::Elastic(_) => "elastic",
            SubstratePlan::RigidPlate { .. } => "rigid-plate",
            SubstratePlan::RigidSphere(_) => "rigid-sphere",
        }
    }
}

/// The elastic substrate cylinder (an O-grid, axis z).
#[derive(Clone, Debug, PartialEq)]
pub struct ElasticPlan {
    /// Cylinder radius, m.
    pub radius_m: f64,
    /// Cylinder height, m.
    pub height_m: f64,
    /// Height of the top face, m.
    pub top_z_m: f64,
    /// O-grid divisions [inner square, radial, layers].
    pub divisions: [usize; 3],
    /// Mass density, kg/m³.
    pub density_kg_per_m3: f64,
    /// Young's modulus E, Pa (eq. 2.4).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio, in (-1, 0.5).
    pub poisson_ratio: f64,
    /// Gurtin–Murdoch surface parameters of the top face (eq. 3.18).
    pub surface: SurfaceStress,
    /// Roller (zero normal displacement) sides instead of free sides.
    pub roller_sides: bool,
    /// Mass-proportional damping rate, 1/s (0 for none).
    pub damping_per_s: f64,
}

/// Gurtin–Murdoch surface parameters (eq. 3.17–3.18), N/m; negative Lamé
/// constants are legal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SurfaceStress {
    /// Surface tension gamma_S, N/m.
    pub gamma_s_n_per_m: f64,
    /// Surface Lamé constant lambda_S, N/m.
    pub lambda_s_n_per_m: f64,
    /// Surface Lamé constant mu_S, N/m.
    pub mu_s_n_per_m: f64,
}

/// A rigid sphere on a piecewise-linear path.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidSpherePlan {
    /// Radius, m.
    pub radius_m: f64,
    /// Knots (t, centre) of the path, times strictly increasing from 0 s;
    /// held at the last knot.
    pub path: Vec<(f64, [f64; 3])>,
    /// Top of a rigid support plate under the liquid besides the sphere, m.
    pub support_plate_top_z_m: Option<f64>,
}

/// A prescribed pressure patch on the elastic substrate's top face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadPlan {
    /// Uniform pressure (positive pushes into the substrate), Pa.
    pub pressure_pa: f64,
    /// Radius of the loaded disc about the axis, m.
    pub patch_radius_m: f64,
    /// Linear ramp time, s (0 for a step load).
    pub ramp_s: f64,
}

/// The LJ adhesion law between liquid and substrate (eq. 2.6, 2.12).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AdhesionPlan {
    /// LJ equilibrium distance sigma_0, m.
    pub sigma_m: f64,
    /// LJ well depth epsilon, J.
    pub epsilon_j: f64,
    /// Number density of the liquid beta_L, 1/m³.
    pub beta_liquid_per_m3: f64,
    /// Number density of the solid beta_S, 1/m³.
    pub beta_solid_per_m3: f64,
    /// Cutoff radius at the molecular scale, m.
    pub cutoff_m: f64,
    /// Coarse-graining parameter eta (1 = molecular scale), resolved:
    /// the scene's number, or the one "auto" took from the liquid's mesh.
    pub coarse_graining_eta: f64,
    /// Whether eta came from "auto" (`super::auto_coarse_graining_eta`).
    pub coarse_graining_auto: bool,
    /// How far (as a fraction of the law's equilibrium gap) a node the
    /// adhesion reaches may move, on either body, before a participant takes
    /// the adhesion integral again; in between it holds the last one with
    /// the gap stiffness (`crate::adhesion::HeldAdhesion`). 0: every
    /// coupling step.
    pub refresh_gap_fraction: f64,
}

/// Largest `adhesion.refresh_gap_fraction`: a tenth of the equilibrium gap,
/// where the linear model of the gap stiffness is off by several per cent.
pub const MAX_REFRESH_GAP_FRACTION: f64 = 0.1;

impl AdhesionPlan {
    /// The distance a node the adhesion reaches may move before the
    /// adhesion integral is taken again, m (`refresh_gap_fraction` of the
    /// equilibrium gap of the law `role` feels; 0: every step).
    pub fn refresh_distance_m(&self, role: Role) -> f64 {
        self.refresh_gap_fraction * crate::adhesion::equilibrium_gap_truncated(&self.law(role))
    }

    /// The wetting switch of the law the liquid feels (its work of adhesion
    /// and equilibrium gap).
    pub fn switch(&self) -> crate::adhesion::WettingSwitch {
        crate::adhesion::WettingSwitch::new(&self.law(Role::Liquid))
    }

    /// The law as felt by `role` (k = that side, l = its partner), with the
    /// cutoff and the coarse-graining applied. The plan's values are
    /// validated, so the law is too.
    pub fn law(&self, felt_by: Role) -> LjParams {
        let (k, l) = match felt_by {
            Role::Liquid => (self.beta_liquid_per_m3, self.beta_solid_per_m3),
            Role::Solid => (self.beta_solid_per_m3, self.beta_liquid_per_m3),
        };
        LjParams {
            sigma_m: self.sigma_m,
            epsilon_j: self.epsilon_j,
            beta_k_per_m3: k,
            beta_l_per_m3: l,
            cutoff_m: self.cutoff_m,
        }
        .coarse_grained(self.coarse_graining_eta)
        .expect("eta validated in the plan")
    }
}

/// How the wetting tension gamma_w = gamma_LS − gamma_GS is given.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Wetting {
    /// A target equilibrium contact angle, degrees (0 to 180).
    TargetAngle {
        /// The angle, degrees.
        degrees: f64,
    },
    /// The tension itself, N/m.
    Tension {
        /// gamma_w, N/m.
        gamma_w_n_per_m: f64,
    },
}

impl Wetting {
    /// gamma_w, N/m: given, or calibrated from a target angle against the
    /// work of adhesion of the LJ law itself (`gamma_w = W - gamma_GL cos(theta)`,
    /// see [`crate::adhesion::WettingSwitch`]).
    pub fn gamma_w_n_per_m(&self, gamma_gl_n_per_m: f64, adhesion: &AdhesionPlan) -> f64 {
        match *self {
            Wetting::TargetAngle { degrees } => adhesion.switch().calibrated_tension(gamma_gl_n_per_m, degrees),
            Wetting::Tension { gamma_w_n_per_m } => gamma_w_n_per_m,
        }
    }
}

/// `[output]`, validated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Output {
    /// When VTK frames and output rows are written.
    pub frames: Frames,
    /// Write VTK frames.
    pub vtk: bool,
    /// Record every n-th coupling step to MCAP (1: all).
    pub record_every: u64,
}

/// When frames are written.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Frames {
    /// At the first and the last step only (`output.every_s` not given).
    EndsOnly,
    /// Every this many seconds of simulated time, and at the last step.
    Every {
        /// Interval, s.
        interval_s: f64,
    },
}

impl Frames {
    /// The interval, s (infinite for [`Frames::EndsOnly`]).
    pub fn interval_s(&self) -> f64 {
        match *self {
            Frames::EndsOnly => f64::INFINITY,
            Frames::Every { interval_s } => interval_s,
        }
    }
}

impl Plan {
    /// The liquid, if the scene has one.
    pub fn liquid(&self) -> Option<&LiquidPlan> {
        match &self.bodies {
            Bodies::FreeLiquid { liquid } | Bodies::Wetting { liquid, .. } => Some(liquid),
            Bodies::LoadedSubstrate { .. } => None,
        }
    }

    /// The scene's `substrate.kind`.
    pub fn substrate_kind(&self) -> &'static str {
        match &self.bodies {
            Bodies::FreeLiquid { .. } => "none",
            Bodies::Wetting { substrate, .. } => substrate.kind_name(),
            Bodies::LoadedSubstrate { .. } => "elastic",
        }
    }
}

/// Builds the plan from a parsed file: every check of the schema, the first
/// violation returned.
pub(crate) fn build(raw: SceneFile, origin: &str, base_dir: &Path, source: String) -> Result<Plan, SceneError> {
    let name = check_name(&raw.name)?;
    let time = check_time(raw.time)?;
    let coupling = check_coupling(raw.coupling)?;
    let output = check_output(&raw.output, time.end_time_s)?;
    let (substrate, ignored_keys) = substrate(origin, raw.substrate)?;
    let bodies = match (raw.liquid, substrate) {
        (Some(table), RawSubstrate::None) => {
            if raw.adhesion.is_some() {
                return Err(not_applicable(
                    "adhesion",
                    "substrate.kind = \"none\": a free droplet has no adhesion partner; remove [adhesion]",
                ));
            }
            let cap = raw
                .capillarity
                .ok_or_else(|| missing("capillarity", "a liquid needs [capillarity] with gamma_gl_n_per_m"))?;
            let why = "substrate.kind = \"none\": there is nothing to wet";
            if cap.target_contact_angle_deg.is_some() {
                return Err(not_applicable("capillarity.target_contact_angle_deg", why));
            }
            if cap.gamma_w_n_per_m.is_some() {
                return Err(not_applicable("capillarity.gamma_w_n_per_m", why));
            }
            if cap.wetted_area_points.is_some() {
                return Err(not_applicable("capillarity.wetted_area_points", why));
            }
            let liquid = liquid(origin, base_dir, table, cap.gamma_gl_n_per_m)?;
            if liquid.rezone_below_quality.is_some() {
                // A rezone holds the contact line's nodes; a free drop has
                // none, so nothing would fix its mesh in place.
                return Err(not_applicable("liquid.rezone_below_quality", why));
            }
            Bodies::FreeLiquid { liquid }
        }
        (Some(table), RawSubstrate::Meets(substrate)) => {
            let a = raw.adhesion.ok_or_else(|| {
                missing(
                    "adhesion",
                    &format!(
                        "substrate.kind = \"{}\" interacts with the liquid through the LJ law: add an [adhesion] section",
                        substrate.kind_name()
                    ),
                )
            })?;
            let cap = raw
                .capillarity
                .ok_or_else(|| missing("capillarity", "a liquid needs [capillarity] with gamma_gl_n_per_m"))?;
            let gamma_gl = in_range("capillarity.gamma_gl_n_per_m", cap.gamma_gl_n_per_m, limits::GAMMA_GL, "N/m")?;
            let mut liquid = liquid(origin, base_dir, table, gamma_gl)?;
            if let Some(n) = cap.wetted_area_points {
                let max = crate::adhesion::MAX_WETTED_AREA_POINTS as f64;
                liquid.wetted_area_points =
                    check_range("capillarity.wetted_area_points", n as f64, 1.0, max, "points per side of a face")? as usize;
            }
            let adhesion = check_adhesion(a, &liquid.body)?;
            if adhesion.refresh_gap_fraction > 0.0 && !matches!(substrate, SubstratePlan::Elastic(_)) {
                return Err(not_applicable(
                    "adhesion.refresh_gap_fraction",
                    "the held integral is that over a meshed partner: it applies to substrate.kind = \"elastic\" (a rigid body's closed forms are taken every step)",
                ));
            }
            let wetting = match (cap.target_contact_angle_deg, cap.gamma_w_n_per_m) {
                (Some(_), Some(_)) => {
                    return Err(not_applicable(
                        "capillarity.gamma_w_n_per_m",
                        "give either target_contact_angle_deg or gamma_w_n_per_m, not both",
                    ))
                }
                (None, None) => {
                    return Err(missing(
                        "capillarity.target_contact_angle_deg",
                        "a scene with a substrate needs the wetting: target_contact_angle_deg (0 to 180) or gamma_w_n_per_m",
                    ))
                }
                (Some(theta), None) => Wetting::TargetAngle {
                    degrees: check_range("capillarity.target_contact_angle_deg", theta, 0.0, 180.0, "degrees")?,
                },
                (None, Some(g)) => Wetting::Tension {
                    gamma_w_n_per_m: check_range("capillarity.gamma_w_n_per_m", g.abs(), 0.0, limits::GAMMA_GL.1, "N/m (magnitude)")?
                        .copysign(g),
                },
            };
            Bodies::Wetting {
                liquid,
                substrate,
                adhesion,
                wetting,
            }
        }
        (Some(_), RawSubstrate::Loaded(..)) => {
            return Err(not_applicable(
                "substrate.load",
                "a prescribed load is for standalone substrate scenes without a [liquid]",
            ))
        }
        (None, RawSubstrate::Loaded(substrate, load)) => {
            if raw.capillarity.is_some() {
                return Err(not_applicable("capillarity", "the scene has no [liquid]"));
            }
            if raw.adhesion.is_some() {
                return Err(not_applicable("adhesion", "a standalone substrate scene has no liquid to adhere"));
            }
            Bodies::LoadedSubstrate { substrate, load }
        }
        (None, _) => {
            if raw.capillarity.is_some() {
                return Err(not_applicable("capillarity", "the scene has no [liquid]"));
            }
            return Err(missing("liquid", "this scene needs a liquid: add a [liquid] section"));
        }
    };
    Ok(Plan {
        name,
        description: raw.description,
        bodies,
        coupling,
        time,
        output,
        ignored_keys,
        source,
    })
}

fn check_name(name: &str) -> Result<String, SceneError> {
    let ok = !name.is_empty()
        && name.len() <= limits::NAME_LEN
        && !name.starts_with('.')
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_' || b == b'.');
    if ok {
        Ok(name.to_string())
    } else {
        Err(SceneError::OutOfRange {
            key: "name".into(),
            value: format!("{name:?}"),
            range: format!(
                "1 to {} characters of A-Z a-z 0-9 - _ . (not starting with `.`): the name becomes a directory under out/",
                limits::NAME_LEN
            ),
        })
    }
}

/// What the `[substrate]` section describes before the liquid is known.
enum RawSubstrate {
    None,
    Meets(SubstratePlan),
    Loaded(ElasticPlan, LoadPlan),
}

fn substrate(origin: &str, table: Option<toml::Table>) -> Result<(RawSubstrate, Vec<String>), SceneError> {
    use file::{ElasticKeys, NoSubstrateKeys, PlateKeys, RigidSphereKeys};
    let mut table = table.unwrap_or_default();
    let kind = selector(origin, "substrate", &table, "kind")?.unwrap_or_else(|| "none".into());
    let kinds: [(&'static str, &'static [&'static str]); 4] = [
        ("elastic", field_names::<ElasticKeys>()),
        ("rigid-plate", field_names::<PlateKeys>()),
        ("rigid-sphere", field_names::<RigidSphereKeys>()),
        ("none", field_names::<NoSubstrateKeys>()),
    ];
    let Some(&(kind, own)) = kinds.iter().find(|(k, _)| *k == kind) else {
        return Err(SceneError::OutOfRange {
            key: "substrate.kind".into(),
            value: format!("\"{kind}\""),
            range: "\"elastic\", \"rigid-plate\", \"rigid-sphere\" or \"none\"".into(),
        });
    };
    let others: Vec<_> = kinds.iter().filter(|(k, _)| *k != kind).copied().collect();
    let ignored = take_foreign_keys(&mut table, "kind", own, &others)
        .into_iter()
        .map(|(k, _)| format!("substrate.{k}"))
        .collect();
    let why = format!("kind = \"{kind}\" needs it (see scenes/droplet-spreading.toml and scenes/capillary-tip.toml)");
    let raw = match kind {
        "elastic" => {
            let k: ElasticKeys = section(origin, "substrate", table, &why)?;
            let load = match &k.load {
                Some(l) => Some(LoadPlan {
                    pressure_pa: in_range(
                        "substrate.load.pressure_pa",
                        l.pressure_pa.abs(),
                        (0.0, limits::MODULUS.1),
                        "Pa (magnitude)",
                    )?
                    .copysign(l.pressure_pa),
                    patch_radius_m: in_range("substrate.load.patch_radius_m", l.patch_radius_m, limits::LENGTH_M, "m")?,
                    ramp_s: check_range("substrate.load.ramp_s", l.ramp_s, 0.0, limits::END_TIME.1, "s")?,
                }),
                None => None,
            };
            let plan = elastic(k)?;
            match load {
                Some(load) => RawSubstrate::Loaded(plan, load),
                None => RawSubstrate::Meets(SubstratePlan::Elastic(plan)),
            }
        }
        "rigid-plate" => {
            let k: PlateKeys = section(origin, "substrate", table, &why)?;
            RawSubstrate::Meets(SubstratePlan::RigidPlate {
                top_z_m: check_range("substrate.top_z_m", k.top_z_m.abs(), 0.0, limits::LENGTH_M.1, "m (magnitude)")?.copysign(k.top_z_m),
            })
        }
        "rigid-sphere" => {
            let k: RigidSphereKeys = section(origin, "substrate", table, &why)?;
            RawSubstrate::Meets(SubstratePlan::RigidSphere(rigid_sphere(k)?))
        }
        _ => {
            let _: NoSubstrateKeys = section(origin, "substrate", table, &why)?;
            RawSubstrate::None
        }
    };
    Ok((raw, ignored))
}

fn elastic(k: file::ElasticKeys) -> Result<ElasticPlan, SceneError> {
    let surface_unit = "N/m (magnitude; negative surface Lame constants are allowed)";
    let surface = |key: &str, v: f64| check_range(key, v.abs(), 0.0, limits::SURFACE_PARAM, surface_unit).map(|_| v);
    let nu = k.poisson_ratio;
    if !(nu > -1.0 && nu < 0.5) {
        return Err(SceneError::OutOfRange {
            key: "substrate.poisson_ratio".into(),
            value: format!("{nu}"),
            range: "-1 < nu < 0.5 (strictly)".into(),
        });
    }
    Ok(ElasticPlan {
        radius_m: in_range("substrate.radius_m", k.radius_m, limits::LENGTH_M, "m")?,
        height_m: in_range("substrate.height_m", k.height_m, limits::LENGTH_M, "m")?,
        top_z_m: check_range("substrate.top_z_m", k.top_z_m.abs(), 0.0, limits::LENGTH_M.1, "m (magnitude)")?.copysign(k.top_z_m),
        divisions: divisions("substrate.divisions", k.divisions, "[inner square, radial, layers]")?,
        density_kg_per_m3: in_range("substrate.density_kg_per_m3", k.density_kg_per_m3, limits::DENSITY, "kg/m^3")?,
        youngs_modulus_pa: in_range("substrate.youngs_modulus_pa", k.youngs_modulus_pa, limits::MODULUS, "Pa")?,
        poisson_ratio: nu,
        surface: SurfaceStress {
            gamma_s_n_per_m: surface("substrate.gamma_s_n_per_m", k.gamma_s_n_per_m)?,
            lambda_s_n_per_m: surface("substrate.lambda_s_n_per_m", k.lambda_s_n_per_m)?,
            mu_s_n_per_m: surface("substrate.mu_s_n_per_m", k.mu_s_n_per_m)?,
        },
        roller_sides: k.roller_sides,
        damping_per_s: check_range("substrate.damping_per_s", k.damping_per_s, 0.0, 1e16, "1/s")?,
    })
}

fn rigid_sphere(k: file::RigidSphereKeys) -> Result<RigidSpherePlan, SceneError> {
    let hi = limits::LENGTH_M.1;
    let radius_m = in_range("substrate.radius_m", k.radius_m, limits::LENGTH_M, "m")?;
    let centre = magnitudes("substrate.center_m", k.center_m, hi, "m")?;
    let mut path = Vec::with_capacity(k.path.len() + 1);
    let mut last_t = -1.0;
    for (i, row) in k.path.iter().enumerate() {
        let key = format!("substrate.path[{i}]");
        check_range(&format!("{key}[0]"), row[0], 0.0, limits::END_TIME.1, "s")?;
        if row[0] <= last_t {
            return Err(SceneError::OutOfRange {
                key,
                value: format!("t = {:e}", row[0]),
                range: format!("a time after the previous row's {last_t:e} s (rows must increase in time)"),
            });
        }
        last_t = row[0];
        let p = magnitudes(&key, [row[1], row[2], row[3]], hi, "m")?;
        path.push((row[0], p));
    }
    // The path starts at t = 0 from the centre unless its first row says otherwise.
    if path.first().is_none_or(|k| k.0 > 0.0) {
        path.insert(0, (0.0, centre));
    }
    let support_plate_top_z_m = match k.support_plate_top_z_m {
        Some(z) => Some(check_range("substrate.support_plate_top_z_m", z.abs(), 0.0, hi, "m (magnitude)")?.copysign(z)),
        None => None,
    };
    Ok(RigidSpherePlan {
        radius_m,
        path,
        support_plate_top_z_m,
    })
}

fn liquid(origin: &str, base_dir: &Path, mut table: toml::Table, gamma_gl: f64) -> Result<LiquidPlan, SceneError> {
    use file::{EllipsoidKeys, FileKeys, FilmKeys, LiquidKeys, SphereKeys};
    let gamma_gl_n_per_m = in_range("capillarity.gamma_gl_n_per_m", gamma_gl, limits::GAMMA_GL, "N/m")?;
    let shape = selector(origin, "liquid", &table, "shape")?
        .ok_or_else(|| missing("liquid.shape", "write shape = \"sphere\", \"ellipsoid\", \"film\" or \"file\""))?;
    let shapes: [(&'static str, &'static [&'static str]); 4] = [
        ("sphere", field_names::<SphereKeys>()),
        ("ellipsoid", field_names::<EllipsoidKeys>()),
        ("film", field_names::<FilmKeys>()),
        ("file", field_names::<FileKeys>()),
    ];
    let Some(&(shape, own)) = shapes.iter().find(|(k, _)| *k == shape) else {
        return Err(SceneError::OutOfRange {
            key: "liquid.shape".into(),
            value: format!("\"{shape}\""),
            range: "\"sphere\", \"ellipsoid\", \"film\" or \"file\"".into(),
        });
    };
    let common: LiquidKeys = section(origin, "liquid", take_fields::<LiquidKeys>(&mut table), "every liquid needs it")?;
    let others: Vec<_> = shapes.iter().filter(|(k, _)| *k != shape).copied().collect();
    if let Some((key, users)) = take_foreign_keys(&mut table, "shape", own, &others).into_iter().next() {
        let users: Vec<String> = users.iter().map(|u| format!("shape = \"{u}\"")).collect();
        return Err(not_applicable(
            &format!("liquid.{key}"),
            &format!("only for {}", users.join(" or ")),
        ));
    }
    let why = format!("shape = \"{shape}\" needs it (see scenes/ for examples)");
    let (lo, hi) = limits::LENGTH_M;
    let cube_sphere = |divisions: Option<[usize; 2]>, mesh: Option<MeshPreset>| -> Result<(usize, usize), SceneError> {
        match (divisions, mesh) {
            (Some(d), _) => divisions_pair(d),
            (None, Some(p)) => Ok(preset_divisions(p)),
            (None, None) => Ok(preset_divisions(MeshPreset::Mesh1)),
        }
    };
    let perturbation = |eps: f64| check_range("liquid.l2_perturbation", eps, 0.0, 0.3, "(relative amplitude)");
    let body = match shape {
        "sphere" => {
            let k: SphereKeys = section(origin, "liquid", table, &why)?;
            LiquidBody::Sphere {
                radius_m: check_range("liquid.radius_m", k.radius_m, lo, hi, "m")?,
                divisions: cube_sphere(k.divisions, k.mesh)?,
                l2_perturbation: perturbation(k.l2_perturbation)?,
            }
        }
        "ellipsoid" => {
            let k: EllipsoidKeys = section(origin, "liquid", table, &why)?;
            for (i, v) in k.semi_axes_m.iter().enumerate() {
                check_range(&format!("liquid.semi_axes_m[{i}]"), *v, lo, hi, "m")?;
            }
            LiquidBody::Ellipsoid {
                semi_axes_m: k.semi_axes_m,
                divisions: cube_sphere(k.divisions, k.mesh)?,
                l2_perturbation: perturbation(k.l2_perturbation)?,
            }
        }
        "film" => {
            let k: FilmKeys = section(origin, "liquid", table, &why)?;
            for (i, v) in k.size_m.iter().enumerate() {
                check_range(&format!("liquid.size_m[{i}]"), *v, lo, hi, "m")?;
            }
            LiquidBody::Film {
                size_m: k.size_m,
                divisions: divisions("liquid.divisions", k.divisions, "[nx, ny, nz]")?,
            }
        }
        _ => {
            let k: FileKeys = section(origin, "liquid", table, &why)?;
            let path = if k.mesh_file.is_absolute() {
                k.mesh_file
            } else {
                base_dir.join(k.mesh_file)
            };
            check_mesh_file(&path)?;
            LiquidBody::File { path }
        }
    };
    let rezone_contact_line = match (common.rezone_contact_line, common.rezone_below_quality, &body) {
        (Some(_), None, _) => {
            return Err(not_applicable(
                "liquid.rezone_contact_line",
                "liquid.rezone_below_quality is not set, so the mesh is never rezoned: set it (e.g. 0.5) or drop this key",
            ))
        }
        (Some(RezoneContactLine::Relay), _, LiquidBody::Sphere { l2_perturbation, .. }) if *l2_perturbation != 0.0 => {
            return Err(not_applicable(
                "liquid.rezone_contact_line",
                "\"relay\" follows the rows of an unperturbed cube-sphere drop: drop liquid.l2_perturbation or this key",
            ))
        }
        (Some(RezoneContactLine::Relay), _, LiquidBody::Sphere { .. }) | (None | Some(RezoneContactLine::Held), ..) => {
            common.rezone_contact_line.unwrap_or_default()
        }
        (Some(RezoneContactLine::Relay), ..) => {
            return Err(not_applicable(
                "liquid.rezone_contact_line",
                &format!(
                    "\"relay\" follows the rows of a cube-sphere drop (shape = \"sphere\"), not shape = \"{}\"",
                    body.shape_name()
                ),
            ))
        }
    };
    Ok(LiquidPlan {
        body,
        center_m: magnitudes("liquid.center_m", common.center_m, hi, "m")?,
        material: LiquidMaterial {
            density_kg_per_m3: in_range("liquid.density_kg_per_m3", common.density_kg_per_m3, limits::DENSITY, "kg/m^3")?,
            viscosity_pa_s: in_range("liquid.viscosity_pa_s", common.viscosity_pa_s, limits::VISCOSITY, "Pa s")?,
            bulk_modulus_pa: in_range("liquid.bulk_modulus_pa", common.bulk_modulus_pa, limits::MODULUS, "Pa")?,
        },
        initial_velocity_m_per_s: magnitudes("liquid.initial_velocity_m_per_s", common.initial_velocity_m_per_s, 1e3, "m/s")?,
        gamma_gl_n_per_m,
        rezone_below_quality: common
            .rezone_below_quality
            .map(|q| {
                check_range(
                    "liquid.rezone_below_quality",
                    q,
                    REZONE_QUALITY.0,
                    REZONE_QUALITY.1,
                    "(scaled Jacobian)",
                )
            })
            .transpose()?,
        rezone_smoothing: match (common.rezone_smoothing, common.rezone_below_quality) {
            (Some(_), None) => {
                return Err(not_applicable(
                    "liquid.rezone_smoothing",
                    "liquid.rezone_below_quality is not set, so the mesh is never rezoned: set it (e.g. 0.5) or drop this key",
                ))
            }
            (s, _) => s.unwrap_or_default(),
        },
        rezone_contact_line,
        stop_when_folded: common.stop_when_folded.unwrap_or(false),
        wetted_area_points: 1,
    })
}

/// Largest mesh file read, bytes (a 1 GiB `.msh` holds millions of elements).
pub const MAX_MESH_FILE_BYTES: u64 = 1 << 30;

/// A mesh file must be a regular, readable file of sane size.
fn check_mesh_file(path: &Path) -> Result<(), SceneError> {
    let err = |message: String| SceneError::MeshFile {
        key: "liquid.mesh_file".into(),
        path: path.to_path_buf(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| {
        err(if e.kind() == std::io::ErrorKind::NotFound {
            "does not exist".into()
        } else {
            format!("cannot be read: {e}")
        })
    })?;
    if meta.is_dir() {
        return Err(err("is a directory, not a .msh file".into()));
    }
    if !meta.is_file() {
        return Err(err("is not a regular file (a device or a pipe?)".into()));
    }
    if meta.len() == 0 {
        return Err(err("is empty".into()));
    }
    if meta.len() > MAX_MESH_FILE_BYTES {
        return Err(err(format!(
            "is {} bytes, more than the {} bytes mmcl reads",
            meta.len(),
            MAX_MESH_FILE_BYTES
        )));
    }
    Ok(())
}

fn divisions_pair(d: [usize; 2]) -> Result<(usize, usize), SceneError> {
    let [n, m] = divisions("liquid.divisions", d, "[inner cube divisions, radial layers]")?;
    Ok((n, m))
}

/// (inner cube divisions, radial layers) of a droplet mesh preset.
pub fn preset_divisions(p: MeshPreset) -> (usize, usize) {
    let preset = match p {
        MeshPreset::Mesh1 => fem::DropletMesh::Mesh1,
        MeshPreset::Mesh2 => fem::DropletMesh::Mesh2,
        MeshPreset::Mesh3 => fem::DropletMesh::Mesh3,
    };
    preset.divisions()
}

/// Largest coarse-graining factor.
const MAX_ETA: f64 = 1e4;

fn check_adhesion(a: file::AdhesionKeys, liquid: &LiquidBody) -> Result<AdhesionPlan, SceneError> {
    let sigma_m = in_range("adhesion.sigma_m", a.sigma_m, limits::SIGMA, "m")?;
    let mut plan = AdhesionPlan {
        sigma_m,
        epsilon_j: in_range("adhesion.epsilon_j", a.epsilon_j, limits::EPSILON, "J")?,
        beta_liquid_per_m3: in_range("adhesion.beta_liquid_per_m3", a.beta_liquid_per_m3, limits::BETA, "1/m^3")?,
        beta_solid_per_m3: in_range("adhesion.beta_solid_per_m3", a.beta_solid_per_m3, limits::BETA, "1/m^3")?,
        coarse_graining_eta: 1.0,
        coarse_graining_auto: false,
        refresh_gap_fraction: check_range(
            "adhesion.refresh_gap_fraction",
            a.refresh_gap_fraction,
            0.0,
            MAX_REFRESH_GAP_FRACTION,
            "(of the law's equilibrium gap; 0: the adhesion integral every coupling step)",
        )?,
        cutoff_m: check_range(
            "adhesion.cutoff_m",
            a.cutoff_m,
            2.0 * sigma_m,
            100.0 * sigma_m,
            "m (2 to 100 sigma)",
        )?,
    };
    plan.coarse_graining_eta = match a.coarse_graining_eta {
        super::CoarseGraining::Eta(eta) => check_range("adhesion.coarse_graining_eta", eta, 1.0, MAX_ETA, "(1 = no coarse-graining)")?,
        super::CoarseGraining::Auto => {
            let face = liquid.surface_face_size_m().ok_or_else(|| {
                not_applicable(
                    "adhesion.coarse_graining_eta",
                    "\"auto\" takes eta from a generated liquid mesh (sphere, ellipsoid or film); give a number for a mesh file",
                )
            })?;
            let gap = crate::adhesion::equilibrium_gap_truncated(&plan.law(Role::Liquid));
            let eta = super::auto_coarse_graining_eta(face, gap);
            plan.coarse_graining_auto = true;
            check_range(
                "adhesion.coarse_graining_eta",
                eta,
                1.0,
                MAX_ETA,
                &format!(
                    "(\"auto\": the surface faces of {face:.4e} m over {} times the gap {gap:.4e} m)",
                    super::RESOLVED_FACE_PER_GAP
                ),
            )?
        }
    };
    Ok(plan)
}

fn check_coupling(c: Coupling) -> Result<Coupling, SceneError> {
    check_range("coupling.relative_tolerance", c.relative_tolerance, 1e-15, 0.5, "")?;
    check_range("coupling.absolute_tolerance_m", c.absolute_tolerance_m, 0.0, 1e-9, "m")?;
    if c.min_iterations == 0 || c.min_iterations > c.max_iterations || c.max_iterations > 1000 {
        return Err(SceneError::OutOfRange {
            key: "coupling.min_iterations".into(),
            value: format!("{} (max_iterations = {})", c.min_iterations, c.max_iterations),
            range: "1 <= min_iterations <= max_iterations <= 1000".into(),
        });
    }
    if !(c.relaxation > 0.0 && c.relaxation <= 1.0) {
        return Err(SceneError::OutOfRange {
            key: "coupling.relaxation".into(),
            value: format!("{}", c.relaxation),
            range: "0 < relaxation <= 1".into(),
        });
    }
    check_range("coupling.iqn_reuse_steps", c.iqn_reuse_steps as f64, 0.0, 100.0, "steps")?;
    let (lo, hi) = limits::THREADS;
    check_range("coupling.threads", c.threads as f64, lo as f64, hi as f64, "(0 = all cores)")?;
    in_range("coupling.peer_timeout_s", c.peer_timeout_s, limits::PEER_TIMEOUT_S, "s")?;
    Ok(c)
}

fn check_time(t: Time) -> Result<Time, SceneError> {
    in_range("time.end_time_s", t.end_time_s, limits::END_TIME, "s")?;
    if let super::TimeStep::Fixed(dt) = t.dt_s {
        in_range("time.dt_s", dt, limits::DT, "s (or \"auto\")")?;
        if dt > t.end_time_s {
            return Err(SceneError::OutOfRange {
                key: "time.dt_s".into(),
                value: format!("{dt:e}"),
                range: format!("at most time.end_time_s = {:e} s", t.end_time_s),
            });
        }
    }
    if !(t.safety_factor > 0.0 && t.safety_factor <= 1.0) {
        return Err(SceneError::OutOfRange {
            key: "time.safety_factor".into(),
            value: format!("{}", t.safety_factor),
            range: "0 < safety_factor <= 1".into(),
        });
    }
    Ok(t)
}

fn check_output(o: &file::OutputKeys, end_time_s: f64) -> Result<Output, SceneError> {
    let frames = match o.every_s {
        None => Frames::EndsOnly,
        Some(s) => {
            if !(s.is_finite() && s > 0.0 && s <= end_time_s) {
                return Err(SceneError::OutOfRange {
                    key: "output.every_s".into(),
                    value: fmt_value(s),
                    range: format!(
                        "above 0 and at most time.end_time_s = {end_time_s:e} s (leave it out for the first and last frame only)"
                    ),
                });
            }
            Frames::Every { interval_s: s }
        }
    };
    check_range("output.record_every", o.record_every as f64, 1.0, 1e9, "steps")?;
    Ok(Output {
        frames,
        vtk: o.vtk,
        record_every: o.record_every,
    })
}

fn fmt_value(v: f64) -> String {
    super::check::fmt_num(v)
}
