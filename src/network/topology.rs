//! The shape of the network as data: its input nodes (the 8 scaled sensors and, if enabled,
//! the 6 edge detectors), its hidden nodes, whether they are recurrent or split between the
//! wheels, and the genome layout, which names every possible connection by one gene index.
//!
//! [`Topology::gene`] and [`Topology::connection`] are inverse over the genome's genes, and
//! every gene enters exactly one node ([`Topology::incoming`]). A topology is only built with
//! 1 to [`MAX_HIDDEN`] hidden nodes ([`Topology::validate`]). It knows nothing of weights.

use serde::{Deserialize, Serialize};

/// Number of IR proximity sensors of the Khepera. \[ksim\]
pub const SENSORS: usize = 8;

/// The edge detectors: signed differences `s[a] - s[b]` of neighbouring scaled sensors.
/// [inferred, SPEC 8: the paper says "edge-detecting inputs", not which ones]
pub const EDGE_PAIRS: [(usize, usize); 6] = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (6, 7)];

/// Hidden nodes of the paper's network. \[paper\]
pub const DEFAULT_HIDDEN: usize = 4;

/// A sane upper bound on hidden nodes: the paper used 4; 32 keeps genomes small (1,537 genes,
/// 2,593 split) and lets a step keep its scratch on the stack. \[default\]
pub const MAX_HIDDEN: usize = 32;

pub(super) const MAX_INPUTS: usize = SENSORS + EDGE_PAIRS.len();

/// The shape of the network, as data. The default is the paper's network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Topology {
    /// Number of linear hidden nodes. [paper: 4]
    pub hidden: usize,
    /// Hidden-to-hidden connections (self loops included) carrying the previous step's
    /// values; off gives a feedforward network with no recurrent genes. [paper: on]
    pub recurrent: bool,
    /// The 6 edge-detector inputs besides the 8 scaled sensors. [paper: on]
    pub edge_inputs: bool,
    /// The other reading of the paper's mirrored network ("two output nodes, one for each
    /// of the motors, while copying the appropriate connections and disallowing the
    /// superfluous ones"): one network whose hidden nodes are split between the wheels,
    /// `hidden` of them on each side. The right side's nodes are the left's mirror images
    /// (the same genes, fed the mirrored inputs), and the two sides are joined: each hidden
    /// node also takes recurrent links from the other side's nodes, and each output also
    /// takes the other side's nodes ([`Connection::CrossRecurrent`],
    /// [`Connection::CrossToOutput`]), so the two wheels' copies see each other. Off, the
    /// reading this project takes [inferred, SPEC 8]: two copies of one network, with no
    /// connections between them. So `hidden = 2` split is the paper's 4 hidden nodes, 2 for
    /// each wheel. Left out of files when off, which keeps their bytes.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub split_hidden: bool,
}

impl Default for Topology {
    fn default() -> Self {
        Topology {
            hidden: DEFAULT_HIDDEN,
            recurrent: true,
            edge_inputs: true,
            split_hidden: false,
        }
    }
}

/// A [`Topology`] that cannot be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TopologyError {
    #[error("hidden = {0}: must be between 1 and {MAX_HIDDEN}")]
    Hidden(usize),
}

/// One possible connection of the network, named by the nodes it joins.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Connection {
    HiddenBias(usize),
    InputToHidden {
        input: usize,
        hidden: usize,
    },
    /// From hidden node `from` at the previous step into hidden node `to`.
    Recurrent {
        from: usize,
        to: usize,
    },
    /// From the other wheel's copy of hidden node `from` at the previous step into hidden
    /// node `to` (split hidden nodes only, see [`Topology::split_hidden`]).
    CrossRecurrent {
        from: usize,
        to: usize,
    },
    OutputBias,
    HiddenToOutput(usize),
    /// From the other wheel's copy of hidden node `k` into this wheel's output (split
    /// hidden nodes only).
    CrossToOutput(usize),
}

/// A non-input node: the nodes that have incoming genes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    Hidden(usize),
    Output,
}

/// The genome layout. Genes are grouped by the node they enter: the hidden biases, then each
/// hidden node's input weights, then each hidden node's recurrent weights, then the output's
/// bias and weights.
impl Topology {
    pub fn validate(&self) -> Result<(), TopologyError> {
        if (1..=MAX_HIDDEN).contains(&self.hidden) {
            Ok(())
        } else {
            Err(TopologyError::Hidden(self.hidden))
        }
    }

    /// Number of input nodes: 8 scaled sensors, plus 6 edge detectors if enabled.
    pub fn inputs(&self) -> usize {
        if self.edge_inputs {
            MAX_INPUTS
        } else {
            SENSORS
        }
    }

    fn recurrent_genes(&self) -> usize {
        if self.recurrent {
            self.hidden * self.hidden
        } else {
            0
        }
    }

    fn cross_recurrent_genes(&self) -> usize {
        if self.split_hidden {
            self.recurrent_genes()
        } else {
            0
        }
    }

    fn input_base(&self) -> usize {
        self.hidden
    }

    fn recurrent_base(&self) -> usize {
        self.hidden + self.hidden * self.inputs()
    }

    fn cross_recurrent_base(&self) -> usize {
        self.recurrent_base() + self.recurrent_genes()
    }

    fn output_base(&self) -> usize {
        self.cross_recurrent_base() + self.cross_recurrent_genes()
    }

    /// The hidden nodes that feed an output or a hidden node's recurrent sum: this side's,
    /// and with split hidden nodes the other side's too.
    pub(super) fn feeding(&self) -> usize {
        if self.split_hidden {
            2 * self.hidden
        } else {
            self.hidden
        }
    }

    /// Number of genes: 81 for the paper's network (43 split, with 2 hidden nodes a side).
    pub fn gene_count(&self) -> usize {
        self.output_base() + 1 + self.feeding()
    }

    /// The non-input nodes: the hidden nodes in order, then the output.
    pub fn nodes(&self) -> impl Iterator<Item = Node> + use<> {
        (0..self.hidden)
            .map(Node::Hidden)
            .chain(std::iter::once(Node::Output))
    }

    /// The gene of a connection, or `None` if this topology has no such connection.
    pub fn gene(&self, connection: Connection) -> Option<usize> {
        let h = self.hidden;
        match connection {
            Connection::HiddenBias(k) if k < h => Some(k),
            Connection::InputToHidden { input, hidden } if input < self.inputs() && hidden < h => {
                Some(self.input_base() + hidden * self.inputs() + input)
            }
            Connection::Recurrent { from, to } if self.recurrent && from < h && to < h => {
                Some(self.recurrent_base() + to * h + from)
            }
            Connection::CrossRecurrent { from, to }
                if self.recurrent && self.split_hidden && from < h && to < h =>
            {
                Some(self.cross_recurrent_base() + to * h + from)
            }
            Connection::OutputBias => Some(self.output_base()),
            Connection::HiddenToOutput(k) if k < h => Some(self.output_base() + 1 + k),
            Connection::CrossToOutput(k) if self.split_hidden && k < h => {
                Some(self.output_base() + 1 + h + k)
            }
            _ => None,
        }
    }

    /// The connection of a gene, or `None` past the end of the genome.
    pub fn connection(&self, gene: usize) -> Option<Connection> {
        let (h, n) = (self.hidden, self.inputs());
        if gene < self.input_base() {
            Some(Connection::HiddenBias(gene))
        } else if gene < self.recurrent_base() {
            let g = gene - self.input_base();
            Some(Connection::InputToHidden {
                input: g % n,
                hidden: g / n,
            })
        } else if gene < self.cross_recurrent_base() {
            let g = gene - self.recurrent_base();
            Some(Connection::Recurrent {
                from: g % h,
                to: g / h,
            })
        } else if gene < self.output_base() {
            let g = gene - self.cross_recurrent_base();
            Some(Connection::CrossRecurrent {
                from: g % h,
                to: g / h,
            })
        } else if gene == self.output_base() {
            Some(Connection::OutputBias)
        } else if gene < self.output_base() + 1 + h {
            Some(Connection::HiddenToOutput(gene - self.output_base() - 1))
        } else if gene < self.gene_count() {
            Some(Connection::CrossToOutput(gene - self.output_base() - 1 - h))
        } else {
            None
        }
    }

    /// The genes entering a node, its bias included (for nodes mutation and nodes
    /// crossover). Every gene enters exactly one node. Empty for a node not in the topology.
    pub fn incoming(&self, node: Node) -> impl Iterator<Item = usize> + use<> {
        let (h, n) = (self.hidden, self.inputs());
        let row = |base: usize, genes: usize, k: usize| {
            if genes > 0 {
                base + k * h..base + (k + 1) * h
            } else {
                0..0
            }
        };
        let (bias, inputs, recurrent, cross) = match node {
            Node::Hidden(k) if k < h => (
                Some(k),
                self.input_base() + k * n..self.input_base() + (k + 1) * n,
                row(self.recurrent_base(), self.recurrent_genes(), k),
                row(self.cross_recurrent_base(), self.cross_recurrent_genes(), k),
            ),
            Node::Hidden(_) => (None, 0..0, 0..0, 0..0),
            Node::Output => (
                Some(self.output_base()),
                self.output_base() + 1..self.gene_count(),
                0..0,
                0..0,
            ),
        };
        bias.into_iter().chain(inputs).chain(recurrent).chain(cross)
    }

    /// Every gene touching a hidden node: its bias, its input weights, its recurrent links in
    /// and out (the self loops once) and its output weights (for node existence mutation).
    /// With split hidden nodes the links to and from the other side's copies count too.
    /// Empty for a hidden node not in the topology.
    pub fn touching(&self, hidden: usize) -> impl Iterator<Item = usize> + use<> {
        let topology = *self;
        let h = if hidden < self.hidden { self.hidden } else { 0 };
        let outgoing_recurrent = (0..h).filter(move |&to| to != hidden).flat_map(move |to| {
            [
                Connection::Recurrent { from: hidden, to },
                Connection::CrossRecurrent { from: hidden, to },
            ]
            .into_iter()
            .filter_map(move |c| topology.gene(c))
        });
        let output = (h > 0)
            .then_some([
                Connection::HiddenToOutput(hidden),
                Connection::CrossToOutput(hidden),
            ])
            .into_iter()
            .flatten()
            .filter_map(move |c| topology.gene(c));
        self.incoming(Node::Hidden(hidden))
            .chain(outgoing_recurrent)
            .chain(output)
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use proptest::prelude::*;

    pub(in crate::network) fn paper() -> Topology {
        Topology::default()
    }

    pub(in crate::network) fn all_topologies() -> Vec<Topology> {
        let mut all = Vec::new();
        for hidden in [1, 2, 4, 7] {
            for recurrent in [false, true] {
                for edge_inputs in [false, true] {
                    for split_hidden in [false, true] {
                        all.push(Topology {
                            hidden,
                            recurrent,
                            edge_inputs,
                            split_hidden,
                        });
                    }
                }
            }
        }
        all
    }

    pub(in crate::network) fn topology() -> impl Strategy<Value = Topology> {
        (1usize..=6, any::<bool>(), any::<bool>(), any::<bool>()).prop_map(
            |(hidden, recurrent, edge_inputs, split_hidden)| Topology {
                hidden,
                recurrent,
                edge_inputs,
                split_hidden,
            },
        )
    }

    #[test]
    fn the_papers_network_has_81_genes() {
        let t = paper();
        assert_eq!((t.inputs(), t.gene_count()), (14, 81));
        let feedforward = Topology {
            recurrent: false,
            ..t
        };
        assert_eq!(feedforward.gene_count(), 81 - 16);
        let no_edges = Topology {
            edge_inputs: false,
            ..t
        };
        assert_eq!(no_edges.gene_count(), 81 - 24);
        // Split: the paper's 4 hidden nodes as 2 a side, each side's nodes also fed by the
        // other's: 2 biases, 14 x 2 inputs, 2 x 2 + 2 x 2 recurrent, 1 + 2 + 2 output genes.
        let split = Topology {
            hidden: 2,
            split_hidden: true,
            ..t
        };
        assert_eq!(split.gene_count(), 43);
    }

    #[test]
    fn genes_and_connections_are_inverse() {
        for t in all_topologies() {
            for g in 0..t.gene_count() {
                let c = t.connection(g).unwrap();
                assert_eq!(t.gene(c), Some(g), "{t:?} gene {g}");
            }
            assert_eq!(t.connection(t.gene_count()), None);
            assert_eq!(t.gene(Connection::HiddenBias(t.hidden)), None);
            assert_eq!(
                t.gene(Connection::Recurrent { from: 0, to: 0 }).is_some(),
                t.recurrent
            );
        }
    }

    #[test]
    fn every_gene_enters_exactly_one_node() {
        for t in all_topologies() {
            let mut owner = vec![None; t.gene_count()];
            for node in t.nodes() {
                for g in t.incoming(node) {
                    assert_eq!(owner[g], None, "{t:?}: gene {g} enters two nodes");
                    owner[g] = Some(node);
                    let to = match t.connection(g).unwrap() {
                        Connection::HiddenBias(k)
                        | Connection::InputToHidden { hidden: k, .. }
                        | Connection::Recurrent { to: k, .. }
                        | Connection::CrossRecurrent { to: k, .. } => Node::Hidden(k),
                        Connection::OutputBias
                        | Connection::HiddenToOutput(_)
                        | Connection::CrossToOutput(_) => Node::Output,
                    };
                    assert_eq!(to, node);
                }
            }
            assert!(
                owner.iter().all(Option::is_some),
                "{t:?}: a gene enters no node"
            );
            assert_eq!(t.nodes().count(), t.hidden + 1);
            assert_eq!(t.incoming(Node::Hidden(t.hidden)).count(), 0);
        }
    }

    #[test]
    fn touching_lists_every_gene_naming_the_node_once() {
        for t in all_topologies() {
            for k in 0..t.hidden {
                let mut touching: Vec<usize> = t.touching(k).collect();
                touching.sort_unstable();
                let expected: Vec<usize> = (0..t.gene_count())
                    .filter(|&g| match t.connection(g).unwrap() {
                        Connection::HiddenBias(j)
                        | Connection::InputToHidden { hidden: j, .. }
                        | Connection::HiddenToOutput(j)
                        | Connection::CrossToOutput(j) => j == k,
                        Connection::Recurrent { from, to }
                        | Connection::CrossRecurrent { from, to } => from == k || to == k,
                        Connection::OutputBias => false,
                    })
                    .collect();
                assert_eq!(touching, expected, "{t:?} node {k}");
                let sides = if t.split_hidden { 2 } else { 1 };
                let recurrent = if t.recurrent { 2 * t.hidden - 1 } else { 0 };
                assert_eq!(
                    touching.len(),
                    1 + t.inputs() + sides * (recurrent + 1),
                    "{t:?}"
                );
            }
            assert_eq!(t.touching(t.hidden).count(), 0);
        }
    }

    #[test]
    fn a_split_topology_round_trips_and_the_shared_one_is_written_as_before() {
        let shared = serde_json::to_string(&paper()).unwrap();
        assert_eq!(
            shared,
            r#"{"hidden":4,"recurrent":true,"edge_inputs":true}"#
        );
        let split = Topology {
            split_hidden: true,
            ..paper()
        };
        let text = serde_json::to_string(&split).unwrap();
        assert_eq!(serde_json::from_str::<Topology>(&text).unwrap(), split);
        assert_eq!(serde_json::from_str::<Topology>(&shared).unwrap(), paper());
    }
}
