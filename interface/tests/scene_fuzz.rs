//! Property-based tests of scene input: scene files made from the shipped
//! scenes by mutation (keys removed and added, values of the wrong type,
//! non-finite, huge, negative and zero numbers, random kind and preset
//! names, truncated text, random bytes) are either valid plans or refused
//! with a message that names what is wrong, and never panic.
//!
//! The seed is fixed, so a run tries the same cases every time; a failure
//! prints the case and the scene text it rendered to.

#[path = "support/scene_mutations.rs"]
mod scene_mutations;

use interface::scene::{available_memory_bytes, Plan, SceneError};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use scene_mutations::{render, scenes_dir, shipped, Case, Rendered, Scene};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::OnceLock;

fn scenes() -> &'static [Scene] {
    static S: OnceLock<Vec<Scene>> = OnceLock::new();
    S.get_or_init(shipped)
}

fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Parses and validates the rendered bytes: text through
/// `Plan::from_toml_str`, anything that is not UTF-8 through a file and
/// `Plan::from_file`. `Err` carries a panic's message.
fn parse(r: &Rendered) -> Result<Result<Plan, SceneError>, String> {
    let text = std::str::from_utf8(&r.bytes);
    catch_unwind(AssertUnwindSafe(|| match text {
        Ok(t) => Plan::from_toml_str(t, "fuzz.toml", &scenes_dir()),
        Err(_) => {
            let dir = tempfile::tempdir().expect("temp dir");
            let path = dir.path().join("fuzz.toml");
            std::fs::write(&path, &r.bytes).expect("write the scene");
            Plan::from_file(&path)
        }
    }))
    .map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    })
}

/// The key names along a dotted path (`liquid.center_m[2]` -> liquid, center_m).
fn names(dotted: &str) -> Vec<String> {
    dotted
        .split('.')
        .map(|s| s.split('[').next().unwrap_or(s).to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// What every outcome must satisfy; see the module docs.
fn judge(case: &Case, r: &Rendered) -> Result<(), TestCaseError> {
    let shown = String::from_utf8_lossy(&r.bytes);
    let outcome = match parse(r) {
        Ok(o) => o,
        Err(panic) => return Err(TestCaseError::fail(format!("panicked: {panic}\ncase {case:?}\nscene:\n{shown}"))),
    };
    match outcome {
        Ok(plan) => {
            // A valid plan's meshes fit the machine (else the memory check refuses it).
            if let Some(avail) = available_memory_bytes() {
                prop_assert!(
                    plan.estimated_memory_bytes() <= avail,
                    "plan needs {} bytes, {} available:\n{shown}",
                    plan.estimated_memory_bytes(),
                    avail
                );
            }
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(msg.trim().len() > 10, "empty or bare message {msg:?} for\n{shown}");
            if let Some(k) = e.key() {
                prop_assert!(msg.contains(k), "message does not show its key `{k}`: {msg}");
            }
            // The parser's own location (line and column, the line shown) or a
            // missing key named count as naming it: the edit may have made
            // another key wrong (a changed kind needs other keys).
            let located = msg.contains("TOML parse error at line") || matches!(e, SceneError::Missing { .. });
            if let (Some(touched), false) = (&r.touched, located) {
                let n = names(touched);
                // The key edited, the section or table holding it, or a key
                // inside the value written there.
                prop_assert!(
                    n.iter().chain(&r.inner_keys).any(|k| msg.contains(k.as_str())),
                    "the edit of `{touched}` is refused without naming it or its section: {msg}\nscene:\n{shown}"
                );
                if r.retyped {
                    let leaf = n.last().expect("a key");
                    prop_assert!(
                        msg.contains(leaf.as_str()),
                        "a value of the wrong type at `{touched}` is refused without naming `{leaf}`: {msg}\nscene:\n{shown}"
                    );
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(3000, 0x5eed_0001))]

    /// Mutated shipped scenes: a plan or a clear error, never a panic.
    #[test]
    fn mutated_scenes_give_a_plan_or_a_clear_error(case in scene_mutations::case()) {
        let r = render(&case, scenes());
        judge(&case, &r)?;
    }
}

proptest! {
    #![proptest_config(config(1500, 0x5eed_0002))]

    /// One edit of one key: the refusal names that key (or its section).
    #[test]
    fn a_single_bad_key_is_named(scene in any::<usize>(), edit in scene_mutations::edit()) {
        let case = Case::Edits { scene, edits: vec![edit] };
        let r = render(&case, scenes());
        judge(&case, &r)?;
    }
}

#[test]
fn every_shipped_scene_is_valid() {
    for s in scenes() {
        if let Err(e) = Plan::from_toml_str(&s.text, &s.name, &scenes_dir()) {
            panic!("{}: {e}", s.name);
        }
    }
}

#[test]
fn empty_and_binary_files_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in [("empty.toml", &b""[..]), ("binary.toml", &[0xff, 0xfe, 0x00, 0x81, b'\n'][..])] {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        let msg = Plan::from_file(&p).unwrap_err().to_string();
        assert!(msg.contains(name), "{msg}");
    }
}

/// The mutations reach the validation, not only the TOML parser: over a
/// fixed sample of scaled and replaced values, some plans stay valid and
/// many are refused by a range check, each naming its key.
#[test]
fn mutations_reach_the_range_checks() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::new(config(1, 0x5eed_0003));
    let strategy = (any::<usize>(), proptest::collection::vec(scene_mutations::mild_edit(), 1..3));
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    for _ in 0..2000 {
        let (scene, edits) = strategy.new_tree(&mut runner).expect("a case").current();
        let case = Case::Edits { scene, edits };
        let r = render(&case, scenes());
        if let Err(e) = judge(&case, &r) {
            panic!("{e}");
        }
        let kind = match parse(&r).expect("no panic") {
            Ok(_) => "valid",
            Err(SceneError::OutOfRange { .. }) => "out of range",
            Err(SceneError::Missing { .. }) => "missing",
            Err(SceneError::Parse { .. }) => "parse",
            Err(_) => "other",
        };
        *counts.entry(kind).or_default() += 1;
    }
    eprintln!("outcomes of 2000 mild mutations: {counts:?}");
    assert!(counts.get("valid").copied().unwrap_or(0) > 200, "{counts:?}");
    assert!(counts.get("out of range").copied().unwrap_or(0) > 200, "{counts:?}");
}
