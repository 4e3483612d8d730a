//! Damaged recordings given to every replay verb (`info`, `export`,
//! `plot`, `drive`): a real recording of a short fake-participant run is
//! flipped bit by bit at pseudo-random offsets (fixed seed), truncated at
//! many lengths, given a record length past the end of the file, a channel
//! of another encoding or schema, payloads that are not JSON or not what
//! the schema says; and replaced by an empty file, a text file, a directory.
//!
//! Each verb must end within a timeout, never panic, and either fail with
//! an `error:` message on stderr or succeed with sane output (a verb that
//! does not need the damaged part, or a truncated file read up to its last
//! complete chunk).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tests::*;

/// What one replay verb did.
struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

const VERBS: [&str; 4] = ["info", "export", "plot", "drive"];

/// Runs `coupler replay FILE VERB` with its outputs under `work`, killed
/// after `timeout` (a hang fails the test).
fn replay(file: &Path, verb: &str, work: &Path) -> Outcome {
    let _ = std::fs::remove_dir_all(work);
    std::fs::create_dir_all(work).unwrap();
    let out = work.join("out");
    let mut args: Vec<String> = vec!["replay".into(), file.to_str().unwrap().into(), verb.into()];
    match verb {
        "export" | "plot" => args.extend(["--out".into(), out.to_str().unwrap().into()]),
        "drive" => args.extend(["--participant".into(), "liquid".into()]),
        _ => {}
    }
    // Outputs to files, not pipes: a verb that writes much cannot block.
    let (so, se) = (work.join("stdout"), work.join("stderr"));
    let mut child = Command::new(bin("coupler"))
        .current_dir(repo())
        .args(&args)
        .stdin(Stdio::null())
        .stdout(File::create(&so).unwrap())
        .stderr(File::create(&se).unwrap())
        .spawn()
        .expect("spawn coupler");
    let timeout = Duration::from_secs(30);
    let status = wait_exit(&mut child, timeout);
    let stdout = std::fs::read_to_string(&so).unwrap_or_default();
    let stderr = std::fs::read_to_string(&se).unwrap_or_default();
    assert!(
        status.is_some(),
        "replay {verb} of {} hung for {timeout:?}: {stderr}",
        file.display()
    );
    Outcome {
        code: status.and_then(|s| s.code()),
        stdout,
        stderr,
    }
}

/// Failures, collected so one run reports all of them.
static FAILURES: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

fn fail(msg: String) {
    FAILURES.lock().unwrap().push(msg);
}

/// What every outcome must satisfy (see the module docs); returns whether
/// the verb succeeded.
fn judge(what: &str, verb: &str, o: &Outcome, work: &Path) -> bool {
    let ctx = format!("{what}, replay {verb}:\nstdout:\n{}\nstderr:\n{}", o.stdout, o.stderr);
    if o.stderr.contains("panicked") {
        fail(format!("panic: {ctx}"));
        return false;
    }
    match o.code {
        Some(0) => {
            let out = work.join("out");
            let sane = match verb {
                "info" => o.stdout.contains("summary section:"),
                "export" => ["steps.csv", "observables-liquid.csv", "observables-solid.csv"]
                    .iter()
                    .all(|f| std::fs::read_to_string(out.join(f)).unwrap_or_default().starts_with("step,time_s")),
                "plot" => {
                    let pngs: Vec<&str> = o.stdout.lines().filter(|l| l.ends_with(".png")).collect();
                    !pngs.is_empty() && pngs.iter().all(|p| std::fs::read(p).unwrap_or_default().starts_with(b"\x89PNG"))
                }
                _ => o.stdout.contains("steps reproduced bitwise"),
            };
            if !sane {
                fail(format!("succeeded without sane output: {ctx}"));
            }
            true
        }
        Some(1) | Some(2) => {
            let msg = o.stderr.lines().find(|l| l.starts_with("error: ")).unwrap_or("");
            if msg.len() <= 20 {
                fail(format!("no clear error line: {ctx}"));
            }
            false
        }
        other => {
            fail(format!("exit {other:?}: {ctx}"));
            false
        }
    }
}

/// Runs every verb on `file`; returns how many succeeded.
fn all_verbs(what: &str, file: &Path, work: &Path) -> usize {
    VERBS
        .iter()
        .filter(|verb| {
            let w = work.join(verb);
            let o = replay(file, verb, &w);
            judge(what, verb, &o, &w)
        })
        .count()
}

/// A recording of 20 fake steps, every step recorded (so `drive` can run).
fn make_recording(d: &Path) -> PathBuf {
    let out = d.join("run");
    let scene = repo().join("scenes/coupling-fake-explicit.toml");
    let o = coupler(&[
        "run",
        scene.to_str().unwrap(),
        "--fake",
        "--quiet",
        "--in-process",
        "--out",
        out.to_str().unwrap(),
        "--end-time",
        "2e-14",
    ]);
    assert!(o.status.success(), "run: {}", String::from_utf8_lossy(&o.stderr));
    out.join("recording.mcap")
}

/// The top-level records of an MCAP file: (offset of the opcode, opcode, length).
fn records(buf: &[u8]) -> Vec<(usize, u8, u64)> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= buf.len() {
        let len = u64::from_le_bytes(buf[at + 1..at + 9].try_into().unwrap());
        out.push((at, buf[at], len));
        match (at + 9).checked_add(len as usize) {
            Some(next) if next <= buf.len() => at = next,
            _ => break,
        }
    }
    out
}

/// A deterministic pseudo-random sequence (64-bit LCG, high bits).
struct Lcg(u64);

impl Lcg {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 33) as usize) % n.max(1)
    }
}

/// How a rewritten channel is declared: (schema name, schema encoding, message encoding).
type Declared = (String, String, String);

/// Rewrites a recording message by message: `declare` may change a
/// channel's schema and encoding, `payload` a message (its topic and its
/// index on that topic).
fn rewrite(src: &Path, dst: &Path, declare: impl Fn(&str, Declared) -> Option<Declared>, payload: impl Fn(&str, usize, &[u8]) -> Vec<u8>) {
    let buf = std::fs::read(src).unwrap();
    let mut w = mcap::Writer::new(BufWriter::new(File::create(dst).unwrap())).unwrap();
    for rec in mcap::read::LinearReader::new(&buf).unwrap() {
        if let Ok(mcap::records::Record::Metadata(m)) = rec {
            w.write_metadata(&m).unwrap();
        }
    }
    let mut channels: BTreeMap<String, u16> = BTreeMap::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for m in mcap::MessageStream::new(&buf).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.clone();
        let id = match channels.get(&topic) {
            Some(id) => *id,
            None => {
                let s = m.channel.schema.as_ref().unwrap();
                let was = (s.name.clone(), s.encoding.clone(), m.channel.message_encoding.clone());
                let id = match declare(&topic, was) {
                    Some((name, enc, menc)) => {
                        let sid = w.add_schema(&name, &enc, &s.data).unwrap();
                        w.add_channel(sid, &topic, &menc, &BTreeMap::new()).unwrap()
                    }
                    // No schema at all.
                    None => w.add_channel(0, &topic, &m.channel.message_encoding, &BTreeMap::new()).unwrap(),
                };
                channels.insert(topic.clone(), id);
                id
            }
        };
        let k = seen.entry(topic.clone()).or_default();
        let data = payload(&topic, *k, &m.data);
        *k += 1;
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: id,
                sequence: m.sequence,
                log_time: m.log_time,
                publish_time: m.publish_time,
            },
            &data,
        )
        .unwrap();
    }
    w.finish().unwrap();
}

/// A JSON payload with `key` set to `value`.
fn with_key(data: &[u8], key: &str, value: serde_json::Value) -> Vec<u8> {
    let mut v: serde_json::Value = serde_json::from_slice(data).unwrap();
    v[key] = value;
    serde_json::to_vec(&v).unwrap()
}

#[test]
fn every_replay_verb_survives_damaged_recordings() {
    let t0 = Instant::now();
    let d = scratch("bad-recordings");
    let good = make_recording(&d);
    let work = d.join("work");
    assert_eq!(
        all_verbs("the intact recording", &good, &work),
        4,
        "every verb works on the intact file"
    );
    let buf = std::fs::read(&good).unwrap();
    let bad = d.join("bad.mcap");
    let mut tried = 0;
    let mut try_bytes = |what: &str, bytes: &[u8]| -> usize {
        std::fs::write(&bad, bytes).unwrap();
        tried += 1;
        all_verbs(what, &bad, &work)
    };

    // Not recordings at all.
    try_bytes("an empty file", b"");
    try_bytes("a text file", b"name = \"not a recording\"\n");
    try_bytes("the MCAP magic alone", mcap::MAGIC);
    let mut noise = mcap::MAGIC.to_vec();
    noise.extend((0..200u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8));
    try_bytes("the MCAP magic and noise", &noise);
    assert_eq!(all_verbs("a directory", &d, &work), 0);

    // Truncated at many lengths: at least the later cuts keep complete chunks.
    let mut recovered = 0;
    for k in 1..=19 {
        let len = buf.len() * k / 20;
        if try_bytes(&format!("truncated to {len} of {} bytes", buf.len()), &buf[..len]) > 0 {
            recovered += 1;
        }
    }
    for cut in [1, 8, 9, 17] {
        try_bytes(&format!("missing its last {cut} bytes"), &buf[..buf.len() - cut]);
    }
    assert!(recovered > 0, "no truncated recording was read up to its complete chunks");

    // A record whose length field points past the end of the file.
    let recs = records(&buf);
    assert!(recs.len() > 5, "{recs:?}");
    for (i, &(at, op, _)) in recs.iter().enumerate().filter(|(i, _)| i % 3 == 0 || *i + 2 >= recs.len()) {
        for len in [buf.len() as u64, u64::MAX, (1 << 32) + 1] {
            let mut b = buf.clone();
            b[at + 1..at + 9].copy_from_slice(&len.to_le_bytes());
            try_bytes(&format!("record {i} (opcode {op:#04x}) with length {len}"), &b);
        }
    }

    // Bit flips at pseudo-random offsets.
    let mut rng = Lcg(0x5eed_0201);
    for _ in 0..80 {
        let at = rng.below(buf.len());
        let bit = rng.below(8);
        let mut b = buf.clone();
        b[at] ^= 1 << bit;
        try_bytes(&format!("bit {bit} of byte {at} flipped"), &b);
    }

    // Channels declared with another encoding or schema, or none.
    let same = |_: &str, was: Declared| Some(was);
    let copy = |_: &str, _: usize, data: &[u8]| data.to_vec();
    let mut rewritten = |what: &str, f: &dyn Fn(&Path)| {
        f(&bad);
        tried += 1;
        all_verbs(what, &bad, &work)
    };
    rewritten("a channel of CDR messages", &|p| {
        rewrite(
            &good,
            p,
            |t, (n, e, m)| {
                Some(if t == "/liquid/interface" {
                    (n, e, "cdr".into())
                } else {
                    (n, e, m)
                })
            },
            copy,
        )
    });
    rewritten("a channel with a protobuf schema", &|p| {
        rewrite(
            &good,
            p,
            |t, (n, e, m)| {
                Some(if t == "/coupling/step" {
                    ("foo.Bar".into(), "protobuf".into(), "protobuf".into())
                } else {
                    (n, e, m)
                })
            },
            copy,
        )
    });
    rewritten("a channel of another schema", &|p| {
        rewrite(
            &good,
            p,
            |t, (n, e, m)| {
                Some(if t == "/solid/interface" {
                    ("mmcl.RigidPose".into(), e, m)
                } else {
                    (n, e, m)
                })
            },
            copy,
        )
    });
    rewritten("a channel without a schema", &|p| {
        rewrite(&good, p, |t, was| if t == "/liquid/observables" { None } else { Some(was) }, copy)
    });
    let rewritten_ok = rewritten("the recording rewritten unchanged", &|p| rewrite(&good, p, same, copy));
    assert_eq!(rewritten_ok, 4, "a faithful rewrite must replay");

    // Payloads that are not JSON, or not what their schema says.
    type Payload = fn(&str, usize, &[u8]) -> Vec<u8>;
    let payloads: [(&str, Payload); 12] = [
        ("a step message that is not JSON", |t, k, d| {
            if t == "/coupling/step" && k == 3 {
                b"{\"step\": 3, garb".to_vec()
            } else {
                d.to_vec()
            }
        }),
        ("an interface message that is not UTF-8", |t, k, d| {
            if t == "/liquid/interface" && k == 5 {
                vec![0xff; 40]
            } else {
                d.to_vec()
            }
        }),
        ("a point cloud whose data is not base64", |t, k, d| {
            if t == "/liquid/interface" && k == 2 {
                with_key(d, "data", "not base64!".into())
            } else {
                d.to_vec()
            }
        }),
        ("a point cloud with fewer nodes than its faces use", |t, k, d| {
            if t.ends_with("/interface") && k == 4 {
                let data = serde_json::json!(base64_of(&[0u8; 72 * 3]));
                with_key(d, "data", data)
            } else {
                d.to_vec()
            }
        }),
        ("a point cloud with no nodes", |t, k, d| {
            if t == "/solid/interface" && k == 0 {
                with_key(d, "data", "".into())
            } else {
                d.to_vec()
            }
        }),
        ("a point cloud with a partial node", |t, k, d| {
            if t == "/liquid/interface" && k == 1 {
                with_key(d, "data", serde_json::json!(base64_of(&[1u8; 100])))
            } else {
                d.to_vec()
            }
        }),
        ("a point cloud without its time", |t, k, d| {
            if t == "/liquid/interface" && k == 6 {
                let mut v: serde_json::Value = serde_json::from_slice(d).unwrap();
                v.as_object_mut().unwrap().remove("time_s");
                serde_json::to_vec(&v).unwrap()
            } else {
                d.to_vec()
            }
        }),
        ("a topology with a node past the end", |t, _, d| {
            if t == "/liquid/topology" {
                with_key(d, "faces", serde_json::json!([[0, 1, 2, 4_000_000_000u64]]))
            } else {
                d.to_vec()
            }
        }),
        ("a topology whose faces are not faces", |t, _, d| {
            if t == "/solid/topology" {
                with_key(d, "faces", serde_json::json!([[0, 1], "x", null]))
            } else {
                d.to_vec()
            }
        }),
        ("observables that are not numbers", |t, k, d| {
            if t == "/liquid/observables" && k == 2 {
                with_key(d, "time_s", "soon".into())
            } else {
                d.to_vec()
            }
        }),
        ("a step with a negative step number", |t, k, d| {
            if t == "/coupling/step" && k == 1 {
                with_key(d, "step", serde_json::json!(-1))
            } else {
                d.to_vec()
            }
        }),
        ("messages that are JSON arrays", |t, _, d| {
            if t == "/coupling/step" || t == "/solid/observables" {
                b"[1, 2, 3]".to_vec()
            } else {
                d.to_vec()
            }
        }),
    ];
    for (what, f) in payloads {
        rewritten(what, &|p| rewrite(&good, p, same, f));
    }
    let failures = FAILURES.lock().unwrap();
    let report = d.join("failures.txt");
    std::fs::write(&report, failures.join("\n----\n")).unwrap();
    assert!(
        failures.is_empty(),
        "{} of {} replays failed (all in {}); the first:\n{}",
        failures.len(),
        4 * tried,
        report.display(),
        failures.iter().take(6).cloned().collect::<Vec<_>>().join("\n----\n")
    );
    eprintln!(
        "{tried} damaged recordings, {} replays, {:.1} s",
        4 * tried,
        t0.elapsed().as_secs_f64()
    );
}

/// Standard padded base64.
fn base64_of(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                s.push(A[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}
