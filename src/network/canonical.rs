//! The canonical form against competing conventions (SPEC 9): a [`Relabelling`] of hidden
//! nodes (a permutation and a sign flip per node), the one that brings a genome to canonical
//! form, and the genotype distance of canonical forms, for crowding.
//!
//! A relabelled genome is the same controller, its motor commands equal bit for bit (the
//! [network's docs](super) say why the sums keep that exact); the canonical form of a
//! canonical genome is itself.

use super::genome::{Gene, Genome};
use super::topology::{Connection, Topology};

impl Genome {
    /// The relabelling of hidden nodes that brings this genome to canonical form.
    ///
    /// Each hidden node's sign is chosen so that the first non-zero of its effective bias,
    /// input weights (in input order) and output weight is positive; so every hidden bias
    /// becomes non-negative, and a node with an absent or zero bias still gets a definite
    /// sign. (A node with all of these zero takes its sign from its raw weights the same way.)
    ///
    /// The nodes are then sorted, lexicographically, by the key: effective bias, effective
    /// input weights, effective output weight, effective self-loop weight, then the same
    /// sequence of raw weights (signed as the node is). So by bias first, as SPEC 9 asks; on
    /// ties (absent biases are common: half the genes start absent) by the rest. The raw
    /// half only matters between nodes with equal effective keys, such as two nodes removed
    /// by node existence mutation: it puts their dormant weights in a definite order, so that
    /// crossover lines them up too. Nodes equal in their whole key (they may differ only in
    /// their links to other hidden nodes) keep their current order.
    pub fn canonical_relabelling(&self) -> Relabelling {
        let (flipped, keys): (Vec<bool>, Vec<Vec<f64>>) = (0..self.topology().hidden)
            .map(|k| self.node_key(k))
            .unzip();
        let mut order: Vec<usize> = (0..self.topology().hidden).collect();
        // A stable sort: nodes with equal keys keep their order.
        order.sort_by(|&a, &b| {
            keys[a]
                .iter()
                .zip(&keys[b])
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        Relabelling { order, flipped }
    }

    /// Whether hidden node `k` is negated in canonical form, and its sort key afterwards (see
    /// [`Genome::canonical_relabelling`]). The signed sequence holds the genes negation
    /// changes; the self loop, which it leaves alone, comes after it.
    fn node_key(&self, k: usize) -> (bool, Vec<f64>) {
        let t = self.topology();
        let signed: Vec<Gene> = std::iter::once(Connection::HiddenBias(k))
            .chain((0..t.inputs()).map(|input| Connection::InputToHidden { input, hidden: k }))
            .chain([Connection::HiddenToOutput(k), Connection::CrossToOutput(k)])
            .filter_map(|c| t.gene(c).map(|g| self.genes()[g]))
            .collect();
        // The loops from a node's own copy and from its mirror image: negation keeps both.
        let self_loop: Vec<Gene> = [
            Connection::Recurrent { from: k, to: k },
            Connection::CrossRecurrent { from: k, to: k },
        ]
        .into_iter()
        .filter_map(|c| t.gene(c).map(|g| self.genes()[g]))
        .collect();
        fn negative_first(mut weights: impl Iterator<Item = f64>) -> Option<bool> {
            weights.find(|&w| w != 0.0).map(|w| w < 0.0)
        }
        let flip = negative_first(signed.iter().map(|g| g.effective()))
            .or_else(|| negative_first(signed.iter().map(|g| g.weight)))
            .unwrap_or(false);
        // Zeros of either sign compare equal: `0.0 * -1.0 + 0.0` is `+0.0`.
        let sign = |w: f64| if flip { -w } else { w } + 0.0;
        let key = signed
            .iter()
            .map(|g| sign(g.effective()))
            .chain(self_loop.iter().map(|g| g.effective()))
            .chain(signed.iter().map(|g| sign(g.weight)))
            .chain(self_loop.iter().map(|g| g.weight + 0.0))
            .collect();
        (flip, key)
    }

    /// This genome with its hidden nodes relabelled: the same controller, exactly.
    pub fn relabelled(&self, relabelling: &Relabelling) -> Genome {
        let mut relabelled = self.clone();
        for (g, to) in relabelled.genes_mut().iter_mut().enumerate() {
            let (source, negate) = relabelling.source(self.topology(), g);
            let gene = self.genes()[source];
            *to = Gene {
                present: gene.present,
                weight: if negate { -gene.weight } else { gene.weight },
            };
        }
        relabelled
    }

    /// The canonical form against competing conventions (Thierens et al.; SPEC 9): the same
    /// controller, with every hidden bias non-negative and the hidden nodes sorted (see
    /// [`Genome::canonical_relabelling`]).
    pub fn canonical(&self) -> Genome {
        self.relabelled(&self.canonical_relabelling())
    }
}

/// The genotype distance for crowding: the [`Genome::weight_distance`] of the canonical
/// forms, so that equivalent networks are at distance 0. [default, SPEC 9]
pub fn genotype_distance(a: &Genome, b: &Genome) -> f64 {
    a.canonical().weight_distance(&b.canonical())
}

/// A relabelling of hidden nodes: a permutation and a sign flip per node. Applied to a genome
/// it gives the same controller; applied to any per-gene data (such as the island each gene
/// came from) it moves that data along with the genes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Relabelling {
    /// Hidden node `p` of the relabelled genome is node `order[p]` of the original.
    order: Vec<usize>,
    /// Whether original node `k` is negated.
    flipped: Vec<bool>,
}

impl Relabelling {
    /// Whether the relabelling changes nothing.
    pub fn is_identity(&self) -> bool {
        self.order.iter().enumerate().all(|(p, &k)| p == k) && !self.flipped.iter().any(|&f| f)
    }

    /// Where gene `gene` of the relabelled genome comes from, and whether its weight is
    /// negated. A link between two hidden nodes is negated iff exactly one end is flipped,
    /// so a self loop never is.
    fn source(&self, topology: &Topology, gene: usize) -> (usize, bool) {
        let old = |p: usize| self.order[p];
        let (connection, negate) = match topology.connection(gene) {
            Some(Connection::HiddenBias(p)) => {
                (Connection::HiddenBias(old(p)), self.flipped[old(p)])
            }
            Some(Connection::InputToHidden { input, hidden }) => (
                Connection::InputToHidden {
                    input,
                    hidden: old(hidden),
                },
                self.flipped[old(hidden)],
            ),
            Some(Connection::Recurrent { from, to }) => (
                Connection::Recurrent {
                    from: old(from),
                    to: old(to),
                },
                self.flipped[old(from)] != self.flipped[old(to)],
            ),
            Some(Connection::CrossRecurrent { from, to }) => (
                Connection::CrossRecurrent {
                    from: old(from),
                    to: old(to),
                },
                self.flipped[old(from)] != self.flipped[old(to)],
            ),
            Some(Connection::HiddenToOutput(p)) => {
                (Connection::HiddenToOutput(old(p)), self.flipped[old(p)])
            }
            Some(Connection::CrossToOutput(p)) => {
                (Connection::CrossToOutput(old(p)), self.flipped[old(p)])
            }
            Some(Connection::OutputBias) | None => (Connection::OutputBias, false),
        };
        (topology.gene(connection).unwrap_or(gene), negate)
    }

    /// Per-gene data moved along with the genes (signs do not apply to it).
    pub fn permute<T: Copy>(&self, topology: &Topology, data: &[T]) -> Vec<T> {
        (0..data.len())
            .map(|g| data[self.source(topology, g).0])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::controller::MirroredController;
    use crate::network::controller::tests::sensors;
    use crate::network::genome::tests::genome;
    use crate::network::motor::motor;
    use crate::network::topology::SENSORS;
    use proptest::prelude::*;

    /// Same value, NaN included; `-0.0` equals `0.0` (see the network's docs).
    fn same(a: f64, b: f64) -> bool {
        a == b || a.is_nan() && b.is_nan()
    }

    /// A genome and an arbitrary relabelling of its hidden nodes.
    fn relabelled_genome() -> impl Strategy<Value = (Genome, Relabelling)> {
        genome().prop_flat_map(|g| {
            let h = g.topology().hidden;
            let order = Just((0..h).collect::<Vec<_>>()).prop_shuffle();
            let flipped = prop::collection::vec(any::<bool>(), h);
            (Just(g), order, flipped)
                .prop_map(|(g, order, flipped)| (g, Relabelling { order, flipped }))
        })
    }

    fn assert_same_controller(a: &Genome, b: &Genome, sequence: &[[u16; SENSORS]]) {
        let (mut ca, mut cb) = (MirroredController::new(a), MirroredController::new(b));
        for (t, s) in sequence.iter().enumerate() {
            let (la, ra) = ca.activations(s);
            let (lb, rb) = cb.activations(s);
            assert!(
                same(la, lb) && same(ra, rb),
                "step {t}: ({la}, {ra}) != ({lb}, {rb})"
            );
            assert_eq!((motor(la), motor(ra)), (motor(lb), motor(rb)));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]
        #[test]
        fn any_relabelling_gives_exactly_the_same_outputs(
            (g, r) in relabelled_genome(),
            sequence in sensors(),
        ) {
            assert_same_controller(&g, &g.relabelled(&r), &sequence);
        }

        #[test]
        fn the_canonical_form_gives_exactly_the_same_outputs(
            g in genome(),
            sequence in sensors(),
        ) {
            assert_same_controller(&g, &g.canonical(), &sequence);
        }

        #[test]
        fn the_canonical_form_has_non_negative_sorted_biases_and_is_idempotent(g in genome()) {
            let c = g.canonical();
            let t = *c.topology();
            let biases: Vec<f64> =
                (0..t.hidden).map(|k| c.effective(Connection::HiddenBias(k))).collect();
            prop_assert!(biases.iter().all(|&b| b >= 0.0), "{biases:?}");
            prop_assert!(biases.windows(2).all(|w| w[0] <= w[1]), "{biases:?}");
            prop_assert!(c.canonical_relabelling().is_identity());
            prop_assert_eq!(c.canonical(), c.clone());
            prop_assert_eq!(genotype_distance(&g, &c), 0.0);
        }

        #[test]
        fn equivalent_genomes_have_one_canonical_form((g, r) in relabelled_genome()) {
            let c = g.canonical();
            let h = c.topology().hidden;
            // Nodes equal in every key are left in place, which may tell such genomes apart.
            prop_assume!((1..h).all(|k| c.node_key(k - 1).1 != c.node_key(k).1));
            let other = g.relabelled(&r);
            prop_assert_eq!(other.canonical(), c);
            prop_assert_eq!(genotype_distance(&g, &other), 0.0);
        }

        #[test]
        fn per_gene_data_moves_with_the_genes((g, r) in relabelled_genome()) {
            let t = *g.topology();
            let ids: Vec<usize> = (0..t.gene_count()).collect();
            let moved = r.permute(&t, &ids);
            let relabelled = g.relabelled(&r);
            for (gene, &source) in relabelled.genes().iter().zip(&moved) {
                prop_assert_eq!(gene.present, g.genes()[source].present);
                prop_assert_eq!(gene.weight.abs(), g.genes()[source].weight.abs());
            }
            let mut sorted = moved.clone();
            sorted.sort_unstable();
            prop_assert_eq!(sorted, ids);
        }
    }
}
