//! The scene file as written: its TOML sections before validation, and the
//! splitting of sections whose keys depend on a kind (`substrate.kind`,
//! `liquid.shape`).
//!
//! Each kind has its own key struct (`deny_unknown_fields`). Which keys a
//! kind uses is read from that struct itself ([`field_names`]), so the list of
//! keys another kind would use, and that this one ignores, is derived from the
//! types and never written out as strings.

use super::check::missing;
use super::SceneError;
use serde::de::{self, DeserializeOwned, Visitor};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A whole scene file, sections still raw where their keys depend on a kind.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub liquid: Option<toml::Table>,
    pub substrate: Option<toml::Table>,
    pub adhesion: Option<AdhesionKeys>,
    pub capillarity: Option<CapillarityKeys>,
    #[serde(default)]
    pub coupling: super::Coupling,
    pub time: super::Time,
    #[serde(default)]
    pub output: OutputKeys,
}

/// `[adhesion]`: the 12-6 LJ law (eq. 2.6) in surface form (2.12).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AdhesionKeys {
    pub sigma_m: f64,
    pub epsilon_j: f64,
    pub beta_liquid_per_m3: f64,
    pub beta_solid_per_m3: f64,
    pub cutoff_m: f64,
    #[serde(default)]
    pub coarse_graining_eta: super::CoarseGraining,
    #[serde(default)]
    pub refresh_gap_fraction: f64,
}

fn yes() -> bool {
    true
}

fn ten() -> u64 {
    10
}

/// `[capillarity]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CapillarityKeys {
    pub gamma_gl_n_per_m: f64,
    pub target_contact_angle_deg: Option<f64>,
    pub gamma_w_n_per_m: Option<f64>,
    pub wetted_area_points: Option<u64>,
}

/// `[output]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OutputKeys {
    pub every_s: Option<f64>,
    #[serde(default = "yes")]
    pub vtk: bool,
    #[serde(default = "ten")]
    pub record_every: u64,
}

impl Default for OutputKeys {
    fn default() -> Self {
        Self {
            every_s: None,
            vtk: true,
            record_every: 10,
        }
    }
}

/// Where a rezone puts the liquid's movable nodes (`liquid.rezone_smoothing`;
/// `liquid_solver::rezone`).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum RezoneSmoothing {
    /// The reference mesh displaced by the harmonic extension of the held
    /// nodes' displacement: each node at its reference offset from the mean
    /// of its neighbours, so an undeformed mesh does not move (the default).
    #[default]
    Displacement,
    /// Laplacian smoothing of the current positions: each node at the mean
    /// of its neighbours, whatever the reference mesh. It forgets the
    /// sphere's layout that a flattened drop no longer fits, and keeps the
    /// spreading drop's mesh fair for longer (README *Rezoning the liquid mesh*).
    Positions,
    /// Laplacian smoothing of the current positions that keeps, inside the
    /// body, each node's reference offset from the mean of its neighbours
    /// mapped by the local deformation gradient: an affinely deformed mesh
    /// stays where it is, and the cube-sphere's irregular nodes (its inner
    /// cube's corners and edges), which plain Laplacian smoothing contracts,
    /// keep their share of the volume. The surface is smoothed as by
    /// `Positions`.
    Affine,
}

/// What a rezone does with the contact line (`liquid.rezone_contact_line`;
/// `liquid_solver::relay`).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum RezoneContactLine {
    /// The contact line's nodes are held where the flow put them (the default).
    #[default]
    Held,
    /// As the wetted base grows, the contact line is handed on to the next
    /// row of the cube-sphere's surface nodes: the surface is re-laid so
    /// that the base is a whole number of rows whose faces are about as
    /// large as the free surface's, with the geometry kept.
    Relay,
}

/// Droplet mesh resolution presets (seed §4(b)).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum MeshPreset {
    /// Mesh 1: 4341 nodes, 4000 elements (inner cube 10³, 5 radial layers).
    Mesh1,
    /// Mesh 2: the paper's 15657 nodes / 13892 elements, as close as the generator allows.
    Mesh2,
    /// Mesh 3: the paper's 21253 nodes / 19300 elements, as close as the generator allows.
    Mesh3,
}

/// `[liquid]` keys every shape has.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LiquidKeys {
    #[serde(default)]
    pub center_m: [f64; 3],
    pub density_kg_per_m3: f64,
    pub viscosity_pa_s: f64,
    pub bulk_modulus_pa: f64,
    #[serde(default)]
    pub initial_velocity_m_per_s: [f64; 3],
    pub rezone_below_quality: Option<f64>,
    pub rezone_smoothing: Option<RezoneSmoothing>,
    pub rezone_contact_line: Option<RezoneContactLine>,
    pub stop_when_folded: Option<bool>,
}

/// `liquid.shape = "sphere"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SphereKeys {
    pub radius_m: f64,
    pub mesh: Option<MeshPreset>,
    pub divisions: Option<[usize; 2]>,
    #[serde(default)]
    pub l2_perturbation: f64,
}

/// `liquid.shape = "ellipsoid"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EllipsoidKeys {
    pub semi_axes_m: [f64; 3],
    pub mesh: Option<MeshPreset>,
    pub divisions: Option<[usize; 2]>,
    #[serde(default)]
    pub l2_perturbation: f64,
}

/// `liquid.shape = "film"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FilmKeys {
    pub size_m: [f64; 3],
    pub divisions: [usize; 3],
}

/// `liquid.shape = "file"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FileKeys {
    pub mesh_file: PathBuf,
}

/// `substrate.kind = "elastic"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ElasticKeys {
    pub radius_m: f64,
    pub height_m: f64,
    #[serde(default)]
    pub top_z_m: f64,
    pub divisions: [usize; 3],
    pub density_kg_per_m3: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    #[serde(default)]
    pub gamma_s_n_per_m: f64,
    #[serde(default)]
    pub lambda_s_n_per_m: f64,
    #[serde(default)]
    pub mu_s_n_per_m: f64,
    #[serde(default)]
    pub roller_sides: bool,
    #[serde(default)]
    pub damping_per_s: f64,
    pub load: Option<LoadKeys>,
}

/// `substrate.load`: a prescribed pressure patch on the top face.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LoadKeys {
    pub pressure_pa: f64,
    pub patch_radius_m: f64,
    #[serde(default)]
    pub ramp_s: f64,
}

/// `substrate.kind = "rigid-plate"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlateKeys {
    #[serde(default)]
    pub top_z_m: f64,
}

/// `substrate.kind = "rigid-sphere"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RigidSphereKeys {
    pub radius_m: f64,
    pub center_m: [f64; 3],
    #[serde(default)]
    pub path: Vec<[f64; 4]>,
    pub support_plate_top_z_m: Option<f64>,
}

/// `substrate.kind = "none"` (or no `[substrate]`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NoSubstrateKeys {}

/// The field names of a struct `T` that derives `Deserialize`, as serde
/// knows them: `T::deserialize` is called on a deserializer that records the
/// names `deserialize_struct` is given and then stops.
pub(crate) fn field_names<T: DeserializeOwned>() -> &'static [&'static str] {
    struct Probe<'a>(&'a mut &'static [&'static str]);
    #[derive(Debug)]
    struct Stop;
    impl std::fmt::Display for Stop {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("field-name probe")
        }
    }
    impl std::error::Error for Stop {}
    impl de::Error for Stop {
        fn custom<M: std::fmt::Display>(_: M) -> Self {
            Stop
        }
    }
    impl<'de> de::Deserializer<'de> for Probe<'_> {
        type Error = Stop;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Stop> {
            Err(Stop)
        }
        fn deserialize_struct<V: Visitor<'de>>(self, _: &'static str, fields: &'static [&'static str], _: V) -> Result<V::Value, Stop> {
            *self.0 = fields;
            Err(Stop)
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
            bytes byte_buf option unit unit_struct newtype_struct seq tuple
            tuple_struct map enum identifier ignored_any
        }
    }
    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Probe(&mut fields));
    fields
}

/// The keys of `table` that another kind of the section uses but this kind
/// does not, with the kinds that use them; those are taken out of `table`.
/// `own` are this kind's keys, `others` each other kind's name and keys, and
/// `selector` the key that chose the kind (kept out of both).
pub(crate) fn take_foreign_keys(
    table: &mut toml::Table,
    selector: &str,
    own: &[&str],
    others: &[(&'static str, &'static [&'static str])],
) -> Vec<(String, Vec<&'static str>)> {
    table.remove(selector);
    let mut foreign = Vec::new();
    let keys: Vec<String> = table.keys().cloned().collect();
    for key in keys {
        if own.contains(&key.as_str()) {
            continue;
        }
        let users: Vec<&'static str> = others
            .iter()
            .filter(|(_, fields)| fields.contains(&key.as_str()))
            .map(|(kind, _)| *kind)
            .collect();
        if !users.is_empty() {
            table.remove(&key);
            foreign.push((key, users));
        }
    }
    foreign
}

/// Moves the keys that `T` declares out of `table` into a new table.
pub(crate) fn take_fields<T: DeserializeOwned>(table: &mut toml::Table) -> toml::Table {
    let mut out = toml::Table::new();
    for f in field_names::<T>() {
        if let Some(v) = table.remove(*f) {
            out.insert((*f).to_string(), v);
        }
    }
    out
}

/// Deserializes section `section` (dotted path, e.g. `substrate`) from
/// `table`. A missing field becomes [`SceneError::Missing`] naming the dotted
/// key with `why`; anything else a [`SceneError::Parse`] naming the section.
pub(crate) fn section<T: DeserializeOwned>(origin: &str, section: &str, table: toml::Table, why: &str) -> Result<T, SceneError> {
    T::deserialize(toml::Value::Table(table)).map_err(|e| {
        let message = e.to_string().trim_end().replace('\n', " ");
        match message.strip_prefix("missing field `").and_then(|m| m.split('`').next()) {
            Some(field) => missing(&format!("{section}.{field}"), why),
            None => SceneError::Parse {
                path: origin.into(),
                message: format!("[{section}]: {message}"),
            },
        }
    })
}

/// The string value of key `key` of `table` (a kind selector), if present.
pub(crate) fn selector(origin: &str, section: &str, table: &toml::Table, key: &str) -> Result<Option<String>, SceneError> {
    match table.get(key) {
        None => Ok(None),
        Some(toml::Value::String(s)) => Ok(Some(s.clone())),
        Some(v) => Err(SceneError::Parse {
            path: origin.into(),
            message: format!("[{section}]: `{key}` must be a string, found {}", v.type_str()),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_names_come_from_the_types() {
        assert_eq!(field_names::<PlateKeys>(), &["top_z_m"]);
        assert!(field_names::<ElasticKeys>().contains(&"youngs_modulus_pa"));
        assert!(field_names::<NoSubstrateKeys>().is_empty());
    }

    #[test]
    fn foreign_keys_are_taken_out() {
        let mut t: toml::Table = toml::from_str("kind = \"rigid-plate\"\ntop_z_m = 1.0\nradius_m = 2.0\ncolour = 3").unwrap();
        let f = take_foreign_keys(
            &mut t,
            "kind",
            field_names::<PlateKeys>(),
            &[
                ("elastic", field_names::<ElasticKeys>()),
                ("rigid-sphere", field_names::<RigidSphereKeys>()),
            ],
        );
        assert_eq!(f, vec![("radius_m".to_string(), vec!["elastic", "rigid-sphere"])]);
        // Unknown keys stay for deny_unknown_fields to report.
        assert!(t.contains_key("colour") && t.contains_key("top_z_m") && !t.contains_key("kind"));
    }
}
