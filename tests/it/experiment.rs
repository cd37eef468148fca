//! Experiments end to end on the box-pushing task, with tiny budgets: records on disk,
//! resuming, refusals, and thread-count independence.

use islands::controller::ControllerFile;
use islands::experiment::{self, Experiment, ExperimentError, ExperimentProgress, record};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

/// Three tiny arms, one per protocol; the EA's trial counts cut down to keep debug builds
/// quick.
pub const TINY: &str = include_str!("../fixtures/tiny-experiment.toml");

pub fn tiny() -> Experiment {
    Experiment::parse("tiny.toml", TINY).unwrap()
}

fn quiet(_: &ExperimentProgress) {}

use crate::snapshot::snapshot;

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// The files of the tiny experiment, run once on 4 threads, shared by the tests.
pub fn tiny_results() -> &'static BTreeMap<String, Vec<u8>> {
    static RESULTS: std::sync::OnceLock<BTreeMap<String, Vec<u8>>> = std::sync::OnceLock::new();
    RESULTS.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        in_pool(4, || experiment::run(&tiny(), dir.path(), &quiet)).unwrap();
        snapshot(dir.path())
    })
}

/// A results directory holding the files of `results` that `keep` accepts.
pub fn restore(
    results: &BTreeMap<String, Vec<u8>>,
    keep: impl Fn(&str) -> bool,
) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in results {
        if keep(name) {
            let path = dir.path().join(name);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, bytes).unwrap();
        }
    }
    dir
}

#[test]
fn a_run_writes_a_copy_and_each_runs_record_history_and_controller() {
    let dir = tempfile::tempdir().unwrap();
    let seen = Mutex::new(Vec::new());
    let summary = experiment::run(&tiny(), dir.path(), &|p: &ExperimentProgress| {
        seen.lock().unwrap().push(*p)
    })
    .unwrap();
    assert_eq!((summary.runs_run, summary.runs_reused), (5, 0));
    let files = snapshot(dir.path());
    assert_eq!(
        &files,
        tiny_results(),
        "the default pool writes what 4 threads write"
    );
    assert_eq!(files.len(), 1 + 5 * 3, "{:?}", files.keys());
    let copy = Experiment::load(&dir.path().join("experiment.toml")).unwrap();
    assert!(copy.same_as(&tiny()));

    let seen = seen.into_inner().unwrap();
    let last = seen.last().unwrap();
    assert_eq!((last.runs_done, last.runs_to_run), (5, 5));
    assert_eq!(last.births, last.max_births);
    assert_eq!(last.max_births, 2 * 6 + 2 * (3 * 4 + 3) + (3 + 3));
    assert!(seen.iter().all(|p| p.births <= p.max_births));

    let mut episodes = 0;
    for (arm, runs) in [("islands", 2), ("seeded", 1), ("standard", 2)] {
        for run in 0..runs {
            let path = experiment::runner::record_path(dir.path(), arm, run);
            let id = record::RunId {
                arm,
                run,
                experiment_seed: 7,
                seed: tiny().run_seed(arm, run).value(),
            };
            let protocol = tiny().arm(arm).unwrap().protocol.clone();
            let text = std::fs::read_to_string(&path).unwrap();
            let r = record::RunRecord::parse(&text, id, &protocol, 9).unwrap();
            // The merge's check of column D (island runs) is simulation too.
            let check = r.islands.as_ref().map_or(0, |i| i.check_episodes);
            assert_eq!(check > 0, arm == "islands", "{arm}");
            if let Some(i) = &r.islands {
                for island in &i.islands {
                    let mine = i.merged.iter().filter(|m| m.island == island.island);
                    let best = mine.map(|m| m.fitness_checked).reduce(f64::max);
                    assert_eq!(Some(island.contributed_best_checked), best);
                }
            }
            episodes += r.episodes + r.final_episodes + check;
            assert_eq!(r.protocol.name(), arm);
            assert_eq!(r.final_per_instance.len(), 9);
            assert!(r.final_per_instance.iter().all(|p| p.trials == 2));
            assert_eq!(r.final_episodes, 18);
            let shares: f64 = r.gene_sources.iter().map(|g| g.population).sum();
            assert!((shares - 1.0).abs() < 1e-12);
            let history = std::fs::read_to_string(path.with_extension("history.csv")).unwrap();
            let mut lines = history.lines();
            assert_eq!(lines.next(), Some(record::HISTORY_HEADER));
            assert!(lines.count() as u64 > r.births / 3);
            let c = ControllerFile::load(&path.with_extension("controller.json")).unwrap();
            assert_eq!(c.origin.seed, r.seed);
            assert_eq!(c.origin.fitness, r.best_fitness);
            match arm {
                "islands" => {
                    let i = r.islands.as_ref().unwrap();
                    assert_eq!(i.islands.len(), 3);
                    assert_eq!(i.merged.len(), 6);
                    assert_eq!(i.islands[2].positions, [2, 6]);
                    assert_eq!(r.gene_sources.len(), 3);
                    let hops: u64 = i.islands.iter().map(|i| i.emigrants).sum();
                    assert_eq!(hops, i.islands.iter().map(|i| i.immigrants).sum::<u64>());
                    for island in &i.islands {
                        assert!(island.contributed_best >= island.best_after_merge);
                    }
                }
                "seeded" => {
                    let s = r.seeded.as_ref().unwrap();
                    assert_eq!((s.seed_positions.as_slice(), s.seed_births), (&[5][..], 3));
                    assert_eq!(r.births, 6);
                }
                _ => assert_eq!(r.gene_sources[0].source, "all"),
            }
        }
    }
    assert_eq!(summary.episodes, episodes);
}

#[test]
fn one_and_four_threads_write_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    in_pool(1, || experiment::run(&tiny(), dir.path(), &quiet)).unwrap();
    assert_eq!(&snapshot(dir.path()), tiny_results());
}

#[test]
fn an_interrupted_experiment_resumes_to_identical_files() {
    let whole = tiny_results();
    // As if interrupted: two runs never finished, one of them after writing its history.
    let dir = restore(whole, |name| {
        !(name.starts_with("islands/run-001") && !name.ends_with("history.csv")
            || name.starts_with("standard/run-000"))
    });
    let summary = experiment::run(&tiny(), dir.path(), &quiet).unwrap();
    assert_eq!((summary.runs_run, summary.runs_reused), (2, 3));
    assert_eq!(&snapshot(dir.path()), whole);
    let again = experiment::run(&tiny(), dir.path(), &quiet).unwrap();
    assert_eq!(
        (again.runs_run, again.runs_reused, again.episodes),
        (0, 5, 0)
    );
}

#[test]
fn a_corrupt_record_is_reported_by_name_and_left_in_place() {
    let dir = restore(tiny_results(), |name| !name.starts_with("seeded/"));
    let record = dir.path().join("standard/run-001.json");
    let text = std::fs::read_to_string(&record).unwrap();
    std::fs::write(&record, &text[..text.len() / 2]).unwrap();
    let before = snapshot(dir.path());
    let e = experiment::run(&tiny(), dir.path(), &quiet).unwrap_err();
    assert!(matches!(e, ExperimentError::CorruptRecord { .. }), "{e}");
    let message = e.to_string();
    assert!(
        message.starts_with(&format!("{}: corrupt record", record.display())),
        "{message}"
    );
    assert_eq!(snapshot(dir.path()), before, "nothing ran, nothing changed");

    // A record of another run, put in this one's place, is corrupt too.
    std::fs::write(&record, &tiny_results()["standard/run-000.json"]).unwrap();
    let message = experiment::run(&tiny(), dir.path(), &quiet)
        .unwrap_err()
        .to_string();
    assert!(message.contains("not of arm standard run 1"), "{message}");
    let message = experiment::read_results(dir.path())
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("run-001.json: corrupt record"),
        "{message}"
    );
}

#[test]
fn a_record_of_the_wrong_shape_is_corrupt_not_a_panic() {
    let dir = restore(tiny_results(), |_| true);
    let record = dir.path().join("islands/run-000.json");
    let text = std::fs::read_to_string(&record).unwrap();
    let merged = text.find("\"merged\": [").unwrap();
    let extra = "\"gene_sources\": [\n    {\"source\": \"x\", \"population\": 0.0, \"best\": 0.0},";
    let cases: [(String, &str); 5] = [
        (
            text.replacen("\"gene_sources\": [", extra, 1),
            "it has 4 gene sources, not 3",
        ),
        (
            format!(
                "{}{}",
                &text[..merged],
                text[merged..].replacen("\"island\": 1,", "\"island\": 7,", 1)
            ),
            "a merged member comes from island 7, beyond 2",
        ),
        (
            text.replacen("\"island\": 1,", "\"island\": 9,", 1),
            "its islands are not the 3 of the arm, in order",
        ),
        (
            text.replacen("\"protocol\": \"islands\"", "\"protocol\": \"standard\"", 1),
            "its protocol is \"standard\", not \"islands\"",
        ),
        (
            text.replacen("\"instance\": 3,", "\"instance\": 30,", 1),
            "names position 30, beyond 8",
        ),
    ];
    for (damaged, why) in cases {
        assert_ne!(damaged, text, "{why}: the edit took");
        std::fs::write(&record, damaged).unwrap();
        let e = islands::report::write_report(dir.path())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("run-000.json: corrupt record: ") && e.contains(why),
            "{why}: {e}"
        );
    }
}

#[test]
fn a_directory_of_another_experiment_or_other_files_is_refused_untouched() {
    let dir = restore(tiny_results(), |_| true);
    let before = snapshot(dir.path());
    let other = tiny().with_seed(8);
    let e = experiment::run(&other, dir.path(), &quiet).unwrap_err();
    assert!(
        matches!(e, ExperimentError::DifferentExperiment { .. }),
        "{e}"
    );
    let message = e.to_string();
    assert!(
        message.contains("experiment.toml: holds a different experiment"),
        "{message}"
    );
    assert!(
        message.contains("`seed = 7` there, `seed = 8` here"),
        "{message}"
    );
    let e = experiment::run(&tiny().with_runs(1).unwrap(), dir.path(), &quiet).unwrap_err();
    assert!(matches!(e, ExperimentError::FewerRuns { .. }), "{e}");
    assert!(e.to_string().contains("holds 2 runs of arm islands"), "{e}");
    assert_eq!(snapshot(dir.path()), before);

    let stranger = tempfile::tempdir().unwrap();
    std::fs::write(stranger.path().join("notes.txt"), "mine").unwrap();
    let e = experiment::run(&tiny(), stranger.path(), &quiet).unwrap_err();
    assert!(
        matches!(e, ExperimentError::NotAnExperimentDir { .. }),
        "{e}"
    );
    assert_eq!(snapshot(stranger.path()).len(), 1);
}

#[test]
fn a_bad_experiment_file_is_refused_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, TINY.replace("size = 4", "size = 1")).unwrap();
    let e = Experiment::load(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: arms.islands.size = 1: must be at least 2",
            path.display()
        )
    );
    std::fs::write(&path, TINY.replace("hop_probability", "hop_probabilty")).unwrap();
    let e = Experiment::load(&path).unwrap_err().to_string();
    assert!(e.contains("unknown field `hop_probabilty`"), "{e}");
    let e = Experiment::load(&dir.path().join("missing.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.toml"), "{e}");
}

#[test]
fn the_report_of_a_results_directory_is_written_beside_it() {
    use islands::report::table::CSV_HEADER;
    use islands::report::write_report;
    let dir = restore(tiny_results(), |name| !name.starts_with("standard/run-001"));
    let markdown = write_report(dir.path()).unwrap().markdown;
    assert_eq!(
        std::fs::read_to_string(dir.path().join("table.md")).unwrap(),
        markdown
    );
    let csv = std::fs::read_to_string(dir.path().join("table.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(csv.lines().next(), Some(CSV_HEADER));
    assert_eq!(rows.len(), 11);
    assert_eq!(rows[10][0], "overall");
    // One standard run left: A but no B. Islands on [0] and [5] fill C and D there only;
    // the island on [2, 6] fills no row.
    for (k, row) in rows[1..10].iter().enumerate() {
        assert!(!row[1].is_empty() && row[2].is_empty(), "{row:?}");
        let home = k == 0 || k == 5;
        assert_eq!(!row[3].is_empty(), home, "{row:?}");
        assert_eq!(!row[4].is_empty(), home, "{row:?}");
        assert!(!row[5].is_empty() && !row[6].is_empty(), "{row:?}");
    }
    assert!(
        markdown.contains("Columns A and B: arm `standard`, 1 run; C to F: arm `islands`, 2 runs"),
        "{markdown}"
    );
    assert!(
        markdown.contains("## Island of origin: arm `islands` (2 runs)"),
        "{markdown}"
    );
    assert!(
        markdown.contains("## Seeded: arm `seeded` (1 run)"),
        "{markdown}"
    );
    assert!(
        markdown.contains("| standard | standard | 1 of 2 |"),
        "{markdown}"
    );

    let empty = restore(tiny_results(), |name| name == "experiment.toml");
    let e = write_report(empty.path()).unwrap_err().to_string();
    assert!(e.ends_with("no finished runs to report"), "{e}");
    assert_eq!(snapshot(empty.path()).len(), 1);

    // A damaged history: the report names it, and writes nothing, not even the tables.
    let before = snapshot(dir.path());
    let history = dir.path().join("islands/run-001.history.csv");
    std::fs::write(&history, "phase,population,births\nphase1,0,x\n").unwrap();
    let e = write_report(dir.path()).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}: damaged", history.display())),
        "{e}"
    );
    let mut after = snapshot(dir.path());
    after.remove("islands/run-001.history.csv");
    let mut expected = before.clone();
    expected.remove("islands/run-001.history.csv");
    assert_eq!(after, expected);
}

#[test]
fn an_experiment_extends_to_more_runs_leaving_the_first_untouched() {
    let dir = restore(tiny_results(), |_| true);
    let before = snapshot(dir.path());
    let modified = |name: &str| {
        std::fs::metadata(dir.path().join(name))
            .unwrap()
            .modified()
            .unwrap()
    };
    let first = modified("standard/run-000.json");
    let three = tiny().with_runs(3).unwrap();
    let summary = experiment::run(&three, dir.path(), &quiet).unwrap();
    assert_eq!((summary.runs_run, summary.runs_reused), (4, 5));
    let after = snapshot(dir.path());
    for (name, bytes) in &before {
        if name != "experiment.toml" {
            assert_eq!(&after[name], bytes, "{name}");
        }
    }
    assert_eq!(modified("standard/run-000.json"), first);
    let fresh = tempfile::tempdir().unwrap();
    experiment::run(&three, fresh.path(), &quiet).unwrap();
    assert_eq!(after, snapshot(fresh.path()));
}

#[test]
fn a_resume_sweeps_temporaries_and_re_creates_damaged_companions() {
    let whole = tiny_results();
    let dir = restore(whole, |_| true);
    // What killed writers leave: temporaries beside the records and the copy.
    let tmp = islands::files::TEMPORARY_PREFIX;
    std::fs::write(dir.path().join(format!("{tmp}abc")), "half a copy").unwrap();
    std::fs::write(
        dir.path().join(format!("standard/{tmp}xyz")),
        "half a record",
    )
    .unwrap();
    // A damaged history and a missing controller of finished runs.
    let history = dir.path().join("islands/run-000.history.csv");
    std::fs::write(&history, "phase,population\n").unwrap();
    std::fs::remove_file(dir.path().join("standard/run-001.controller.json")).unwrap();
    let e = experiment::read_results(dir.path()).unwrap_err();
    assert!(matches!(e, ExperimentError::DamagedFile { .. }), "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("{}: damaged", history.display())),
        "{e}"
    );
    let summary = experiment::run(&tiny(), dir.path(), &quiet).unwrap();
    assert_eq!((summary.runs_run, summary.runs_reused), (2, 3));
    assert_eq!(&snapshot(dir.path()), whole);
}

#[test]
fn a_directory_left_by_a_kill_during_its_first_write_resumes() {
    // Killed while writing experiment.toml: only a temporary (and the lock) is there.
    let dir = tempfile::tempdir().unwrap();
    let tmp = islands::files::TEMPORARY_PREFIX;
    std::fs::write(dir.path().join(format!("{tmp}copy")), "seed = ").unwrap();
    std::fs::write(dir.path().join(islands::files::LOCK_FILE), "").unwrap();
    experiment::run(&tiny(), dir.path(), &quiet).unwrap();
    assert_eq!(&snapshot(dir.path()), tiny_results());
}

#[test]
fn a_directory_in_use_by_another_process_is_refused() {
    let dir = restore(tiny_results(), |_| true);
    let held = islands::files::lock_dir(dir.path()).unwrap();
    let e = experiment::run(&tiny().with_seed(9), dir.path(), &quiet).unwrap_err();
    assert!(
        anyhow_like(&e).contains("in use by another islands process"),
        "{e}"
    );
    drop(held);
}

/// An error and its sources, as the binary prints them.
fn anyhow_like(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut source = e.source();
    while let Some(inner) = source {
        s.push_str(&format!(": {inner}"));
        source = inner.source();
    }
    s
}

/// `experiments/compare.toml` cut down to tiny budgets: every method of the comparison, one
/// run each, 400 episodes (phase 1 and the probe well within them).
fn tiny_compare() -> Experiment {
    let text = include_str!("../../experiments/compare.toml")
        .replace("runs = 30", "runs = 1")
        .replace("max_episodes = 120000", "max_episodes = 400")
        .replace("final_trials = 100", "final_trials = 1")
        .replace(
            "champion = { candidates = 10, trials = 10 }",
            "champion = { candidates = 3, trials = 1 }",
        )
        .replace("retrials = 10 ", "retrials = 2 ")
        .replace("best_trials = 100", "best_trials = 2")
        .replace("max_births = 475", "max_births = 3")
        .replace("max_births = 1425", "max_births = 3")
        .replace("population = 90", "population = 6")
        .replace("size = 25", "size = 4")
        .replace("size = 45", "size = 6")
        .replace("merge_best = 10", "merge_best = 2")
        .replace("merge_best = 30", "merge_best = 3")
        .replace("initial = 90", "initial = 9")
        .replace("probe = 90", "probe = 6")
        .replace("probe_top = 10", "probe_top = 2");
    Experiment::parse("compare.toml", &text).unwrap()
}

#[test]
fn every_method_of_the_comparison_runs_reports_and_is_thread_invariant() {
    use islands::report::write_report;
    let compare = tiny_compare();
    assert_eq!(compare.arms().len(), 9);
    let one = tempfile::tempdir().unwrap();
    let four = tempfile::tempdir().unwrap();
    in_pool(1, || experiment::run(&compare, one.path(), &quiet)).unwrap();
    in_pool(4, || experiment::run(&compare, four.path(), &quiet)).unwrap();
    assert_eq!(snapshot(one.path()), snapshot(four.path()));
    for (name, _) in compare.arms() {
        let text = std::fs::read_to_string(one.path().join(format!("{name}/run-000.json")));
        let r: record::RunRecord = serde_json::from_str(&text.unwrap()).unwrap();
        // The episode budget binds every arm, within a birth; the champion rule is counted.
        assert_eq!(
            r.termination,
            islands::evolve::Termination::EpisodeBudget,
            "{name}"
        );
        assert!(
            r.episodes >= 400 && r.episodes < 400 + 60,
            "{name}: {}",
            r.episodes
        );
        let c = r.champion.as_ref().expect("a champion rule");
        assert!(c.episodes > 0 && c.candidates.len() <= 3, "{name}");
        assert_eq!(r.map_elites.is_some(), name == "map-elites", "{name}");
        let probe = r.islands.as_ref().and_then(|i| i.probe.as_ref());
        assert_eq!(probe.is_some(), name == "adaptive", "{name}");
    }
    let markdown = write_report(one.path()).unwrap().markdown;
    for part in [
        "## Final fitness by arm",
        "## Every pair of arms",
        "on the episode budget",
        "## adaptive: the positions its probe found hard",
        "| down-sampled-1 | standard | 1 |",
    ] {
        assert!(markdown.contains(part), "{part} in {markdown}");
    }
    for figure in ["episodes.svg", "final.svg", "fitness.svg"] {
        let svg = std::fs::read_to_string(one.path().join(figure)).unwrap();
        assert!(
            svg.contains("down-sampled-3") && !svg.contains("NaN"),
            "{figure}"
        );
    }
}

/// A copy of `from` (a directory of files, one level of subdirectories) at `to`.
fn copy_tree(from: &Path, to: &Path) {
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.path().is_dir() {
            std::fs::create_dir_all(&target).unwrap();
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

/// The fixture directory `tests/fixtures/{name}`, and a copy of it in a temporary directory.
fn fixture_copy(name: &str) -> (std::path::PathBuf, tempfile::TempDir) {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name);
    let dir = tempfile::tempdir().unwrap();
    copy_tree(&fixture, dir.path());
    (fixture, dir)
}

#[test]
fn a_results_directory_of_record_version_3_reports_and_resumes() {
    // The tiny experiment's directory as the build before record version 4 wrote it (its
    // controllers are of controller file version 1).
    let (fixture, dir) = fixture_copy("results-v3");
    let old = experiment::read_results(dir.path()).unwrap();
    let counts: BTreeMap<&str, usize> = old
        .arms
        .iter()
        .map(|a| (a.name.as_str(), a.records.len()))
        .collect();
    assert_eq!(
        counts,
        BTreeMap::from([("islands", 2), ("seeded", 1), ("standard", 2)])
    );
    assert!(
        old.arms
            .iter()
            .flat_map(|a| &a.records)
            .all(|r| r.version == 3)
    );
    let v3 = |arm: &str, run: u32| -> record::RunRecord {
        let a = old.arms.iter().find(|a| a.name == arm).unwrap();
        a.records.iter().find(|r| r.run == run).unwrap().clone()
    };
    // An island run's record: every island's best per position read, the merge too.
    let islands = v3("islands", 1);
    let phase1 = islands.islands.as_ref().unwrap();
    assert!(
        phase1
            .islands
            .iter()
            .all(|i| !i.best_per_instance.is_empty())
    );
    assert_eq!(islands.final_per_instance.len(), 9);

    // One run gone: a rerun makes it again, in version 4, with the same results, and
    // leaves the others as they were.
    let removed = v3("standard", 1);
    for file in [
        "run-001.json",
        "run-001.history.csv",
        "run-001.controller.json",
    ] {
        std::fs::remove_file(dir.path().join("standard").join(file)).unwrap();
    }
    let experiment = Experiment::load(&dir.path().join("experiment.toml")).unwrap();
    experiment::run(&experiment, dir.path(), &quiet).unwrap();
    let after = snapshot(dir.path());
    for (name, bytes) in snapshot(&fixture) {
        if !name.starts_with("standard/run-001") {
            assert_eq!(after[&name], bytes, "{name} was rewritten");
        }
    }
    let new = experiment::read_results(dir.path()).unwrap();
    let standard = new.arms.iter().find(|a| a.name == "standard").unwrap();
    let remade = standard.records.iter().find(|r| r.run == 1).unwrap();
    assert_eq!(remade.version, record::VERSION);
    assert_eq!(
        (
            remade.final_fitness,
            &remade.final_per_instance,
            remade.best_fitness,
            remade.births
        ),
        (
            removed.final_fitness,
            &removed.final_per_instance,
            removed.best_fitness,
            removed.births
        )
    );
    let controller = ControllerFile::load(&dir.path().join("standard/run-001.controller.json"));
    assert_eq!(controller.unwrap().version, islands::controller::VERSION);
    // And the report covers both versions' runs.
    islands::report::write_report(dir.path()).unwrap();
    let table = std::fs::read_to_string(dir.path().join("table.md")).unwrap();
    assert!(table.contains("| standard | 2 |"), "{table}");
}

#[test]
fn records_of_version_3_with_elites_a_probe_and_a_champion_read_and_report() {
    // The MAP-Elites and adaptive arms of the tiny comparison, as the build before record
    // version 4 wrote them: elites named their fitness `mean`, an adaptive run's islands
    // kept their best under `best_per_position`.
    let (fixture, dir) = fixture_copy("results-v3-compare");
    let results = experiment::read_results(dir.path()).unwrap();
    let arm = |name: &str| {
        let a = results.arms.iter().find(|a| a.name == name).unwrap();
        assert_eq!(a.records.len(), 1, "{name}");
        a.records[0].clone()
    };
    let text = std::fs::read_to_string(fixture.join("map-elites/run-000.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let elites = &arm("map-elites").map_elites.unwrap().elites;
    assert_eq!(elites.len(), 9);
    for (elite, old) in elites
        .iter()
        .zip(json["map_elites"]["elites"].as_array().unwrap())
    {
        assert_eq!(elite.fitness, old["mean"].as_f64().unwrap());
        assert_eq!(elite.instance as u64, old["instance"].as_u64().unwrap());
    }
    let adaptive = arm("adaptive");
    let islands = adaptive.islands.as_ref().unwrap();
    assert!(islands.probe.is_some());
    assert!(
        islands
            .islands
            .iter()
            .all(|i| !i.best_per_instance.is_empty())
    );
    assert!(adaptive.champion.is_some() && arm("map-elites").champion.is_some());
    islands::report::write_report(dir.path()).unwrap();
    let table = std::fs::read_to_string(dir.path().join("table.md")).unwrap();
    assert!(
        table.contains("## adaptive: the positions its probe found hard"),
        "{table}"
    );
}
