//! `coupler replay FILE info|export|plot|drive`: inspect and re-use a recording.
//!
//! * `info`: channels (topic, schema, message count), simulated time span,
//!   metadata.
//! * `export --out DIR`: `observables-<role>.csv`, `steps.csv`, and the
//!   interface of each mesh participant over time as VTK
//!   (`<role>-interface-NNNNNN.vtu` + `<role>-interface.pvd`).
//! * `plot --out DIR`: PNG plots of every observable and of the coupling
//!   iterations and residuals against time (see `plot`).
//! * `drive --participant liquid|solid`: rebuilds that participant (the fake
//!   one for a `--fake` recording, otherwise from the recorded scene) and
//!   re-runs it alone against the recorded partner interface, step by step,
//!   checking that its interface matches the recording bitwise. Needs a run
//!   recorded with `--record-every 1` and an explicit scheme (an implicit
//!   step's last partner iterate is not recorded).
//!
//! A recording whose run was killed has no summary section and may end in
//! the middle of a chunk: every verb then works on the messages of the
//! complete chunks before the damage and says how many it recovered. A file
//! that is not a regular MCAP file, or larger than the memory available, is
//! refused with a message naming it. Damage anywhere else (a record length
//! past the end of the file, a chunk whose CRC fails, a message that is not
//! a JSON object) is treated the same way: the MCAP reader only sees the
//! records before it, so it neither overflows nor allocates what a damaged
//! length asks. A channel of this coupler's topics with another encoding or
//! schema is refused by name; a message whose content is not what its
//! schema says is refused by the verb that needs it, naming topic and step.

use crate::interface_vtk::{drawn_faces, write_drawn_vtu};
use crate::record::{decode_point_cloud, LOG_TIME_SCALE};
use anyhow::{bail, Context};
use interface::exchange::{Face, Geometry, InterfaceState, RigidPose, Role, Vec3};
use interface::scene::Plan;
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Arguments of `coupler replay`.
#[derive(clap::Args, Debug, Clone)]
pub struct ReplayArgs {
    /// The recording (recording.mcap of a run).
    pub file: PathBuf,
    /// What to do.
    #[command(subcommand)]
    pub action: ReplayAction,
}

/// The replay actions.
#[derive(clap::Subcommand, Debug, Clone)]
pub enum ReplayAction {
    /// List channels, message counts, time span and metadata.
    Info,
    /// Write CSV of observables and VTK of the interface over time.
    Export {
        /// Output directory (default: next to the recording, `export/`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write PNG plots of the observables and coupling residuals.
    Plot {
        /// Output directory (default: next to the recording, `plots/`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Re-run one participant against the recorded partner; check bitwise reproduction.
    Drive {
        /// Which participant to re-run.
        #[arg(long, value_parser = ["liquid", "solid"])]
        participant: String,
        /// Stop after this many steps (default: all recorded).
        #[arg(long)]
        steps: Option<u64>,
    },
}

/// A decoded recording.
pub struct Recording {
    /// Messages in file order: (topic, log time ns, JSON).
    pub messages: Vec<(String, u64, Value)>,
    /// Schema name per topic.
    pub schemas: BTreeMap<String, String>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Whether the file has a summary section (closed properly).
    pub has_summary: bool,
    /// Where reading stopped early in a damaged (truncated) file, and why.
    pub damage: Option<String>,
}

impl Recording {
    /// Reads and decodes `path`. A file without a summary (its run was
    /// killed) is read up to its last complete chunk; see [`Recording::damage`].
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let name = path.display();
        let meta = std::fs::metadata(path).with_context(|| format!("reading {name}"))?;
        if !meta.is_file() {
            bail!("{name} is not a recording: not a regular file");
        }
        if let Some(avail) = interface::scene::available_memory_bytes() {
            if meta.len() as f64 > 0.5 * avail {
                bail!(
                    "{name} is {:.1} GiB, more than half the {:.1} GiB of memory available: replay reads a recording whole",
                    meta.len() as f64 / f64::from(1u32 << 30),
                    avail / f64::from(1u32 << 30)
                );
            }
        }
        let buf = std::fs::read(path).with_context(|| format!("reading {name}"))?;
        if buf.is_empty() {
            bail!("{name} is not a recording: the file is empty (0 bytes)");
        }
        if !buf.starts_with(mcap::MAGIC) {
            bail!("{name} is not an MCAP file: it does not start with the MCAP magic bytes");
        }
        // The reader is handed only the records that lie whole in the file:
        // a length field past the end (a truncated or damaged file) would
        // otherwise overflow or allocate without bound inside it.
        let (intact, framing) = complete_records(&buf);
        let data = &buf[..intact];
        let mut damage: Option<String> = framing;
        let has_summary = guarded(|| mcap::Summary::read(&buf).ok().flatten().is_some()).unwrap_or(false);
        let options = mcap::read::Options::IgnoreEndMagic | mcap::read::Options::ValidateChunkCrcs;
        let mut metadata = BTreeMap::new();
        let scanned = guarded(|| -> anyhow::Result<Option<String>> {
            let reader = mcap::read::LinearReader::new_with_options(data, options).with_context(|| format!("reading {name}"))?;
            for rec in reader {
                match rec {
                    Ok(mcap::records::Record::Metadata(m)) => {
                        metadata.insert(m.name.clone(), m.metadata.clone());
                    }
                    Ok(_) => {}
                    Err(e) => return Ok(Some(format!("record scan stopped: {e}"))),
                }
            }
            Ok(None)
        });
        match scanned {
            Ok(r) => {
                if let Some(d) = r? {
                    damage.get_or_insert(d);
                }
            }
            Err(panic) => {
                damage.get_or_insert(format!("record scan stopped: the MCAP reader failed ({panic})"));
            }
        }
        let mut messages = Vec::new();
        let mut schemas = BTreeMap::new();
        let mut foreign = BTreeMap::<String, u64>::new();
        let streamed = guarded(|| -> anyhow::Result<Option<String>> {
            let stream = mcap::MessageStream::new_with_options(data, options).with_context(|| format!("reading {name}"))?;
            for m in stream {
                let m = match m {
                    Ok(m) => m,
                    Err(e) => return Ok(Some(format!("after {} messages: {e}", messages.len()))),
                };
                let topic = m.channel.topic.clone();
                let Some(want) = expected_schema(&topic) else {
                    // Not a channel this coupler writes: counted and left out.
                    *foreign.entry(topic).or_default() += 1;
                    continue;
                };
                if !schemas.contains_key(&topic) {
                    check_channel(&m.channel, want).with_context(|| format!("{name} is not a recording of this coupler"))?;
                    schemas.insert(topic.clone(), want.to_string());
                }
                match serde_json::from_slice::<Value>(&m.data) {
                    Ok(v) if v.is_object() => messages.push((topic, m.log_time, v)),
                    Ok(_) => {
                        return Ok(Some(format!(
                            "after {} messages: a message on {topic} is JSON but not an object",
                            messages.len()
                        )))
                    }
                    Err(e) => {
                        return Ok(Some(format!(
                            "after {} messages: a message on {topic} is not JSON: {e}",
                            messages.len()
                        )))
                    }
                }
            }
            Ok(None)
        });
        match streamed {
            Ok(r) => {
                if let Some(d) = r? {
                    damage = Some(d);
                }
            }
            Err(panic) => damage = Some(format!("after {} messages: the MCAP reader failed ({panic})", messages.len())),
        }
        for (topic, n) in &foreign {
            eprintln!("note: {name}: {n} messages on {topic}, not a channel of this coupler, are left out");
        }
        if messages.is_empty() && damage.is_none() {
            bail!("{name} holds no messages of this coupler (a run records its topology and first step at once)");
        }
        if let Some(d) = &damage {
            if messages.is_empty() {
                bail!("{name} is damaged and holds no complete message ({d})");
            }
            eprintln!(
                "warning: {name} is damaged{}; recovered {} messages from its complete chunks ({d})",
                if has_summary {
                    ""
                } else {
                    " (no summary: its run did not close it)"
                },
                messages.len()
            );
        }
        Ok(Self {
            messages,
            schemas,
            metadata,
            has_summary,
            damage,
        })
    }

    /// Messages on `topic`.
    pub fn on(&self, topic: &str) -> std::vec::IntoIter<&Value> {
        self.messages
            .iter()
            .filter(|(t, _, _)| t == topic)
            .map(|(_, _, v)| v)
            .collect::<Vec<_>>()
            .into_iter()
    }
}

/// The schema a channel of this coupler has (see `record`), by topic; None
/// for a topic it does not write.
fn expected_schema(topic: &str) -> Option<&'static str> {
    if topic == "/coupling/step" {
        return Some("mmcl.CouplingStep");
    }
    let (role, kind) = topic.strip_prefix('/')?.split_once('/')?;
    if role != "liquid" && role != "solid" {
        return None;
    }
    match kind {
        "interface" => Some("foxglove.PointCloud"),
        "rigid" => Some("mmcl.RigidPose"),
        "topology" => Some("mmcl.Topology"),
        "observables" => Some("mmcl.Observables"),
        _ => None,
    }
}

/// A channel of this coupler must carry JSON under its JSON schema.
fn check_channel(c: &mcap::Channel, want: &str) -> anyhow::Result<()> {
    let topic = &c.topic;
    if c.message_encoding != "json" {
        bail!("channel {topic} has message encoding `{}`, expected `json`", c.message_encoding);
    }
    match &c.schema {
        None => bail!("channel {topic} has no schema, expected the JSON schema `{want}`"),
        Some(s) if s.name != want || s.encoding != "jsonschema" => bail!(
            "channel {topic} has the {} schema `{}`, expected the jsonschema `{want}`",
            s.encoding,
            s.name
        ),
        Some(_) => Ok(()),
    }
}

/// The length of the leading run of whole top-level records of an MCAP
/// file (after its magic), and where the first record that does not fit
/// lies, if one does not. A chunk that claims an uncompressed size out of
/// proportion to its bytes counts as damaged too: the reader would
/// allocate that size before decompressing.
fn complete_records(buf: &[u8]) -> (usize, Option<String>) {
    const CHUNK: u8 = 0x06;
    let mut at = mcap::MAGIC.len();
    loop {
        let left = buf.len() - at;
        if left == 0 || (left == mcap::MAGIC.len() && buf[at..] == *mcap::MAGIC) {
            return (buf.len(), None);
        }
        if left < 9 {
            return (at, Some(format!("the file ends inside the record header at byte {at}")));
        }
        let op = buf[at];
        let len = u64::from_le_bytes(buf[at + 1..at + 9].try_into().expect("8 bytes"));
        let room = (left - 9) as u64;
        if len > room && op == CHUNK && len < 1 << 40 {
            // A run killed while writing a chunk: the reader streams the
            // messages before the cut, if what is there reads as records.
            let bound = (64u64 << 20).max(len.saturating_mul(1000));
            let size = buf
                .get(at + 25..at + 33)
                .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")));
            if size.is_some_and(|s| s <= bound) && scan_chunk(&buf[at..], bound as usize, false).is_ok() {
                return (
                    buf.len(),
                    Some(format!("the file ends inside the chunk at byte {at} ({room} of its {len} bytes)")),
                );
            }
        }
        if len > room {
            return (
                at,
                Some(format!(
                    "the record at byte {at} (opcode {op:#04x}) has length {len}, past the end of the file ({room} bytes left)"
                )),
            );
        }
        let end = at + 9 + len as usize;
        if op == CHUNK {
            // Message start and end time, then the uncompressed size.
            let size = buf[at + 9..end]
                .get(16..24)
                .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")));
            let bound = (64u64 << 20).max(len.saturating_mul(1000));
            match size {
                Some(size) if size <= bound => {
                    if let Err(e) = scan_chunk(&buf[at..end], bound as usize, true) {
                        return (at, Some(format!("the chunk at byte {at} is damaged: {e}")));
                    }
                }
                Some(size) => {
                    return (
                        at,
                        Some(format!(
                            "the chunk at byte {at} claims {size} uncompressed bytes from {len} bytes: its header is damaged"
                        )),
                    )
                }
                None => return (at, Some(format!("the chunk at byte {at} is too short for a chunk header"))),
            }
        }
        at = end;
    }
}

/// Reads the records of one chunk record (opcode, length and body, or the
/// start of them in a truncated file), each nested record no longer than
/// `limit`; `whole` also checks its CRC before any record in it is read.
/// Damaged compressed bytes would otherwise decode to record lengths the
/// MCAP reader allocates.
fn scan_chunk(record: &[u8], limit: usize, whole: bool) -> Result<(), String> {
    use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let mut r = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(whole)
            .with_record_length_limit(limit),
    );
    let mut rest = record;
    while let Some(event) = r.next_event() {
        match event {
            // The bytes given are used up: the chunk read so far is sound.
            Ok(LinearReadEvent::ReadRequest(_)) if rest.is_empty() => return Ok(()),
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = need.min(rest.len());
                r.insert(n).copy_from_slice(&rest[..n]);
                r.notify_read(n);
                rest = &rest[n..];
            }
            Ok(LinearReadEvent::Record { .. }) => {}
            Err(e) => return Err(e.to_string()),
        }
    }
    Ok(())
}

/// Runs `f`; a panic (of the MCAP reader on a damaged file) becomes its
/// message instead of ending the verb, and is not reported by the hook.
fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    std::panic::set_hook(hook);
    r.map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "a panic".into())
    })
}

/// The `step` of a message on `topic`.
fn step_of(topic: &str, v: &Value) -> anyhow::Result<u64> {
    v.get("step")
        .and_then(Value::as_u64)
        .with_context(|| format!("a message on {topic} has no step number (`step`, a whole number >= 0)"))
}

/// Decodes a point-cloud message of `topic` into `s`, checking its nodes
/// against the faces of the topology.
fn decode_interface(topic: &str, v: &Value, s: &mut InterfaceState, faces: &[Face]) -> anyhow::Result<u64> {
    let step = step_of(topic, v)?;
    decode_point_cloud(v, s).with_context(|| {
        format!("the {topic} message of step {step} is not a point cloud of this coupler (`data`: base64 of whole 72-byte nodes; `time_s`: a number)")
    })?;
    let n = s.node_count();
    if let Some(bad) = faces.iter().flatten().find(|&&i| i as usize >= n) {
        bail!("the topology names node {bad}, but the {topic} message of step {step} has {n} nodes");
    }
    Ok(step)
}

/// Runs `coupler replay`.
pub fn run(args: &ReplayArgs) -> anyhow::Result<()> {
    let rec = Recording::read(&args.file)?;
    let dir = args.file.parent().map(Path::to_path_buf).unwrap_or_default();
    match &args.action {
        ReplayAction::Info => info(&rec),
        ReplayAction::Export { out } => export(&rec, &out.clone().unwrap_or_else(|| dir.join("export"))),
        ReplayAction::Plot { out } => plot(&rec, &out.clone().unwrap_or_else(|| dir.join("plots"))),
        ReplayAction::Drive { participant, steps } => {
            let role = if participant == "liquid" { Role::Liquid } else { Role::Solid };
            let n = drive(&rec, role, *steps)?;
            println!("drive {role}: {n} steps reproduced bitwise");
            Ok(())
        }
    }
}

fn info(rec: &Recording) -> anyhow::Result<()> {
    let mut counts: BTreeMap<&str, (u64, u64, u64)> = BTreeMap::new();
    for (t, lt, _) in &rec.messages {
        let e = counts.entry(t).or_insert((0, u64::MAX, 0));
        e.0 += 1;
        e.1 = e.1.min(*lt);
        e.2 = e.2.max(*lt);
    }
    println!(
        "summary section: {}",
        if rec.has_summary { "present" } else { "MISSING (file not closed)" }
    );
    if let Some(d) = &rec.damage {
        println!("damaged: read {} messages, then stopped {d}", rec.messages.len());
    }
    println!(
        "{:<24} {:<22} {:>8} {:>14} {:>14}",
        "topic", "schema", "messages", "t_first_s", "t_last_s"
    );
    for (t, (n, a, b)) in &counts {
        let schema = rec.schemas.get(*t).map(String::as_str).unwrap_or("-");
        println!(
            "{t:<24} {schema:<22} {n:>8} {:>14.6e} {:>14.6e}",
            *a as f64 / LOG_TIME_SCALE,
            *b as f64 / LOG_TIME_SCALE
        );
    }
    for (name, m) in &rec.metadata {
        println!("metadata {name}:");
        for (k, v) in m {
            if k == "toml" {
                println!("  {k}: ({} lines)", v.lines().count());
            } else {
                println!("  {k}: {v}");
            }
        }
    }
    Ok(())
}

/// Columns of a set of flat JSON objects (numbers only), `step` and `time_s` first.
fn table(msgs: &[&Value]) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut keys: Vec<String> = vec!["step".into(), "time_s".into()];
    for m in msgs {
        if let Some(o) = m.as_object() {
            for (k, v) in o {
                if v.is_number() && !keys.contains(k) {
                    keys.push(k.clone());
                }
            }
        }
    }
    let rows = msgs
        .iter()
        .map(|m| keys.iter().map(|k| m.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN)).collect())
        .collect();
    (keys, rows)
}

fn write_csv(path: &Path, keys: &[String], rows: &[Vec<f64>]) -> anyhow::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?);
    let mut write = || -> std::io::Result<()> {
        writeln!(f, "{}", keys.join(","))?;
        for r in rows {
            let line: Vec<String> = r.iter().map(|v| format!("{v:e}")).collect();
            writeln!(f, "{}", line.join(","))?;
        }
        f.flush()
    };
    write().with_context(|| format!("writing {}", path.display()))
}

fn faces_of(rec: &Recording, role: Role) -> anyhow::Result<Vec<Face>> {
    let topic = format!("/{role}/topology");
    let Some(v) = rec.on(&topic).next() else { return Ok(Vec::new()) };
    match v.get("faces") {
        None => Ok(Vec::new()),
        Some(f) => serde_json::from_value::<Vec<Face>>(f.clone())
            .with_context(|| format!("the faces of the {topic} message are not lists of 4 node numbers")),
    }
}

fn export(rec: &Recording, out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    for role in [Role::Liquid, Role::Solid] {
        let msgs: Vec<&Value> = rec.on(&format!("/{role}/observables")).collect();
        let (k, r) = table(&msgs);
        write_csv(&out.join(format!("observables-{role}.csv")), &k, &r)?;
        let mesh_faces: Vec<[usize; 4]> = faces_of(rec, role)?.iter().map(|f| f.map(|n| n as usize)).collect();
        let mut pvd: Option<fem::vtk::PvdWriter> = None;
        let mut drawn: Option<Vec<[usize; 4]>> = None;
        for (step, s) in states(rec, role)? {
            // A mesh as recorded, a rigid sphere drawn at its recorded pose, a plate not at all.
            let faces = match &drawn {
                Some(f) => f,
                None => match drawn_faces(s.geometry, mesh_faces.clone()) {
                    Some(f) => drawn.insert(f),
                    None => continue,
                },
            };
            let name = format!("{role}-interface-{step:06}.vtu");
            write_drawn_vtu(&out.join(&name), &s, faces)?;
            let pvd = match &mut pvd {
                Some(p) => p,
                None => pvd.insert(fem::vtk::PvdWriter::create(out.join(format!("{role}-interface.pvd")))?),
            };
            pvd.push(s.time, &name)?;
        }
    }
    let steps: Vec<&Value> = rec.on("/coupling/step").collect();
    let (k, r) = table(&steps);
    write_csv(&out.join("steps.csv"), &k, &r)?;
    println!("exported to {}", out.display());
    Ok(())
}

fn plot(rec: &Recording, out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut written = Vec::new();
    let mut one = |name: String, title: &str, ylabel: &str, x: &[f64], y: &[f64]| -> anyhow::Result<()> {
        let p = out.join(format!("{name}.png"));
        let s = crate::plot::Series {
            x,
            y,
            colour: [20, 80, 200],
        };
        crate::plot::plot(&p, title, "time_s", ylabel, &[s], false).with_context(|| format!("writing {}", p.display()))?;
        written.push(p);
        Ok(())
    };
    for role in [Role::Liquid, Role::Solid] {
        let msgs: Vec<&Value> = rec.on(&format!("/{role}/observables")).collect();
        let (keys, rows) = table(&msgs);
        let t: Vec<f64> = rows.iter().map(|r| r[1]).collect();
        for (j, k) in keys.iter().enumerate().skip(2) {
            let y: Vec<f64> = rows.iter().map(|r| r[j]).collect();
            one(format!("{role}-{k}"), &format!("{role} {k}"), k, &t, &y)?;
        }
    }
    let steps: Vec<&Value> = rec.on("/coupling/step").collect();
    let (keys, rows) = table(&steps);
    let t: Vec<f64> = rows.iter().map(|r| r[1]).collect();
    for k in ["iterations", "residual_position", "residual_traction"] {
        if let Some(j) = keys.iter().position(|x| x == k) {
            let y: Vec<f64> = rows.iter().map(|r| r[j]).collect();
            one(format!("coupling-{k}"), &format!("coupling {k}"), k, &t, &y)?;
        }
    }
    if written.is_empty() {
        bail!("nothing to plot: the recording holds no observables and no coupling steps");
    }
    for p in &written {
        println!("{}", p.display());
    }
    Ok(())
}

/// The recorded state of `role` at each recorded step: step -> state.
fn states(rec: &Recording, role: Role) -> anyhow::Result<BTreeMap<u64, InterfaceState>> {
    let faces: Arc<[Face]> = Arc::from(faces_of(rec, role)?);
    let mut out = BTreeMap::new();
    let topic = format!("/{role}/interface");
    for v in rec.on(&topic) {
        let mut s = InterfaceState::none();
        s.geometry = Geometry::Mesh;
        s.faces = faces.clone();
        let step = decode_interface(&topic, v, &mut s, &faces)?;
        out.insert(step, s);
    }
    let topic = format!("/{role}/rigid");
    for v in rec.on(&topic) {
        let arr =
            |k: &str| -> Vec3 { Vec3::from(serde_json::from_value::<[f64; 3]>(v.get(k).cloned().unwrap_or_default()).unwrap_or([0.0; 3])) };
        let sphere = v.get("geometry").and_then(Value::as_str) == Some("sphere");
        let mut s = InterfaceState::none();
        s.geometry = if sphere { Geometry::Sphere } else { Geometry::Plate };
        s.time = v.get("time_s").and_then(Value::as_f64).unwrap_or(0.0);
        s.rigid = RigidPose {
            point: arr("point_m"),
            normal: arr("normal"),
            radius: v.get("radius_m").and_then(Value::as_f64).unwrap_or(0.0),
            velocity: arr("velocity_m_per_s"),
        };
        s.support = v.get("support_normal").map(|_| RigidPose {
            point: arr("support_point_m"),
            normal: arr("support_normal"),
            radius: 0.0,
            velocity: Vec3::zeros(),
        });
        s.force = arr("force_n");
        out.insert(step_of(&topic, v)?, s);
    }
    Ok(out)
}

/// Re-runs `role` against the recorded partner; returns the steps checked.
pub fn drive(rec: &Recording, role: Role, max_steps: Option<u64>) -> anyhow::Result<u64> {
    let run = rec.metadata.get("run").context("recording has no `run` metadata")?;
    let scheme = run.get("scheme").map(String::as_str).unwrap_or("");
    if !scheme.ends_with("Explicit") {
        bail!(
            "drive needs a recording of an explicit scheme (this one is {scheme}): an implicit step's last partner iterate is not recorded"
        );
    }
    let parallel = scheme.starts_with("Parallel");
    let fake = run.get("fake").map(String::as_str) == Some("true");
    let mut p: Box<dyn interface::participant::Participant> = if fake {
        Box::new(crate::fake::FakeSheet::new(crate::fake::FakeConfig::default_for(role)))
    } else {
        let toml = rec
            .metadata
            .get("scene")
            .and_then(|m| m.get("toml"))
            .context("recording has no scene")?;
        let plan = Plan::from_toml_str(toml, "recorded scene", Path::new("."))?;
        crate::solvers::participant(&plan, role)?
    };
    let own = states(rec, role)?;
    let partner = states(rec, role.partner())?;
    let dts: BTreeMap<u64, f64> = rec
        .on("/coupling/step")
        .filter_map(|v| Some((v.get("step")?.as_u64()?, v.get("dt_s")?.as_f64()?)))
        .collect();
    let last = *dts.keys().last().context("no steps recorded")?;
    let last = max_steps.map(|m| m.min(last)).unwrap_or(last);
    let compare = |step: u64, s: &InterfaceState, r: &InterfaceState| -> anyhow::Result<()> {
        let same = match s.geometry {
            Geometry::Mesh => {
                let mut a = s.clone();
                a.force = r.force;
                a.rigid = r.rigid;
                a.geometry = r.geometry;
                a.bitwise_eq(r)
            }
            _ => {
                let mut a = s.clone();
                a.tractions.clear();
                a.faces = r.faces.clone();
                a.bitwise_eq(r)
            }
        };
        if !same {
            bail!("{role} interface differs from the recording at step {step} (t = {:e} s)", s.time);
        }
        Ok(())
    };
    compare(0, p.state(), own.get(&0).context("step 0 not recorded")?)?;
    for step in 1..=last {
        let dt = *dts.get(&step).with_context(|| {
            format!("step {step} not recorded: drive needs every step, record the run with `coupler run SCENE --record-every 1`")
        })?;
        // Which partner state this side saw: serial liquid and parallel
        // schemes use the partner's previous step; the serial solid the
        // liquid's current one.
        let k = if role == Role::Solid && !parallel { step } else { step - 1 };
        let ps = partner.get(&k).with_context(|| {
            format!("partner step {k} not recorded: drive needs every step, record the run with `coupler run SCENE --record-every 1`")
        })?;
        p.advance(dt, ps).map_err(|e| anyhow::anyhow!("{role} at step {step}: {e}"))?;
        let r = own.get(&step).with_context(|| {
            format!("step {step} not recorded: drive needs every step, record the run with `coupler run SCENE --record-every 1`")
        })?;
        compare(step, p.state(), r)?;
    }
    Ok(last)
}
