//! Scenes: one TOML file, SI units, every key named with its unit, parsed and
//! validated once into a [`Plan`].
//!
//! A scene names the liquid, the substrate, the adhesion law, capillarity,
//! coupling, time and output. Reading it ([`Plan::from_file`]) rejects
//! malformed TOML, unknown and missing keys, values off by orders of magnitude
//! (a 5 m droplet), physically impossible values and scenes too large for the
//! machine; every error names the key, the value and the valid range
//! ([`SceneError`]). The result is a [`Plan`] of sum types: a substrate is
//! elastic, a rigid plate or a rigid sphere (or absent), each variant holding
//! exactly its values, so nothing downstream sees an option or checks a value
//! again.
//!
//! Keys of `[substrate]` that the chosen `kind` does not use are ignored and
//! listed in [`Plan::ignored_keys`] (so a scene switches between elastic,
//! rigid and no substrate by that one key); which keys a kind uses is read
//! from its key struct, not from a list of strings ([`file`]).
//!
//! Command-line flags that override scene keys ([`Overrides`]) are written
//! into the parsed file before validation, so a flag goes through exactly
//! the check of its key, and the message names the flag too.

mod check;
mod error;
mod file;
mod plan;

pub use check::{fmt_num, limits};
pub use error::SceneError;
pub use plan::{
    preset_divisions, AdhesionPlan, Bodies, ElasticPlan, Frames, LiquidBody, LiquidMaterial, LiquidPlan, LoadPlan, MeshPreset, Output,
    Plan, RezoneContactLine, RezoneSmoothing, RigidSpherePlan, SubstratePlan, SurfaceStress, Wetting, MAX_MESH_FILE_BYTES,
};

use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest scene file read, bytes: a scene is a few kilobytes of TOML.
pub const MAX_SCENE_BYTES: u64 = 1 << 20;

/// Coupling schemes.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CouplingScheme {
    /// Liquid then solid, once per step.
    #[default]
    SerialExplicit,
    /// Both at once from the previous step's states, once per step.
    ParallelExplicit,
    /// Liquid then solid, iterated to convergence with checkpoints.
    SerialImplicit,
    /// Both at once, iterated to convergence with checkpoints.
    ParallelImplicit,
}

impl CouplingScheme {
    /// Whether the scheme iterates each step to convergence.
    pub fn is_implicit(self) -> bool {
        matches!(self, CouplingScheme::SerialImplicit | CouplingScheme::ParallelImplicit)
    }
}

/// Acceleration of implicit coupling iterations.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Acceleration {
    /// Plain fixed-point iteration.
    #[default]
    None,
    /// Constant under-relaxation by `relaxation`.
    Constant,
    /// Aitken dynamic relaxation starting from `relaxation`.
    Aitken,
    /// Interface quasi-Newton, inverse least squares, with a QR filter.
    IqnIls,
}

/// The `[coupling]` section (every key has a default).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Coupling {
    /// The scheme.
    pub scheme: CouplingScheme,
    /// Acceleration of implicit iterations.
    pub acceleration: Acceleration,
    /// Convergence: relative change of interface positions and tractions.
    pub relative_tolerance: f64,
    /// Convergence: absolute change of interface positions, m.
    pub absolute_tolerance_m: f64,
    /// Minimum iterations per step (implicit schemes).
    pub min_iterations: usize,
    /// Maximum iterations per step (implicit schemes).
    pub max_iterations: usize,
    /// Initial or constant relaxation factor, in (0, 1].
    pub relaxation: f64,
    /// Reuse of past time steps in IQN-ILS.
    pub iqn_reuse_steps: usize,
    /// Total worker threads for the solvers (0: all cores).
    pub threads: usize,
    /// A peer that has not answered for this long is considered hung, s.
    pub peer_timeout_s: f64,
}

impl Default for Coupling {
    fn default() -> Self {
        Self {
            scheme: CouplingScheme::SerialExplicit,
            acceleration: Acceleration::None,
            relative_tolerance: 1e-6,
            absolute_tolerance_m: 1e-15,
            min_iterations: 1,
            max_iterations: 20,
            relaxation: 0.5,
            iqn_reuse_steps: 0,
            threads: 0,
            peer_timeout_s: 10.0,
        }
    }
}

/// A time step: a fixed value in seconds or "auto".
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeStep {
    /// The smaller stable dt of the participants times `safety_factor`.
    Auto,
    /// A fixed step, s.
    Fixed(f64),
}

impl Serialize for TimeStep {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            TimeStep::Auto => s.serialize_str("auto"),
            TimeStep::Fixed(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for TimeStep {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(number_or_auto(d, "a number of seconds")?.map_or(TimeStep::Auto, TimeStep::Fixed))
    }
}

/// A key that takes a number or the string "auto" (`None`); anything else
/// is an error that says so (`number` names what the number is).
fn number_or_auto<'de, D: serde::Deserializer<'de>>(d: D, number: &str) -> Result<Option<f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Raw {
        Num(f64),
        Str(String),
    }
    match Raw::deserialize(d)? {
        Raw::Num(v) => Ok(Some(v)),
        Raw::Str(s) if s == "auto" => Ok(None),
        Raw::Str(s) => Err(serde::de::Error::custom(format!("expected {number} or \"auto\", found \"{s}\""))),
    }
}

/// `adhesion.coarse_graining_eta`: a length factor eta >= 1, or "auto",
/// which takes it from the liquid's mesh ([`auto_coarse_graining_eta`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum CoarseGraining {
    /// From the liquid's surface face size.
    Auto,
    /// This eta.
    Eta(f64),
}

impl Default for CoarseGraining {
    fn default() -> Self {
        CoarseGraining::Eta(1.0)
    }
}

impl<'de> Deserialize<'de> for CoarseGraining {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(number_or_auto(d, "a length factor")?.map_or(CoarseGraining::Auto, CoarseGraining::Eta))
    }
}

/// Surface face size over the law's equilibrium gap at which the adhesion
/// is validated: the paper's 5 nm water drop on mesh 1 (600 faces of
/// sqrt(4 pi R^2 / 600) = 0.7236 nm) against the water-copper gap at its
/// 1.5 nm cutoff (0.19422 nm), 3.7256, rounded up so that drop itself gets
/// eta = 1. Every wetting figure of the README was measured at it.
pub const RESOLVED_FACE_PER_GAP: f64 = 3.726;

/// The coarse-graining factor "auto" gives a liquid of surface face size
/// `face_m` under a law whose molecular equilibrium gap is `gap_m` (both
/// m): the eta at which the coarse-grained gap eta a0 is resolved by the
/// faces as the validated 5 nm drop resolves the molecular one,
/// eta = (h / a0) / [`RESOLVED_FACE_PER_GAP`], and at least 1. A drop k
/// times the paper's on the same mesh gets eta = k (1000 for 5 um).
pub fn auto_coarse_graining_eta(face_m: f64, gap_m: f64) -> f64 {
    (face_m / gap_m / RESOLVED_FACE_PER_GAP).max(1.0)
}

/// The `[time]` section.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// Time step, s, or "auto".
    pub dt_s: TimeStep,
    /// Simulated end time, s.
    pub end_time_s: f64,
    /// Fraction of the stable time step used when dt_s = "auto", in (0, 1];
    /// default 1: the participants' limits are bounds with margin of their
    /// own (the coupled scenes ran stable at 1.6 to 3 times them, the
    /// liquid alone at about 1.8 times its bulk estimate; README *Stability*).
    #[serde(default = "default_safety")]
    pub safety_factor: f64,
}

/// The default `time.safety_factor`.
pub const DEFAULT_SAFETY_FACTOR: f64 = 1.0;

fn default_safety() -> f64 {
    DEFAULT_SAFETY_FACTOR
}

/// Command-line values that replace scene keys before validation (`None`:
/// keep the scene's). Each is checked exactly as its key is.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `--end-time`: `time.end_time_s`, s.
    pub end_time_s: Option<f64>,
    /// `--dt`: `time.dt_s`.
    pub dt_s: Option<TimeStep>,
    /// `--threads`: `coupling.threads`.
    pub threads: Option<usize>,
    /// `--peer-timeout`: `coupling.peer_timeout_s`, s.
    pub peer_timeout_s: Option<f64>,
    /// `--scheme`: `coupling.scheme`, as written on the command line.
    pub scheme: Option<String>,
    /// `--acceleration`: `coupling.acceleration`, as written.
    pub acceleration: Option<String>,
    /// `--record-every`: `output.record_every`.
    pub record_every: Option<u64>,
}

impl Overrides {
    /// Writes the overrides into the parsed file; returns (key, flag) of each.
    fn apply(&self, raw: &mut file::SceneFile) -> Result<Vec<(&'static str, &'static str)>, SceneError> {
        let mut set = Vec::new();
        if let Some(v) = self.end_time_s {
            raw.time.end_time_s = v;
            set.push(("time.end_time_s", "--end-time"));
        }
        if let Some(v) = self.dt_s {
            raw.time.dt_s = v;
            set.push(("time.dt_s", "--dt"));
        }
        if let Some(v) = self.threads {
            raw.coupling.threads = v;
            set.push(("coupling.threads", "--threads"));
        }
        if let Some(v) = self.peer_timeout_s {
            raw.coupling.peer_timeout_s = v;
            set.push(("coupling.peer_timeout_s", "--peer-timeout"));
        }
        if let Some(s) = &self.scheme {
            raw.coupling.scheme = named(
                s,
                "coupling.scheme (--scheme)",
                "serial-explicit, parallel-explicit, serial-implicit or parallel-implicit",
            )?;
        }
        if let Some(s) = &self.acceleration {
            raw.coupling.acceleration = named(s, "coupling.acceleration (--acceleration)", "none, constant, aitken or iqn-ils")?;
        }
        if let Some(v) = self.record_every {
            raw.output.record_every = v;
            set.push(("output.record_every", "--record-every"));
        }
        Ok(set)
    }
}

fn named<T: serde::de::DeserializeOwned>(s: &str, key: &str, valid: &str) -> Result<T, SceneError> {
    serde_json::from_value(serde_json::Value::String(s.to_string())).map_err(|_| SceneError::OutOfRange {
        key: key.into(),
        value: format!("{s:?}"),
        range: valid.into(),
    })
}

impl Plan {
    /// Reads, parses and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Self, SceneError> {
        Self::from_file_with(path, &Overrides::default())
    }

    /// [`Plan::from_file`] with command-line overrides.
    pub fn from_file_with(path: &Path, overrides: &Overrides) -> Result<Self, SceneError> {
        let io = |error| SceneError::Io {
            path: path.to_path_buf(),
            error,
        };
        let meta = std::fs::metadata(path).map_err(io)?;
        if !meta.is_file() || meta.len() > MAX_SCENE_BYTES {
            return Err(SceneError::Parse {
                path: path.display().to_string(),
                message: format!("not a scene file: expected a regular TOML file of at most {MAX_SCENE_BYTES} bytes"),
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_toml_str_with(&text, &path.display().to_string(), &base, overrides)
    }

    /// Parses and validates a scene from TOML text. `origin` names the source
    /// in messages; `base_dir` resolves relative mesh files.
    pub fn from_toml_str(text: &str, origin: &str, base_dir: &Path) -> Result<Self, SceneError> {
        Self::from_toml_str_with(text, origin, base_dir, &Overrides::default())
    }

    /// [`Plan::from_toml_str`] with command-line overrides.
    pub fn from_toml_str_with(text: &str, origin: &str, base_dir: &Path, overrides: &Overrides) -> Result<Self, SceneError> {
        let mut raw: file::SceneFile = toml::from_str(text).map_err(|e| SceneError::Parse {
            path: origin.into(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let set = overrides.apply(&mut raw)?;
        let plan = plan::build(raw, origin, base_dir, text.to_string()).map_err(|e| {
            let flag = e.key().and_then(|k| set.iter().find(|(key, _)| *key == k)).map(|(_, f)| *f);
            match flag {
                Some(f) => e.with_key_note(&format!(" (set by {f})")),
                None => e,
            }
        })?;
        plan.check_memory()?;
        Ok(plan)
    }

    /// Node and element counts of the liquid and the substrate meshes the
    /// scene asks for, known without building them (None for a mesh file).
    pub fn mesh_counts(&self) -> MeshCounts {
        let liquid = self.liquid().and_then(|l| match &l.body {
            LiquidBody::Sphere { divisions: (n, m), .. } | LiquidBody::Ellipsoid { divisions: (n, m), .. } => {
                Some(fem::generators::cube_sphere_counts(*n, *m))
            }
            LiquidBody::Film { divisions: [x, y, z], .. } => Some(((x + 1) * (y + 1) * (z + 1), x * y * z)),
            LiquidBody::File { .. } => None,
        });
        let elastic = match &self.bodies {
            Bodies::Wetting {
                substrate: SubstratePlan::Elastic(e),
                ..
            }
            | Bodies::LoadedSubstrate { substrate: e, .. } => Some(e),
            _ => None,
        };
        let substrate = elastic.map(|e| {
            let [n, r, l] = e.divisions;
            let plane_nodes = (n + 1) * (n + 1) + 4 * n * r;
            (plane_nodes * (l + 1), (n * n + 4 * n * r) * l)
        });
        MeshCounts { liquid, substrate }
    }

    /// Estimated peak memory of a run of this scene, bytes.
    pub fn estimated_memory_bytes(&self) -> f64 {
        let c = self.mesh_counts();
        let (ln, le) = c.liquid.unwrap_or_else(|| match self.liquid().map(|l| &l.body) {
            // A mesh file: its size bounds the mesh (at least ~40 bytes per node or element).
            Some(LiquidBody::File { path }) => {
                let bytes = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0) as usize;
                (bytes / 40, bytes / 40)
            }
            _ => (0, 0),
        });
        let (sn, se) = c.substrate.unwrap_or((0, 0));
        LIQUID_BYTES_PER_NODE * ln as f64
            + LIQUID_BYTES_PER_ELEMENT * le as f64
            + SOLID_BYTES_PER_NODE * sn as f64
            + SOLID_BYTES_PER_ELEMENT * se as f64
    }

    /// Refuses a scene whose estimated memory exceeds what the machine has.
    fn check_memory(&self) -> Result<(), SceneError> {
        const GIB: f64 = (1u64 << 30) as f64;
        let need = self.estimated_memory_bytes();
        let Some(available) = available_memory_bytes() else {
            return Ok(());
        };
        if need <= available {
            return Ok(());
        }
        let c = self.mesh_counts();
        let count = |v: Option<(usize, usize)>| v.map_or("from a mesh file".to_string(), |(n, e)| format!("{n} nodes, {e} elements"));
        Err(SceneError::TooLarge {
            what: format!(
                "the meshes of `liquid.divisions` / `substrate.divisions` (liquid {}, substrate {})",
                count(c.liquid),
                count(c.substrate.or(Some((0, 0))))
            ),
            need_gib: need / GIB,
            available_gib: available / GIB,
            advice: "use fewer divisions (a mesh preset such as mesh = \"mesh1\") or a larger machine".into(),
        })
    }
}

/// Bytes per liquid node in a run (state, forces, adjacency, output), a
/// generous bound measured on mesh 3.
const LIQUID_BYTES_PER_NODE: f64 = 600.0;
/// Bytes per liquid element (connectivity, element responses, volumes).
const LIQUID_BYTES_PER_ELEMENT: f64 = 800.0;
/// Bytes per substrate node.
const SOLID_BYTES_PER_NODE: f64 = 600.0;
/// Bytes per substrate element (Gauss-point geometry, responses).
const SOLID_BYTES_PER_ELEMENT: f64 = 2500.0;

/// The memory this process may still use, bytes: `MemAvailable` of
/// `/proc/meminfo`, or None where that cannot be read.
pub fn available_memory_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Node and element counts of a scene's meshes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct MeshCounts {
    /// Liquid (nodes, elements); None for a mesh file or no liquid.
    pub liquid: Option<(usize, usize)>,
    /// Elastic substrate (nodes, elements); None for a rigid or no substrate.
    pub substrate: Option<(usize, usize)>,
}

#[cfg(test)]
mod tests {
    use super::*;

    const FREE: &str = r#"
name = "t"
[liquid]
shape = "sphere"
radius_m = 5e-9
mesh = "mesh1"
density_kg_per_m3 = 1000.0
viscosity_pa_s = 0.6e-3
bulk_modulus_pa = 2.2e9
[capillarity]
gamma_gl_n_per_m = 0.0728
[time]
dt_s = "auto"
end_time_s = 1e-10
"#;

    fn parse(text: &str) -> Result<Plan, SceneError> {
        Plan::from_toml_str(text, "test", Path::new("."))
    }

    fn spreading() -> String {
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/droplet-spreading.toml")).unwrap()
    }

    #[test]
    fn free_droplet_parses_with_defaults() {
        let s = parse(FREE).unwrap();
        assert!(matches!(s.bodies, Bodies::FreeLiquid { .. }));
        assert_eq!(s.time.dt_s, TimeStep::Auto);
        assert_eq!(s.output.record_every, 10);
        assert_eq!(s.output.frames, Frames::EndsOnly);
        let l = s.liquid().unwrap();
        assert_eq!(
            l.body,
            LiquidBody::Sphere {
                radius_m: 5e-9,
                divisions: (10, 5),
                l2_perturbation: 0.0
            }
        );
    }

    #[test]
    fn unknown_key_is_named() {
        let err = parse(&FREE.replace("mesh = \"mesh1\"", "mesh = \"mesh1\"\ncolour = 3")).unwrap_err();
        assert!(matches!(err, SceneError::Parse { .. }));
        assert!(err.to_string().contains("colour"), "{err}");
        let err = parse(&FREE.replace("[time]", "[thyme]\nx = 1\n[time]")).unwrap_err();
        assert!(err.to_string().contains("thyme") && err.to_string().contains("line"), "{err}");
    }

    #[test]
    fn five_metre_droplet_is_rejected_with_range() {
        let err = parse(&FREE.replace("radius_m = 5e-9", "radius_m = 5.0")).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("liquid.radius_m") && msg.contains("= 5 ") && msg.contains("1e-4"),
            "{msg}"
        );
    }

    #[test]
    fn stopping_on_a_folded_corner_is_a_boolean_off_by_default() {
        let with = |v: &str| {
            spreading().replace(
                "bulk_modulus_pa = 2.2e9",
                &format!("bulk_modulus_pa = 2.2e9\nstop_when_folded = {v}"),
            )
        };
        assert!(!parse(&spreading()).unwrap().liquid().unwrap().stop_when_folded);
        assert!(parse(&with("true")).unwrap().liquid().unwrap().stop_when_folded);
        assert!(!parse(&with("false")).unwrap().liquid().unwrap().stop_when_folded);
        // A free drop may fold too: the standalone run checks it as well.
        let free = FREE.replace("mesh = \"mesh1\"", "mesh = \"mesh1\"\nstop_when_folded = true");
        assert!(parse(&free).unwrap().liquid().unwrap().stop_when_folded);
        for bad in ["1", "\"yes\""] {
            let msg = parse(&with(bad)).unwrap_err().to_string();
            assert!(msg.contains("stop_when_folded") && msg.contains("bool"), "{bad}: {msg}");
        }
    }

    #[test]
    fn the_held_integral_is_a_fraction_of_the_gap_for_an_elastic_substrate() {
        use crate::exchange::Role;
        let with = |v: &str| spreading().replace("cutoff_m = 1.5e-9", &format!("cutoff_m = 1.5e-9\nrefresh_gap_fraction = {v}"));
        let adhesion = |p: &Plan| match &p.bodies {
            Bodies::Wetting { adhesion, .. } => *adhesion,
            _ => unreachable!("a wetting scene"),
        };
        let off = adhesion(&parse(&spreading()).unwrap());
        assert_eq!((off.refresh_gap_fraction, off.refresh_distance_m(Role::Solid)), (0.0, 0.0));
        let on = adhesion(&parse(&with("0.01")).unwrap());
        let gap = crate::adhesion::equilibrium_gap_truncated(&on.law(Role::Liquid));
        assert_eq!(on.refresh_distance_m(Role::Liquid), 0.01 * gap);
        assert_eq!(on.refresh_distance_m(Role::Solid), 0.01 * gap, "one gap for both sides");
        for bad in ["0.2", "-0.01", "nan"] {
            let msg = parse(&with(bad)).unwrap_err().to_string();
            assert!(
                msg.contains("adhesion.refresh_gap_fraction") && msg.contains("0 to 0.1"),
                "{bad}: {msg}"
            );
        }
        let plate = with("0.01").replace("kind = \"elastic\"", "kind = \"rigid-plate\"");
        let msg = parse(&plate).unwrap_err().to_string();
        assert!(msg.contains("adhesion.refresh_gap_fraction") && msg.contains("elastic"), "{msg}");
    }

    #[test]
    fn rezone_threshold_is_a_scaled_jacobian_in_range() {
        let with = |q: &str| {
            spreading().replace(
                "bulk_modulus_pa = 2.2e9",
                &format!("bulk_modulus_pa = 2.2e9\nrezone_below_quality = {q}"),
            )
        };
        assert_eq!(parse(&spreading()).unwrap().liquid().unwrap().rezone_below_quality, None);
        assert_eq!(parse(&with("0.4")).unwrap().liquid().unwrap().rezone_below_quality, Some(0.4));
        for bad in ["0.9", "0.0", "-0.2"] {
            let msg = parse(&with(bad)).unwrap_err().to_string();
            assert!(msg.contains("liquid.rezone_below_quality") && msg.contains("0.7"), "{bad}: {msg}");
        }
        // A free drop has no contact line to hold: the key is refused by name.
        let free = FREE.replace("mesh = \"mesh1\"", "mesh = \"mesh1\"\nrezone_below_quality = 0.4");
        let msg = parse(&free).unwrap_err().to_string();
        assert!(
            msg.contains("liquid.rezone_below_quality") && msg.contains("nothing to wet"),
            "{msg}"
        );
    }

    #[test]
    fn the_wetted_area_rule_takes_one_to_eight_points_per_side() {
        let with = |n: &str| {
            spreading().replace(
                "target_contact_angle_deg = 50.0",
                &format!("target_contact_angle_deg = 50.0\nwetted_area_points = {n}"),
            )
        };
        assert_eq!(parse(&spreading()).unwrap().liquid().unwrap().wetted_area_points, 1);
        assert_eq!(parse(&with("4")).unwrap().liquid().unwrap().wetted_area_points, 4);
        for bad in ["0", "9"] {
            let msg = parse(&with(bad)).unwrap_err().to_string();
            assert!(
                msg.contains("capillarity.wetted_area_points") && msg.contains("1 to 8"),
                "{bad}: {msg}"
            );
        }
        for bad in ["-1", "2.5", "\"four\""] {
            let msg = parse(&with(bad)).unwrap_err().to_string();
            assert!(msg.contains("wetted_area_points"), "{bad}: {msg}");
        }
        let free = FREE.replace("gamma_gl_n_per_m = 0.0728", "gamma_gl_n_per_m = 0.0728\nwetted_area_points = 4");
        let msg = parse(&free).unwrap_err().to_string();
        assert!(
            msg.contains("capillarity.wetted_area_points") && msg.contains("nothing to wet"),
            "{msg}"
        );
    }

    #[test]
    fn the_relayed_contact_line_needs_the_threshold_and_a_cube_sphere_drop() {
        let with = |extra: &str| spreading().replace("bulk_modulus_pa = 2.2e9", &format!("bulk_modulus_pa = 2.2e9\n{extra}"));
        let line = |text: &str| parse(text).unwrap().liquid().unwrap().rezone_contact_line;
        assert_eq!(line(&spreading()), RezoneContactLine::Held);
        let both = |s: &str| with(&format!("rezone_below_quality = 0.5\nrezone_contact_line = \"{s}\""));
        assert_eq!(line(&both("relay")), RezoneContactLine::Relay);
        assert_eq!(line(&both("held")), RezoneContactLine::Held);
        let msg = parse(&both("slide")).unwrap_err().to_string();
        assert!(
            msg.contains("rezone_contact_line") && msg.contains("relay") && msg.contains("held"),
            "{msg}"
        );
        let msg = parse(&with("rezone_contact_line = \"relay\"")).unwrap_err().to_string();
        assert!(
            msg.contains("liquid.rezone_contact_line") && msg.contains("liquid.rezone_below_quality"),
            "{msg}"
        );
        // The rows it follows are those of an unperturbed cube-sphere.
        let perturbed = both("relay").replace("mesh = \"mesh1\"", "mesh = \"mesh1\"\nl2_perturbation = 0.1");
        let msg = parse(&perturbed).unwrap_err().to_string();
        assert!(
            msg.contains("liquid.rezone_contact_line") && msg.contains("l2_perturbation"),
            "{msg}"
        );
        let tip = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/capillary-tip.toml")).unwrap();
        let film = tip.replace(
            "bulk_modulus_pa = 2.2e9",
            "bulk_modulus_pa = 2.2e9\nrezone_below_quality = 0.5\nrezone_contact_line = \"relay\"",
        );
        let msg = parse(&film).unwrap_err().to_string();
        assert!(msg.contains("liquid.rezone_contact_line") && msg.contains("film"), "{msg}");
    }

    #[test]
    fn rezone_smoothing_is_a_named_choice_that_needs_the_threshold() {
        let with = |extra: &str| spreading().replace("bulk_modulus_pa = 2.2e9", &format!("bulk_modulus_pa = 2.2e9\n{extra}"));
        let smoothing = |text: &str| parse(text).unwrap().liquid().unwrap().rezone_smoothing;
        assert_eq!(smoothing(&spreading()), RezoneSmoothing::Displacement);
        assert_eq!(smoothing(&with("rezone_below_quality = 0.5")), RezoneSmoothing::Displacement);
        let both = |s: &str| with(&format!("rezone_below_quality = 0.5\nrezone_smoothing = \"{s}\""));
        assert_eq!(smoothing(&both("positions")), RezoneSmoothing::Positions);
        assert_eq!(smoothing(&both("displacement")), RezoneSmoothing::Displacement);
        assert_eq!(smoothing(&both("affine")), RezoneSmoothing::Affine);
        // A misspelt choice names the key's choices; one without a threshold is refused by name.
        let msg = parse(&both("laplace")).unwrap_err().to_string();
        assert!(
            msg.contains("rezone_smoothing") && msg.contains("positions") && msg.contains("affine"),
            "{msg}"
        );
        let msg = parse(&with("rezone_smoothing = \"positions\"")).unwrap_err().to_string();
        assert!(
            msg.contains("liquid.rezone_smoothing") && msg.contains("liquid.rezone_below_quality"),
            "{msg}"
        );
    }

    #[test]
    fn negative_viscosity_is_rejected() {
        let err = parse(&FREE.replace("viscosity_pa_s = 0.6e-3", "viscosity_pa_s = -1.0")).unwrap_err();
        assert!(err.to_string().contains("liquid.viscosity_pa_s"), "{err}");
    }

    #[test]
    fn shape_keys_of_another_shape_are_errors() {
        let err = parse(&FREE.replace("mesh = \"mesh1\"", "mesh = \"mesh1\"\nsize_m = [1e-9, 1e-9, 1e-9]")).unwrap_err();
        assert!(
            matches!(&err, SceneError::NotApplicable { key, .. } if key == "liquid.size_m"),
            "{err}"
        );
        assert!(err.to_string().contains("film"), "{err}");
    }

    #[test]
    fn substrate_needs_adhesion_and_wetting() {
        let text = FREE.replace("[capillarity]", "[substrate]\nkind = \"rigid-plate\"\n[capillarity]");
        let err = parse(&text).unwrap_err();
        assert!(matches!(&err, SceneError::Missing { key, .. } if key == "adhesion"), "{err}");
    }

    #[test]
    fn substrate_kind_switches_by_one_key() {
        let elastic = spreading();
        let s = parse(&elastic).unwrap();
        assert!(s.ignored_keys.is_empty(), "{:?}", s.ignored_keys);
        assert!(matches!(
            s.bodies,
            Bodies::Wetting {
                substrate: SubstratePlan::Elastic(_),
                ..
            }
        ));
        let plate = parse(&elastic.replace("kind = \"elastic\"", "kind = \"rigid-plate\"")).unwrap();
        assert_eq!(plate.substrate_kind(), "rigid-plate");
        assert!(
            plate.ignored_keys.contains(&"substrate.youngs_modulus_pa".to_string())
                && plate.ignored_keys.contains(&"substrate.radius_m".to_string())
                && !plate.ignored_keys.contains(&"substrate.top_z_m".to_string()),
            "{:?}",
            plate.ignored_keys
        );
        // Without a substrate the adhesion and wetting sections must go too.
        assert!(parse(&elastic.replace("kind = \"elastic\"", "kind = \"none\"")).is_err());
        // A key no kind knows is an error, not ignored.
        let err = parse(&elastic.replace("kind = \"elastic\"", "kind = \"elastic\"\ncolour = 1")).unwrap_err();
        assert!(err.to_string().contains("colour"), "{err}");
    }

    #[test]
    fn standalone_substrate_needs_no_liquid() {
        let text = r#"
name = "load"
[substrate]
kind = "elastic"
radius_m = 20e-9
height_m = 4.5e-9
divisions = [18, 9, 3]
density_kg_per_m3 = 8940.0
youngs_modulus_pa = 1.2e11
poisson_ratio = 0.34
load = { pressure_pa = 1e8, patch_radius_m = 5e-9 }
[time]
dt_s = "auto"
end_time_s = 1e-11
"#;
        let s = parse(text).unwrap();
        assert!(s.liquid().is_none());
        assert!(matches!(s.bodies, Bodies::LoadedSubstrate { .. }));
        // Without the load it is not a standalone scene and needs a liquid.
        let err = parse(&text.replace("load = { pressure_pa = 1e8, patch_radius_m = 5e-9 }", "")).unwrap_err();
        assert!(matches!(&err, SceneError::Missing { key, .. } if key == "liquid"), "{err}");
    }

    #[test]
    fn bad_dt_string() {
        let err = parse(&FREE.replace("dt_s = \"auto\"", "dt_s = \"fast\"")).unwrap_err();
        assert!(err.to_string().contains("auto"), "{err}");
    }

    #[test]
    fn names_are_plain_identifiers() {
        for bad in ["../../escape", "/abs/path", "", ".hidden", "a b"] {
            let err = parse(&FREE.replace("name = \"t\"", &format!("name = {bad:?}"))).unwrap_err();
            assert!(matches!(&err, SceneError::OutOfRange { key, .. } if key == "name"), "{bad}: {err}");
        }
        assert!(parse(&FREE.replace("name = \"t\"", "name = \"mesh-2_v1.5\"")).is_ok());
    }

    #[test]
    fn every_s_must_be_positive() {
        let err = parse(&format!("{FREE}[output]\nevery_s = 0.0\n")).unwrap_err();
        assert!(err.to_string().contains("output.every_s"), "{err}");
        let ok = parse(&format!("{FREE}[output]\nevery_s = 1e-11\n")).unwrap();
        assert_eq!(ok.output.frames, Frames::Every { interval_s: 1e-11 });
    }

    #[test]
    fn overrides_go_through_the_key_checks() {
        let with = |o: Overrides| Plan::from_toml_str_with(FREE, "test", Path::new("."), &o);
        let err = with(Overrides {
            threads: Some(100_000),
            ..Default::default()
        })
        .unwrap_err()
        .to_string();
        assert!(err.contains("coupling.threads (set by --threads)") && err.contains("1024"), "{err}");
        for bad in [0.0, f64::NAN, -5.0] {
            let err = with(Overrides {
                peer_timeout_s: Some(bad),
                ..Default::default()
            })
            .unwrap_err()
            .to_string();
            assert!(err.contains("--peer-timeout"), "{err}");
        }
        let err = with(Overrides {
            record_every: Some(0),
            ..Default::default()
        })
        .unwrap_err()
        .to_string();
        assert!(err.contains("--record-every"), "{err}");
        let err = with(Overrides {
            scheme: Some("fast".into()),
            ..Default::default()
        })
        .unwrap_err()
        .to_string();
        assert!(err.contains("--scheme") && err.contains("serial-implicit"), "{err}");
        let ok = with(Overrides {
            end_time_s: Some(2e-10),
            threads: Some(2),
            ..Default::default()
        })
        .unwrap();
        assert_eq!((ok.time.end_time_s, ok.coupling.threads), (2e-10, 2));
    }

    #[test]
    fn huge_meshes_are_refused_before_they_are_built() {
        let s = parse(&FREE.replace("mesh = \"mesh1\"", "divisions = [200, 200]"));
        match available_memory_bytes() {
            Some(avail) if avail < 1e13 => {
                let err = s.unwrap_err();
                assert!(matches!(err, SceneError::TooLarge { .. }), "{err}");
                assert!(err.to_string().contains("liquid.divisions"), "{err}");
            }
            _ => assert!(s.is_ok()),
        }
        let counts = parse(FREE).unwrap().mesh_counts();
        assert_eq!(counts.liquid, Some((4341, 4000)));
        let paper = parse(&spreading()).unwrap().mesh_counts();
        assert_eq!(paper.substrate, Some((4036, 2916)));
    }

    #[test]
    fn adhesion_law_is_built_once_for_each_side() {
        let s = parse(&spreading()).unwrap();
        let Bodies::Wetting { adhesion, .. } = &s.bodies else { panic!() };
        let l = adhesion.law(crate::exchange::Role::Liquid);
        let k = adhesion.law(crate::exchange::Role::Solid);
        assert_eq!((l.beta_k_per_m3, l.beta_l_per_m3), (3.33e28, 8.47e28));
        assert_eq!((k.beta_k_per_m3, k.beta_l_per_m3), (8.47e28, 3.33e28));
        assert_eq!(l.cutoff_m, 1.5e-9);
    }

    #[test]
    fn auto_coarse_graining_resolves_the_gap_as_on_the_5_nm_drop() {
        use crate::adhesion::equilibrium_gap_truncated;
        use crate::exchange::Role;
        let eta_of = |text: &str| -> Result<(f64, f64, f64), SceneError> {
            let p = parse(text)?;
            let Bodies::Wetting { adhesion, liquid, .. } = &p.bodies else {
                panic!()
            };
            assert!(adhesion.coarse_graining_auto);
            let face = liquid.body.surface_face_size_m().unwrap();
            Ok((
                adhesion.coarse_graining_eta,
                face,
                equilibrium_gap_truncated(&adhesion.law(Role::Liquid)),
            ))
        };
        let auto = spreading().replace("cutoff_m = 1.5e-9", "cutoff_m = 1.5e-9\ncoarse_graining_eta = \"auto\"");
        // The 5 nm drop itself: its faces of 0.724 nm resolve the molecular law.
        let (eta, face, gap) = eta_of(&auto).unwrap();
        assert!((eta - 1.0).abs() < 1e-12 && (face - 7.236e-10).abs() < 1e-13, "{eta} {face}");
        assert!((face / gap / RESOLVED_FACE_PER_GAP - 1.0).abs() < 2e-4, "{face} {gap}");
        // A drop 1000 times larger on the same mesh: eta 1000 (to the rounding
        // of the reference ratio), and the coarse gap sits as far into a face.
        let large = auto
            .replace("radius_m = 5.0e-9", "radius_m = 5.0e-6")
            .replace("center_m = [0.0, 0.0, 5.25e-9]", "center_m = [0.0, 0.0, 5.3e-6]");
        let (eta, face, gap) = eta_of(&large).unwrap();
        assert!((eta / 1000.0 - 1.0).abs() < 2e-4, "{eta}");
        assert!((face / gap - RESOLVED_FACE_PER_GAP).abs() < 1e-9, "{face} {gap}");
        // A finer mesh takes a smaller eta, never below 1.
        let (eta2, ..) = eta_of(&large.replace("mesh = \"mesh1\"", "mesh = \"mesh2\"")).unwrap();
        assert!(eta2 < eta && eta2 > 1.0, "{eta2}");
        // Anything else is named.
        let err = parse(&auto.replace("\"auto\"", "\"big\"")).unwrap_err();
        assert!(err.to_string().contains("a length factor or \"auto\""), "{err}");
        let err = parse(&auto.replace("coarse_graining_eta = \"auto\"", "coarse_graining_eta = 0.5")).unwrap_err();
        assert!(err.to_string().contains("adhesion.coarse_graining_eta"), "{err}");
    }
}
