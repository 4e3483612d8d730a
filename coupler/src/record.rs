//! MCAP recording of a run (see docs/architecture.md).
//!
//! * zstd-compressed chunks, with summary, chunk and message indexes.
//! * Every channel has a schema, all JSON Schema with JSON messages:
//!   - `/liquid/interface`, `/solid/interface`: `foxglove.PointCloud`
//!     (mesh participants) with float64 fields `x y z` (position, m),
//!     `vx vy vz` (velocity, m/s) and `tx ty tz` (applied adhesion traction,
//!     Pa); `data` is base64 of little-endian f64, so lossless. Viewable in
//!     Foxglove's 3D panel.
//!   - `/liquid/rigid`, `/solid/rigid`: pose of a rigid body (`mmcl.RigidPose`).
//!   - `/liquid/topology`, `/solid/topology`: faces, once (`mmcl.Topology`).
//!   - `/coupling/step`: iterations, residuals, dt per step (`mmcl.CouplingStep`).
//!   - `/liquid/observables`, `/solid/observables`: flat objects of named
//!     numbers (`mmcl.Observables`), plottable.
//! * Metadata records `scene` (the scene TOML), `versions`, `run`.
//! * Decimation: step 0, every `record_every`-th step and the last step.
//!
//! Message log and publish times are the simulated time in picoseconds
//! written as nanoseconds, i.e. 1 ps of simulation shows as 1 s in a viewer
//! (femtosecond steps would collide at nanosecond resolution otherwise). The
//! exact time is in each message's `time_s`.

use crate::schemes::StepLog;
use anyhow::Context;
use base64::{engine::general_purpose::STANDARD, Engine as _};
use interface::exchange::{Geometry, InterfaceDescription, InterfaceState, Observables, Role, Vec3};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// JSON Schema of `foxglove.PointCloud` (the subset mmcl writes).
pub const POINT_CLOUD_SCHEMA: &str = r#"{
  "title": "foxglove.PointCloud",
  "description": "A collection of N-dimensional points, which may contain additional fields with information like normals, intensity, etc.",
  "type": "object",
  "properties": {
    "timestamp": {"type": "object", "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}},
    "frame_id": {"type": "string"},
    "pose": {"type": "object", "properties": {
      "position": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}},
      "orientation": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}}}},
    "point_stride": {"type": "integer", "minimum": 0},
    "fields": {"type": "array", "items": {"type": "object", "properties": {
      "name": {"type": "string"}, "offset": {"type": "integer", "minimum": 0},
      "type": {"type": "integer", "description": "foxglove.NumericType; 8 = FLOAT64"}}}},
    "data": {"type": "string", "contentEncoding": "base64"},
    "step": {"type": "integer"},
    "time_s": {"type": "number"}
  }
}"#;

const RIGID_SCHEMA: &str = r#"{"title": "mmcl.RigidPose", "type": "object", "properties": {
  "step": {"type": "integer"}, "time_s": {"type": "number"},
  "geometry": {"type": "string", "enum": ["plate", "sphere"]},
  "point_m": {"type": "array", "items": {"type": "number"}, "description": "plate point or sphere centre, m"},
  "normal": {"type": "array", "items": {"type": "number"}},
  "radius_m": {"type": "number"},
  "velocity_m_per_s": {"type": "array", "items": {"type": "number"}},
  "force_n": {"type": "array", "items": {"type": "number"}, "description": "adhesion force applied, N"},
  "support_point_m": {"type": "array", "items": {"type": "number"}, "description": "support plate beside a sphere: a point of its surface, m"},
  "support_normal": {"type": "array", "items": {"type": "number"}, "description": "support plate: unit normal towards the liquid"}}}"#;

const TOPOLOGY_SCHEMA: &str = r#"{"title": "mmcl.Topology", "type": "object", "properties": {
  "role": {"type": "string"}, "name": {"type": "string"}, "geometry": {"type": "string"},
  "node_count": {"type": "integer"},
  "faces": {"type": "array", "items": {"type": "array", "items": {"type": "integer"}, "minItems": 4, "maxItems": 4}}}}"#;

const STEP_SCHEMA: &str = r#"{"title": "mmcl.CouplingStep", "type": "object", "properties": {
  "step": {"type": "integer"}, "time_s": {"type": "number"}, "dt_s": {"type": "number"},
  "iterations": {"type": "integer"}, "converged": {"type": "boolean"},
  "residual_position": {"type": "number"}, "residual_traction": {"type": "number"},
  "omega": {"type": ["number", "null"]},
  "substeps_liquid": {"type": "integer"}, "substeps_solid": {"type": "integer"},
  "wall_s": {"type": "number", "description": "wall time of the step, s"}}}"#;

const OBSERVABLES_SCHEMA: &str = r#"{"title": "mmcl.Observables", "type": "object",
  "properties": {"step": {"type": "integer"}, "time_s": {"type": "number"}},
  "additionalProperties": {"type": "number"},
  "description": "named scalar observables; each key ends with its unit"}"#;

/// Nanoseconds of MCAP log time per second of simulated time (1 ps -> 1 s).
pub const LOG_TIME_SCALE: f64 = 1e21;

/// Log time of simulated time `t` seconds.
pub fn log_time(t: f64) -> u64 {
    (t * LOG_TIME_SCALE).round().max(0.0) as u64
}

/// Base64 (standard alphabet, padded).
pub fn base64(bytes: &[u8]) -> String {
    STANDARD.encode(bytes)
}

/// Inverse of [`base64`]; `None` for text that is not padded standard base64.
pub fn unbase64(s: &str) -> Option<Vec<u8>> {
    STANDARD.decode(s).ok()
}

/// The names of the PointCloud fields, in order (each a float64).
pub const FIELDS: [&str; 9] = ["x", "y", "z", "vx", "vy", "vz", "tx", "ty", "tz"];

/// Encodes a mesh state as a `foxglove.PointCloud` JSON message.
pub fn point_cloud(state: &InterfaceState, step: u64) -> Value {
    let mut data = Vec::with_capacity(state.node_count() * 72);
    for i in 0..state.node_count() {
        for v in [state.positions[i], state.velocities[i], state.tractions[i]] {
            for x in v.iter() {
                data.extend_from_slice(&x.to_le_bytes());
            }
        }
    }
    let lt = log_time(state.time);
    json!({
        "timestamp": {"sec": lt / 1_000_000_000, "nsec": lt % 1_000_000_000},
        "frame_id": "world",
        "pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
        "point_stride": 72,
        "fields": FIELDS.iter().enumerate().map(|(k, n)| json!({"name": n, "offset": 8 * k, "type": 8})).collect::<Vec<_>>(),
        "data": base64(&data),
        "step": step,
        "time_s": state.time,
    })
}

/// Decodes the node data of a [`point_cloud`] message into `state` (positions, velocities, tractions).
pub fn decode_point_cloud(msg: &Value, state: &mut InterfaceState) -> Option<()> {
    let data = unbase64(msg.get("data")?.as_str()?)?;
    if data.len() % 72 != 0 {
        return None;
    }
    let n = data.len() / 72;
    state.resize(n);
    let f = |k: usize| f64::from_le_bytes(data[8 * k..8 * k + 8].try_into().unwrap());
    for i in 0..n {
        let b = 9 * i;
        state.positions[i] = Vec3::new(f(b), f(b + 1), f(b + 2));
        state.velocities[i] = Vec3::new(f(b + 3), f(b + 4), f(b + 5));
        state.tractions[i] = Vec3::new(f(b + 6), f(b + 7), f(b + 8));
    }
    state.time = msg.get("time_s")?.as_f64()?;
    Some(())
}

/// A rigid-body pose message.
pub fn rigid_pose(state: &InterfaceState, step: u64) -> Value {
    let g = if state.geometry == Geometry::Sphere { "sphere" } else { "plate" };
    let mut v = json!({
        "step": step, "time_s": state.time, "geometry": g,
        "point_m": <[f64; 3]>::from(state.rigid.point), "normal": <[f64; 3]>::from(state.rigid.normal),
        "radius_m": state.rigid.radius,
        "velocity_m_per_s": <[f64; 3]>::from(state.rigid.velocity), "force_n": <[f64; 3]>::from(state.force),
    });
    if let (Some(s), Some(m)) = (state.support, v.as_object_mut()) {
        m.insert("support_point_m".into(), json!(<[f64; 3]>::from(s.point)));
        m.insert("support_normal".into(), json!(<[f64; 3]>::from(s.normal)));
    }
    v
}

/// An open recording.
pub struct Recorder {
    writer: mcap::Writer<BufWriter<File>>,
    channels: BTreeMap<String, u16>,
    seq: u32,
    record_every: u64,
    last_recorded: Option<u64>,
    /// Messages written so far, per topic.
    pub counts: BTreeMap<String, u64>,
}

impl Recorder {
    /// Creates `path` and writes the metadata and both topologies.
    pub fn create(
        path: &Path,
        record_every: u64,
        metadata: &[(&str, BTreeMap<String, String>)],
        descs: [&InterfaceDescription; 2],
    ) -> anyhow::Result<Self> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let opts = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(format!("mmcl-coupler {}", env!("CARGO_PKG_VERSION")));
        let mut writer = mcap::Writer::with_options(BufWriter::new(file), opts)?;
        for (name, map) in metadata {
            writer.write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata: map.clone(),
            })?;
        }
        let mut rec = Self {
            writer,
            channels: BTreeMap::new(),
            seq: 0,
            record_every: record_every.max(1),
            last_recorded: None,
            counts: BTreeMap::new(),
        };
        let schemas = [
            ("foxglove.PointCloud", POINT_CLOUD_SCHEMA),
            ("mmcl.RigidPose", RIGID_SCHEMA),
            ("mmcl.Topology", TOPOLOGY_SCHEMA),
            ("mmcl.CouplingStep", STEP_SCHEMA),
            ("mmcl.Observables", OBSERVABLES_SCHEMA),
        ];
        let mut ids = BTreeMap::new();
        for (name, schema) in schemas {
            ids.insert(name, rec.writer.add_schema(name, "jsonschema", schema.as_bytes())?);
        }
        let mut topics: Vec<(String, &str)> = vec![("/coupling/step".into(), "mmcl.CouplingStep")];
        for d in descs {
            let r = d.role.name();
            topics.push((format!("/{r}/topology"), "mmcl.Topology"));
            topics.push((format!("/{r}/observables"), "mmcl.Observables"));
            match d.geometry {
                Geometry::Mesh => topics.push((format!("/{r}/interface"), "foxglove.PointCloud")),
                Geometry::Plate | Geometry::Sphere => topics.push((format!("/{r}/rigid"), "mmcl.RigidPose")),
                Geometry::None => {}
            }
        }
        for (topic, schema) in topics {
            let id = rec.writer.add_channel(ids[schema], &topic, "json", &BTreeMap::new())?;
            rec.channels.insert(topic, id);
        }
        for d in descs {
            let g = match d.geometry {
                Geometry::Mesh => "mesh",
                Geometry::Plate => "plate",
                Geometry::Sphere => "sphere",
                Geometry::None => "none",
            };
            let msg = json!({"role": d.role.name(), "name": d.name, "geometry": g, "node_count": d.node_count, "faces": &d.faces[..]});
            rec.write(&format!("/{}/topology", d.role.name()), 0.0, &msg)?;
        }
        Ok(rec)
    }

    fn write(&mut self, topic: &str, t: f64, msg: &Value) -> anyhow::Result<()> {
        let id = *self.channels.get(topic).with_context(|| format!("no channel {topic}"))?;
        let data = serde_json::to_vec(msg)?;
        let lt = log_time(t);
        self.writer.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: id,
                sequence: self.seq,
                log_time: lt,
                publish_time: lt,
            },
            &data,
        )?;
        self.seq += 1;
        *self.counts.entry(topic.to_string()).or_default() += 1;
        Ok(())
    }

    /// Whether step `step` is recorded (step 0, every `record_every`-th; the
    /// last step is forced by the caller with `force`).
    pub fn wants(&self, step: u64, force: bool) -> bool {
        self.last_recorded != Some(step) && (force || step.is_multiple_of(self.record_every))
    }

    /// Records the states of both participants at `step` (and the step log and observables when given).
    pub fn record(
        &mut self,
        step: u64,
        states: [(Role, &InterfaceState); 2],
        log: Option<(&StepLog, f64)>,
        observables: [(Role, &Observables); 2],
    ) -> anyhow::Result<()> {
        self.last_recorded = Some(step);
        let t = states[0].1.time.max(states[1].1.time);
        if let Some((log, wall)) = log {
            let mut v = serde_json::to_value(log)?;
            v["wall_s"] = json!(wall);
            self.write("/coupling/step", log.time_s, &v)?;
        }
        for (role, s) in states {
            match s.geometry {
                Geometry::Mesh => self.write(&format!("/{role}/interface"), s.time, &point_cloud(s, step))?,
                Geometry::Plate | Geometry::Sphere => self.write(&format!("/{role}/rigid"), s.time, &rigid_pose(s, step))?,
                Geometry::None => {}
            }
        }
        for (role, o) in observables {
            let mut v = json!({"step": step, "time_s": t});
            for (k, x) in o {
                if x.is_finite() {
                    v[k] = json!(x);
                }
            }
            self.write(&format!("/{role}/observables"), t, &v)?;
        }
        Ok(())
    }

    /// Writes the summary and indexes and closes the file.
    pub fn finish(mut self) -> anyhow::Result<BTreeMap<String, u64>> {
        self.writer.finish()?;
        Ok(self.counts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trip() {
        for n in 0..20 {
            let b: Vec<u8> = (0..n as u8).map(|x| x.wrapping_mul(37)).collect();
            assert_eq!(unbase64(&base64(&b)).unwrap(), b);
        }
        assert_eq!(base64(b"Man"), "TWFu");
        assert_eq!(base64(b"Ma"), "TWE=");
        assert_eq!(base64(b"M"), "TQ==");
        assert_eq!(unbase64("TWE"), None, "padding is required");
        assert_eq!(unbase64("TW-="), None);
    }
}
