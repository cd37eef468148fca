//! The checks that make a setup and a protocol a [`Plan`]: every parameter against the
//! setup's EA and the number of the task's instances, each refusal a [`ParamError`] naming
//! the key as the experiment file writes it.
//!
//! What a Plan holds can run: the code of a run checks nothing again, and where it unwraps
//! it says so with [`VALIDATED`]; a panic there is a check missing here.

use super::setup::{Adaptive, Evolution, Islands, MAX_BIRTHS, MapElites, Protocol, Setup};
use crate::evolve::IslandTag;
use crate::param::ParamError;

/// A protocol checked against a setup and against the number of instances of the task it
/// will run on: what [`run`] takes, so that nothing in a run can fail. Only [`Plan::new`]
/// makes one.
///
/// [`run`]: fn@crate::protocol::run
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    setup: Setup,
    protocol: Protocol,
    instances: usize,
}

impl Plan {
    /// Checks `setup` ([`Setup::validate`]) and `protocol` ([`Protocol::validate`]) for a
    /// task of `instances` instances; the protocol's keys are written under `prefix`.
    pub fn new(
        setup: &Setup,
        protocol: &Protocol,
        instances: usize,
        prefix: &str,
    ) -> Result<Plan, ParamError> {
        setup.validate()?;
        protocol.validate(setup, instances, prefix)?;
        Ok(Plan {
            setup: setup.clone(),
            protocol: protocol.clone(),
            instances,
        })
    }

    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    pub fn protocol(&self) -> &Protocol {
        &self.protocol
    }

    /// The number of instances of the task it was checked for.
    pub(super) fn instances(&self) -> usize {
        self.instances
    }
}

pub(super) const VALIDATED: &str = "a Plan holds a validated protocol";

impl Setup {
    pub fn validate(&self) -> Result<(), ParamError> {
        self.ea.validate().map_err(|e| e.under("ea."))?;
        self.network.validate().map_err(|_| {
            ParamError::new("network.hidden", self.network.hidden, "must be 1 to 32")
        })?;
        let (trials, population) = (crate::evolve::MAX_TRIALS, crate::evolve::MAX_POPULATION);
        one_to("final_trials", self.final_trials, trials, trials)?;
        if let Some(c) = self.champion {
            one_to("champion.candidates", c.candidates, population, population)?;
            one_to("champion.trials", c.trials, trials, trials)?;
        }
        Ok(())
    }
}

impl Protocol {
    /// Checks every parameter against the setup and a task of `instances` positions, so that
    /// [`run`] cannot fail. Keys are written under `prefix`; the setup's as they are.
    ///
    /// [`run`]: fn@crate::protocol::run
    pub fn validate(
        &self,
        setup: &Setup,
        instances: usize,
        prefix: &str,
    ) -> Result<(), ParamError> {
        let check = Checker {
            prefix,
            setup,
            instances,
        };
        let down_sampled = matches!(
            setup.ea.selection,
            crate::evolve::Selection::DownSampledLexicase { .. }
        );
        if down_sampled && !matches!(self, Protocol::Standard(_)) {
            // Islands, merges and seeds evaluate newcomers afresh on every position, which
            // would undo the sample; an archive evaluates each birth on one position anyway.
            return Err(ParamError::new(
                "ea.selection",
                setup.ea.selection.name(),
                format!(
                    "down-sampling is for the standard protocol, not {}",
                    self.name()
                ),
            ));
        }
        match self {
            Protocol::Standard(e) => check.evolution("", e),
            Protocol::Islands(p) => check.islands(p),
            Protocol::Seeded(s) => {
                check.evolution("seed.", &s.seed)?;
                check.evolution("standard.", &s.standard)
            }
            Protocol::MapElites(m) => check.map_elites(m),
            Protocol::Adaptive(a) => check.adaptive(a),
        }?;
        // A run keeps a row of history per birth of every population it runs.
        let key = match self {
            Protocol::Seeded(_) => "standard.max_births",
            Protocol::Standard(_)
            | Protocol::Islands(_)
            | Protocol::MapElites(_)
            | Protocol::Adaptive(_) => "max_births",
        };
        if self.max_births() > MAX_BIRTHS {
            return Err(ParamError::new(
                check.key(key),
                self.max_births(),
                format!("is the run's total of births, which must be at most {MAX_BIRTHS}"),
            ));
        }
        Ok(())
    }
}

/// Checks of one protocol's keys, written under `prefix` (`arms.islands.` in an experiment).
struct Checker<'a> {
    prefix: &'a str,
    setup: &'a Setup,
    instances: usize,
}

impl Checker<'_> {
    fn key(&self, key: &str) -> String {
        format!("{}{key}", self.prefix)
    }

    fn positions(&self, key: &str, positions: &[usize]) -> Result<(), ParamError> {
        let bad = |expected: String| Err(ParamError::new(self.key(key), list(positions), expected));
        if positions.is_empty() {
            return bad("must name at least one position".into());
        }
        if self.instances == 0 {
            return bad("the task has no instances".into());
        }
        if let Some(p) = positions.iter().find(|&&p| p >= self.instances) {
            return bad(format!(
                "position {p}: positions are 0 to {}",
                self.instances - 1
            ));
        }
        let mut sorted = positions.to_vec();
        sorted.sort_unstable();
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return bad(format!("position {} appears twice", w[0]));
        }
        Ok(())
    }

    /// A population of `size`: at least 2, at most the EA's largest, and large enough for
    /// the EA's tournament and crowding.
    fn population(&self, key: &str, size: usize) -> Result<(), ParamError> {
        if size < 2 {
            return Err(ParamError::new(self.key(key), size, "must be at least 2"));
        }
        if size > crate::evolve::MAX_POPULATION {
            return Err(ParamError::new(
                self.key(key),
                size,
                format!("must be at most {}", crate::evolve::MAX_POPULATION),
            ));
        }
        self.fits(&format!("{} = {size}", self.key(key)), size)
    }

    fn births(&self, key: &str, births: u64) -> Result<(), ParamError> {
        if births > MAX_BIRTHS {
            return Err(ParamError::new(
                self.key(key),
                births,
                format!("must be at most {MAX_BIRTHS}"),
            ));
        }
        Ok(())
    }

    /// A population of `size`, `what` in messages, large enough for a tournament and for
    /// crowding, which never draws the best.
    fn fits(&self, what: &str, size: usize) -> Result<(), ParamError> {
        let ea = &self.setup.ea;
        if ea.tournament_size > size {
            return Err(ParamError::new(
                "ea.tournament_size",
                ea.tournament_size,
                format!("must not exceed the population, {what}"),
            ));
        }
        if ea.crowding_factor >= size {
            return Err(ParamError::new(
                "ea.crowding_factor",
                ea.crowding_factor,
                format!("must be less than the population, {what}, whose best is never drawn"),
            ));
        }
        Ok(())
    }

    fn target(&self, key: &str, target: f64) -> Result<(), ParamError> {
        if target.is_nan() {
            return Err(ParamError::new(self.key(key), target, "must be a number"));
        }
        Ok(())
    }

    fn evolution(&self, at: &str, e: &Evolution) -> Result<(), ParamError> {
        self.population(&format!("{at}population"), e.population)?;
        self.births(&format!("{at}max_births"), e.max_births)?;
        self.positions(&format!("{at}positions"), &e.positions)?;
        self.target(&format!("{at}target"), e.target)
    }

    fn map_elites(&self, m: &MapElites) -> Result<(), ParamError> {
        self.positions("positions", &m.positions)?;
        let most = crate::evolve::MAX_POPULATION;
        one_to(self.key("initial"), m.initial, most, most)?;
        self.births("max_births", m.max_births)?;
        if self.setup.champion.is_none() {
            return Err(ParamError::new(
                self.key("protocol"),
                "map_elites",
                "needs the experiment's champion rule (champion = { candidates, trials }): \
                 its elites are each fit on one position",
            ));
        }
        Ok(())
    }

    fn adaptive(&self, a: &Adaptive) -> Result<(), ParamError> {
        let most = crate::evolve::MAX_POPULATION;
        one_to(self.key("probe"), a.probe, most, most)?;
        let probe = format!("the probe, {}", a.probe);
        one_to(self.key("probe_top"), a.probe_top, a.probe, probe)?;
        let positions = format!("the task's {} positions", self.instances);
        one_to(self.key("hard"), a.hard, self.instances, positions)?;
        // Any `hard` positions stand for the ones the probe will choose.
        let some: Vec<usize> = (0..a.hard).collect();
        self.islands(&a.islands(&some))
    }

    fn islands(&self, p: &Islands) -> Result<(), ParamError> {
        let count = p.islands.len();
        if count == 0 || count > usize::from(IslandTag::MAX) + 1 {
            return Err(ParamError::new(
                self.key("islands"),
                format!("{count} islands"),
                format!("must hold 1 to {} islands", usize::from(IslandTag::MAX) + 1),
            ));
        }
        for (i, positions) in p.islands.iter().enumerate() {
            self.positions(&format!("islands[{i}]"), positions)?;
        }
        self.population("size", p.size)?;
        if count.saturating_mul(p.size) > crate::evolve::MAX_POPULATION {
            return Err(ParamError::new(
                self.key("size"),
                p.size,
                format!(
                    "{count} islands of it exceed {} individuals",
                    crate::evolve::MAX_POPULATION
                ),
            ));
        }
        self.births("max_births", p.max_births)?;
        self.births("phase2.max_births", p.phase2.max_births)?;
        self.target("target", p.target)?;
        if !(0.0..=1.0).contains(&p.hop_probability) {
            return Err(ParamError::new(
                self.key("hop_probability"),
                p.hop_probability,
                "must be a probability in [0, 1]",
            ));
        }
        if p.hop_probability > 0.0 && count < 2 {
            return Err(ParamError::new(
                self.key("hop_probability"),
                p.hop_probability,
                "must be 0 with a single island: there is nowhere to hop to",
            ));
        }
        let size = format!("the island size, {}", p.size);
        one_to(self.key("merge_best"), p.merge_best, p.size, size)?;
        let merged = count * p.merge_best;
        if merged < 2 {
            return Err(ParamError::new(
                self.key("merge_best"),
                p.merge_best,
                "must be at least 2 with a single island: a population needs 2 members",
            ));
        }
        self.fits(
            &format!("{merged} after the merge ({count} islands x merge_best)"),
            merged,
        )?;
        self.positions("phase2.positions", &p.phase2.positions)?;
        self.target("phase2.target", p.phase2.target)
    }
}

/// `value` if it is 1 to `max`, or the error naming `key`: "must be 1 to `upto`", where
/// `upto` says what `max` is.
pub(crate) fn one_to<N: Copy + PartialOrd + From<u8> + std::fmt::Display>(
    key: impl Into<String>,
    value: N,
    max: N,
    upto: impl std::fmt::Display,
) -> Result<(), ParamError> {
    if value >= N::from(1) && value <= max {
        Ok(())
    } else {
        Err(ParamError::new(key, value, format!("must be 1 to {upto}")))
    }
}

fn list(values: &[usize]) -> String {
    let items: Vec<String> = values.iter().map(usize::to_string).collect();
    format!("[{}]", items.join(", "))
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::EaParams;
    use crate::protocol::Seeded;
    use crate::protocol::testing::*;

    #[test]
    fn bad_protocols_are_refused_by_key_and_value() {
        let setup = setup();
        let refused = |p: Protocol| p.validate(&setup, 4, "arms.x.").unwrap_err().to_string();
        let with = |edit: fn(&mut Islands)| {
            let mut p = islands(8, 10, 325.0, 0.0);
            edit(&mut p);
            refused(Protocol::Islands(p))
        };
        assert_eq!(with(|p| p.size = 1), "arms.x.size = 1: must be at least 2");
        assert_eq!(
            with(|p| p.hop_probability = 1.5),
            "arms.x.hop_probability = 1.5: must be a probability in [0, 1]"
        );
        assert_eq!(
            with(|p| p.islands[2] = vec![1, 4]),
            "arms.x.islands[2] = [1, 4]: position 4: positions are 0 to 3"
        );
        assert_eq!(
            with(|p| p.phase2.positions = vec![0, 0]),
            "arms.x.phase2.positions = [0, 0]: position 0 appears twice"
        );
        assert_eq!(
            with(|p| p.merge_best = 9),
            "arms.x.merge_best = 9: must be 1 to the island size, 8"
        );
        assert_eq!(
            with(|p| p.islands.clear()),
            "arms.x.islands = 0 islands: must hold 1 to 65536 islands"
        );
        assert_eq!(
            with(|p| p.target = f64::NAN),
            "arms.x.target = NaN: must be a number"
        );
        assert_eq!(
            refused(standard(1, 10, 325.0)),
            "arms.x.population = 1: must be at least 2"
        );
        let big_tournament = Setup {
            ea: EaParams {
                tournament_size: 30,
                ..EaParams::default()
            },
            ..setup.clone()
        };
        let e = Protocol::Islands(islands(25, 10, 325.0, 0.0))
            .validate(&big_tournament, 4, "arms.x.")
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "ea.tournament_size = 30: must not exceed the population, arms.x.size = 25"
        );
        let e = standard(3, 10, 325.0).validate(&setup, 4, "").unwrap_err();
        assert_eq!(e.key, "ea.crowding_factor");
        let seeded = Protocol::Seeded(Seeded {
            seed: Evolution {
                population: 10,
                positions: vec![],
                max_births: 1,
                target: 1.0,
                max_episodes: None,
            },
            standard: Evolution {
                population: 10,
                positions: ALL.to_vec(),
                max_births: 1,
                target: 1.0,
                max_episodes: None,
            },
        });
        assert_eq!(
            refused(seeded),
            "arms.x.seed.positions = []: must name at least one position"
        );
        let bad_setup = Setup {
            final_trials: 0,
            ..setup.clone()
        };
        assert_eq!(
            bad_setup.validate().unwrap_err().to_string(),
            "final_trials = 0: must be 1 to 100000"
        );
        // Sizes that would not fit in memory are refused before anything runs.
        let huge = Setup {
            final_trials: 3_000_000_000,
            ..setup.clone()
        };
        assert_eq!(huge.validate().unwrap_err().key, "final_trials");
        assert_eq!(
            refused(standard(3_000_000_000, 10, 325.0)),
            "arms.x.population = 3000000000: must be at most 100000"
        );
        assert_eq!(
            refused(standard(10, u64::MAX, 325.0)),
            "arms.x.max_births = 18446744073709551615: must be at most 100000000"
        );
        let many = Protocol::Islands(Islands {
            islands: (0..5000).map(|k| vec![k % 4]).collect(),
            ..islands(25, 10, 325.0, 0.0)
        });
        assert!(refused(many).contains("5000 islands of it exceed 100000"));
        let long = Protocol::Islands(Islands {
            max_births: MAX_BIRTHS,
            ..islands(8, 10, 325.0, 0.0)
        });
        let e = refused(long);
        assert!(e.contains("the run's total of births"), "{e}");
        let bad_ea = Setup {
            ea: EaParams {
                connectivity_flip_probability: 1.5,
                ..EaParams::default()
            },
            ..setup
        };
        assert_eq!(
            bad_ea.validate().unwrap_err().to_string(),
            "ea.connectivity_flip_probability = 1.5: must be a probability in [0, 1]"
        );
    }
}
