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
//! refused with a message naming it.

use crate::interface_vtk::write_interface_vtu;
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
        if !buf.starts_with(mcap::MAGIC) {
            bail!("{name} is not an MCAP file: it does not start with the MCAP magic bytes");
        }
        let has_summary = mcap::Summary::read(&buf).ok().flatten().is_some();
        let mut damage: Option<String> = None;
        let mut metadata = BTreeMap::new();
        let reader = mcap::read::LinearReader::new_with_options(&buf, mcap::read::Options::IgnoreEndMagic.into())
            .with_context(|| format!("reading {name}"))?;
        for rec in reader {
            match rec {
                Ok(mcap::records::Record::Metadata(m)) => {
                    metadata.insert(m.name.clone(), m.metadata.clone());
                }
                Ok(_) => {}
                Err(e) => {
                    damage.get_or_insert_with(|| format!("record scan stopped: {e}"));
                    break;
                }
            }
        }
        let mut messages = Vec::new();
        let mut schemas = BTreeMap::new();
        let stream = mcap::MessageStream::new_with_options(&buf, mcap::read::Options::IgnoreEndMagic.into())
            .with_context(|| format!("reading {name}"))?;
        for m in stream {
            let m = match m {
                Ok(m) => m,
                Err(e) => {
                    damage = Some(format!("after {} messages: {e}", messages.len()));
                    break;
                }
            };
            let topic = m.channel.topic.clone();
            if let Some(s) = &m.channel.schema {
                schemas.entry(topic.clone()).or_insert_with(|| s.name.clone());
            }
            match serde_json::from_slice::<Value>(&m.data) {
                Ok(v) => messages.push((topic, m.log_time, v)),
                Err(e) => {
                    damage = Some(format!("after {} messages: a message on {topic} is not JSON: {e}", messages.len()));
                    break;
                }
            }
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

fn faces_of(rec: &Recording, role: Role) -> Vec<Face> {
    rec.on(&format!("/{role}/topology"))
        .next()
        .and_then(|v| v.get("faces").cloned())
        .and_then(|f| serde_json::from_value::<Vec<Face>>(f).ok())
        .unwrap_or_default()
}

fn export(rec: &Recording, out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    for role in [Role::Liquid, Role::Solid] {
        let msgs: Vec<&Value> = rec.on(&format!("/{role}/observables")).collect();
        let (k, r) = table(&msgs);
        write_csv(&out.join(format!("observables-{role}.csv")), &k, &r)?;
        let faces: Vec<[usize; 4]> = faces_of(rec, role).iter().map(|f| f.map(|n| n as usize)).collect();
        let mut pvd: Option<fem::vtk::PvdWriter> = None;
        for v in rec.on(&format!("/{role}/interface")) {
            let mut s = InterfaceState::none();
            decode_point_cloud(v, &mut s).context("bad interface message")?;
            let step = v.get("step").and_then(Value::as_u64).unwrap_or(0);
            let name = format!("{role}-interface-{step:06}.vtu");
            write_interface_vtu(&out.join(&name), &s, &faces)?;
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
    for p in &written {
        println!("{}", p.display());
    }
    Ok(())
}

/// The recorded state of `role` at each recorded step: step -> state.
fn states(rec: &Recording, role: Role) -> anyhow::Result<BTreeMap<u64, InterfaceState>> {
    let faces: Arc<[Face]> = Arc::from(faces_of(rec, role));
    let mut out = BTreeMap::new();
    for v in rec.on(&format!("/{role}/interface")) {
        let mut s = InterfaceState::none();
        s.geometry = Geometry::Mesh;
        s.faces = faces.clone();
        decode_point_cloud(v, &mut s).context("bad interface message")?;
        out.insert(v.get("step").and_then(Value::as_u64).unwrap_or(0), s);
    }
    for v in rec.on(&format!("/{role}/rigid")) {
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
        s.force = arr("force_n");
        out.insert(v.get("step").and_then(Value::as_u64).unwrap_or(0), s);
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
