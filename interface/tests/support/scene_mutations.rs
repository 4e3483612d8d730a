//! Scene files made from the shipped scenes by mutation, for the
//! property-based tests of scene parsing (`interface/tests/scene_fuzz.rs`)
//! and of what `coupler scene check` builds (the coupler's `scene_check`
//! tests include this file).
//!
//! A [`Case`] is either a list of edits of a shipped scene's TOML tree (a
//! key removed, added, or its value replaced by one of another type, a
//! non-finite, huge, negative or zero number, a number scaled by a power of
//! ten, a random string for a kind or preset) or damage to its text
//! (truncation, random bytes spliced in, random bytes alone).

#![allow(dead_code)] // each including test uses its own part

use proptest::prelude::*;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// A shipped scene: its file name, text and parsed tree.
#[derive(Clone, Debug)]
pub struct Scene {
    /// File name under `scenes/`.
    pub name: String,
    /// The text as shipped.
    pub text: String,
    /// The parsed TOML.
    pub table: Table,
}

/// The `scenes/` directory of the workspace.
pub fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

/// Every shipped scene, sorted by name.
pub fn shipped() -> Vec<Scene> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(scenes_dir()).expect("scenes/") {
        let p = e.expect("scenes/ entry").path();
        if p.extension().is_some_and(|x| x == "toml") {
            let text = std::fs::read_to_string(&p).expect("read a shipped scene");
            let table: Table = toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            out.push(Scene {
                name: p.file_name().unwrap().to_string_lossy().into_owned(),
                text,
                table,
            });
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    assert!(out.len() >= 10, "expected the shipped scenes, found {}", out.len());
    out
}

/// One step of a path into a TOML tree.
#[derive(Clone, Debug, PartialEq)]
pub enum Seg {
    /// A key of a table.
    Key(String),
    /// An element of an array.
    Index(usize),
}

/// A path as written in a message: `liquid.center_m[2]`.
pub fn dotted(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Every path of a tree (tables, arrays and leaves), depth first.
pub fn paths(table: &Table) -> Vec<Vec<Seg>> {
    fn walk(v: &Value, at: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
        out.push(at.clone());
        match v {
            Value::Table(t) => {
                for (k, v) in t {
                    at.push(Seg::Key(k.clone()));
                    walk(v, at, out);
                    at.pop();
                }
            }
            Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    at.push(Seg::Index(i));
                    walk(v, at, out);
                    at.pop();
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    for (k, v) in table {
        let mut at = vec![Seg::Key(k.clone())];
        walk(v, &mut at, &mut out);
    }
    out
}

/// The paths of the tables of a tree, the root (empty path) first.
pub fn table_paths(table: &Table) -> Vec<Vec<Seg>> {
    let mut out = vec![Vec::new()];
    out.extend(paths(table).into_iter().filter(|p| matches!(get(table, p), Some(Value::Table(_)))));
    out
}

/// The value at `path`.
pub fn get<'a>(table: &'a Table, path: &[Seg]) -> Option<&'a Value> {
    let (first, rest) = path.split_first()?;
    let Seg::Key(k) = first else { return None };
    let mut v = table.get(k)?;
    for seg in rest {
        v = match (seg, v) {
            (Seg::Key(k), Value::Table(t)) => t.get(k)?,
            (Seg::Index(i), Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

/// Runs `f` on the container holding the last step of `path` (`Err` the
/// table, `Ok` the array) with that step.
fn with_parent(table: &mut Table, path: &[Seg], f: impl FnOnce(Result<&mut Vec<Value>, &mut Table>, &Seg)) {
    let Some((last, parents)) = path.split_last() else { return };
    let mut cur: Result<&mut Vec<Value>, &mut Table> = Err(table);
    for seg in parents {
        let next = match (seg, cur) {
            (Seg::Key(k), Err(t)) => t.get_mut(k),
            (Seg::Index(i), Ok(a)) => a.get_mut(*i),
            _ => return,
        };
        cur = match next {
            Some(Value::Table(t)) => Err(t),
            Some(Value::Array(a)) => Ok(a),
            _ => return,
        };
    }
    f(cur, last);
}

/// Keys the schema knows (so an added key often lands where another kind
/// or section would use it) and a few it does not.
const KEYS: &[&str] = &[
    "radius_m",
    "divisions",
    "mesh",
    "shape",
    "kind",
    "load",
    "path",
    "every_s",
    "dt_s",
    "end_time_s",
    "semi_axes_m",
    "size_m",
    "mesh_file",
    "support_plate_top_z_m",
    "gamma_w_n_per_m",
    "target_contact_angle_deg",
    "l2_perturbation",
    "center_m",
    "top_z_m",
    "roller_sides",
    "scheme",
    "acceleration",
    "record_every",
    "threads",
    "coarse_graining_eta",
    "poisson_ratio",
    "height_m",
    "liquid",
    "substrate",
    "adhesion",
    "capillarity",
    "coupling",
    "time",
    "output",
    "name",
    "colour",
];

/// Strings for the keys whose value picks a kind, a preset or a scheme.
const WORDS: &[&str] = &[
    "auto",
    "sphere",
    "ellipsoid",
    "film",
    "file",
    "elastic",
    "rigid-plate",
    "rigid-sphere",
    "none",
    "mesh1",
    "mesh2",
    "mesh3",
    "mesh4",
    "serial-implicit",
    "iqn-ils",
    "aitken",
    "",
    " ",
    "../../x",
    "/dev/zero",
    "SPHERE",
    "nan",
    "\u{1F4A7}",
];

/// The keys whose values are names of a kind, preset or scheme.
const ENUM_KEYS: &[&[&str]] = &[
    &["liquid", "shape"],
    &["liquid", "mesh"],
    &["substrate", "kind"],
    &["coupling", "scheme"],
    &["coupling", "acceleration"],
    &["time", "dt_s"],
    &["name"],
];

/// A number that is wrong in some way: non-finite, huge, tiny, zero,
/// negative, or any bit pattern.
pub fn bad_float() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(1e300),
        Just(-1e300),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(-1.0),
        Just(1.0),
        any::<f64>(),
    ]
}

/// An integer that is wrong in some way, or a small one.
pub fn bad_int() -> impl Strategy<Value = i64> {
    prop_oneof![
        Just(0i64),
        Just(-1),
        Just(1),
        Just(i64::MAX),
        Just(i64::MIN),
        Just(u32::MAX as i64 + 1),
        0i64..300,
        any::<i64>(),
    ]
}

/// A random string: a word of the schema or printable noise.
pub fn word() -> impl Strategy<Value = String> {
    prop_oneof![proptest::sample::select(WORDS).prop_map(str::to_string), "[ -~]{0,16}", "\\PC{0,8}",]
}

/// A TOML value of any type.
pub fn value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        any::<bool>().prop_map(Value::Boolean),
        word().prop_map(Value::String),
        bad_int().prop_map(Value::Integer),
        bad_float().prop_map(Value::Float),
        Just(Value::Datetime("1979-05-27T07:32:00Z".parse().unwrap())),
    ];
    leaf.prop_recursive(2, 12, 4, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..5).prop_map(Value::Array),
            proptest::collection::btree_map("[a-z_]{1,10}", inner, 0..3).prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

/// One edit of a scene tree. `pick` selects a path, wrapped to the number
/// of candidates.
#[derive(Clone, Debug)]
pub enum Edit {
    /// Remove the key or array element at a path.
    Remove {
        /// Which path.
        pick: usize,
    },
    /// Replace the value at a path.
    Replace {
        /// Which path.
        pick: usize,
        /// The new value.
        value: Value,
    },
    /// Scale a number at a path by 10^`exponent` (or negate it): a value
    /// of the right type off by orders of magnitude.
    Scale {
        /// Which numeric path.
        pick: usize,
        /// Power of ten; 0 negates instead.
        exponent: i32,
    },
    /// Add a key to a table (root or section).
    Add {
        /// Which table.
        pick: usize,
        /// The key.
        key: String,
        /// Its value.
        value: Value,
    },
    /// Give a kind, preset or scheme key a random string.
    Word {
        /// Which of the enum keys.
        pick: usize,
        /// The string.
        text: String,
    },
}

/// A generated scene input.
#[derive(Clone, Debug)]
pub enum Case {
    /// Edits of shipped scene `scene` (an index, wrapped).
    Edits {
        /// Which scene.
        scene: usize,
        /// The edits, applied in order.
        edits: Vec<Edit>,
    },
    /// The shipped text cut after `per_mille` thousandths of its bytes.
    Truncate {
        /// Which scene.
        scene: usize,
        /// Where to cut, thousandths of the length.
        per_mille: usize,
    },
    /// Random bytes spliced into the shipped text at `per_mille`.
    Splice {
        /// Which scene.
        scene: usize,
        /// Where, thousandths of the length.
        per_mille: usize,
        /// How many bytes after it to drop.
        drop: usize,
        /// The bytes.
        bytes: Vec<u8>,
    },
    /// Random bytes alone.
    Bytes(Vec<u8>),
}

/// A single edit of any kind.
pub fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(|pick| Edit::Remove { pick }),
        (any::<usize>(), value()).prop_map(|(pick, value)| Edit::Replace { pick, value }),
        (any::<usize>(), -40i32..40).prop_map(|(pick, exponent)| Edit::Scale { pick, exponent }),
        (
            any::<usize>(),
            prop_oneof![proptest::sample::select(KEYS).prop_map(str::to_string), "[a-z_]{1,12}"],
            value()
        )
            .prop_map(|(pick, key, value)| Edit::Add { pick, key, value }),
        (any::<usize>(), word()).prop_map(|(pick, text)| Edit::Word { pick, text }),
    ]
}

/// Value edits only (scaled numbers, wrong words, removed keys): inputs
/// that often stay valid and so reach the mesh builders.
pub fn mild_edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), -3i32..4).prop_map(|(pick, exponent)| Edit::Scale { pick, exponent }),
        1 => any::<usize>().prop_map(|pick| Edit::Remove { pick }),
        1 => (any::<usize>(), word()).prop_map(|(pick, text)| Edit::Word { pick, text }),
        1 => (any::<usize>(), bad_float()).prop_map(|(pick, v)| Edit::Replace { pick, value: Value::Float(v) }),
    ]
}

/// Any case.
pub fn case() -> impl Strategy<Value = Case> {
    prop_oneof![
        6 => (any::<usize>(), proptest::collection::vec(edit(), 1..4)).prop_map(|(scene, edits)| Case::Edits { scene, edits }),
        1 => (any::<usize>(), 0usize..1000).prop_map(|(scene, per_mille)| Case::Truncate { scene, per_mille }),
        1 => (any::<usize>(), 0usize..1000, 0usize..8, proptest::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(scene, per_mille, drop, bytes)| Case::Splice { scene, per_mille, drop, bytes }),
        1 => proptest::collection::vec(any::<u8>(), 0..200).prop_map(Case::Bytes),
    ]
}

/// The numeric value at a path scaled, or None where it is not a number.
fn scaled(v: &Value, exponent: i32) -> Option<Value> {
    let f = 10f64.powi(exponent);
    match v {
        Value::Float(x) if exponent == 0 => Some(Value::Float(-x)),
        Value::Float(x) => Some(Value::Float(x * f)),
        Value::Integer(i) if exponent == 0 => Some(Value::Integer(i.saturating_neg())),
        Value::Integer(i) if exponent > 0 && exponent < 19 => Some(Value::Integer(i.saturating_mul(10i64.pow(exponent as u32)))),
        Value::Integer(i) => Some(Value::Integer(i / 10i64.pow(exponent.unsigned_abs().min(18)))),
        _ => None,
    }
}

/// Applies one edit; returns the dotted path it touched.
pub fn apply(table: &mut Table, edit: &Edit) -> Option<String> {
    match edit {
        Edit::Remove { pick } => {
            let ps = paths(table);
            let p = ps.get(pick % ps.len().max(1))?.clone();
            with_parent(table, &p, |parent, last| match (parent, last) {
                (Err(t), Seg::Key(k)) => {
                    t.remove(k);
                }
                (Ok(a), Seg::Index(i)) if *i < a.len() => {
                    a.remove(*i);
                }
                _ => {}
            });
            Some(dotted(&p))
        }
        Edit::Replace { pick, value } => {
            let ps = paths(table);
            let p = ps.get(pick % ps.len().max(1))?.clone();
            set(table, &p, value.clone());
            Some(dotted(&p))
        }
        Edit::Scale { pick, exponent } => {
            let ps: Vec<_> = paths(table)
                .into_iter()
                .filter(|p| matches!(get(table, p), Some(Value::Float(_) | Value::Integer(_))))
                .collect();
            let p = ps.get(pick % ps.len().max(1))?.clone();
            let v = scaled(get(table, &p)?, *exponent)?;
            set(table, &p, v);
            Some(dotted(&p))
        }
        Edit::Add { pick, key, value } => {
            let ps = table_paths(table);
            let p = ps[pick % ps.len()].clone();
            let mut full = p.clone();
            full.push(Seg::Key(key.clone()));
            if p.is_empty() {
                table.insert(key.clone(), value.clone());
            } else {
                with_parent(table, &p, |parent, last| {
                    let target = match (parent, last) {
                        (Err(t), Seg::Key(k)) => t.get_mut(k),
                        (Ok(a), Seg::Index(i)) => a.get_mut(*i),
                        _ => None,
                    };
                    if let Some(Value::Table(t)) = target {
                        t.insert(key.clone(), value.clone());
                    }
                });
            }
            Some(dotted(&full))
        }
        Edit::Word { pick, text } => {
            let keys = ENUM_KEYS[pick % ENUM_KEYS.len()];
            let p: Vec<Seg> = keys.iter().map(|k| Seg::Key(k.to_string())).collect();
            if p.len() == 1 || table.contains_key(keys[0]) {
                set(table, &p, Value::String(text.clone()));
            }
            Some(dotted(&p))
        }
    }
}

/// Sets the value at `path` (creating the key in an existing table).
fn set(table: &mut Table, path: &[Seg], value: Value) {
    with_parent(table, path, |parent, last| match (parent, last) {
        (Err(t), Seg::Key(k)) => {
            t.insert(k.clone(), value);
        }
        (Ok(a), Seg::Index(i)) if *i < a.len() => a[*i] = value,
        _ => {}
    });
}

/// What a case renders to: the bytes of the scene file, and for a single
/// edit the dotted path it touched (a clear error names it).
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The scene file's bytes.
    pub bytes: Vec<u8>,
    /// The path of the one edit, if the case is a single edit.
    pub touched: Option<String>,
    /// The edit replaced a value by one of another TOML type.
    pub retyped: bool,
    /// The keys inside the value a single edit wrote (an unknown one among
    /// them is named instead of the path).
    pub inner_keys: Vec<String>,
}

/// The keys of the tables inside a value.
fn inner_keys(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                out.push(k.clone());
                inner_keys(v, out);
            }
        }
        Value::Array(a) => a.iter().for_each(|v| inner_keys(v, out)),
        _ => {}
    }
}

/// Renders a case against the shipped scenes.
pub fn render(case: &Case, scenes: &[Scene]) -> Rendered {
    let pick = |i: usize| &scenes[i % scenes.len()];
    let cut = |text: &str, per_mille: usize| {
        let mut at = text.len() * per_mille / 1000;
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        at
    };
    match case {
        Case::Edits { scene, edits } => {
            let mut t = pick(*scene).table.clone();
            let mut touched = Vec::new();
            let mut retyped = false;
            for e in edits {
                let before = t.clone();
                if let Some(p) = apply(&mut t, e) {
                    if let Edit::Replace { pick, value } = e {
                        let ps = paths(&before);
                        if let Some(old) = ps.get(pick % ps.len().max(1)).and_then(|p| get(&before, p)) {
                            retyped = old.type_str() != value.type_str() && !(old.is_integer() && value.is_float());
                        }
                    }
                    touched.push(p);
                }
            }
            let text = toml::to_string(&t).unwrap_or_else(|e| format!("# not serialisable: {e}\n"));
            let mut inner = Vec::new();
            if let [Edit::Replace { value, .. } | Edit::Add { value, .. }] = &edits[..] {
                inner_keys(value, &mut inner);
            }
            Rendered {
                bytes: text.into_bytes(),
                touched: if touched.len() == 1 { touched.pop() } else { None },
                retyped: retyped && edits.len() == 1,
                inner_keys: inner,
            }
        }
        Case::Truncate { scene, per_mille } => {
            let s = &pick(*scene).text;
            Rendered {
                bytes: s.as_bytes()[..cut(s, *per_mille)].to_vec(),
                touched: None,
                retyped: false,
                inner_keys: Vec::new(),
            }
        }
        Case::Splice {
            scene,
            per_mille,
            drop,
            bytes,
        } => {
            let s = pick(*scene).text.as_bytes();
            let at = s.len() * per_mille / 1000;
            let mut out = s[..at].to_vec();
            out.extend_from_slice(bytes);
            out.extend_from_slice(&s[(at + drop).min(s.len())..]);
            Rendered {
                bytes: out,
                touched: None,
                retyped: false,
                inner_keys: Vec::new(),
            }
        }
        Case::Bytes(b) => Rendered {
            bytes: b.clone(),
            touched: None,
            retyped: false,
            inner_keys: Vec::new(),
        },
    }
}
