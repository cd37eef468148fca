//! An experiment file: TOML in, a validated [`Experiment`] out, refused whole (file, key and
//! value named) before anything runs.

use super::ExperimentError;
use crate::evolve::EaParams;
use crate::khepera::{StartPosition, World, WorldParams};
use crate::network::Topology;
use crate::protocol::{Champion, ParamError, Plan, Protocol, Setup};
use crate::seed::Seed;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The paper's two protocols, 8 runs each: the settings of Table 1, built in so that
/// `islands reproduce` needs no file.
pub const TABLE1: &str = include_str!("../../experiments/table1.toml");

/// The paper's task, the default: push the box up the corridor ([`crate::task::BoxPushing`]).
pub const BOX_PUSHING: &str = "box-pushing";

/// The cheap task of easy and hard instances ([`crate::evolve::synthetic::Synthetic`]).
pub const SYNTHETIC: &str = "synthetic";

/// The most instances of a task of one's own. \[default\]
pub const MAX_INSTANCES: usize = 10_000;

fn box_pushing() -> String {
    BOX_PUSHING.to_owned()
}

fn is_box_pushing(task: &str) -> bool {
    task == BOX_PUSHING
}

/// An experiment file as written. Every scientific parameter must be stated; only the world
/// may be partial (its missing keys keep [`WorldParams::default`]), and the task may be left
/// out (the paper's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentFile {
    /// The task the runs learn: [`BOX_PUSHING`] (the default, left out of files), [`SYNTHETIC`],
    /// or the name of a task of a program's own, run by [`super::run_task`], which then
    /// needs `instances`.
    #[serde(default = "box_pushing", skip_serializing_if = "is_box_pushing")]
    task: String,
    /// The instances of a task of one's own (a built-in task has its own number).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    instances: Option<usize>,
    seed: u64,
    final_trials: u32,
    /// How each run's champion is chosen; none: the final population's best.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    champion: Option<Champion>,
    ea: EaParams,
    network: Topology,
    /// The box-pushing task's world: partial as written, whole once validated (so that the
    /// copy beside the results states every number); absent for any other task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    world: Option<WorldParams>,
    arms: BTreeMap<String, Arm>,
}

/// The most runs of an arm. \[default\]
pub const MAX_RUNS: u32 = 10_000;

/// The longest name of an arm (it names a directory). \[default\]
pub const MAX_ARM_NAME: usize = 64;

/// One arm of an experiment: a protocol and how many runs of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Arm {
    /// 1 to [`MAX_RUNS`].
    pub runs: u32,
    /// Keys of the experiment's `[ea]` this arm sets otherwise (`[arms.NAME.ea]`), each
    /// replacing the experiment's value whole: for arms that differ in their EA, such as
    /// their selection.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ea: Option<toml::Table>,
    #[serde(flatten)]
    pub protocol: Protocol,
}

/// A validated experiment: its arms can run, and nothing in a run can fail.
#[derive(Clone)]
pub struct Experiment {
    /// Where it came from, for messages.
    origin: String,
    file: ExperimentFile,
    setup: Setup,
    world: World,
    /// The task's instances, which the arms' positions number.
    instances: usize,
    /// Each arm's protocol, checked: by arm name, the same names as `file.arms`.
    plans: BTreeMap<String, Plan>,
}

/// Its origin and parameters; not the built world, whose bitmap is 31 KB.
impl std::fmt::Debug for Experiment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Experiment")
            .field("origin", &self.origin)
            .field("file", &self.file)
            .finish_non_exhaustive()
    }
}

/// `runs` if it is 1 to [`MAX_RUNS`].
fn runs_in_range(runs: u32) -> Result<(), ParamError> {
    crate::protocol::one_to("runs", runs, MAX_RUNS, MAX_RUNS)
}

/// The experiment's EA with an arm's `changes`, each key replacing the experiment's value.
fn arm_ea(ea: &EaParams, changes: &toml::Table) -> Result<EaParams, ParamError> {
    let mut table = toml::Table::try_from(ea).expect("EA parameters always serialise");
    for (key, value) in changes {
        if !table.contains_key(key) {
            return Err(ParamError::new(
                key,
                value,
                "is not a key of [ea]: an arm may set only those",
            ));
        }
        table.insert(key.clone(), value.clone());
    }
    let ea = EaParams::deserialize(table).map_err(|e| {
        let problem = e.to_string();
        let joined = |items: Vec<String>| items.join(", ");
        ParamError::new(
            joined(changes.keys().cloned().collect()),
            joined(changes.values().map(toml::Value::to_string).collect()),
            problem.trim().replace('\n', " "),
        )
    })?;
    ea.validate()?;
    Ok(ea)
}

/// The instances of a built-in task, by name; `None` for a task of one's own.
pub(crate) fn builtin_instances(task: &str) -> Option<usize> {
    match task {
        BOX_PUSHING => Some(StartPosition::COUNT),
        SYNTHETIC => Some(crate::evolve::Task::instances(
            &crate::evolve::synthetic::Synthetic,
        )),
        _ => None,
    }
}

/// The number of instances of the file's task: a built-in task's own, or the file's
/// `instances` for a task of one's own. Only the box-pushing task has a world.
fn task_instances(file: &ExperimentFile) -> Result<usize, ParamError> {
    let task = file.task.as_str();
    let builtin = builtin_instances(task);
    if task != BOX_PUSHING && file.world.is_some() {
        return Err(ParamError::new(
            "world",
            format!("(for task {task:?})"),
            "only the box-pushing task has a world: leave [world] out",
        ));
    }
    match (builtin, file.instances) {
        (Some(n), None) => Ok(n),
        (Some(n), Some(given)) => Err(ParamError::new(
            "instances",
            given,
            format!("task {task:?} has {n} of its own: leave instances out"),
        )),
        (None, _) if !named(task) => Err(ParamError::new(
            "task",
            format!("{task:?}"),
            format!(
                "must be {BOX_PUSHING:?}, {SYNTHETIC:?} or a task of your own, named by 1 to \
                 {MAX_ARM_NAME} letters, digits, '_' or '-'"
            ),
        )),
        (None, None) => Err(ParamError::new(
            "task",
            format!("{task:?}"),
            format!(
                "is no built-in task ({BOX_PUSHING:?}, {SYNTHETIC:?}): a task of your own needs \
                 instances = N"
            ),
        )),
        (None, Some(n)) => {
            crate::protocol::one_to("instances", n, MAX_INSTANCES, MAX_INSTANCES)?;
            Ok(n)
        }
    }
}

/// Whether `name` can name an arm (a directory) or a task: 1 to [`MAX_ARM_NAME`] letters,
/// digits, `_` or `-`.
fn named(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= MAX_ARM_NAME
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// An arm's key in the seed tree: FNV-1a of its name, so that adding or renaming one arm
/// leaves the others' runs as they were.
fn arm_key(name: &str) -> u64 {
    crate::seed::fnv1a(name.bytes())
}

impl Experiment {
    /// Parses and validates an experiment file's text; `origin` (its path) names it in errors.
    pub fn parse(origin: &str, text: &str) -> Result<Self, ExperimentError> {
        let file: ExperimentFile = toml::from_str(text).map_err(|e| ExperimentError::Syntax {
            file: origin.to_owned(),
            problem: crate::files::toml_problem(text, &e),
        })?;
        Experiment::validated(origin, file)
    }

    /// Reads and validates an experiment file.
    pub fn load(path: &Path) -> Result<Self, ExperimentError> {
        let text = crate::files::read_text(path)?;
        Experiment::parse(&path.display().to_string(), &text)
    }

    /// The committed `experiments/table1.toml`: the paper's standard and island protocols,
    /// 8 runs each.
    pub fn table1() -> Self {
        Experiment::parse("experiments/table1.toml", TABLE1)
            .expect("the committed table1.toml is valid (a test checks it)")
    }

    fn validated(origin: &str, mut file: ExperimentFile) -> Result<Self, ExperimentError> {
        let invalid = |error: ParamError| ExperimentError::Invalid {
            file: origin.to_owned(),
            error,
        };
        let setup = Setup {
            ea: file.ea.clone(),
            network: file.network,
            final_trials: file.final_trials,
            champion: file.champion,
        };
        setup.validate().map_err(invalid)?;
        let instances = task_instances(&file).map_err(invalid)?;
        if file.task == BOX_PUSHING {
            file.world.get_or_insert_with(WorldParams::default);
        }
        let params = file.world.clone().unwrap_or_default();
        let world = World::new(&params).map_err(|e| invalid(e.under("world.")))?;
        if file.arms.is_empty() {
            return Err(invalid(ParamError::new(
                "arms",
                "{}",
                "must hold at least one arm, as [arms.NAME]",
            )));
        }
        let mut plans = BTreeMap::new();
        for (name, arm) in &file.arms {
            if !named(name) {
                let shown: String = name.chars().take(MAX_ARM_NAME).collect();
                return Err(invalid(ParamError::new(
                    "arms",
                    format!(
                        "{shown:?}{}",
                        if shown.len() < name.len() { "..." } else { "" }
                    ),
                    format!(
                        "an arm's name must be 1 to {MAX_ARM_NAME} letters, digits, '_' or '-': it names a directory"
                    ),
                )));
            }
            runs_in_range(arm.runs).map_err(|e| invalid(e.under(&format!("arms.{name}."))))?;
            let setup = match &arm.ea {
                Some(changes) => Setup {
                    ea: arm_ea(&file.ea, changes)
                        .map_err(|e| invalid(e.under(&format!("arms.{name}.ea."))))?,
                    ..setup.clone()
                },
                None => setup.clone(),
            };
            let plan = Plan::new(&setup, &arm.protocol, instances, &format!("arms.{name}."))
                .map_err(invalid)?;
            plans.insert(name.clone(), plan);
        }
        Ok(Experiment {
            origin: origin.to_owned(),
            file,
            setup,
            world,
            instances,
            plans,
        })
    }

    /// The same experiment with `runs` runs of every arm.
    pub fn with_runs(mut self, runs: u32) -> Result<Self, ExperimentError> {
        if let Err(error) = runs_in_range(runs) {
            return Err(ExperimentError::Invalid {
                file: self.origin,
                error,
            });
        }
        for arm in self.file.arms.values_mut() {
            arm.runs = runs;
        }
        Ok(self)
    }

    /// The same experiment in another world, validated.
    pub fn with_world(self, world: WorldParams) -> Result<Self, ExperimentError> {
        let mut file = self.file;
        file.world = Some(world);
        Experiment::validated(&self.origin, file)
    }

    /// The same experiment with only the arm `name`; `None` if it has no such arm.
    pub fn only_arm(mut self, name: &str) -> Option<Self> {
        let arm = self.file.arms.remove(name)?;
        let plan = self.plans.remove(name)?;
        self.file.arms = BTreeMap::from([(name.to_owned(), arm)]);
        self.plans = BTreeMap::from([(name.to_owned(), plan)]);
        Some(self)
    }

    /// The world's parameters as the experiment states them.
    pub fn world_params(&self) -> &WorldParams {
        self.world.params()
    }

    /// The same experiment with another seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.file.seed = seed;
        self
    }

    /// Where it came from: the path it was read from.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    pub fn seed(&self) -> u64 {
        self.file.seed
    }

    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// The world of the box-pushing task (the default world for any other task).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The task the runs learn, by name: [`BOX_PUSHING`], [`SYNTHETIC`] or a task of one's own.
    pub fn task(&self) -> &str {
        &self.file.task
    }

    /// The task's instances, which the arms' positions number.
    pub fn instances(&self) -> usize {
        self.instances
    }

    /// The arms, by name.
    pub fn arms(&self) -> impl ExactSizeIterator<Item = (&str, &Arm)> {
        self.file.arms.iter().map(|(n, a)| (n.as_str(), a))
    }

    pub fn arm(&self, name: &str) -> Option<&Arm> {
        self.file.arms.get(name)
    }

    /// The arms with their checked protocols, by name.
    pub fn plans(&self) -> impl Iterator<Item = (&str, &Arm, &Plan)> {
        self.file
            .arms
            .iter()
            .zip(self.plans.values())
            .map(|((n, a), p)| (n.as_str(), a, p))
    }

    /// Runs of every arm together.
    pub fn total_runs(&self) -> u64 {
        self.file.arms.values().map(|a| u64::from(a.runs)).sum()
    }

    /// The seed of run `run` of arm `arm`: a function of the experiment's seed, the arm's name
    /// and the run's index alone.
    pub fn run_seed(&self, arm: &str, run: u32) -> Seed {
        Seed::new(self.file.seed)
            .child(arm_key(arm))
            .child(u64::from(run))
    }

    /// The experiment with every parameter stated, world included: the copy kept beside its
    /// results, which reads back as the same experiment.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.file).expect("an experiment always serialises")
    }

    /// Whether `other` runs exactly the same runs; where it comes from does not matter.
    pub fn same_as(&self, other: &Experiment) -> bool {
        self.file == other.file
    }

    /// Whether `other` is this experiment with other numbers of runs (a run is a function of
    /// the experiment, its arm and its index alone, so runs can be added to it).
    pub fn same_but_runs(&self, other: &Experiment) -> bool {
        let mut file = other.file.clone();
        for (name, arm) in file.arms.iter_mut() {
            if let Some(mine) = self.file.arms.get(name) {
                arm.runs = mine.runs;
            }
        }
        self.file == file
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::{HOP_PROBABILITY, PAPER_RUNS, SEEDED_RUNS};

    const HOPPING: &str = include_str!("../../experiments/hopping.toml");
    const SEEDED: &str = include_str!("../../experiments/seeded.toml");
    const NO_TARGET: &str = include_str!("../../experiments/table1-no-target.toml");
    const SEEDING: &str = include_str!("../../experiments/seeding.toml");
    const COMPARE: &str = include_str!("../../experiments/compare.toml");
    const SPLIT: &str = include_str!("../../experiments/split-hidden.toml");

    #[test]
    fn the_comparison_gives_every_arm_the_same_episodes_no_target_and_the_papers_ea() {
        let e = Experiment::parse("compare.toml", COMPARE).unwrap();
        assert_eq!(e.arms().len(), 9);
        assert!(e.setup().champion.is_some());
        for (name, arm, plan) in e.plans() {
            assert_eq!(arm.runs, 30, "{name}");
            let (budget, targets) = match &arm.protocol {
                Protocol::Standard(s) => (s.max_episodes, vec![s.target]),
                Protocol::Islands(i) => (i.phase2.max_episodes, vec![i.target, i.phase2.target]),
                Protocol::Adaptive(a) => (a.phase2.max_episodes, vec![a.target, a.phase2.target]),
                Protocol::MapElites(m) => (m.max_episodes, vec![]),
                Protocol::Seeded(_) => panic!("{name}: no seeded arm"),
            };
            assert_eq!(budget, Some(120_000), "{name}");
            assert!(targets.iter().all(|t| *t == f64::INFINITY), "{name}");
            // Only the selection differs from the paper's EA.
            let ea = EaParams {
                selection: crate::evolve::Selection::Tournament,
                ..plan.setup().ea.clone()
            };
            assert_eq!(ea, EaParams::default(), "{name}");
        }
    }

    /// Table 1 with a champion rule and a third arm whose EA selects by lexicase, with `extra`
    /// lines in that arm's `[ea]`.
    fn with_lexicase_arm(extra: &str) -> String {
        TABLE1.replace(
            "final_trials = 100\n",
            "final_trials = 100\nchampion = { candidates = 10, trials = 10 }\n",
        ) + "\n[arms.lexicase]\nprotocol = \"standard\"\nruns = 2\npopulation = 90\n\
             positions = [0, 1, 2, 3, 4, 5, 6, 7, 8]\nmax_births = 100000\n\
             max_episodes = 150000\ntarget = inf\n\
             [arms.lexicase.ea]\nselection = { method = \"lexicase\" }\n"
            + extra
    }

    #[test]
    fn an_arm_may_set_keys_of_the_ea_and_an_experiment_a_champion_rule() {
        use crate::evolve::Selection;
        let e = Experiment::parse("x.toml", &with_lexicase_arm("")).unwrap();
        let plans: Vec<_> = e.plans().map(|(n, _, p)| (n, p.setup().clone())).collect();
        assert_eq!(plans.len(), 3);
        for (name, setup) in &plans {
            let expected = if *name == "lexicase" {
                Selection::Lexicase
            } else {
                Selection::Tournament
            };
            assert_eq!(setup.ea.selection, expected, "{name}");
            assert_eq!(setup.ea.retrials, 10);
            assert_eq!(
                setup.champion,
                Some(Champion {
                    candidates: 10,
                    trials: 10
                })
            );
        }
        let Protocol::Standard(s) = &e.arm("lexicase").unwrap().protocol else {
            panic!("a standard arm")
        };
        assert_eq!(s.max_episodes, Some(150_000));
        // The copy kept beside the results states it all and reads back the same.
        let copy = Experiment::parse("copy.toml", &e.to_toml()).unwrap();
        assert!(copy.same_as(&e));
        // A key [ea] does not have, or a bad value, is named under the arm.
        let err = |extra: &str| {
            Experiment::parse("x.toml", &with_lexicase_arm(extra))
                .unwrap_err()
                .to_string()
        };
        let unknown = err("retrails = 3\n");
        assert!(
            unknown.contains("x.toml") && unknown.contains("arms.lexicase.ea.retrails"),
            "{unknown}"
        );
        let bad = err("retrials = 0\n");
        assert!(bad.contains("arms.lexicase.ea.retrials = 0"), "{bad}");
        let wrong = err("crowding_factor = \"three\"\n");
        assert!(
            wrong.contains("arms.lexicase.ea.crowding_factor"),
            "{wrong}"
        );
        assert!(!wrong.contains('\n'), "{wrong}");
    }

    #[test]
    fn an_experiment_can_move_to_another_world_and_keep_one_arm() {
        let t = Experiment::table1();
        let p = WorldParams {
            box_slot_offset: 55.0,
            ..WorldParams::default()
        };
        let moved = t.clone().with_world(p.clone()).unwrap();
        assert_eq!(moved.world_params(), &p);
        assert!(!moved.same_as(&t));
        let bad = WorldParams {
            box_radius: -1.0,
            ..WorldParams::default()
        };
        let e = t.clone().with_world(bad).unwrap_err().to_string();
        assert!(e.contains("world.box_radius = -1"), "{e}");
        let standard = t.clone().only_arm("standard").unwrap();
        assert_eq!(standard.arms().len(), 1);
        assert_eq!(standard.run_seed("standard", 3), t.run_seed("standard", 3));
        assert!(t.only_arm("nonesuch").is_none());
    }

    #[test]
    fn the_committed_experiments_state_the_papers_settings() {
        let t = Experiment::table1();
        assert_eq!(t.setup(), &Setup::paper());
        assert_eq!(t.world().params(), &WorldParams::default());
        let arms: Vec<(&str, u32)> = t.arms().map(|(n, a)| (n, a.runs)).collect();
        assert_eq!(arms, [("islands", PAPER_RUNS), ("standard", PAPER_RUNS)]);
        assert_eq!(
            t.arm("standard").unwrap().protocol,
            Protocol::paper_standard()
        );
        assert_eq!(
            t.arm("islands").unwrap().protocol,
            Protocol::paper_islands(0.0)
        );

        let h = Experiment::parse("hopping.toml", HOPPING).unwrap();
        assert_eq!(h.setup(), &Setup::paper());
        assert_eq!(
            h.arm("islands").unwrap().protocol,
            Protocol::paper_islands(0.0)
        );
        assert_eq!(
            h.arm("hopping").unwrap().protocol,
            Protocol::paper_islands(HOP_PROBABILITY)
        );

        let s = Experiment::parse("seeded.toml", SEEDED).unwrap();
        assert_eq!(s.setup(), &Setup::paper());
        let arm = s.arm("seeded").unwrap();
        assert_eq!(
            (arm.runs, &arm.protocol),
            (SEEDED_RUNS, &Protocol::paper_seeded())
        );
    }

    #[test]
    fn the_variants_of_table1_change_only_what_they_say() {
        let paper = Experiment::table1();
        let no_target = Experiment::parse("table1-no-target.toml", NO_TARGET).unwrap();
        assert_eq!(no_target.setup(), &Setup::paper());
        let unbounded = |mut p: Protocol| {
            match &mut p {
                Protocol::Standard(e) => e.target = f64::INFINITY,
                Protocol::Islands(i) => {
                    i.target = f64::INFINITY;
                    i.phase2.target = f64::INFINITY;
                }
                Protocol::Seeded(_) | Protocol::MapElites(_) | Protocol::Adaptive(_) => {
                    unreachable!("table1 has standard and island arms")
                }
            }
            p
        };
        for (name, arm) in paper.arms() {
            let variant = no_target.arm(name).unwrap();
            assert_eq!(variant.runs, arm.runs);
            assert_eq!(variant.protocol, unbounded(arm.protocol.clone()), "{name}");
        }
        assert_eq!(no_target.arms().count(), 2);

        // The split-hidden variant: Table 1's arms, seed and EA, another network.
        let split = Experiment::parse("split-hidden.toml", SPLIT).unwrap();
        let network = crate::network::Topology {
            hidden: 2,
            split_hidden: true,
            ..Default::default()
        };
        assert_eq!(
            split.setup(),
            &Setup {
                network,
                ..Setup::paper()
            }
        );
        assert_eq!(split.seed(), paper.seed());
        assert!(split.arms().eq(paper.arms()));

        let seeding = Experiment::parse("seeding.toml", SEEDING).unwrap();
        assert_eq!(seeding.setup(), &Setup::paper());
        assert_eq!(seeding.arm("standard"), paper.arm("standard"));
        for k in 0..9 {
            let arm = seeding.arm(&format!("seeded-{k}")).unwrap();
            let Protocol::Seeded(mut from_k) = arm.protocol.clone() else {
                panic!("seeded-{k} is not seeded");
            };
            assert_eq!(from_k.seed.positions, [k]);
            // From position 5 it is the paper's seeded arm.
            from_k.seed.positions = vec![5];
            assert_eq!(
                Protocol::Seeded(from_k),
                Protocol::paper_seeded(),
                "seeded-{k}"
            );
            assert_eq!(arm.runs, SEEDED_RUNS);
        }
        assert_eq!(seeding.arms().count(), 10);
    }

    #[test]
    fn the_copy_reads_back_as_the_same_experiment() {
        let t = Experiment::table1();
        let copy = Experiment::parse("copy.toml", &t.to_toml()).unwrap();
        assert!(copy.same_as(&t));
        assert!(!copy.same_as(&t.clone().with_seed(99)));
        assert!(!copy.same_as(&t.clone().with_runs(2).unwrap()));
        assert!(
            t.to_toml().contains("[world.right_wall]"),
            "the world is stated in full"
        );
    }

    #[test]
    fn run_seeds_depend_on_the_experiment_seed_the_arm_and_the_run_only() {
        let t = Experiment::table1();
        let s = t.run_seed("standard", 3);
        assert_eq!(s, t.clone().with_runs(1).unwrap().run_seed("standard", 3));
        assert_ne!(s, t.run_seed("standard", 4));
        assert_ne!(s, t.run_seed("islands", 3));
        assert_ne!(s, t.clone().with_seed(2).run_seed("standard", 3));
    }

    fn refused(text: &str) -> String {
        Experiment::parse("table1.toml", text)
            .unwrap_err()
            .to_string()
    }

    /// `TABLE1` with the line of `key` in table `[section]` (`""` for the top level)
    /// replaced by `line`.
    fn edit(section: &str, key: &str, line: &str) -> String {
        let mut current = String::new();
        let mut done = false;
        let lines: Vec<String> = TABLE1
            .lines()
            .map(|l| {
                if let Some(name) = l.strip_prefix('[') {
                    current = name.trim_end_matches(']').to_owned();
                }
                let is_key = l.split('=').next().map(str::trim) == Some(key);
                if !done && current == section && is_key {
                    done = true;
                    line.to_owned()
                } else {
                    l.to_owned()
                }
            })
            .collect();
        assert!(done, "table1.toml has no {key} in [{section}]");
        lines.join("\n")
    }

    #[test]
    fn bad_files_are_refused_naming_file_key_and_value() {
        let islands = "arms.islands";
        let e = refused(&edit(islands, "size", "size = 1"));
        assert_eq!(e, "table1.toml: arms.islands.size = 1: must be at least 2");
        let e = refused(&edit(islands, "hop_probability", "hop_probability = 1.5"));
        assert_eq!(
            e,
            "table1.toml: arms.islands.hop_probability = 1.5: must be a probability in [0, 1]"
        );
        let e = refused(&edit("ea", "tournament_size", "tournament_size = 30"));
        assert_eq!(
            e,
            "table1.toml: ea.tournament_size = 30: must not exceed the population, arms.islands.size = 25"
        );
        let e = refused(&edit("arms.standard", "max_births", "max_birth = 4410"));
        assert!(e.starts_with("table1.toml: line "), "{e}");
        assert!(e.contains("unknown field `max_birth`"), "{e}");
        let e = refused(&edit("ea", "crowding_factor", "crowding_factr = 3"));
        assert!(e.contains("unknown field `crowding_factr`"), "{e}");
        let e = refused(&edit(islands, "merge_best", ""));
        assert!(e.contains("missing field `merge_best`"), "{e}");
        let e = refused(&edit(islands, "protocol", "protocol = \"island\""));
        assert!(e.contains("unknown variant `island`"), "{e}");
        let e = refused(&edit("arms.standard", "runs", "runs = 0"));
        assert_eq!(e, "table1.toml: arms.standard.runs = 0: must be 1 to 10000");
        let e = refused(&edit("arms.standard", "population", "population = 1"));
        assert_eq!(
            e,
            "table1.toml: arms.standard.population = 1: must be at least 2"
        );
        let e = refused(&edit("arms.islands.phase2", "target", "target = nan"));
        assert_eq!(
            e,
            "table1.toml: arms.islands.phase2.target = NaN: must be a number"
        );
        let e = refused(&format!("{TABLE1}\n[world]\nbox_radius = -1.0\n"));
        assert_eq!(
            e,
            "table1.toml: world.box_radius = -1: must be more than 2 and at most 100 mm"
        );
        let e = refused(&TABLE1.replace("[arms.standard]", "[arms.\"a b\"]"));
        assert!(
            e.starts_with("table1.toml: arms = \"a b\": an arm's name"),
            "{e}"
        );
        let long = "x".repeat(300);
        let e = refused(&TABLE1.replace("[arms.standard]", &format!("[arms.{long}]")));
        assert!(e.contains(&format!("arms = \"{}\"...", &long[..64])), "{e}");
        let e = refused(&edit("", "final_trials", "final_trials = 0"));
        assert_eq!(e, "table1.toml: final_trials = 0: must be 1 to 100000");
        let e = Experiment::table1().with_runs(0).unwrap_err().to_string();
        assert_eq!(e, "experiments/table1.toml: runs = 0: must be 1 to 10000");
        let e = Experiment::table1()
            .with_runs(u32::MAX)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "experiments/table1.toml: runs = 4294967295: must be 1 to 10000"
        );
    }

    #[test]
    fn a_partial_world_keeps_the_world_defaults() {
        let e = Experiment::parse("t.toml", &format!("{TABLE1}\n[world]\nbox_radius = 22.0\n"))
            .unwrap();
        assert_eq!(e.world().params().box_radius, 22.0);
        assert_eq!(
            e.world().params().box_slot_offset,
            WorldParams::default().box_slot_offset
        );
    }
}
