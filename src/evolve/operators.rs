//! The six genetic operators (SPEC 9) and random initial chromosomes.
//!
//! Mutations change a genome in place and leave its island tags alone; crossovers bring both
//! parents to canonical form (Thierens et al.'s treatment of competing conventions), then make
//! two complementary children whose genes carry their tags with them.

use super::{EaParams, IslandTag, OperatorWeights};
use crate::network::{Gene, Genome, GenomeError, Node, Topology};
use crate::seed::Rng;
use rand::RngExt;

/// A genome and, per gene, the island it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Chromosome {
    genome: Genome,
    tags: Vec<IslandTag>,
}

impl Chromosome {
    /// A chromosome whose every gene comes from island `tag`.
    pub fn new(genome: Genome, tag: IslandTag) -> Self {
        let tags = vec![tag; genome.genes().len()];
        Chromosome { genome, tags }
    }

    pub fn genome(&self) -> &Genome {
        &self.genome
    }

    /// The genome, for mutation; its topology, hence its length, cannot change.
    pub fn genome_mut(&mut self) -> &mut Genome {
        &mut self.genome
    }

    /// The island each gene came from, gene by gene.
    pub fn tags(&self) -> &[IslandTag] {
        &self.tags
    }

    /// The genome in canonical form, the tags moved along with the genes.
    pub fn canonical(&self) -> Chromosome {
        let relabelling = self.genome.canonical_relabelling();
        Chromosome {
            genome: self.genome.relabelled(&relabelling),
            tags: relabelling.permute(self.genome.topology(), &self.tags),
        }
    }

    /// A random initial chromosome \[paper\]: each gene present with the initial presence
    /// probability, each weight uniform in the initial range.
    pub fn random(
        topology: Topology,
        params: &EaParams,
        tag: IslandTag,
        rng: &mut Rng,
    ) -> Result<Self, GenomeError> {
        topology.validate()?;
        let r = params.initial_weight_range;
        let genes = (0..topology.gene_count())
            .map(|_| Gene {
                present: rng.random_bool(params.initial_presence_probability),
                weight: rng.random_range(-r..=r),
            })
            .collect();
        Ok(Chromosome::new(Genome::new(topology, genes)?, tag))
    }
}

/// The four mutations: one parent, one child; island tags are kept. \[paper\]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mutation {
    /// Each weight, with the weight mutation probability, gets += uniform(-r, r).
    BiasedWeight,
    /// One non-input node: each of its incoming weights gets += uniform(-r, r).
    BiasedNodes,
    /// One hidden node: removed (all its connections absent) or, rarely, fully activated.
    NodeExistence,
    /// Each presence bit flips with the flip probability.
    Connectivity,
}

/// The two crossovers: two parents, brought to canonical form, give two complementary
/// children. \[paper\]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Crossover {
    /// Each gene from either parent; the second child gets the other parent's gene.
    Uniform,
    /// Each non-input node with all its incoming genes from one parent, half the nodes from
    /// each.
    Nodes,
}

/// One of the six operators, drawn once per birth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Operator {
    Mutation(Mutation),
    Crossover(Crossover),
}

impl Operator {
    /// The six operators, in the paper's order.
    pub const ALL: [Operator; 6] = [
        Operator::Crossover(Crossover::Uniform),
        Operator::Mutation(Mutation::BiasedWeight),
        Operator::Mutation(Mutation::BiasedNodes),
        Operator::Crossover(Crossover::Nodes),
        Operator::Mutation(Mutation::NodeExistence),
        Operator::Mutation(Mutation::Connectivity),
    ];

    fn weight(self, weights: &OperatorWeights) -> u32 {
        match self {
            Operator::Crossover(Crossover::Uniform) => weights.uniform_crossover,
            Operator::Mutation(Mutation::BiasedWeight) => weights.biased_weight_mutation,
            Operator::Mutation(Mutation::BiasedNodes) => weights.biased_nodes_mutation,
            Operator::Crossover(Crossover::Nodes) => weights.nodes_crossover,
            Operator::Mutation(Mutation::NodeExistence) => weights.node_existence_mutation,
            Operator::Mutation(Mutation::Connectivity) => weights.connectivity_mutation,
        }
    }

    /// Draws an operator with probability proportional to its weight.
    pub fn choose(weights: &OperatorWeights, rng: &mut Rng) -> Operator {
        let total: u64 = Operator::ALL
            .iter()
            .map(|o| u64::from(o.weight(weights)))
            .sum();
        let mut x = rng.random_range(0..total.max(1));
        for o in Operator::ALL {
            let w = u64::from(o.weight(weights));
            if x < w {
                return o;
            }
            x -= w;
        }
        // Only reached with all weights zero, which validation refuses.
        Operator::Mutation(Mutation::BiasedWeight)
    }

    /// The children of `first`: a mutation's one, or a crossover's two with a second parent
    /// that `second` draws (after `first` was drawn, before the crossover's own draws).
    pub fn breed<'c>(
        self,
        first: &Chromosome,
        second: impl FnOnce(&mut Rng) -> &'c Chromosome,
        params: &EaParams,
        rng: &mut Rng,
    ) -> Vec<Chromosome> {
        match self {
            Operator::Mutation(mutation) => {
                let mut child = first.clone();
                mutation.apply(child.genome_mut(), params, rng);
                vec![child]
            }
            Operator::Crossover(crossover) => {
                let second = second(rng);
                crossover.apply(first, second, rng).into()
            }
        }
    }
}

impl Mutation {
    pub fn apply(self, genome: &mut Genome, params: &EaParams, rng: &mut Rng) {
        match self {
            Mutation::BiasedWeight => biased_weight_mutation(genome, params, rng),
            Mutation::BiasedNodes => biased_nodes_mutation(genome, params, rng),
            Mutation::NodeExistence => node_existence_mutation(genome, params, rng),
            Mutation::Connectivity => connectivity_mutation(genome, params, rng),
        }
    }
}

impl Crossover {
    /// Two children of the canonical forms of `a` and `b`. Parents of different topologies
    /// cannot be lined up; they come back canonical but otherwise unchanged.
    pub fn apply(self, a: &Chromosome, b: &Chromosome, rng: &mut Rng) -> [Chromosome; 2] {
        let children = [a.canonical(), b.canonical()];
        if a.genome.topology() != b.genome.topology() {
            return children;
        }
        match self {
            Crossover::Uniform => uniform_crossover(children, rng),
            Crossover::Nodes => nodes_crossover(children, rng),
        }
    }
}

/// uniform(-r, r), inclusive: a change is "in a range of [-0.3, +0.3]". \[paper\]
fn perturbation(params: &EaParams, rng: &mut Rng) -> f64 {
    let r = params.weight_mutation_range;
    rng.random_range(-r..=r)
}

fn biased_weight_mutation(genome: &mut Genome, params: &EaParams, rng: &mut Rng) {
    for gene in genome.genes_mut() {
        if rng.random_bool(params.weight_mutation_probability) {
            gene.weight += perturbation(params, rng);
        }
    }
}

fn biased_nodes_mutation(genome: &mut Genome, params: &EaParams, rng: &mut Rng) {
    let topology = *genome.topology();
    let node = random_node(&topology, rng);
    for g in topology.incoming(node) {
        genome.genes_mut()[g].weight += perturbation(params, rng);
    }
}

fn node_existence_mutation(genome: &mut Genome, params: &EaParams, rng: &mut Rng) {
    let topology = *genome.topology();
    let hidden = rng.random_range(0..topology.hidden.max(1));
    let present = !rng.random_bool(params.node_removal_probability);
    for g in topology.touching(hidden) {
        genome.genes_mut()[g].present = present;
    }
}

fn connectivity_mutation(genome: &mut Genome, params: &EaParams, rng: &mut Rng) {
    for gene in genome.genes_mut() {
        if rng.random_bool(params.connectivity_flip_probability) {
            gene.present = !gene.present;
        }
    }
}

fn random_node(topology: &Topology, rng: &mut Rng) -> Node {
    let k = rng.random_range(0..=topology.hidden);
    if k < topology.hidden {
        Node::Hidden(k)
    } else {
        Node::Output
    }
}

/// Swaps gene `g` (and its tag) between the two children.
fn swap_gene(children: &mut [Chromosome; 2], g: usize) {
    let [x, y] = children;
    std::mem::swap(&mut x.genome.genes_mut()[g], &mut y.genome.genes_mut()[g]);
    std::mem::swap(&mut x.tags[g], &mut y.tags[g]);
}

fn uniform_crossover(mut children: [Chromosome; 2], rng: &mut Rng) -> [Chromosome; 2] {
    for g in 0..children[0].tags.len() {
        if rng.random_bool(0.5) {
            swap_gene(&mut children, g);
        }
    }
    children
}

fn nodes_crossover(mut children: [Chromosome; 2], rng: &mut Rng) -> [Chromosome; 2] {
    let topology = *children[0].genome.topology();
    let mut nodes: Vec<Node> = topology.nodes().collect();
    // A uniform random half of the nodes (rounded down) goes to the first child from the
    // second parent: a partial Fisher-Yates shuffle picks it.
    let half = nodes.len() / 2;
    for i in 0..half {
        let j = rng.random_range(i..nodes.len());
        nodes.swap(i, j);
    }
    for &node in &nodes[..half] {
        for g in topology.incoming(node) {
            swap_gene(&mut children, g);
        }
    }
    children
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::Seed;

    fn random(seed: u64, tag: IslandTag) -> Chromosome {
        Chromosome::random(
            Topology::default(),
            &EaParams::default(),
            tag,
            &mut Seed::new(seed).rng(),
        )
        .unwrap()
    }

    /// A random parent and its child by `mutation`, over seeds `0..n`.
    fn mutations(mutation: Mutation, params: &EaParams, n: u64) -> Vec<(Genome, Genome)> {
        (0..n)
            .map(|s| {
                let parent = random(s, 0).genome;
                let mut child = parent.clone();
                mutation.apply(&mut child, params, &mut Seed::new(s).child(1).rng());
                (parent, child)
            })
            .collect()
    }

    #[test]
    fn initial_chromosomes_have_half_their_genes_present_and_weights_in_range() {
        let (mut present, mut total) = (0, 0);
        let mut extreme = 0.0f64;
        for s in 0..200 {
            let c = random(s, 7);
            assert!(c.tags().iter().all(|&t| t == 7));
            for g in c.genome().genes() {
                present += usize::from(g.present);
                total += 1;
                assert!((-1.0..=1.0).contains(&g.weight));
                extreme = extreme.max(g.weight.abs());
            }
        }
        let share = present as f64 / total as f64;
        assert!((0.48..0.52).contains(&share), "{share}");
        assert!(extreme > 0.99);
        let params = EaParams::default();
        for hidden in [0, usize::MAX] {
            let bad = Topology {
                hidden,
                ..Topology::default()
            };
            let err = Chromosome::random(bad, &params, 0, &mut Seed::new(0).rng()).unwrap_err();
            assert!(matches!(err, GenomeError::Topology(_)), "{err}");
        }
    }

    #[test]
    fn the_operator_mix_follows_the_weights() {
        let mut rng = Seed::new(1).rng();
        let weights = OperatorWeights::default();
        let draws = 80_000;
        let mut counts = [0usize; 6];
        for _ in 0..draws {
            let o = Operator::choose(&weights, &mut rng);
            counts[Operator::ALL.iter().position(|&x| x == o).unwrap()] += 1;
        }
        for (count, expected) in counts.iter().zip([2.0, 2.0, 1.0, 1.0, 1.0, 1.0]) {
            let share = *count as f64 / draws as f64;
            assert!((share - expected / 8.0).abs() < 0.01, "{counts:?}");
        }
        let only_nodes = OperatorWeights {
            uniform_crossover: 0,
            biased_weight_mutation: 0,
            biased_nodes_mutation: 3,
            nodes_crossover: 0,
            node_existence_mutation: 0,
            connectivity_mutation: 0,
        };
        for _ in 0..100 {
            assert_eq!(
                Operator::choose(&only_nodes, &mut rng),
                Operator::Mutation(Mutation::BiasedNodes)
            );
        }
    }

    #[test]
    fn biased_weight_mutation_changes_a_tenth_of_the_weights_by_at_most_the_range() {
        let (mut changed, mut total) = (0, 0);
        let mut largest = 0.0f64;
        for (parent, child) in mutations(Mutation::BiasedWeight, &EaParams::default(), 1000) {
            for (a, b) in parent.genes().iter().zip(child.genes()) {
                assert_eq!(a.present, b.present);
                let d = (a.weight - b.weight).abs();
                assert!(d <= 0.3 + 1e-12, "{d}");
                largest = largest.max(d);
                changed += usize::from(d > 0.0);
                total += 1;
            }
        }
        let share = changed as f64 / total as f64;
        assert!((0.095..0.105).contains(&share), "{share}");
        assert!(largest > 0.29);
    }

    #[test]
    fn biased_nodes_mutation_changes_the_incoming_weights_of_one_node() {
        let topology = Topology::default();
        let nodes: Vec<Node> = topology.nodes().collect();
        let mut hits = vec![0usize; nodes.len()];
        for (parent, child) in mutations(Mutation::BiasedNodes, &EaParams::default(), 2000) {
            let changed: Vec<usize> = (0..topology.gene_count())
                .filter(|&g| parent.genes()[g] != child.genes()[g])
                .collect();
            let node = nodes
                .iter()
                .position(|&n| topology.incoming(n).eq(changed.iter().copied()))
                .expect("the changed genes are exactly one node's incoming genes");
            hits[node] += 1;
            for &g in &changed {
                let (a, b) = (parent.genes()[g], child.genes()[g]);
                assert_eq!(a.present, b.present);
                assert!((a.weight - b.weight).abs() <= 0.3 + 1e-12);
            }
        }
        // Each of the 5 non-input nodes about 400 times in 2000.
        assert!(hits.iter().all(|&h| (330..470).contains(&h)), "{hits:?}");
    }

    #[test]
    fn node_existence_mutation_removes_a_node_95_percent_of_the_time() {
        let topology = Topology::default();
        let (mut removed, mut activated) = (0u32, 0u32);
        for (parent, child) in mutations(Mutation::NodeExistence, &EaParams::default(), 4000) {
            // The mutated node is the one whose connections now all agree; in a random
            // parent, 23 presence bits agree by chance with probability 2^-22.
            let uniform: Vec<usize> = (0..topology.hidden)
                .filter(|&k| {
                    let mut bits = topology.touching(k).map(|g| child.genes()[g].present);
                    let first = bits.next();
                    bits.all(|b| Some(b) == first)
                })
                .collect();
            let [k] = uniform[..] else {
                panic!("one mutated node, found {uniform:?}")
            };
            let touching: Vec<usize> = topology.touching(k).collect();
            if child.genes()[touching[0]].present {
                activated += 1;
            } else {
                removed += 1;
            }
            for g in 0..topology.gene_count() {
                let (a, b) = (parent.genes()[g], child.genes()[g]);
                assert_eq!(a.weight, b.weight);
                assert!(touching.contains(&g) || a.present == b.present);
            }
        }
        let share = f64::from(removed) / f64::from(removed + activated);
        assert!((0.94..0.96).contains(&share), "{share}");
        let always = EaParams {
            node_removal_probability: 1.0,
            ..EaParams::default()
        };
        for (_, child) in mutations(Mutation::NodeExistence, &always, 50) {
            let absent = (0..topology.hidden)
                .filter(|&k| topology.touching(k).all(|g| !child.genes()[g].present))
                .count();
            assert!(absent >= 1);
        }
    }

    #[test]
    fn connectivity_mutation_flips_a_tenth_of_the_bits() {
        let (mut flipped, mut total) = (0, 0);
        for (parent, child) in mutations(Mutation::Connectivity, &EaParams::default(), 1000) {
            for (a, b) in parent.genes().iter().zip(child.genes()) {
                assert_eq!(a.weight, b.weight);
                flipped += usize::from(a.present != b.present);
                total += 1;
            }
        }
        let share = flipped as f64 / total as f64;
        assert!((0.095..0.105).contains(&share), "{share}");
    }

    /// Which parent (tag 0 or 1) each gene of a child came from.
    fn origins(child: &Chromosome) -> Vec<usize> {
        child.tags().iter().map(|&t| usize::from(t)).collect()
    }

    #[test]
    fn uniform_crossover_makes_complementary_children_from_canonical_parents() {
        let (mut from_first, mut total) = (0, 0);
        for s in 0..300 {
            let (a, b) = (random(2 * s, 0), random(2 * s + 1, 1));
            let (ca, cb) = (a.canonical(), b.canonical());
            let [x, y] = Crossover::Uniform.apply(&a, &b, &mut Seed::new(s).rng());
            let parent = |o: usize| if o == 0 { &ca } else { &cb };
            for (g, (ox, oy)) in origins(&x).into_iter().zip(origins(&y)).enumerate() {
                assert_eq!(ox + oy, 1, "the children are complementary");
                assert_eq!(x.genome().genes()[g], parent(ox).genome().genes()[g]);
                assert_eq!(y.genome().genes()[g], parent(oy).genome().genes()[g]);
                from_first += usize::from(ox == 0);
                total += 1;
            }
        }
        let share = from_first as f64 / total as f64;
        assert!((0.48..0.52).contains(&share), "{share}");
    }

    #[test]
    fn nodes_crossover_takes_whole_nodes_half_from_each_parent() {
        let topology = Topology::default();
        let nodes: Vec<Node> = topology.nodes().collect();
        let mut from_second = vec![0usize; nodes.len()];
        for s in 0..1000 {
            let (a, b) = (random(2 * s, 0), random(2 * s + 1, 1));
            let (ca, cb) = (a.canonical(), b.canonical());
            let [x, y] = Crossover::Nodes.apply(&a, &b, &mut Seed::new(s).rng());
            let (ox, oy) = (origins(&x), origins(&y));
            let mut swapped = 0;
            for (n, &node) in nodes.iter().enumerate() {
                let incoming: Vec<usize> = topology.incoming(node).collect();
                let o = ox[incoming[0]];
                let (px, py) = if o == 0 { (&ca, &cb) } else { (&cb, &ca) };
                for &g in &incoming {
                    assert_eq!((ox[g], oy[g]), (o, 1 - o), "a node comes whole");
                    assert_eq!(x.genome().genes()[g], px.genome().genes()[g]);
                    assert_eq!(y.genome().genes()[g], py.genome().genes()[g]);
                }
                swapped += o;
                from_second[n] += o;
            }
            assert_eq!(swapped, nodes.len() / 2);
        }
        // Each node goes to the first child from the second parent 2 times in 5.
        assert!(
            from_second.iter().all(|&c| (340..460).contains(&c)),
            "{from_second:?}"
        );
    }

    #[test]
    fn crossover_lines_up_a_network_with_a_relabelled_copy_of_itself() {
        let mut relabelled = 0;
        for s in 0..50 {
            let a = random(s, 0);
            // Some relabelling of `a`: the canonical one of another random genome.
            let relabelling = random(1000 + s, 0).genome().canonical_relabelling();
            relabelled += usize::from(!relabelling.is_identity());
            let b = Chromosome::new(a.genome().relabelled(&relabelling), 1);
            for crossover in [Crossover::Uniform, Crossover::Nodes] {
                let [x, y] = crossover.apply(&a, &b, &mut Seed::new(s).rng());
                assert_eq!(x.genome(), a.canonical().genome(), "{crossover:?}");
                assert_eq!(y.genome(), a.canonical().genome(), "{crossover:?}");
            }
        }
        assert!(relabelled > 40);
    }

    #[test]
    fn canonical_chromosomes_move_tags_with_genes() {
        let a = random(3, 0);
        let mut tags = a.clone();
        tags.tags = (0..a.tags.len()).map(|g| g as IslandTag).collect();
        let c = tags.canonical();
        for (gene, &source) in c.genome().genes().iter().zip(c.tags()) {
            let original = a.genome().genes()[usize::from(source)];
            assert_eq!(gene.present, original.present);
            assert_eq!(gene.weight.abs(), original.weight.abs());
        }
    }
}
