//! The controller: a layered recurrent network over connection genes, driving both wheels
//! through mirror symmetry (SPEC 8), and the canonical form of its genome (SPEC 9).
//!
//! This module knows nothing of the simulator or of evolution. A [`Genome`] is a flat array
//! of connection genes laid out by its [`Topology`]; a [`MirroredController`] compiles it into
//! dense weight arrays once and then turns 8 sensor readings into two motor commands per step
//! without allocating.
//!
//! # Exactness of the canonical form
//!
//! Negating or permuting hidden nodes must leave the motor commands *exactly* unchanged, not
//! just up to rounding, so that a canonical genome is the same controller. Two things make
//! that hold in floating point:
//!
//! - Every sum whose terms are indexed by hidden nodes (a hidden node's recurrent inputs, the
//!   output's inputs) is taken by `symmetric_sum`: the terms are sorted by value, then added
//!   pairwise from both ends. The result depends only on the multiset of terms, so permuting
//!   hidden nodes cannot change it; and negating every term negates it exactly, because the
//!   sorted order of the negated terms is the reverse of the original and the pairing is
//!   palindromic.
//! - Sums over inputs are taken in the fixed input order, which relabelling never changes.
//!
//! IEEE round-to-nearest is symmetric, so `fl(-a - b) = -fl(a + b)` and `(-a) * b = -(a * b)`
//! exactly. The only asymmetry is the sign of a zero sum (`x + -x` is `+0` either way); a
//! signed zero only ever reaches another sum, a product or the motor's steps (where `-0.0`
//! and `0.0` are one activation), none of which lets it change a non-zero value, so the motor
//! commands agree exactly.
//!
//! # Non-finite values
//!
//! Linear recurrent units can grow geometrically. The rule, applied at every step:
//!
//! - a hidden value is clamped to `[-HIDDEN_LIMIT, HIDDEN_LIMIT]` before it is used or stored
//!   as recurrent state, and a NaN hidden value (only possible when `inf - inf` arises from
//!   astronomically large weights) becomes 0, both as output and as state. So the recurrent
//!   state is always finite, and an absent connection (effective weight 0) contributes
//!   exactly nothing, never `0 * inf = NaN`;
//! - the output's sigmoid maps an activation of `+inf` to +10 and `-inf` to -10 (its limits),
//!   and a NaN activation drives the motor at 0.
//!
//! Both rules commute with negation, so they keep the canonical form exact.

use crate::math::exp;
use serde::{Deserialize, Serialize};

/// Number of IR proximity sensors of the Khepera. \[ksim\]
pub const SENSORS: usize = 8;

/// Largest sensor reading; readings are scaled by it into [0, 1]. Larger readings are treated
/// as this value. \[ksim\]
pub const SENSOR_MAX: u16 = 1023;

/// The edge detectors: signed differences `s[a] - s[b]` of neighbouring scaled sensors.
/// [inferred, SPEC 8: the paper says "edge-detecting inputs", not which ones]
pub const EDGE_PAIRS: [(usize, usize); 6] = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (6, 7)];

/// The mirror image of the robot's sensor ring: sensor `i` of the mirrored robot is sensor
/// `MIRROR[i]` of the real one (left and right swapped, front and back kept). [ksim layout,
/// paper: mirror symmetry]
pub const MIRROR: [usize; SENSORS] = [5, 4, 3, 2, 1, 0, 7, 6];

/// Largest motor command in absolute value; the output sigmoid maps onto [-10, +10]. \[paper\]
pub const MOTOR_MAX: i32 = 10;

/// Hidden nodes of the paper's network. \[paper\]
pub const DEFAULT_HIDDEN: usize = 4;

/// A sane upper bound on hidden nodes: the paper used 4; 32 keeps genomes small (1,537 genes,
/// 2,593 split) and lets a step keep its scratch on the stack. \[default\]
pub const MAX_HIDDEN: usize = 32;

/// Bound on a hidden value's magnitude (see the module docs). Far beyond anything a controller
/// with weights of order 1 produces from inputs in [-1, 1], yet small enough that products
/// with any plausible evolved weight cannot overflow. \[default\]
pub const HIDDEN_LIMIT: f64 = 1e12;

const MAX_INPUTS: usize = SENSORS + EDGE_PAIRS.len();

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
    fn feeding(&self) -> usize {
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

    fn effective(&self, connection: Connection) -> f64 {
        self.topology
            .gene(connection)
            .map_or(0.0, |g| self.genes[g].effective())
    }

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
        let (flipped, keys): (Vec<bool>, Vec<Vec<f64>>) =
            (0..self.topology.hidden).map(|k| self.node_key(k)).unzip();
        let mut order: Vec<usize> = (0..self.topology.hidden).collect();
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
        let t = &self.topology;
        let signed: Vec<Gene> = std::iter::once(Connection::HiddenBias(k))
            .chain((0..t.inputs()).map(|input| Connection::InputToHidden { input, hidden: k }))
            .chain([Connection::HiddenToOutput(k), Connection::CrossToOutput(k)])
            .filter_map(|c| t.gene(c).map(|g| self.genes[g]))
            .collect();
        // The loops from a node's own copy and from its mirror image: negation keeps both.
        let self_loop: Vec<Gene> = [
            Connection::Recurrent { from: k, to: k },
            Connection::CrossRecurrent { from: k, to: k },
        ]
        .into_iter()
        .filter_map(|c| t.gene(c).map(|g| self.genes[g]))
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
        let genes = (0..self.genes.len())
            .map(|g| {
                let (source, negate) = relabelling.source(&self.topology, g);
                let gene = self.genes[source];
                Gene {
                    present: gene.present,
                    weight: if negate { -gene.weight } else { gene.weight },
                }
            })
            .collect();
        Genome {
            topology: self.topology,
            genes,
        }
    }

    /// The canonical form against competing conventions (Thierens et al.; SPEC 9): the same
    /// controller, with every hidden bias non-negative and the hidden nodes sorted (see
    /// [`Genome::canonical_relabelling`]).
    pub fn canonical(&self) -> Genome {
        self.relabelled(&self.canonical_relabelling())
    }

    /// Sum of absolute differences of effective weights, gene by gene, as the genomes stand;
    /// infinite for genomes of different topologies. See [`genotype_distance`].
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

/// A value of the left copy and of the right copy, side by side: the two copies run in
/// lockstep on the same weights, so each operation is one of two lanes.
type Pair = [f64; 2];

/// One node's values in `N` copies of the network side by side: the left and right copies of
/// one controller ([`Pair`]), or of several robots' controllers, the left copies first and
/// then the right ones in the same order (`[left 0, left 1, ..., right 0, right 1, ...]`,
/// see [`MirroredController::step_lanes`]). So the right copies' inputs are the left copies'
/// inputs of the mirrored sensor, taken whole, and a copy's other side is `N / 2` lanes on.
type Lanes<const N: usize> = [f64; N];

/// Robots whose controllers [`MirroredController::step_lanes`] steps side by side: so that
/// the additions of one robot's network, each waiting for the one before, run beside the
/// others'. \[default\]
pub const LANES: usize = 4;

/// Copies of the network in [`MirroredController::step_lanes`]: two a robot.
const COPIES: usize = 2 * LANES;

/// `a` and `b` in increasing order. Only the sign of a zero can depend on which was which
/// (`-0.0` and `0.0` compare equal), and a term's zero sign can only change the sign of a
/// zero sum (see the module docs). A NaN term (a non-finite weight, which `genes_mut` allows,
/// times a zero hidden value) may land anywhere, but it makes the sum NaN in every order, and
/// a NaN sum becomes 0 as a hidden value and stops the motor as an output.
#[inline(always)]
fn ordered(a: f64, b: f64) -> (f64, f64) {
    if b < a { (b, a) } else { (a, b) }
}

/// For each lane, the sum of `terms` as a function of their multiset alone, with
/// `sum(-t) = -sum(t)` exactly (up to the sign of a zero result; see the module docs): the
/// terms sorted by value, then added pairwise from both ends. Sorts `terms` in place.
#[inline(always)]
fn symmetric_sum<const N: usize, const L: usize>(terms: &mut [Lanes<L>; N]) -> Lanes<L> {
    if N == 4 {
        // The paper's 4 hidden nodes: the sorting network without its last exchange, free of
        // data-dependent branches (a minimum and a maximum per exchange, both lanes at once).
        // It puts the least term first and the greatest last; the middle two may stay out of
        // order, but they are added to each other, which does not depend on their order.
        for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3)] {
            let [first, second] = [terms[i], terms[j]];
            for lane in 0..L {
                (terms[i][lane], terms[j][lane]) = ordered(first[lane], second[lane]);
            }
        }
    } else {
        // Insertion sort, a lane at a time: a network has few hidden nodes.
        for lane in 0..L {
            let mut column: [f64; N] = std::array::from_fn(|i| terms[i][lane]);
            for i in 1..N {
                let mut j = i;
                while j > 0 && column[j] < column[j - 1] {
                    column.swap(j - 1, j);
                    j -= 1;
                }
            }
            for (term, value) in terms.iter_mut().zip(column) {
                term[lane] = value;
            }
        }
    }
    let mut sum = [0.0; L];
    for lane in 0..L {
        for i in 0..N / 2 {
            sum[lane] += terms[i][lane] + terms[N - 1 - i][lane];
        }
        if N % 2 == 1 {
            sum[lane] += terms[N / 2][lane];
        }
    }
    sum
}

/// A hidden value made safe to use and store (see the module docs): clamped as
/// `f64::clamp` clamps, and 0 for NaN. Written as selects, without `clamp`'s branch on NaN,
/// so that the lanes' step takes all its lanes at once (compare, select), where it took
/// them one by one.
#[inline(always)]
fn sanitise(value: f64) -> f64 {
    let low = if value < -HIDDEN_LIMIT {
        -HIDDEN_LIMIT
    } else {
        value
    };
    let clamped = if low > HIDDEN_LIMIT {
        HIDDEN_LIMIT
    } else {
        low
    };
    if value.is_nan() { 0.0 } else { clamped }
}

/// The motor command for an output activation by the output's sigmoid \[paper\]:
/// `round(20 / (1 + e^-a) - 10)`, and 0 for NaN. This is the rule; [`motor`] gives the same
/// commands without computing `e^-a`.
fn sigmoid_motor(activation: f64) -> i32 {
    if activation.is_nan() {
        0
    } else {
        let span = f64::from(2 * MOTOR_MAX);
        (span / (1.0 + exp(-activation)) - f64::from(MOTOR_MAX)).round() as i32
    }
}

/// A key whose integer order is the order of the doubles (for non-NaN values), and back.
fn order_key(x: f64) -> i64 {
    let bits = x.to_bits() as i64;
    bits ^ ((((bits >> 63) as u64) >> 1) as i64)
}

fn from_order_key(key: i64) -> f64 {
    f64::from_bits((key ^ ((((key >> 63) as u64) >> 1) as i64)) as u64)
}

/// Activations at which [`sigmoid_motor`] is -10 and +10, beyond which it stays there: the
/// bisection's ends. \[default\] Any ends beyond +-ln 39 (about 3.66, where the sigmoid's 20
/// steps end) would do.
const MOTOR_SATURATED: (f64, f64) = (-40.0, 40.0);

/// The least activation at which [`sigmoid_motor`] gives `command` or more, by bisection over
/// the doubles in order between the saturated ends.
fn first_activation_for(command: i32) -> f64 {
    // Invariant: sigmoid_motor(lo) < command <= sigmoid_motor(hi).
    let (mut lo, mut hi) = (order_key(MOTOR_SATURATED.0), order_key(MOTOR_SATURATED.1));
    while i128::from(hi) - i128::from(lo) > 1 {
        let mid = ((i128::from(lo) + i128::from(hi)) / 2) as i64;
        if sigmoid_motor(from_order_key(mid)) >= command {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    from_order_key(hi)
}

/// The steps of the motor command: the least activation at which [`sigmoid_motor`] gives
/// -9, -8, ..., +10, found once.
static MOTOR_STEPS: std::sync::LazyLock<[f64; 2 * MOTOR_MAX as usize]> =
    std::sync::LazyLock::new(|| {
        std::array::from_fn(|k| first_activation_for(k as i32 + 1 - MOTOR_MAX))
    });

/// The motor command for an output activation: [`sigmoid_motor`]'s, as -10 plus the number of
/// its steps at or below the activation, and 0 for NaN.
///
/// This gives the sigmoid's command for every activation if the rule never steps back as the
/// activation grows. Every operation of it but `exp` is monotone under round-to-nearest, and
/// `exp` is within an ulp of the truth, so a step back could only lie within a few ulps of a
/// step: the test checks every double within 100,000 of each step exactly, and doubles across
/// the whole range at random (farther from a step, the sigmoid is at least 1e-11 away from a
/// half-integer, far beyond what `exp`'s error can move).
#[inline(always)]
fn motor(activation: f64) -> i32 {
    motors(&[activation], &MOTOR_STEPS)[0]
}

/// [`motor`] of each of `N` activations, by the steps `steps` (which must be
/// [`MOTOR_STEPS`]): each step compared with all the activations at once. The counts are
/// 64-bit, as wide as the activations, so that a comparison's mask is counted as it is;
/// with 32-bit counts the compiler took each activation against all the steps instead,
/// and twice the instructions.
#[inline(always)]
fn motors<const N: usize>(
    activations: &[f64; N],
    steps: &[f64; 2 * MOTOR_MAX as usize],
) -> [i32; N] {
    let mut reached = [0i64; N];
    for &t in steps {
        for (count, &a) in reached.iter_mut().zip(activations) {
            *count += i64::from(a >= t);
        }
    }
    let mut commands = [0; N];
    for ((command, &count), &a) in commands.iter_mut().zip(&reached).zip(activations) {
        // At most 20 steps: the count fits.
        *command = if a.is_nan() {
            0
        } else {
            count as i32 - MOTOR_MAX
        };
    }
    commands
}

/// The effective weights (absent genes as 0) of a network with `H` hidden nodes, in fixed
/// arrays so that a step runs in registers, without bounds checks or allocation. `T` is the
/// number of hidden nodes feeding each hidden-indexed sum: `H` for two separate copies, `2H`
/// for split hidden nodes (this side's, then the other side's).
#[derive(Clone, Debug)]
struct Weights<const H: usize, const T: usize> {
    inputs: usize,
    recurrent: bool,
    bias: [f64; H],
    /// `input[i][k]`: input `i` into hidden node `k`. Input-major, so that a step accumulates
    /// all hidden nodes side by side: independent chains of additions, each in input order.
    input: [[f64; H]; MAX_INPUTS],
    /// `recurrent_weights[to][from]`: from this side's node `from` for `from < H`, from the
    /// other side's node `from - H` beyond.
    recurrent_weights: [[f64; T]; H],
    output_bias: f64,
    /// From this side's nodes, then the other side's.
    output: [f64; T],
}

impl<const H: usize, const T: usize> Weights<H, T> {
    fn new(genome: &Genome) -> Self {
        debug_assert_eq!(T, genome.topology.feeding());
        let t = genome.topology;
        let get = |c| genome.effective(c);
        let n = t.inputs();
        Weights {
            inputs: n,
            recurrent: t.recurrent,
            bias: std::array::from_fn(|k| get(Connection::HiddenBias(k))),
            input: std::array::from_fn(|input| {
                std::array::from_fn(|hidden| {
                    if input < n {
                        get(Connection::InputToHidden { input, hidden })
                    } else {
                        0.0
                    }
                })
            }),
            recurrent_weights: std::array::from_fn(|to| {
                std::array::from_fn(|from| {
                    if from < H {
                        get(Connection::Recurrent { from, to })
                    } else {
                        get(Connection::CrossRecurrent { from: from - H, to })
                    }
                })
            }),
            output_bias: get(Connection::OutputBias),
            output: std::array::from_fn(|k| {
                if k < H {
                    get(Connection::HiddenToOutput(k))
                } else {
                    get(Connection::CrossToOutput(k - H))
                }
            }),
        }
    }

    /// Node `j` of the `T` feeding a sum, in every lane: this side's node for `j < H`, else
    /// the other side's node `j - H` (the left and right halves of the lanes swapped).
    #[inline(always)]
    fn feeder<const L: usize>(state: &[Lanes<L>; H], j: usize) -> Lanes<L> {
        if j < H {
            state[j]
        } else {
            let other = state[j - H];
            std::array::from_fn(|lane| other[(lane + L / 2) % L])
        }
    }

    /// One step of `L` copies (laid out as [`Lanes`] says): updates their
    /// hidden `state` (the previous step's values) from their `inputs` and returns their
    /// output activations. Each lane computes what one copy alone would, operation for
    /// operation.
    #[inline(always)]
    fn step<const L: usize>(
        &self,
        inputs: &[Lanes<L>; MAX_INPUTS],
        state: &mut [Lanes<L>; H],
    ) -> Lanes<L> {
        let mut next: [Lanes<L>; H] = self.bias.map(|b| [b; L]);
        for (row, x) in self.input[..self.inputs].iter().zip(inputs) {
            for k in 0..H {
                for lane in 0..L {
                    next[k][lane] += row[k] * x[lane];
                }
            }
        }
        self.step_from(next, state)
    }

    /// [`Weights::step`] of [`COPIES`] lanes with AVX2: the hidden nodes' input sums in
    /// whole vectors of four lanes, each node's bias and then each input's product added in
    /// input order, as [`Weights::step`] adds them; then the rest of its step. The compiler
    /// had taken the portable loop's sums across nodes and lanes at once, with shuffles
    /// between.
    ///
    /// # Safety
    /// The machine must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn step_avx2(
        &self,
        inputs: &[Lanes<COPIES>; MAX_INPUTS],
        state: &mut [Lanes<COPIES>; H],
    ) -> Lanes<COPIES> {
        use std::arch::x86_64::*;
        const _: () = assert!(COPIES == 8);
        let mut sums = self.bias.map(|b| [_mm256_set1_pd(b); 2]);
        for (row, x) in self.input[..self.inputs].iter().zip(inputs) {
            // SAFETY: a lane array holds 8 doubles: 4 from its start and 4 from its middle.
            let x = unsafe {
                [
                    _mm256_loadu_pd(x.as_ptr()),
                    _mm256_loadu_pd(x.as_ptr().add(4)),
                ]
            };
            for (sum, &w) in sums.iter_mut().zip(row) {
                let w = _mm256_set1_pd(w);
                for (half, x) in sum.iter_mut().zip(x) {
                    *half = _mm256_add_pd(*half, _mm256_mul_pd(w, x));
                }
            }
        }
        let mut next = [[0.0; COPIES]; H];
        for (value, [left, right]) in next.iter_mut().zip(sums) {
            store_halves(value, left, right);
        }
        self.step_from(next, state)
    }

    /// The rest of [`Weights::step`] from the hidden nodes' input sums `next` (bias and
    /// inputs): their recurrent inputs, the state kept, and the output.
    #[inline(always)]
    fn step_from<const L: usize>(
        &self,
        mut next: [Lanes<L>; H],
        state: &mut [Lanes<L>; H],
    ) -> Lanes<L> {
        if self.recurrent {
            for (value, weights) in next.iter_mut().zip(&self.recurrent_weights) {
                let mut terms: [Lanes<L>; T] =
                    std::array::from_fn(|j| Self::feeder(state, j).map(|h| weights[j] * h));
                let sum = symmetric_sum(&mut terms);
                for lane in 0..L {
                    value[lane] += sum[lane];
                }
            }
        }
        // Loops, not `array::map`, whose closures the compiler may leave out of line.
        for (kept, value) in state.iter_mut().zip(&next) {
            for (kept, &value) in kept.iter_mut().zip(value) {
                *kept = sanitise(value);
            }
        }
        let mut terms: [Lanes<L>; T] =
            std::array::from_fn(|j| Self::feeder(state, j).map(|h| self.output[j] * h));
        symmetric_sum(&mut terms).map(|sum| self.output_bias + sum)
    }
}

/// Every reading scaled to [0, 1]: `SCALED[s]` is `s / SENSOR_MAX`, the division done once
/// (at compile time, by the same IEEE rule), so that a step looks it up.
const SCALED: [f64; SENSOR_MAX as usize + 1] = {
    let mut t = [0.0; SENSOR_MAX as usize + 1];
    let mut s = 0;
    while s <= SENSOR_MAX as usize {
        t[s] = s as f64 / SENSOR_MAX as f64;
        s += 1;
    }
    t
};

/// The sensor readings scaled to [0, 1] (larger readings as [`SENSOR_MAX`]).
#[inline(always)]
fn scale(sensors: &[u16; SENSORS]) -> [f64; SENSORS] {
    sensors.map(|s| SCALED[usize::from(s.min(SENSOR_MAX))])
}

/// The inputs of the copies of `L / 2` robots from their readings (see [`Lanes`]), into
/// `inputs` (every value written): each robot's left copy sees its readings as they are,
/// its right copy through [`MIRROR`]. The left halves are filled robot by robot; each
/// sensor's right half is then its mirror sensor's left half, and the edge detectors are
/// taken across all lanes at once. Written into the caller's array rather than returned,
/// which the compiler copied whole (a tenth of the lanes' step's instructions).
#[inline(always)]
fn fill_inputs<const L: usize>(sensors: &[[u16; SENSORS]], inputs: &mut [Lanes<L>; MAX_INPUTS]) {
    let robots = L / 2;
    debug_assert_eq!(sensors.len(), robots);
    for (robot, readings) in sensors.iter().enumerate() {
        for (input, scaled) in inputs.iter_mut().zip(scale(readings)) {
            input[robot] = scaled;
        }
    }
    for k in 0..SENSORS {
        let mirrored = inputs[MIRROR[k]];
        inputs[k][robots..].copy_from_slice(&mirrored[..robots]);
    }
    for (n, &(a, b)) in EDGE_PAIRS.iter().enumerate() {
        let (x, y) = (inputs[a], inputs[b]);
        for ((edge, x), y) in inputs[SENSORS + n].iter_mut().zip(x).zip(y) {
            *edge = x - y;
        }
    }
}

/// The two copies of a network with `H` hidden nodes and their recurrent states, left
/// and right side by side.
#[derive(Clone, Debug)]
struct Mirrored<const H: usize, const T: usize> {
    weights: Weights<H, T>,
    state: [Pair; H],
    /// The states of [`LANES`] robots' copies, for [`MirroredController::step_lanes`].
    lanes: [Lanes<COPIES>; H],
    /// Scratch for the lanes' inputs, every value written afresh each step (kept here so
    /// that no step clears an array first).
    inputs: [Lanes<COPIES>; MAX_INPUTS],
}

/// One step of [`LANES`] robots' networks ([`Weights::step`]), and their motor commands;
/// `inputs` is scratch.
#[inline(always)]
fn lane_step<const H: usize, const T: usize>(
    weights: &Weights<H, T>,
    sensors: &[[u16; SENSORS]; LANES],
    state: &mut [Lanes<COPIES>; H],
    inputs: &mut [Lanes<COPIES>; MAX_INPUTS],
    steps: &[f64; 2 * MOTOR_MAX as usize],
) -> [(i32, i32); LANES] {
    fill_inputs(sensors, inputs);
    lane_motors(&weights.step(inputs, state), steps)
}

/// [`lane_step`]'s results with AVX2, whose 16 registers of four lanes hold the sums that
/// SSE2's of two spill: its inputs filled by [`fill_inputs_avx2`] and its hidden nodes'
/// input sums taken by [`Weights::step_avx2`], the rest of the step compiled for AVX2 from
/// the portable code. The same IEEE operations in the same order (no fused multiply-add),
/// so the same bits.
///
/// # Safety
/// The machine must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lane_step_avx2<const H: usize, const T: usize>(
    weights: &Weights<H, T>,
    sensors: &[[u16; SENSORS]; LANES],
    state: &mut [Lanes<COPIES>; H],
    inputs: &mut [Lanes<COPIES>; MAX_INPUTS],
    steps: &[f64; 2 * MOTOR_MAX as usize],
) -> [(i32, i32); LANES] {
    // SAFETY: the machine has AVX2.
    let activations = unsafe {
        fill_inputs_avx2(sensors, inputs);
        weights.step_avx2(inputs, state)
    };
    lane_motors(&activations, steps)
}

/// [`fill_inputs`] of [`LANES`] robots with AVX2: the same values, each the same table
/// entry or the same IEEE difference, in whole vectors of four lanes. The compiler made
/// [`fill_inputs`] one value at a time, each reading extracted, looked up and stored alone,
/// and the network's first loads of four then waited on those single stores.
///
/// The readings are turned sensor by sensor (all four robots' readings of a sensor side by
/// side), each sensor's four scaled readings gathered from [`SCALED`]: the left copies'
/// inputs. A right copy's input is its mirror sensor's left one.
///
/// # Safety
/// The machine must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn fill_inputs_avx2(
    sensors: &[[u16; SENSORS]; LANES],
    inputs: &mut [Lanes<COPIES>; MAX_INPUTS],
) {
    use std::arch::x86_64::*;
    const _: () = assert!(LANES == 4 && SENSORS == 8);
    let cap = _mm_set1_epi16(SENSOR_MAX as i16);
    // SAFETY: each robot's 8 readings are 16 bytes.
    let robot =
        |r: usize| _mm_min_epu16(unsafe { _mm_loadu_si128(sensors[r].as_ptr().cast()) }, cap);
    let (r0, r1, r2, r3) = (robot(0), robot(1), robot(2), robot(3));
    // Sensors 0 to 3, then 4 to 7: each 32-bit unit holds one sensor of two robots.
    let (a, b) = (_mm_unpacklo_epi16(r0, r1), _mm_unpacklo_epi16(r2, r3));
    let (c, d) = (_mm_unpackhi_epi16(r0, r1), _mm_unpackhi_epi16(r2, r3));
    // Each holds two sensors, the four robots' readings of each in 64 bits.
    let pairs = [
        _mm_unpacklo_epi32(a, b),
        _mm_unpackhi_epi32(a, b),
        _mm_unpacklo_epi32(c, d),
        _mm_unpackhi_epi32(c, d),
    ];
    let mut left = [_mm256_setzero_pd(); SENSORS];
    for (p, &pair) in pairs.iter().enumerate() {
        let (low, high) = (
            _mm_cvtepu16_epi32(pair),
            _mm_cvtepu16_epi32(_mm_unpackhi_epi64(pair, pair)),
        );
        // SAFETY: every index is a reading capped at SENSOR_MAX, inside SCALED.
        unsafe {
            left[2 * p] = _mm256_i32gather_pd::<8>(SCALED.as_ptr(), low);
            left[2 * p + 1] = _mm256_i32gather_pd::<8>(SCALED.as_ptr(), high);
        }
    }
    for (k, input) in inputs[..SENSORS].iter_mut().enumerate() {
        store_halves(input, left[k], left[MIRROR[k]]);
    }
    for (input, &(a, b)) in inputs[SENSORS..].iter_mut().zip(&EDGE_PAIRS) {
        store_halves(
            input,
            _mm256_sub_pd(left[a], left[b]),
            _mm256_sub_pd(left[MIRROR[a]], left[MIRROR[b]]),
        );
    }
}

/// `left` into the first 4 lanes of `to` and `right` into the other 4: the left and the
/// right copies (see [`Lanes`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn store_halves(
    to: &mut Lanes<COPIES>,
    left: std::arch::x86_64::__m256d,
    right: std::arch::x86_64::__m256d,
) {
    use std::arch::x86_64::_mm256_storeu_pd;
    const _: () = assert!(COPIES == 2 * LANES && LANES == 4);
    // SAFETY: a lane array holds 8 doubles: 4 from its start and 4 from its middle.
    unsafe {
        _mm256_storeu_pd(to.as_mut_ptr(), left);
        _mm256_storeu_pd(to.as_mut_ptr().add(LANES), right);
    }
}

/// The motor commands of every lane ([`motors`]), robot by robot `(left, right)`.
#[inline(always)]
fn lane_motors(
    activations: &Lanes<COPIES>,
    steps: &[f64; 2 * MOTOR_MAX as usize],
) -> [(i32, i32); LANES] {
    let commands = motors(activations, steps);
    let mut pairs = [(0, 0); LANES];
    for (robot, pair) in pairs.iter_mut().enumerate() {
        *pair = (commands[robot], commands[LANES + robot]);
    }
    pairs
}

/// What [`MirroredController`] needs of a [`Mirrored`] network of any size.
trait Copies: std::fmt::Debug + Send + Sync {
    fn reset(&mut self);
    fn activations(&mut self, sensors: &[u16; SENSORS]) -> (f64, f64);
    fn lane_motors(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES];
    #[cfg(test)]
    fn state(&self) -> (Vec<f64>, Vec<f64>);
    /// [`Copies::lane_motors`] by the portable step, whatever the machine: its path where
    /// the machine lacks AVX2.
    fn portable_lane_motors(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES];
    fn boxed_clone(&self) -> Box<dyn Copies>;
}

impl<const H: usize, const T: usize> Copies for Mirrored<H, T> {
    fn reset(&mut self) {
        self.state = [[0.0; 2]; H];
        self.lanes = [[0.0; COPIES]; H];
    }

    fn activations(&mut self, sensors: &[u16; SENSORS]) -> (f64, f64) {
        let mut inputs = [[0.0; 2]; MAX_INPUTS];
        fill_inputs(std::slice::from_ref(sensors), &mut inputs);
        let [left, right] = self.weights.step(&inputs, &mut self.state);
        (left, right)
    }

    fn lane_motors(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the machine has AVX2.
            return unsafe {
                lane_step_avx2(
                    &self.weights,
                    sensors,
                    &mut self.lanes,
                    &mut self.inputs,
                    &MOTOR_STEPS,
                )
            };
        }
        self.portable_lane_motors(sensors)
    }

    fn portable_lane_motors(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES] {
        let steps = &*MOTOR_STEPS;
        lane_step(
            &self.weights,
            sensors,
            &mut self.lanes,
            &mut self.inputs,
            steps,
        )
    }

    #[cfg(test)]
    fn state(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.state.iter().map(|s| s[0]).collect(),
            self.state.iter().map(|s| s[1]).collect(),
        )
    }

    fn boxed_clone(&self) -> Box<dyn Copies> {
        Box::new(self.clone())
    }
}

/// A [`Mirrored`] network for `genome`, of the size its topology says.
fn mirrored(genome: &Genome) -> Box<dyn Copies> {
    fn build<const H: usize, const T: usize>(genome: &Genome) -> Box<dyn Copies> {
        Box::new(Mirrored::<H, T> {
            weights: Weights::new(genome),
            state: [[0.0; 2]; H],
            lanes: [[0.0; COPIES]; H],
            inputs: [[0.0; COPIES]; MAX_INPUTS],
        })
    }
    macro_rules! by_size {
        ($($h:literal)+) => {
            match (genome.topology.hidden, genome.topology.split_hidden) {
                $(($h, false) => build::<$h, $h>(genome),)+
                $(($h, true) => build::<$h, { 2 * $h }>(genome),)+
                (h, _) => unreachable!("hidden = {h}: Topology::validate keeps it in 1..={MAX_HIDDEN}"),
            }
        };
    }
    by_size!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32)
}

/// The two-wheel controller \[paper\]: one genome; the left motor is the network fed the
/// sensors as they are, the right motor the same network fed the mirrored sensors (with split
/// hidden nodes, each side's nodes and output also take the other side's nodes). Each copy
/// keeps its own recurrent state, zero at construction and after [`MirroredController::reset`].
#[derive(Debug)]
pub struct MirroredController {
    copies: Box<dyn Copies>,
}

impl Clone for MirroredController {
    fn clone(&self) -> Self {
        MirroredController {
            copies: self.copies.boxed_clone(),
        }
    }
}

impl MirroredController {
    pub fn new(genome: &Genome) -> Self {
        MirroredController {
            copies: mirrored(genome),
        }
    }

    /// Zeroes the recurrent state of both copies, as at the start of a trial, and of every
    /// robot of [`MirroredController::step_lanes`].
    pub fn reset(&mut self) {
        self.copies.reset();
    }

    /// One step: sensor readings (0..=1023) to motor commands `(left, right)`, each in
    /// -10..=10.
    pub fn step(&mut self, sensors: &[u16; SENSORS]) -> (i32, i32) {
        let (left, right) = self.activations(sensors);
        (motor(left), motor(right))
    }

    /// One step of [`LANES`] robots side by side, each with its own recurrent state (apart
    /// from [`MirroredController::step`]'s): robot `i`'s motor commands are what a controller
    /// of its own, reset when these were and stepped by `step` with robot `i`'s readings
    /// alone, would give, bit for bit.
    pub fn step_lanes(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES] {
        self.copies.lane_motors(sensors)
    }

    /// The output activations before the sigmoid, `(left, right)`.
    fn activations(&mut self, sensors: &[u16; SENSORS]) -> (f64, f64) {
        self.copies.activations(sensors)
    }

    /// The recurrent states of the left and right copies.
    #[cfg(test)]
    fn state(&self) -> (Vec<f64>, Vec<f64>) {
        self.copies.state()
    }

    /// [`MirroredController::step_lanes`] by the portable step, whatever the machine.
    #[cfg(test)]
    fn step_lanes_portably(&mut self, sensors: &[[u16; SENSORS]; LANES]) -> [(i32, i32); LANES] {
        self.copies.portable_lane_motors(sensors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn paper() -> Topology {
        Topology::default()
    }

    fn genome_with(topology: Topology, set: &[(Connection, f64)]) -> Genome {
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

    /// Same value, NaN included; `-0.0` equals `0.0` (see the module docs).
    fn same(a: f64, b: f64) -> bool {
        a == b || a.is_nan() && b.is_nan()
    }

    fn all_topologies() -> Vec<Topology> {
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

    #[test]
    fn the_output_is_the_rounded_sigmoid() {
        for (a, m) in [
            (0.0, 0),
            (0.2, 1),
            (-0.2, -1),
            (0.05, 0),
            (3.0, 9),
            (5.0, 10),
            (-5.0, -10),
        ] {
            let g = genome_with(paper(), &[(Connection::OutputBias, a)]);
            let mut c = MirroredController::new(&g);
            assert_eq!(c.step(&[0; 8]), (m, m), "bias {a}");
        }
        assert_eq!(motor(f64::INFINITY), 10);
        assert_eq!(motor(f64::NEG_INFINITY), -10);
        assert_eq!(motor(f64::NAN), 0);
    }

    #[test]
    fn the_motor_steps_give_the_sigmoids_command_for_every_activation() {
        // Around every step, where rounding decides, every double within 100,000 of it.
        for &t in MOTOR_STEPS.iter() {
            let k = order_key(t);
            for a in (k - 100_000..=k + 100_000).map(from_order_key) {
                assert_eq!(motor(a), sigmoid_motor(a), "{a:e}");
            }
        }
        // Everywhere else, at random, the saturated ends and the special values included.
        let mut rng = crate::seed::Seed::new(4).rng();
        for _ in 0..1_000_000 {
            let a = match rng.random_range(0..4) {
                0 => rng.random_range(-12.0..12.0),
                1 => rng.random_range(-60.0..60.0),
                2 => from_order_key(rng.random_range(order_key(f64::MIN)..=order_key(f64::MAX))),
                _ => f64::from(rng.random_range(-80..=80)) / 4.0,
            };
            assert_eq!(motor(a), sigmoid_motor(a), "{a:e}");
        }
        for a in [
            0.0,
            -0.0,
            f64::MIN,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            assert_eq!(motor(a), sigmoid_motor(a), "{a:e}");
        }
        assert_eq!(sigmoid_motor(MOTOR_SATURATED.0), -MOTOR_MAX);
        assert_eq!(sigmoid_motor(MOTOR_SATURATED.1), MOTOR_MAX);
        // The steps lie between the saturated ends, in order, about the sigmoid's own.
        assert!(MOTOR_STEPS.windows(2).all(|w| w[0] < w[1]));
        assert!(MOTOR_STEPS[0] > MOTOR_SATURATED.0 && MOTOR_STEPS[19] < MOTOR_SATURATED.1);
        // Command 1 from 20 / (1 + e^-a) - 10 = 0.5 on.
        assert!((MOTOR_STEPS[10] - (10.5f64 / 9.5).ln()).abs() < 1e-9);
    }

    #[test]
    fn hidden_nodes_are_linear_and_recurrence_uses_the_previous_step() {
        // h0 = 0.5 + 2 * s2 + 0.5 * h0(t-1); h1 = edge s0-s1 + h0(t-1); a = h0 - h1.
        let edge01 = SENSORS;
        let g = genome_with(
            paper(),
            &[
                (Connection::HiddenBias(0), 0.5),
                (
                    Connection::InputToHidden {
                        input: 2,
                        hidden: 0,
                    },
                    2.0,
                ),
                (Connection::Recurrent { from: 0, to: 0 }, 0.5),
                (
                    Connection::InputToHidden {
                        input: edge01,
                        hidden: 1,
                    },
                    1.0,
                ),
                (Connection::Recurrent { from: 0, to: 1 }, 1.0),
                (Connection::HiddenToOutput(0), 1.0),
                (Connection::HiddenToOutput(1), -1.0),
            ],
        );
        let mut c = MirroredController::new(&g);
        let sensors = [1023, 0, 1023, 0, 0, 0, 0, 0];
        let mut h0 = 0.0;
        for _ in 0..5 {
            let h1 = 1.0 + h0;
            h0 = 0.5 + 2.0 + 0.5 * h0;
            let (left, _) = c.activations(&sensors);
            assert_eq!(left, h0 - h1);
        }
        // The right copy sees the mirror image: s2 becomes s3 = 0, s0 - s1 becomes s5 - s4.
        let mut c = MirroredController::new(&g);
        let (_, right) = c.activations(&sensors);
        assert_eq!(right, 0.5);
    }

    #[test]
    fn the_scaled_readings_are_the_divisions() {
        for s in 0..=SENSOR_MAX {
            let want = f64::from(s) / f64::from(SENSOR_MAX);
            assert_eq!(SCALED[usize::from(s)].to_bits(), want.to_bits(), "{s}");
        }
        assert_eq!(scale(&[5000, 1023, 0, 1, 2, 3, 4, 65535])[0], 1.0);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_lanes_inputs_with_avx2_are_the_portable_ones() {
        use rand::RngExt;
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = crate::seed::Seed::new(9).rng();
        for _ in 0..2_000 {
            let sensors: [[u16; SENSORS]; LANES] = std::array::from_fn(|_| {
                std::array::from_fn(|_| match rng.random_range(0..10) {
                    0 => u16::MAX,
                    1 => rng.random_range(SENSOR_MAX..u16::MAX),
                    _ => rng.random_range(0..=SENSOR_MAX),
                })
            });
            let (mut want, mut got) = (
                [[f64::NAN; COPIES]; MAX_INPUTS],
                [[0.0; COPIES]; MAX_INPUTS],
            );
            fill_inputs(&sensors, &mut want);
            // SAFETY: the machine has AVX2.
            unsafe { fill_inputs_avx2(&sensors, &mut got) };
            let bits =
                |inputs: &[Lanes<COPIES>; MAX_INPUTS]| inputs.map(|lanes| lanes.map(f64::to_bits));
            assert_eq!(bits(&got), bits(&want), "{sensors:?}");
        }
    }

    #[test]
    fn edge_detectors_are_differences_of_neighbours_and_readings_saturate() {
        let sensors = [1023, 0, 512, 100, 2000, 7, 300, 1];
        let mut both: [Pair; MAX_INPUTS] = [[f64::NAN; 2]; MAX_INPUTS];
        fill_inputs(&[sensors], &mut both);
        let (inputs, mirrored): (Vec<f64>, Vec<f64>) = both.iter().map(|&[l, r]| (l, r)).unzip();
        let s = |i: usize| f64::from(sensors[i].min(1023)) / 1023.0;
        assert_eq!(inputs[4], 1.0);
        for (e, &(a, b)) in EDGE_PAIRS.iter().enumerate() {
            assert_eq!(inputs[SENSORS + e], s(a) - s(b));
        }
        assert_eq!(
            &mirrored[..SENSORS],
            &[s(5), s(4), s(3), s(2), s(1), s(0), s(7), s(6)]
        );
        assert_eq!(mirrored[SENSORS], s(5) - s(4));
        assert_eq!(mirrored[SENSORS + 5], s(7) - s(6));
    }

    #[test]
    fn an_exploding_recurrent_node_saturates_and_never_reaches_a_motor_as_non_finite() {
        let g = genome_with(
            paper(),
            &[
                (Connection::HiddenBias(0), 1.0),
                (Connection::Recurrent { from: 0, to: 0 }, 10.0),
                (Connection::HiddenToOutput(0), -1e-12),
            ],
        );
        let mut c = MirroredController::new(&g);
        for _ in 0..100 {
            let (l, r) = c.step(&[0; 8]);
            assert!((-10..=10).contains(&l) && (-10..=10).contains(&r));
        }
        assert_eq!(c.state().0[0], HIDDEN_LIMIT);
        assert_eq!(c.activations(&[0; 8]).0, -1.0);
        assert_eq!(c.step(&[0; 8]), (-5, -5));
    }

    #[test]
    fn a_nan_hidden_value_becomes_zero_and_a_nan_activation_stops_the_motor() {
        // Node 1 saturates at -HIDDEN_LIMIT; at the next step node 0's inputs overflow to
        // +inf and its recurrent link from node 1 to -inf: their sum is NaN.
        let t = paper();
        let g = genome_with(
            t,
            &[
                (Connection::HiddenBias(0), f64::MAX),
                (
                    Connection::InputToHidden {
                        input: 0,
                        hidden: 0,
                    },
                    f64::MAX,
                ),
                (Connection::HiddenBias(1), -1e13),
                (Connection::Recurrent { from: 1, to: 0 }, 1e300),
                (Connection::HiddenToOutput(0), 1.0),
                (Connection::OutputBias, 0.5),
            ],
        );
        let mut c = MirroredController::new(&g);
        let sensors = [1023, 0, 0, 0, 0, 0, 0, 0];
        let (a, _) = c.activations(&sensors);
        assert_eq!(
            (c.state().0[0], c.state().0[1], a),
            (HIDDEN_LIMIT, -HIDDEN_LIMIT, 1e12 + 0.5)
        );
        let (a, _) = c.activations(&sensors);
        assert_eq!((c.state().0[0], a), (0.0, 0.5));
        // Two hidden nodes at the limit, weighted to overflow in opposite directions.
        let g = genome_with(
            t,
            &[
                (Connection::HiddenBias(0), 1e13),
                (Connection::HiddenBias(1), 1e13),
                (Connection::HiddenToOutput(0), 1e300),
                (Connection::HiddenToOutput(1), -1e300),
            ],
        );
        let mut c = MirroredController::new(&g);
        assert!(c.activations(&[0; 8]).0.is_nan());
        assert_eq!(c.step(&[0; 8]), (0, 0));
        assert!(c.state().0.iter().all(|h| h.is_finite()));
    }

    #[test]
    fn reset_zeroes_both_copies() {
        let g = genome_with(
            paper(),
            &[
                (
                    Connection::InputToHidden {
                        input: 0,
                        hidden: 0,
                    },
                    1.0,
                ),
                (Connection::Recurrent { from: 0, to: 0 }, 0.9),
                (Connection::HiddenToOutput(0), 2.0),
            ],
        );
        let sensors = [900, 0, 0, 0, 0, 300, 0, 0];
        let mut fresh = MirroredController::new(&g);
        let first = fresh.activations(&sensors);
        let mut used = MirroredController::new(&g);
        for _ in 0..10 {
            used.activations(&sensors);
        }
        assert_ne!(used.activations(&sensors), first);
        used.reset();
        assert_eq!(used.activations(&sensors), first);
    }

    #[test]
    fn symmetric_sum_has_teeth() {
        // Left to right, these terms give 0 or 1 depending on their order.
        let naive = |t: &[f64]| t.iter().fold(0.0, |s, x| s + x);
        assert_ne!(naive(&[1e16, 1.0, -1e16]), naive(&[1e16, -1e16, 1.0]));
        // Both lanes, and the general sort (5 terms) beside the network (4).
        let mut a = [[1e16, 1e16], [1.0, 1.0], [-1e16, -1e16], [3.5, 3.5]];
        let mut b = [[3.5, -1e16], [-1e16, 1.0], [1.0, 3.5], [1e16, 1e16]];
        let mut neg = [[-1e16, 1e16], [-1.0, -1.0], [1e16, -1e16], [-3.5, -3.5]];
        let s = symmetric_sum(&mut a);
        assert_eq!(s, symmetric_sum(&mut b));
        assert_eq!(s.map(|x| -x), symmetric_sum(&mut neg));
        let mut five = [
            [1e16, 0.25],
            [1.0, 1e16],
            [-1e16, 3.5],
            [3.5, -1e16],
            [0.25, 1.0],
        ];
        let mut again = [
            [0.25, 1.0],
            [3.5, -1e16],
            [1e16, 0.25],
            [-1e16, 3.5],
            [1.0, 1e16],
        ];
        let s5 = symmetric_sum(&mut five);
        assert_eq!(s5, symmetric_sum(&mut again));
        assert_eq!(s5[0], s5[1]);
    }

    fn weight() -> impl Strategy<Value = f64> {
        prop_oneof![
            6 => -2.0..2.0f64,
            // Ties, between nodes and between terms.
            2 => (-2i32..=2).prop_map(f64::from),
            1 => -1e6..1e6f64,
            // Overflow to infinities and NaN.
            1 => prop_oneof![Just(1e300), Just(-1e300), Just(f64::MAX)],
        ]
    }

    fn topology() -> impl Strategy<Value = Topology> {
        (1usize..=6, any::<bool>(), any::<bool>(), any::<bool>()).prop_map(
            |(hidden, recurrent, edge_inputs, split_hidden)| Topology {
                hidden,
                recurrent,
                edge_inputs,
                split_hidden,
            },
        )
    }

    fn genome() -> impl Strategy<Value = Genome> {
        topology().prop_flat_map(|t| {
            prop::collection::vec(
                (any::<bool>(), weight()).prop_map(|(present, weight)| Gene { present, weight }),
                t.gene_count(),
            )
            .prop_map(move |genes| Genome::new(t, genes).unwrap())
        })
    }

    fn sensors() -> impl Strategy<Value = Vec<[u16; SENSORS]>> {
        let reading = prop_oneof![4 => 0u16..=1023, 1 => Just(0u16), 1 => Just(1023u16)];
        prop::collection::vec(prop::array::uniform8(reading), 1..40)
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

    /// The network one copy at a time, written out from the genome's connections: the
    /// reference the two-lane step must reproduce. Sums over hidden nodes sort their terms by
    /// `total_cmp` and add them pairwise from both ends; sums over inputs go in input order.
    struct Reference {
        genome: Genome,
        left: Vec<f64>,
        right: Vec<f64>,
    }

    impl Reference {
        fn new(genome: &Genome) -> Self {
            let h = genome.topology().hidden;
            Reference {
                genome: genome.clone(),
                left: vec![0.0; h],
                right: vec![0.0; h],
            }
        }

        fn sum(mut terms: Vec<f64>) -> f64 {
            terms.sort_by(f64::total_cmp);
            let n = terms.len();
            let mut sum = 0.0;
            for i in 0..n / 2 {
                sum += terms[i] + terms[n - 1 - i];
            }
            if n % 2 == 1 {
                sum += terms[n / 2];
            }
            sum
        }

        /// One side's next hidden values, from its inputs and both sides' previous values
        /// (the other side's only with split hidden nodes).
        fn side(genome: &Genome, inputs: &[f64], own: &[f64], other: &[f64]) -> Vec<f64> {
            let t = *genome.topology();
            let w = |c| genome.effective(c);
            (0..t.hidden)
                .map(|k| {
                    let mut v = w(Connection::HiddenBias(k));
                    for (input, &x) in inputs.iter().enumerate().take(t.inputs()) {
                        v += w(Connection::InputToHidden { input, hidden: k }) * x;
                    }
                    if t.recurrent {
                        let mut terms: Vec<f64> = (0..t.hidden)
                            .map(|from| w(Connection::Recurrent { from, to: k }) * own[from])
                            .collect();
                        if t.split_hidden {
                            terms.extend((0..t.hidden).map(|from| {
                                w(Connection::CrossRecurrent { from, to: k }) * other[from]
                            }));
                        }
                        v += Self::sum(terms);
                    }
                    sanitise(v)
                })
                .collect()
        }

        /// One side's output activation from both sides' new hidden values.
        fn output(genome: &Genome, own: &[f64], other: &[f64]) -> f64 {
            let t = *genome.topology();
            let w = |c| genome.effective(c);
            let mut terms: Vec<f64> = (0..t.hidden)
                .map(|k| w(Connection::HiddenToOutput(k)) * own[k])
                .collect();
            if t.split_hidden {
                terms.extend((0..t.hidden).map(|k| w(Connection::CrossToOutput(k)) * other[k]));
            }
            w(Connection::OutputBias) + Self::sum(terms)
        }

        fn activations(&mut self, sensors: &[u16; SENSORS]) -> (f64, f64) {
            let scaled = scale(sensors);
            let inputs = |view: [usize; SENSORS]| -> Vec<f64> {
                let seen: Vec<f64> = view.iter().map(|&k| scaled[k]).collect();
                let edges = EDGE_PAIRS.iter().map(|&(a, b)| seen[a] - seen[b]);
                seen.iter().copied().chain(edges).collect()
            };
            let (l, r) = (inputs(std::array::from_fn(|k| k)), inputs(MIRROR));
            let g = &self.genome;
            let left = Self::side(g, &l, &self.left, &self.right);
            let right = Self::side(g, &r, &self.right, &self.left);
            (self.left, self.right) = (left, right);
            (
                Self::output(g, &self.left, &self.right),
                Self::output(g, &self.right, &self.left),
            )
        }
    }

    #[test]
    fn the_lanes_motor_commands_are_the_motors() {
        let steps = &*MOTOR_STEPS;
        let mut values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 1e300];
        for &t in steps.iter() {
            values.extend([
                t,
                f64::from_bits(t.to_bits() - 1),
                f64::from_bits(t.to_bits() + 1),
            ]);
        }
        for chunk in values.chunks(COPIES) {
            let mut a = [0.25; COPIES];
            a[..chunk.len()].copy_from_slice(chunk);
            let got = lane_motors(&a, steps);
            for (robot, &(left, right)) in got.iter().enumerate() {
                assert_eq!((left, right), (motor(a[robot]), motor(a[LANES + robot])));
            }
        }
    }

    #[test]
    fn robots_stepped_side_by_side_move_as_each_alone() {
        use rand::RngExt;
        let mut rng = crate::seed::Seed::new(77).rng();
        let mut turned = 0;
        for topology in all_topologies() {
            for _ in 0..4 {
                let genes = (0..topology.gene_count())
                    .map(|_| Gene {
                        present: rng.random_range(0..10) < 7,
                        weight: rng.random_range(-3.0..3.0),
                    })
                    .collect();
                let g = Genome::new(topology, genes).unwrap();
                let mut side = MirroredController::new(&g);
                let mut portable = MirroredController::new(&g);
                let mut alone: Vec<_> = (0..LANES).map(|_| MirroredController::new(&g)).collect();
                let mut single = MirroredController::new(&g);
                for step in 0..60 {
                    if step == 40 {
                        side.reset();
                        portable.reset();
                        alone.iter_mut().for_each(MirroredController::reset);
                        single.reset();
                    }
                    let sensors: [[u16; SENSORS]; LANES] = std::array::from_fn(|_| {
                        std::array::from_fn(|_| {
                            if rng.random_range(0..3) == 0 {
                                0
                            } else {
                                rng.random_range(0..1100)
                            }
                        })
                    });
                    let want: [(i32, i32); LANES] =
                        std::array::from_fn(|i| alone[i].step(&sensors[i]));
                    assert_eq!(side.step_lanes(&sensors), want, "{topology:?}, step {step}");
                    // The portable lanes' step too, which an AVX2 machine does not take.
                    assert_eq!(
                        portable.step_lanes_portably(&sensors),
                        want,
                        "{topology:?}, step {step}"
                    );
                    // Its own single robot is apart from the lanes.
                    assert_eq!(side.step(&sensors[1]), single.step(&sensors[1]));
                    turned += want.iter().filter(|(l, r)| l != r).count();
                }
            }
        }
        // The robots do not all drive alike: the lanes are checked on varied commands.
        assert!(turned > 1000, "{turned}");
    }

    #[test]
    fn split_hidden_nodes_see_the_other_sides_copies() {
        let t = Topology {
            hidden: 2,
            split_hidden: true,
            ..paper()
        };
        // Node 0 reads sensor 0; the right side's node 0 reads its mirror image, sensor 5.
        // Each output takes only the other side's node 0.
        let g = genome_with(
            t,
            &[
                (
                    Connection::InputToHidden {
                        input: 0,
                        hidden: 0,
                    },
                    1.0,
                ),
                (Connection::CrossToOutput(0), 2.0),
                (Connection::CrossRecurrent { from: 0, to: 1 }, 3.0),
                (Connection::HiddenToOutput(1), 5.0),
            ],
        );
        let mut c = MirroredController::new(&g);
        let mut sensors = [0; SENSORS];
        sensors[5] = 1023;
        // Step 1: right node 0 = 1 (sensor 5); the left output takes it, twice.
        assert_eq!(c.activations(&sensors), (2.0, 0.0));
        // Step 2: left node 1 = 3 x right node 0 of step 1; the left output adds 5 x that.
        assert_eq!(c.activations(&[0; SENSORS]), (15.0, 0.0));
        assert_eq!(c.state(), (vec![0.0, 3.0], vec![0.0, 0.0]));
        // Without the split the same connections are refused.
        assert!(paper().gene(Connection::CrossToOutput(0)).is_none());
        assert!(
            paper()
                .gene(Connection::CrossRecurrent { from: 0, to: 0 })
                .is_none()
        );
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

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]
        #[test]
        fn the_two_lane_step_is_the_reference_network(g in genome(), sequence in sensors()) {
            // Bit for bit, NaN aside: no sum of either ever comes out as -0.0, since each
            // starts from a bias that is never -0.0, or from +0.0.
            let bits = |a: f64, b: f64| a.to_bits() == b.to_bits() || a.is_nan() && b.is_nan();
            let (mut fast, mut reference) = (MirroredController::new(&g), Reference::new(&g));
            for (t, s) in sequence.iter().enumerate() {
                let (l, r) = fast.activations(s);
                let (rl, rr) = reference.activations(s);
                prop_assert!(
                    bits(l, rl) && bits(r, rr),
                    "step {}: ({}, {}) != ({}, {})", t, l, r, rl, rr
                );
                let (left, right) = fast.state();
                prop_assert!(left.iter().zip(&reference.left).all(|(&a, &b)| bits(a, b)));
                prop_assert!(right.iter().zip(&reference.right).all(|(&a, &b)| bits(a, b)));
            }
        }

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

        #[test]
        fn mirrored_sensors_swap_the_motors(g in genome(), sequence in sensors()) {
            let mut straight = MirroredController::new(&g);
            let mut mirrored = MirroredController::new(&g);
            for s in &sequence {
                let m: [u16; SENSORS] = std::array::from_fn(|i| s[MIRROR[i]]);
                let (l, r) = straight.step(s);
                prop_assert_eq!(mirrored.step(&m), (r, l));
            }
        }

        #[test]
        fn motors_stay_in_range(g in genome(), sequence in sensors()) {
            let mut c = MirroredController::new(&g);
            for s in &sequence {
                let (l, r) = c.step(s);
                prop_assert!((-MOTOR_MAX..=MOTOR_MAX).contains(&l));
                prop_assert!((-MOTOR_MAX..=MOTOR_MAX).contains(&r));
                prop_assert!(c.state().0.iter().chain(&c.state().1).all(|h| h.is_finite()));
            }
        }
    }
}
