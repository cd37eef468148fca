//! Fuzzing the files the tool reads: the committed world, the tiny experiment and a saved
//! controller, each damaged by a random edit (a key dropped, a value made huge, negative,
//! NaN, infinite or of the wrong type, the text truncated, junk bytes put in). Loading
//! either succeeds and what runs is sane, or fails with one line that names the file (and
//! the key, when a value was changed).

use crate::cli::{islands, stderr, stdout};
use crate::experiment::TINY;
use islands::experiment::{self, Experiment};
use proptest::prelude::*;

/// Values a key may be given in place of its own.
const VALUES: [&str; 16] = [
    "1e308",
    "-1e308",
    "inf",
    "-inf",
    "nan",
    "0",
    "-1",
    "0.5",
    "18446744073709551615",
    "-9223372036854775808",
    "4294967296",
    "\"x\"",
    "true",
    "[1, 2]",
    "{ a = 1 }",
    "1e-320",
];

/// One damage to a file's text.
#[derive(Clone, Debug)]
enum Edit {
    /// Drop line `n` (mod the line count).
    Drop(usize),
    /// Give the key on line `n` the value `VALUES[v]`.
    Value(usize, usize),
    /// Cut the text at byte `n` (mod its length).
    Truncate(usize),
    /// Put these bytes in at byte `n`.
    Junk(usize, Vec<u8>),
}

fn edits() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::Drop),
        (any::<usize>(), 0..VALUES.len()).prop_map(|(n, v)| Edit::Value(n, v)),
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(n, b)| Edit::Junk(n, b)),
    ]
}

/// The damaged text, and the key whose value was changed, if any. `separator` is `=` in
/// TOML, `:` in JSON.
fn apply(text: &str, edit: &Edit, separator: char) -> (Vec<u8>, Option<String>) {
    let lines: Vec<&str> = text.lines().collect();
    match edit {
        Edit::Drop(n) => {
            let k = n % lines.len();
            let kept: Vec<&str> = lines
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != k)
                .map(|(_, l)| *l)
                .collect();
            (kept.join("\n").into_bytes(), None)
        }
        Edit::Value(n, v) => {
            // The n-th line holding a key and a value.
            let keyed: Vec<usize> = (0..lines.len())
                .filter(|&i| {
                    lines[i].contains(separator) && !lines[i].trim_start().starts_with('#')
                })
                .collect();
            let i = keyed[n % keyed.len()];
            let (key, rest) = lines[i].split_once(separator).unwrap();
            let comma = if separator == ':' && rest.trim_end().ends_with(',') {
                ","
            } else {
                ""
            };
            let value = if separator == ':' {
                json_value(VALUES[*v])
            } else {
                VALUES[*v].to_owned()
            };
            let mut out: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
            out[i] = format!("{key}{separator} {value}{comma}");
            let name = key.trim().trim_matches('"').to_owned();
            (out.join("\n").into_bytes(), Some(name))
        }
        Edit::Truncate(n) => {
            let bytes = text.as_bytes();
            (bytes[..n % bytes.len()].to_vec(), None)
        }
        Edit::Junk(n, junk) => {
            let mut bytes = text.as_bytes().to_vec();
            let at = n % bytes.len();
            bytes.splice(at..at, junk.iter().copied());
            (bytes, None)
        }
    }
}

/// A TOML value written as JSON (JSON has no inf or NaN: those stay as bad tokens).
fn json_value(v: &str) -> String {
    match v {
        "{ a = 1 }" => "{\"a\": 1}".to_owned(),
        other => other.to_owned(),
    }
}

/// A refusal: exit code 2 and one line naming the file (and `key`, if given).
fn check_refusal(
    o: &std::process::Output,
    file: &str,
    key: Option<&str>,
) -> Result<(), TestCaseError> {
    let err = stderr(o);
    prop_assert_eq!(o.status.code(), Some(2), "{}", err);
    prop_assert_eq!(err.trim_end().lines().count(), 1, "{}", err);
    prop_assert!(err.contains(file), "{}", err);
    if let Some(key) = key {
        prop_assert!(err.contains(key), "{} should name {}", err, key);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn a_damaged_world_file_runs_sanely_or_is_refused_by_name(edit in edits()) {
        let text = include_str!("../../worlds/default.toml");
        let (bytes, key) = apply(text, &edit, '=');
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("w.toml"), &bytes).unwrap();
        let o = islands(
            &["simulate", "--position", "5", "--constant", "10,9", "--trials", "2", "--world", "w.toml", "--json"],
            dir.path(),
        );
        if o.status.success() {
            let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
            let mean = v["mean"].as_f64().unwrap();
            // A trial's fitness is bounded by the corridor: under a metre either way.
            prop_assert!(mean.is_finite() && mean.abs() < 1500.0, "{}", mean);
        } else {
            // A wall table's key is named within its table: `friction`, not `right_wall.friction`.
            check_refusal(&o, "w.toml", key.as_deref())?;
        }
    }

    #[test]
    fn a_damaged_controller_file_drives_sanely_or_is_refused_by_name(edit in edits()) {
        let text = controller_text();
        // JSON errors name a line and column, not always the key: the key is not checked.
        let (bytes, _) = apply(text, &edit, ':');
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("c.json"), &bytes).unwrap();
        let o = islands(
            &["simulate", "--position", "2", "--controller", "c.json", "--trials", "2", "--json"],
            dir.path(),
        );
        if o.status.success() {
            let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
            prop_assert!(v["mean"].as_f64().unwrap().is_finite());
        } else {
            check_refusal(&o, "c.json", None)?;
        }
    }

    #[test]
    fn a_damaged_experiment_file_runs_sanely_or_is_refused_by_name(edit in edits()) {
        let (bytes, key) = apply(TINY, &edit, '=');
        let text = String::from_utf8_lossy(&bytes);
        match Experiment::parse("tiny.toml", &text) {
            Ok(e) => {
                // Valid: run it when it is still tiny (a changed budget can make it long).
                let small = e.arms().all(|(_, a)| a.protocol.max_births() <= 40 && a.runs <= 2)
                    && e.setup().final_trials <= 4
                    && e.setup().ea.best_trials <= 4
                    && e.setup().ea.retrials <= 4;
                if small {
                    let dir = tempfile::tempdir().unwrap();
                    experiment::run(&e, dir.path(), &|_| {}).unwrap();
                    let results = experiment::read_results(dir.path()).unwrap();
                    for arm in &results.arms {
                        for r in &arm.records {
                            prop_assert!(r.final_fitness.is_finite());
                        }
                    }
                }
            }
            Err(error) => {
                let message = error.to_string();
                prop_assert!(!message.contains('\n'), "{}", message);
                prop_assert!(message.starts_with("tiny.toml: "), "{}", message);
                if let (Some(key), false) = (key, message.contains("line ")) {
                    prop_assert!(message.contains(&key), "{} should name {}", message, key);
                }
            }
        }
    }
}

/// A controller file as `evolve` saves it.
fn controller_text() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let o = islands(
            &[
                "evolve",
                "--population",
                "4",
                "--births",
                "2",
                "--positions",
                "5",
                "--out",
                "c.json",
                "--quiet",
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(dir.path().join("c.json")).unwrap()
    })
}
