//! Records for the tables' tests: a run whose final best scores given values per position;
//! an island run whose C, D and origins are known; and the results of Table 1's experiment,
//! its island and standard arms of 8 runs, those not given counted missing.

use crate::evolve::{InstanceFitness, Termination};
use crate::experiment::Experiment;
use crate::experiment::RunRecord;
use crate::experiment::record::GeneSource;
use crate::experiment::runner::{ArmResults, Results};
use crate::protocol::{IslandOutcome, IslandsOutcome};

/// A record whose final best scores `per_position`.
pub(super) fn record(arm: &str, protocol: &str, run: u32, per_position: [f64; 9]) -> RunRecord {
    RunRecord {
        format: "islands-run".into(),
        version: crate::experiment::record::VERSION,
        arm: arm.into(),
        protocol: serde_json::from_value(serde_json::json!(protocol)).unwrap(),
        run,
        experiment_seed: 1,
        seed: 2,
        termination: Termination::BirthBudget,
        births: 10,
        episodes: 100,
        final_episodes: 900,
        evolved_on: (0..9).collect(),
        best_fitness: 300.0,
        final_fitness: per_position.iter().sum::<f64>() / 9.0,
        final_per_instance: per_position
            .iter()
            .enumerate()
            .map(|(instance, &fitness)| InstanceFitness {
                instance,
                fitness,
                trials: 100,
            })
            .collect(),
        gene_sources: vec![],
        islands: None,
        seeded: None,
        map_elites: None,
        champion: None,
        files: crate::experiment::record::Companions {
            history: String::new(),
            controller: String::new(),
        },
    }
}

/// An island run: island k scores `c + k` at home and contributes `d + k` at best; the
/// top of the merged population comes from island `top`, whose genes fill it.
pub(super) fn island_run(run: u32, c: f64, d: f64, top: usize) -> RunRecord {
    let mut r = record("islands", "islands", run, [200.0 + f64::from(run); 9]);
    let islands = (0..9)
        .map(|k| IslandOutcome {
            island: k,
            positions: vec![k],
            termination: Termination::TargetReached,
            children: 5,
            births: 5,
            emigrants: 0,
            immigrants: 0,
            episodes: 50,
            best_fitness: c + k as f64,
            best_per_instance: vec![],
            best_after_merge: d + k as f64 - 1.0,
            contributed_best: d + k as f64,
            contributed_top_rank: if k == top { 0 } else { 5 + k },
            contributed_best_checked: d + k as f64 - 20.0,
        })
        .collect();
    let merged = (0..9)
        .map(|k| crate::protocol::MergedMember {
            island: k,
            island_rank: 0,
            island_fitness: c + k as f64,
            fitness: d + k as f64,
            trials: 10,
            rank: if k == top { 0 } else { 5 + k },
            fitness_checked: d + k as f64 - 20.0,
        })
        .collect();
    r.islands = Some(IslandsOutcome {
        islands,
        merged,
        phase2_births: 3,
        check_episodes: 700,
        probe: None,
    });
    r.gene_sources = (0..9)
        .map(|k| GeneSource {
            source: format!("island {k}"),
            population: if k == top { 0.6 } else { 0.05 },
            best: if k == top { 1.0 } else { 0.0 },
        })
        .collect();
    r
}

pub(super) fn results(standard: Vec<RunRecord>, islands: Vec<RunRecord>) -> Results {
    let experiment = Experiment::table1();
    let arm = |name: &str, records: Vec<RunRecord>| ArmResults {
        name: name.into(),
        arm: experiment.arm(name).unwrap().clone(),
        missing: (records.len() as u32..8).collect(),
        records,
    };
    Results {
        arms: vec![arm("islands", islands), arm("standard", standard)],
        experiment,
    }
}
