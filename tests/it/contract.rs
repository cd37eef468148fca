//! The reliability contract through the binary, class by class: bad input gets one line
//! naming the file, key and value, and exit code 2; never a panic or an abort, never a
//! half-written or misplaced file.

use crate::cli::{assert_refused, islands, stderr, stdout};
use crate::experiment::TINY;
use std::path::Path;
use std::process::{Command, Stdio};

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

const SIM: [&str; 5] = ["simulate", "--position", "4", "--constant", "10,10"];

fn simulate_in(world: &str, d: &Path) -> std::process::Output {
    let mut args = SIM.to_vec();
    args.extend(["--trials", "2", "--world", world]);
    islands(&args, d)
}

#[test]
fn numbers_the_core_cannot_live_with_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (key, line, value) in [
        (
            "ea.initial_weight_range",
            "initial_weight_range = 1.0",
            "1.7976931348623157e308",
        ),
        (
            "ea.weight_mutation_range",
            "weight_mutation_range = 0.3",
            "1e300",
        ),
        ("final_trials", "final_trials = 2", "3000000000"),
        ("ea.best_trials", "best_trials = 3", "4000000000"),
        ("arms.standard.population", "population = 5", "3000000000"),
        (
            "arms.standard.max_births",
            "max_births = 6",
            "18446744073709551615",
        ),
    ] {
        write(
            d,
            "bad.toml",
            &TINY.replacen(
                line,
                &line.replace(line.rsplit(' ').next().unwrap(), value),
                1,
            ),
        );
        assert_refused(
            &islands(&["run", "bad.toml", "--out", "res", "--quiet"], d),
            &format!("bad.toml: {key} = "),
        );
        assert!(!d.join("res").exists(), "{key}: nothing is written");
    }
    assert_refused(
        &islands(
            &["evolve", "--population", "3000000000", "--out", "x.json"],
            d,
        ),
        "population size = 3000000000",
    );
    let mut huge = SIM.to_vec();
    huge.extend(["--trials", "18446744073709551615"]);
    assert_refused(&islands(&huge, d), "--trials");
    write(d, "tiny.toml", TINY);
    assert_refused(
        &islands(&["run", "tiny.toml", "--runs", "4294967295"], d),
        "runs = 4294967295",
    );
}

#[test]
fn worlds_whose_starts_leave_the_corridor_are_refused_by_the_key_given() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (key, value) in [
        ("start_gap", "1e10"),
        ("start_gap", "1e6"),
        ("robot_slot_offset", "1e10"),
        ("box_slot_offset", "1e10"),
        ("robot_start_y", "1e10"),
        ("robot_start_y", "-500.0"),
    ] {
        write(d, "w.toml", &format!("{key} = {value}\n"));
        let o = simulate_in("w.toml", d);
        assert_refused(&o, &format!("w.toml: {key} = "));
    }
}

#[test]
fn an_error_says_each_cause_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "bad.toml", &TINY.replace("size = 4", "size = 1"));
    let o = islands(&["run", "bad.toml", "--out", "res"], d);
    assert_refused(&o, "arms.islands.size = 1: must be at least 2");
    assert_eq!(
        stderr(&o).matches("must be at least 2").count(),
        1,
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_closed_stdout_ends_quietly_and_a_full_one_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "tiny.toml", TINY);
    let run = islands(&["run", "tiny.toml", "--out", "res", "--quiet"], d);
    assert!(run.status.success(), "{}", stderr(&run));
    for args in [
        vec!["report", "res"],
        [SIM.as_slice(), &["--trials", "50"]].concat(),
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_islands"))
            .args(&args)
            .current_dir(d)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // The reader goes away before anything is written.
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(
            !stderr(&o).contains("error") && !stderr(&o).contains("panicked"),
            "{}",
            stderr(&o)
        );
    }
    if Path::new("/dev/full").exists() {
        let full = std::fs::File::create("/dev/full").unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_islands"))
            .args(SIM)
            .current_dir(d)
            .stdout(full)
            .output()
            .unwrap();
        assert_refused(&o, "standard output");
    }
}

#[cfg(unix)]
#[test]
fn output_paths_replace_only_regular_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A pipe where the drawing should go is refused and stays a pipe.
    let fifo = d.join("fifo.svg");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    assert_refused(
        &islands(&["draw", "--out", "fifo.svg"], d),
        "fifo.svg: not a regular file",
    );
    assert!(
        !std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_file()
    );
    // A symbolic link planted at the output is refused, and what it points to untouched.
    write(d, "victim.txt", "precious");
    std::os::unix::fs::symlink(d.join("victim.txt"), d.join("best.json")).unwrap();
    let o = islands(
        &[
            "evolve",
            "--population",
            "4",
            "--births",
            "2",
            "--out",
            "best.json",
            "--quiet",
        ],
        d,
    );
    assert_refused(&o, "best.json");
    assert_eq!(
        std::fs::read_to_string(d.join("victim.txt")).unwrap(),
        "precious"
    );
    // No temporary is left behind.
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(
        names.iter().all(|n| !n.starts_with(".islands-tmp")),
        "{names:?}"
    );
}

#[test]
fn a_results_directory_is_one_processes_and_bad_arms_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "tiny.toml", TINY);
    std::fs::create_dir(d.join("res")).unwrap();
    let held = islands::files::lock_dir(&d.join("res")).unwrap();
    let o = islands(&["run", "tiny.toml", "--out", "res", "--quiet"], d);
    assert_refused(&o, "in use by another islands process");
    drop(held);
    assert!(!d.join("res/experiment.toml").exists());
    // A 300-character arm name is refused before the directory is touched.
    write(
        d,
        "long.toml",
        &TINY
            .replace("[arms.seeded]", &format!("[arms.{}]", "s".repeat(300)))
            .replace("[arms.seeded.", &format!("[arms.{}.", "s".repeat(300))),
    );
    assert_refused(
        &islands(&["run", "long.toml", "--out", "long", "--quiet"], d),
        "long.toml: arms = ",
    );
    assert!(!d.join("long").exists());
    // Resumed with more runs, the directory grows; the report reads them all.
    let more = islands(
        &["run", "tiny.toml", "--out", "res", "--runs", "3", "--quiet"],
        d,
    );
    assert!(more.status.success(), "{}", stderr(&more));
    assert!(d.join("res/standard/run-002.json").is_file());
    assert!(stdout(&more).contains("# Table 1"));
}
