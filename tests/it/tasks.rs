//! Experiments on tasks other than the paper's: the built-in synthetic task by name, and a
//! task of a program's own through `experiment::run_task`; what their reports show.

use islands::evolve::Task;
use islands::experiment::{self, Experiment, ExperimentError, ExperimentProgress};
use islands::network::{Connection, Genome};
use islands::report::write_report;
use islands::seed::{RngExt, Seed};

fn quiet(_: &ExperimentProgress) {}

/// The tiny experiment (tests/fixtures) on another task: `head` replaces nothing but adds
/// its lines at the top, and the arms' positions are cut to `positions`.
fn on_task(head: &str, instances: usize) -> String {
    let tiny = include_str!("../fixtures/tiny-experiment.toml");
    let all: Vec<String> = (0..instances).map(|k| k.to_string()).collect();
    let text = tiny
        .replace("positions = [0, 4, 5]", "positions = [0, 1]")
        .replace("islands = [[0], [5], [2, 6]]", "islands = [[0], [1]]")
        .replace(
            "positions = [0, 1, 2, 3, 4, 5, 6, 7, 8]",
            &format!("positions = [{}]", all.join(", ")),
        )
        .replace("positions = [5]", "positions = [1]")
        .replace("positions = [0, 5]", "positions = [0, 1]");
    format!("{head}\n{text}")
}

#[test]
fn the_synthetic_task_runs_by_name_and_its_report_draws_no_corridor() {
    let e = Experiment::parse("synthetic.toml", &on_task("task = \"synthetic\"", 4)).unwrap();
    assert_eq!((e.task(), e.instances()), ("synthetic", 4));
    let dir = tempfile::tempdir().unwrap();
    experiment::run(&e, dir.path(), &quiet).unwrap();
    // The copy beside the results names the task, and reads back as the same experiment.
    let copy = std::fs::read_to_string(dir.path().join("experiment.toml")).unwrap();
    assert!(copy.contains("task = \"synthetic\""), "{copy}");
    // It has no world, so it reads back whatever the default world becomes.
    assert!(!copy.contains("[world"), "{copy}");
    let report = write_report(dir.path()).unwrap();
    let md = &report.markdown;
    assert!(
        md.starts_with("# Results\n\nTask `synthetic`, 4 instances"),
        "{md}"
    );
    assert!(
        !md.contains("Table 1 of the paper") && !md.contains("paper:"),
        "{md}"
    );
    assert!(
        md.contains("## Final fitness by arm") && md.contains("| 0 | 1 | 2 | 3 | overall |"),
        "{md}"
    );
    assert!(md.contains("## Islands against standard"), "{md}");
    assert!(dir.path().join("fitness.svg").is_file());
    assert!(!dir.path().join("figure3.svg").exists());
    assert!(!dir.path().join("table.csv").exists());
    // A second run of the same experiment into the directory is a resume: nothing to do.
    let again = experiment::run(&e, dir.path(), &quiet).unwrap();
    assert_eq!((again.runs_run, again.runs_reused), (0, 5));
}

/// A task of a program's own: reach an output bias of 1, 2 or 3, one per instance.
struct Reach;

impl Task for Reach {
    fn instances(&self) -> usize {
        3
    }
    fn episode(&self, genome: &Genome, instance: usize, seed: Seed) -> f64 {
        let gene = genome.topology().gene(Connection::OutputBias).unwrap();
        let bias = genome.genes()[gene].effective();
        let noise: f64 = seed.rng().random_range(0.0..0.001);
        400.0 - 100.0 * (bias - (1 + instance) as f64).abs() + noise
    }
}

#[test]
fn a_task_of_ones_own_runs_through_run_task_and_is_refused_elsewhere() {
    let text = on_task("task = \"reach\"\ninstances = 3", 3);
    let e = Experiment::parse("reach.toml", &text).unwrap();
    assert_eq!((e.task(), e.instances()), ("reach", 3));
    let dir = tempfile::tempdir().unwrap();
    // The built-in runner cannot build it, and says so by name.
    let err = experiment::run(&e, dir.path(), &quiet).unwrap_err();
    assert!(matches!(err, ExperimentError::Invalid { .. }));
    assert!(err.to_string().contains("task = \"reach\""), "{err}");
    let one = tempfile::tempdir().unwrap();
    let four = tempfile::tempdir().unwrap();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    pool(1)
        .install(|| experiment::run_task(&e, &Reach, one.path(), &quiet))
        .unwrap();
    pool(4)
        .install(|| experiment::run_task(&e, &Reach, four.path(), &quiet))
        .unwrap();
    assert_eq!(
        crate::snapshot::snapshot(one.path()),
        crate::snapshot::snapshot(four.path())
    );
    let md = write_report(one.path()).unwrap().markdown;
    assert!(md.contains("Task `reach`, 3 instances"), "{md}");
    // A task whose instances are not the file's is refused before anything is written.
    let wrong = Experiment::parse(
        "reach.toml",
        &text.replace("instances = 3", "instances = 4"),
    );
    let wrong = wrong.unwrap();
    let empty = tempfile::tempdir().unwrap();
    let err = experiment::run_task(&wrong, &Reach, empty.path(), &quiet).unwrap_err();
    assert_eq!(
        err.to_string(),
        "reach.toml: instances = 4: but the task given has 3"
    );
    assert_eq!(std::fs::read_dir(empty.path()).unwrap().count(), 0);
    // The paper's experiment is not run on another task, even one of nine instances.
    let table1 = Experiment::table1();
    let err = experiment::run_task(&table1, &Reach, empty.path(), &quiet).unwrap_err();
    assert!(
        err.to_string()
            .contains("task = \"box-pushing\": is a built-in task"),
        "{err}"
    );
}

#[test]
fn a_tasks_keys_are_checked_by_name() {
    let refused = |head: &str| match Experiment::parse("t.toml", &on_task(head, 3)) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("{head} was accepted"),
    };
    assert_eq!(
        refused("task = \"mine\""),
        "t.toml: task = \"mine\": is no built-in task (\"box-pushing\", \"synthetic\"): a task \
         of your own needs instances = N"
    );
    assert_eq!(
        refused("task = \"synthetic\"\ninstances = 3"),
        "t.toml: instances = 3: task \"synthetic\" has 4 of its own: leave instances out"
    );
    assert!(refused("task = \"my task\"\ninstances = 3").contains("task = \"my task\": must be"));
    assert!(refused("task = \"mine\"\ninstances = 0").contains("instances = 0"));
    let with_world =
        on_task("task = \"mine\"\ninstances = 3", 3) + "\n[world]\nbox_radius = 22.0\n";
    let world = Experiment::parse("t.toml", &with_world)
        .unwrap_err()
        .to_string();
    assert!(
        world.contains("only the box-pushing task has a world"),
        "{world}"
    );
    // A position beyond the task's instances names its arm.
    let beyond = Experiment::parse("t.toml", &on_task("task = \"mine\"\ninstances = 1", 1));
    assert!(beyond.unwrap_err().to_string().contains("arms."));
}
