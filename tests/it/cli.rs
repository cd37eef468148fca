//! The command line, through the real binary.

use crate::snapshot::snapshot;
use std::path::Path;
use std::process::{Command, Output};

pub fn islands(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_islands"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// A failure: exit code 2, one line on stderr that mentions `what`, nothing on stdout.
pub fn assert_refused(o: &Output, what: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(what), "{err} should mention {what}");
    assert!(stdout(o).is_empty());
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_str(stdout(o).trim()).expect("one JSON object on stdout")
}

#[test]
fn simulate_prints_one_json_object_with_the_contract_keys() {
    let dir = tempfile::tempdir().unwrap();
    let o = islands(
        &[
            "simulate",
            "--position",
            "4",
            "--constant",
            "10,10",
            "--trials",
            "50",
            "--json",
        ],
        dir.path(),
    );
    let v = json(&o);
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    let mut want = vec![
        "position",
        "trials",
        "mean",
        "sd",
        "min",
        "max",
        "box_displacement_mean",
    ];
    want.sort_unstable();
    let mut got = keys.clone();
    got.sort_unstable();
    assert_eq!(got, want);
    assert_eq!(
        (v["position"].as_u64(), v["trials"].as_u64()),
        (Some(4), Some(50))
    );
    let mean = v["mean"].as_f64().unwrap();
    assert!((360.0..=420.0).contains(&mean), "{mean}");
    assert!(v["min"].as_f64().unwrap() <= mean && mean <= v["max"].as_f64().unwrap());
}

#[test]
fn negative_speeds_are_speeds_not_flags() {
    let dir = tempfile::tempdir().unwrap();
    let o = islands(
        &[
            "simulate",
            "--position",
            "4",
            "--constant",
            "-10,10",
            "--trials",
            "3",
            "--json",
        ],
        dir.path(),
    );
    let v = json(&o);
    let gap = islands::khepera::WorldParams::default().start_gap;
    assert_eq!(v["mean"].as_f64(), Some(-0.5 * gap));
}

#[test]
fn bad_arguments_get_one_line_and_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("typo.toml"), "box_radius = 20.0\nslot_ofset = 3.0\n").unwrap();
    let wall = "[right_wall]\ntilt_deg = 15.0\npattern = \"+.\"\nfriction = 1.5\n";
    std::fs::write(d.join("range.toml"), wall).unwrap();
    std::fs::write(d.join("broken.toml"), "box_radius = [\n").unwrap();
    std::fs::write(d.join("bad.json"), "{\"format\": \"islands-controller\"").unwrap();
    let cases: [(&[&str], &str); 13] = [
        (&["simulate", "--position", "9", "--constant", "1,1"], "'9'"),
        (&["simulate", "--position", "4", "--constant", "11,0"], "11"),
        (&["simulate", "--position", "4", "--constant", "1"], "'1'"),
        (&["simulate", "--constant", "1,1"], "--position"),
        (
            &[
                "simulate",
                "--position",
                "4",
                "--constant",
                "1,1",
                "--world",
                "none.toml",
            ],
            "none.toml",
        ),
        (
            &[
                "simulate",
                "--position",
                "4",
                "--constant",
                "1,1",
                "--world",
                "typo.toml",
            ],
            "slot_ofset",
        ),
        (
            &[
                "simulate",
                "--position",
                "4",
                "--constant",
                "1,1",
                "--world",
                "range.toml",
            ],
            "right_wall.friction = 1.5",
        ),
        (
            &[
                "simulate",
                "--position",
                "4",
                "--constant",
                "1,1",
                "--world",
                "broken.toml",
            ],
            "broken.toml: line 1",
        ),
        (
            &["simulate", "--position", "4", "--controller", "bad.json"],
            "bad.json: not a controller file",
        ),
        (&["draw", "--out", "missing/f.svg"], "missing"),
        // Neither file is written when one cannot be.
        (
            &["draw", "--out", "f.svg", "--gif", "missing/f.gif"],
            "missing",
        ),
        (
            &["draw", "--out", "f.gif", "--gif", "f.gif"],
            "the same file",
        ),
        (&["draw", "--positions", "4"], "--gif"),
    ];
    for (args, what) in cases {
        assert_refused(&islands(args, d), what);
    }
    // Nothing was written by the refused commands.
    let mut names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["bad.json", "broken.toml", "range.toml", "typo.toml"]
    );
}

#[test]
fn draw_writes_a_figure_of_the_chosen_positions() {
    let dir = tempfile::tempdir().unwrap();
    let o = islands(
        &[
            "draw",
            "--out",
            "f.svg",
            "--positions",
            "0,4,8",
            "--constant",
            "10,9",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(dir.path().join("f.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("position 8 ") && !svg.contains("position 5 "));
}

#[test]
fn draw_writes_an_animation_of_a_frame_a_step_of_each_trial() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "draw",
        "--gif",
        "f.gif",
        "--positions",
        "2,6",
        "--constant",
        "10,9",
    ];
    let o = islands(&args, dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!dir.path().join("f.svg").exists());
    let bytes = std::fs::read(dir.path().join("f.gif")).unwrap();
    let mut decoder = gif::DecodeOptions::new().read_info(&bytes[..]).unwrap();
    let mut frames = 0;
    while decoder.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    assert_eq!(frames, 2 * (islands::khepera::STEPS + 1));
}

#[test]
fn evolve_saves_a_controller_that_simulate_and_draw_accept_and_threads_do_not_matter() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |threads: &str, out: &str| {
        islands(
            &[
                "evolve",
                "--positions",
                "2,4-5",
                "--population",
                "6",
                "--births",
                "12",
                "--seed",
                "9",
                "--threads",
                threads,
                "--out",
                out,
                "--quiet",
            ],
            d,
        )
    };
    let (one, four) = (run("1", "a.json"), run("4", "b.json"));
    let v = json(&one);
    assert_eq!(stdout(&one), stdout(&four));
    assert_eq!(
        std::fs::read(d.join("a.json")).unwrap(),
        std::fs::read(d.join("b.json")).unwrap()
    );
    assert_eq!(v["births"].as_u64(), Some(12));
    let per: Vec<u64> = v["per_instance"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["instance"].as_u64().unwrap())
        .collect();
    assert_eq!(per, [2, 4, 5]);
    assert!(v["episodes"].as_u64().unwrap() >= 6 * 3 + 12 * 3);

    let sim = islands(
        &[
            "simulate",
            "--position",
            "4",
            "--controller",
            "a.json",
            "--trials",
            "5",
            "--json",
        ],
        d,
    );
    assert!(json(&sim)["mean"].as_f64().unwrap().is_finite());
    let draw = islands(&["draw", "--controller", "a.json", "--out", "c.svg"], d);
    assert!(draw.status.success(), "{}", stderr(&draw));
}

#[test]
fn several_files_run_as_one_pool_each_into_its_own_directory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let other_world = format!("{}\n[world]\nbox_radius = 18.0\n", crate::experiment::TINY);
    std::fs::write(d.join("a.toml"), crate::experiment::TINY).unwrap();
    std::fs::write(d.join("b.toml"), &other_world).unwrap();
    // One run of each arm is enough to see every job go to its own experiment.
    let pool = islands(
        &[
            "run", "a.toml", "b.toml", "--out", "pool", "--runs", "1", "--quiet",
        ],
        d,
    );
    assert!(pool.status.success(), "{}", stderr(&pool));
    assert_eq!(stdout(&pool).matches("# Table 1").count(), 2);
    for name in ["a", "b"] {
        let file = format!("{name}.toml");
        let alone = islands(&["run", &file, "--out", name, "--runs", "1", "--quiet"], d);
        assert!(alone.status.success(), "{}", stderr(&alone));
        let want = snapshot(&d.join(name));
        assert!(
            want.contains_key("standard/run-000.json"),
            "{:?}",
            want.keys()
        );
        assert_eq!(snapshot(&d.join("pool").join(name)), want, "{name}");
    }
    assert_ne!(snapshot(&d.join("a")), snapshot(&d.join("b")));
    // Two files of one name would share a directory: refused before anything runs.
    std::fs::create_dir(d.join("sub")).unwrap();
    std::fs::write(d.join("sub/a.toml"), &other_world).unwrap();
    let twice = islands(&["run", "a.toml", "sub/a.toml", "--out", "same"], d);
    assert_refused(&twice, "both a.toml and sub/a.toml would run into it");
    assert!(snapshot(&d.join("same")).is_empty());
    // So are two names of one directory.
    std::fs::create_dir_all(d.join("results/a")).unwrap();
    std::os::unix::fs::symlink("a", d.join("results/also-a")).unwrap();
    std::fs::write(d.join("also-a.toml"), crate::experiment::TINY).unwrap();
    let aliased = islands(&["run", "a.toml", "also-a.toml"], d);
    assert_refused(&aliased, "both a.toml and also-a.toml would run into it");
    assert!(snapshot(&d.join("results")).is_empty());
}

#[test]
fn run_writes_results_resumes_and_reports_and_bad_input_is_refused_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("tiny.toml"), crate::experiment::TINY).unwrap();
    let first = islands(&["run", "tiny.toml", "--out", "res", "--quiet"], d);
    assert!(first.status.success(), "{}", stderr(&first));
    let table = stdout(&first);
    assert!(table.starts_with("# Table 1"), "{table}");
    for f in [
        "table.md",
        "table.csv",
        "figure3.svg",
        "fitness.svg",
        "experiment.toml",
    ] {
        assert!(d.join("res").join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(d.join("res/table.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "position,A,B,C,D,E,F,paper_A,paper_B,paper_C,paper_D,paper_E,paper_F"
    );
    assert_eq!(lines.len(), 11);
    assert!(lines[10].starts_with("overall,"));
    let record = std::fs::read(d.join("res/standard/run-001.json")).unwrap();

    // Again: everything is reused, nothing changes.
    let again = islands(&["run", "tiny.toml", "--out", "res", "--quiet"], d);
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(
        stderr(&again).contains("0 runs run, 5 reused"),
        "{}",
        stderr(&again)
    );
    assert_eq!(
        std::fs::read(d.join("res/standard/run-001.json")).unwrap(),
        record
    );
    assert_eq!(stdout(&again), table);

    // The report alone prints the same table.
    let report = islands(&["report", "res"], d);
    assert_eq!(stdout(&report), table);

    // Bad input: one line, exit code 2, the results untouched.
    std::fs::write(
        d.join("bad.toml"),
        crate::experiment::TINY.replace("size = 4", "size = 1"),
    )
    .unwrap();
    assert_refused(
        &islands(&["run", "bad.toml", "--out", "res"], d),
        "size = 1",
    );
    assert_refused(&islands(&["run", "none.toml"], d), "none.toml");
    assert_refused(&islands(&["report", "nowhere"], d), "nowhere");
    assert_refused(
        &islands(&["run", "tiny.toml", "--out", "res", "--runs", "1"], d),
        "runs can be added to an experiment, not taken away",
    );
    assert_refused(
        &islands(&["run", "tiny.toml", "--out", "res", "--seed", "3"], d),
        "different experiment",
    );
    assert_eq!(
        std::fs::read(d.join("res/standard/run-001.json")).unwrap(),
        record
    );
}
