//! What a run leaves on disk: its record (JSON), its fitness history (CSV) and its best
//! controller, made from the protocol's [`RunOutcome`].

use crate::controller::{ControllerFile, Origin};
use crate::evolve::{Evaluation, InstanceFitness, Termination};
use crate::protocol::{
    ChampionOutcome, Detail, IslandsOutcome, MapElitesOutcome, Protocol, ProtocolKind, RunOutcome,
    SeededOutcome,
};
use serde::{Deserialize, Serialize};

/// The `format` field of every run record.
pub const FORMAT: &str = "islands-run";
/// The version of the record format this build writes. (2: the digests of the companion
/// files; 3: the merge's check with at least 10 trials a position, and, optional and absent
/// from the paper's protocols' records, the champion rule's choice, a MAP-Elites archive's
/// elites and the adaptive protocol's probe; 4: every fitness on one instance is an
/// [`InstanceFitness`], under `final_per_instance` and `best_per_instance`.)
pub const VERSION: u32 = 4;
/// The versions this build reads: version 3's names (`final_per_position`,
/// `best_per_position`, `position`, and `mean` in MAP-Elites' elites) are read as version
/// 4's, so that a results directory of version 3 still reports and resumes. Its records are
/// kept as they are; the runs added to it are written in version 4.
pub const READS: std::ops::RangeInclusive<u32> = 3..=VERSION;

/// The header of every history file.
pub const HISTORY_HEADER: &str = "phase,population,births,episodes,best_fitness,mean_fitness";

/// One finished run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`] when written; any of [`READS`] when read.
    pub version: u32,
    pub arm: String,
    pub protocol: ProtocolKind,
    /// The run's index in its arm, from 0.
    pub run: u32,
    /// The experiment's seed, and the run's own (derived from it, the arm and the run).
    pub experiment_seed: u64,
    pub seed: u64,
    /// Why the last phase stopped.
    pub termination: Termination,
    /// Births of every phase and island.
    pub births: u64,
    /// Episodes of evolution, every trial included.
    pub episodes: u64,
    /// Episodes of the final fresh evaluation, on top of those.
    pub final_episodes: u64,
    /// The positions the final population evolved on, and the champion's fitness as the EA
    /// measured it: on those positions for the paper's protocols and the standard one with
    /// any selection; on its own position for a MAP-Elites elite.
    pub evolved_on: Vec<usize>,
    pub best_fitness: f64,
    /// The final best's fresh evaluation: the mean over all positions, and each position's.
    pub final_fitness: f64,
    #[serde(alias = "final_per_position")]
    pub final_per_instance: Vec<InstanceFitness>,
    /// Where the final population's genes came from, source by source.
    pub gene_sources: Vec<GeneSource>,
    /// The island protocol's phase 1 and merge.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub islands: Option<IslandsOutcome>,
    /// The seeded protocol's seed.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub seeded: Option<SeededOutcome>,
    /// A MAP-Elites run's elites at the end.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub map_elites: Option<MapElitesOutcome>,
    /// How the champion was chosen, when the experiment has a champion rule; its episodes
    /// come on top of evolution's.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub champion: Option<ChampionOutcome>,
    /// The digests of the files written beside the record, to tell a damaged one.
    pub files: Companions,
}

/// The digests (`fnv1a64:` and 16 hexadecimal digits) of a run's companion files, its
/// history and its controller.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Companions {
    pub history: String,
    pub controller: String,
}

/// A file's digest as a record keeps it: `fnv1a64:` and 16 hexadecimal digits.
pub(crate) fn digest(bytes: &[u8]) -> String {
    format!("fnv1a64:{:016x}", crate::seed::fnv1a(bytes.iter().copied()))
}

/// The share of a source's genes (by their island tags).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneSource {
    /// `all` (standard), `island 3`, or `seed` and `random` (seeded).
    pub source: String,
    /// Its share of all the final population's genes.
    pub population: f64,
    /// Its share of the final best's genes.
    pub best: f64,
}

fn episodes(e: &Evaluation) -> u64 {
    e.per_instance().map(|f| u64::from(f.trials)).sum()
}

/// Which run a record belongs to.
#[derive(Clone, Copy, Debug)]
pub struct RunId<'a> {
    pub arm: &'a str,
    pub run: u32,
    pub experiment_seed: u64,
    pub seed: u64,
}

impl RunRecord {
    /// The record of run `id`, whose companion files hold `files`.
    pub fn new(id: RunId, protocol: &Protocol, o: &RunOutcome, files: Companions) -> Self {
        let sources: Vec<String> = match protocol {
            Protocol::Standard(_) | Protocol::MapElites(_) => vec!["all".into()],
            Protocol::Islands(_) | Protocol::Adaptive(_) => (0..protocol.sources())
                .map(|i| format!("island {i}"))
                .collect(),
            Protocol::Seeded(_) => vec!["seed".into(), "random".into()],
        };
        let gene_sources = sources
            .into_iter()
            .zip(o.gene_share.iter().zip(&o.best_gene_share))
            .map(|(source, (&population, &best))| GeneSource {
                source,
                population,
                best,
            })
            .collect();
        let (islands, seeded, map_elites) = match &o.detail {
            Detail::Standard => (None, None, None),
            Detail::Islands(d) => (Some(d.clone()), None, None),
            Detail::Seeded(d) => (None, Some(d.clone()), None),
            Detail::MapElites(d) => (None, None, Some(d.clone())),
        };
        RunRecord {
            format: FORMAT.into(),
            version: VERSION,
            arm: id.arm.into(),
            protocol: protocol.kind(),
            run: id.run,
            experiment_seed: id.experiment_seed,
            seed: id.seed,
            termination: o.termination,
            births: o.births,
            episodes: o.episodes,
            final_episodes: episodes(&o.final_evaluation),
            evolved_on: o.evolved_on.clone(),
            best_fitness: o.best.fitness(),
            final_fitness: o.final_evaluation.fitness(),
            final_per_instance: o.final_evaluation.per_instance().collect(),
            gene_sources,
            islands,
            seeded,
            map_elites,
            champion: o.champion.clone(),
            files,
        }
    }

    /// The record as pretty JSON.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a record always serialises");
        s.push('\n');
        s
    }

    /// Parses a record and checks that it is the record of run `id` of an arm running
    /// `protocol` on a task of `instances` instances, shaped as that protocol's records are;
    /// the error says what is wrong.
    pub fn parse(
        text: &str,
        id: RunId,
        protocol: &Protocol,
        instances: usize,
    ) -> Result<Self, String> {
        #[derive(Deserialize)]
        struct Header {
            format: String,
            version: u32,
        }
        let h: Header = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if h.format != FORMAT || !READS.contains(&h.version) {
            return Err(format!(
                "format {:?} version {}: this build reads {FORMAT:?} versions {} to {}",
                h.format,
                h.version,
                READS.start(),
                READS.end()
            ));
        }
        let r: RunRecord = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let found = (r.arm.as_str(), r.run, r.experiment_seed, r.seed);
        let expected = (id.arm, id.run, id.experiment_seed, id.seed);
        if found != expected {
            return Err(format!(
                "it is the record of arm {} run {} (seeds {}, {}), not of arm {} run {} (seeds {}, {})",
                found.0, found.1, found.2, found.3, expected.0, expected.1, expected.2, expected.3
            ));
        }
        r.fits(protocol, instances)?;
        Ok(r)
    }

    /// Whether the record has the shape a run of `protocol` gives its record: the protocol's
    /// name, a gene source for each of its sources, known positions, and for an island run
    /// a record of each island, merged members from those islands, and for a seeded run its
    /// seed's record.
    fn fits(&self, protocol: &Protocol, instances: usize) -> Result<(), String> {
        let known =
            |mut positions: &mut dyn Iterator<Item = usize>, what: &str| match Iterator::find(
                &mut positions,
                |&p| p >= instances,
            ) {
                Some(p) => Err(format!(
                    "{what} names position {p}, beyond {}",
                    instances - 1
                )),
                None => Ok(()),
            };
        if self.protocol != protocol.kind() {
            return Err(format!(
                "its protocol is \"{}\", not \"{}\"",
                self.protocol,
                protocol.kind()
            ));
        }
        if self.gene_sources.len() != protocol.sources() {
            return Err(format!(
                "it has {} gene sources, not {}",
                self.gene_sources.len(),
                protocol.sources()
            ));
        }
        known(
            &mut self.final_per_instance.iter().map(|f| f.instance),
            "final_per_instance",
        )?;
        known(&mut self.evolved_on.iter().copied(), "evolved_on")?;
        match (protocol, &self.islands, &self.seeded) {
            (Protocol::Standard(_), None, None) => Ok(()),
            (Protocol::MapElites(_), None, None) if self.map_elites.is_some() => Ok(()),
            (Protocol::Adaptive(_), Some(i), None) if i.probe.is_none() => {
                Err("it has no probe, as an adaptive run has".into())
            }
            (Protocol::Islands(_) | Protocol::Adaptive(_), Some(i), None) => {
                let n = protocol.sources();
                if i.islands.len() != n || i.islands.iter().enumerate().any(|(k, r)| r.island != k)
                {
                    return Err(format!("its islands are not the {n} of the arm, in order"));
                }
                if let Some(m) = i.merged.iter().find(|m| m.island >= n) {
                    return Err(format!(
                        "a merged member comes from island {}, beyond {}",
                        m.island,
                        n - 1
                    ));
                }
                for r in &i.islands {
                    known(&mut r.positions.iter().copied(), "an island")?;
                    known(
                        &mut r.best_per_instance.iter().map(|f| f.instance),
                        "an island's best",
                    )?;
                }
                Ok(())
            }
            (Protocol::Seeded(_), None, Some(s)) => {
                known(&mut s.seed_positions.iter().copied(), "the seed")
            }
            _ => Err(format!(
                "its details are not those of a {} run",
                protocol.name()
            )),
        }
    }
}

/// One line of a history file, as [`history_csv`] writes it.
#[derive(Serialize)]
struct HistoryLine {
    phase: &'static str,
    population: usize,
    births: u64,
    episodes: u64,
    #[serde(serialize_with = "shortest")]
    best_fitness: f64,
    #[serde(serialize_with = "shortest")]
    mean_fitness: f64,
}

/// A fitness as Rust prints it: the shortest decimal that reads back as the same double,
/// without an exponent (`325`, `312.75`), as history files have always held it.
fn shortest<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(v)
}

/// The run's fitness history as CSV: [`HISTORY_HEADER`], then a row per population at its
/// start and after each birth (after each round of births on the islands).
pub fn history_csv(o: &RunOutcome) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::with_capacity(48 * (o.history.len() + 1)));
    let written = w.write_record(HISTORY_HEADER.split(',')).and_then(|()| {
        o.history.iter().try_for_each(|r| {
            w.serialize(HistoryLine {
                phase: r.phase.name(),
                population: r.population,
                births: r.births,
                episodes: r.episodes,
                best_fitness: r.best_fitness,
                mean_fitness: r.mean_fitness,
            })
        })
    });
    written.expect("writing CSV into memory cannot fail");
    let bytes = w.into_inner().expect("a buffer in memory flushes");
    String::from_utf8(bytes).expect("the CSV of names and numbers is UTF-8")
}

/// The run's best as a controller file.
pub fn controller(id: RunId, o: &RunOutcome) -> ControllerFile {
    let origin = Origin {
        source: format!("experiment arm {} run {}", id.arm, id.run),
        seed: id.seed,
        positions: o.evolved_on.clone(),
        births: o.births,
        fitness: o.best.fitness(),
        per_instance: o.best.evaluation().per_instance().collect(),
    };
    ControllerFile::new(origin, o.best.genome().clone())
}
