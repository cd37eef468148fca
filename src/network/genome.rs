//! The genome: one [`Gene`] (a presence bit and a weight) per possible connection of its
//! [`Topology`], and the distance of two genomes gene by gene as they stand.
//!
//! A [`Genome`] always has a valid topology and exactly as many genes as it has connections,
//! each of finite weight when built or read: [`Genome::new`] and deserialisation check both,
//! and only this file builds one. The genetic operators may change genes but not their number.

use super::topology::{Connection, Topology, TopologyError};
use serde::{Deserialize, Serialize};

/// A connection gene: a presence bit and a weight. An absent gene contributes nothing but
/// keeps its weight, so that switching it back on restores it. \[paper\]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gene {
    pub present: bool,
    pub weight: f64,
}

impl Gene {
    /// The weight the network uses: the weight if present, else 0. Never `-0.0`, so that
    /// comparing effective weights (in the canonical form's sort) never depends on the sign
    /// of a zero.
    pub fn effective(self) -> f64 {
        if self.present && self.weight != 0.0 {
            self.weight
        } else {
            0.0
        }
    }
}

/// A genome: one gene per possible connection of its topology.
///
/// Its topology is valid and its genes match it in number: both are checked on construction
/// and deserialisation, so a malformed controller file is refused with a clear error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GenomeData")]
pub struct Genome {
    topology: Topology,
    genes: Vec<Gene>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GenomeData {
    topology: Topology,
    genes: Vec<Gene>,
}

impl TryFrom<GenomeData> for Genome {
    type Error = GenomeError;
    fn try_from(data: GenomeData) -> Result<Self, GenomeError> {
        Genome::new(data.topology, data.genes)
    }
}

/// A genome that cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GenomeError {
    #[error("topology: {0}")]
    Topology(#[from] TopologyError),
    #[error("genes: {found} genes, but the topology has {expected}")]
    GeneCount { expected: usize, found: usize },
    #[error("genes[{gene}].weight = {weight}: must be finite")]
    NonFiniteWeight { gene: usize, weight: f64 },
    #[error("{connection:?}: the topology has no such connection")]
    NoSuchConnection { connection: Connection },
}

impl Genome {
    pub fn new(topology: Topology, genes: Vec<Gene>) -> Result<Self, GenomeError> {
        topology.validate()?;
        if genes.len() != topology.gene_count() {
            return Err(GenomeError::GeneCount {
                expected: topology.gene_count(),
                found: genes.len(),
            });
        }
        if let Some((gene, g)) = genes
            .iter()
            .enumerate()
            .find(|(_, g)| !g.weight.is_finite())
        {
            return Err(GenomeError::NonFiniteWeight {
                gene,
                weight: g.weight,
            });
        }
        Ok(Genome { topology, genes })
    }

    /// A genome with just these connections present, at these weights; every other gene
    /// absent, at weight 0. For controllers built by hand.
    pub fn from_connections(
        topology: Topology,
        connections: &[(Connection, f64)],
    ) -> Result<Self, GenomeError> {
        let mut genes = vec![
            Gene {
                present: false,
                weight: 0.0
            };
            topology.gene_count()
        ];
        for &(connection, weight) in connections {
            let g = topology
                .gene(connection)
                .ok_or(GenomeError::NoSuchConnection { connection })?;
            genes[g] = Gene {
                present: true,
                weight,
            };
        }
        Genome::new(topology, genes)
    }

    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    pub fn genes(&self) -> &[Gene] {
        &self.genes
    }

    /// Mutable genes, for the genetic operators. Weights should stay finite; if one does not,
    /// the controller still never lets a non-finite value reach a motor.
    pub fn genes_mut(&mut self) -> &mut [Gene] {
        &mut self.genes
    }

    pub(super) fn effective(&self, connection: Connection) -> f64 {
        self.topology
            .gene(connection)
            .map_or(0.0, |g| self.genes[g].effective())
    }

    /// Sum of absolute differences of effective weights, gene by gene, as the genomes stand;
    /// infinite for genomes of different topologies. See [`genotype_distance`].
    ///
    /// [`genotype_distance`]: super::genotype_distance
    pub fn weight_distance(&self, other: &Genome) -> f64 {
        if self.topology != other.topology {
            return f64::INFINITY;
        }
        self.genes
            .iter()
            .zip(&other.genes)
            .map(|(a, b)| (a.effective() - b.effective()).abs())
            .sum()
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::network::topology::tests::{paper, topology};
    use proptest::prelude::*;

    pub(in crate::network) fn genome_with(topology: Topology, set: &[(Connection, f64)]) -> Genome {
        let mut genes = vec![
            Gene {
                present: false,
                weight: 0.7
            };
            topology.gene_count()
        ];
        for &(c, w) in set {
            genes[topology.gene(c).unwrap()] = Gene {
                present: true,
                weight: w,
            };
        }
        Genome::new(topology, genes).unwrap()
    }

    pub(in crate::network) fn weight() -> impl Strategy<Value = f64> {
        prop_oneof![
            6 => -2.0..2.0f64,
            // Ties, between nodes and between terms.
            2 => (-2i32..=2).prop_map(f64::from),
            1 => -1e6..1e6f64,
            // Overflow to infinities and NaN.
            1 => prop_oneof![Just(1e300), Just(-1e300), Just(f64::MAX)],
        ]
    }

    pub(in crate::network) fn genome() -> impl Strategy<Value = Genome> {
        topology().prop_flat_map(|t| {
            prop::collection::vec(
                (any::<bool>(), weight()).prop_map(|(present, weight)| Gene { present, weight }),
                t.gene_count(),
            )
            .prop_map(move |genes| Genome::new(t, genes).unwrap())
        })
    }

    #[test]
    fn a_genome_from_connections_has_just_those() {
        let t = paper();
        let c = Connection::Recurrent { from: 1, to: 3 };
        let g = Genome::from_connections(t, &[(c, 0.5)]).unwrap();
        assert_eq!(g.effective(c), 0.5);
        assert_eq!(g.genes().iter().filter(|g| g.present).count(), 1);
        let e = Genome::from_connections(t, &[(Connection::HiddenBias(4), 1.0)]).unwrap_err();
        assert!(e.to_string().contains("HiddenBias(4)"), "{e}");
    }

    #[test]
    fn bad_topologies_and_genomes_are_refused_by_name() {
        let zero = Topology {
            hidden: 0,
            ..paper()
        };
        assert_eq!(
            zero.validate().unwrap_err().to_string(),
            "hidden = 0: must be between 1 and 32"
        );
        assert!(
            Topology {
                hidden: 33,
                ..paper()
            }
            .validate()
            .is_err()
        );
        assert!(
            Topology {
                hidden: 32,
                ..paper()
            }
            .validate()
            .is_ok()
        );
        let gene = Gene {
            present: true,
            weight: 1.0,
        };
        assert_eq!(
            Genome::new(paper(), vec![gene; 80])
                .unwrap_err()
                .to_string(),
            "genes: 80 genes, but the topology has 81"
        );
        let mut genes = vec![gene; 81];
        genes[7].weight = f64::NAN;
        assert_eq!(
            Genome::new(paper(), genes).unwrap_err().to_string(),
            "genes[7].weight = NaN: must be finite"
        );
    }

    #[test]
    fn a_genome_round_trips_through_json_and_a_mismatch_is_refused() {
        let g = genome_with(paper(), &[(Connection::OutputBias, -0.25)]);
        let json = serde_json::to_string(&g).unwrap();
        assert_eq!(serde_json::from_str::<Genome>(&json).unwrap(), g);
        let small = json.replace("\"hidden\":4", "\"hidden\":3");
        let err = serde_json::from_str::<Genome>(&small)
            .unwrap_err()
            .to_string();
        assert!(err.contains("81 genes, but the topology has 58"), "{err}");
        let misspelt = json.replace("\"recurrent\"", "\"recurent\"");
        assert!(serde_json::from_str::<Genome>(&misspelt).is_err());
        let topology: Topology =
            serde_json::from_str(r#"{"hidden":2,"recurrent":false,"edge_inputs":true}"#).unwrap();
        assert_eq!(topology.gene_count(), 2 + 28 + 1 + 2);
    }
}
