"""The genetic operators: neat-python genomes with the reference's MultiNEAT initial genome,
mutation and crossover on top of them, and a run's random state and innovation tracker as JSON.

`CppnSpace` holds one neat-python `DefaultGenomeConfig` (one per CPPN: body, brain) with its
innovation tracker and node-key counter. neat-python is the genome container (node and link
genes, innovation numbers, NEAT crossover, copy); the initial genome and the mutation are
MultiNEAT's as the reference calls them (ci-group/MultiNEAT at 7f40de3, the Revolve
submodule, src/Genome.cpp), written here on neat-python's genes:

* initial genome (the ``Genome`` constructor, seed type 0): every input linked to every
  output with weight 0, no hidden node, outputs tanh with slope A = (MinActivationA +
  MaxActivationA) / 2; then ``initial_mutations`` mutations.
* mutation (``Mutate(False, COMPLEXIFYING, ...)``): one operator per call, chosen by roulette
  over add-neuron, add-link, activation type and link weights, redrawn until one succeeds
  (COMPLEXIFYING zeroes the removal operators).

Node genes carry MultiNEAT's per-node values: ``response`` is the slope A, ``activation``
the function, ``split_y`` MultiNEAT's SplitY (inputs 0, outputs 1, a new hidden node the mean
of its split link's ends), which the add-link rule reads; ``bias`` stays 0.

neat-python draws its random numbers from the global `random` module, and so do these
operators; `neat_random` runs a block with that module set to a run's own state and hands the
new state back, so a run's stream is independent of anything else in the process and can be
saved and restored.
"""

from __future__ import annotations

import random
from collections.abc import Collection, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import count
from typing import Any

from neat.attributes import FloatAttribute
from neat.genes import DefaultConnectionGene, DefaultNodeGene
from neat.genome import DefaultGenome, DefaultGenomeConfig
from neat.graphs import creates_cycle
from neat.innovation import InnovationTracker

from evomorph.errors import InputError
from evomorph.genome.cppn import ACTIVATIONS, HIDDEN_ACTIVATIONS, OUTPUT_ACTIVATION, Cppn
from evomorph.reference import BUGS

RandomState = tuple[Any, ...]

#: The reference's CPPN bugs a run can reproduce (`evomorph.reference.BUGS` of the genome).
CPPN_REFERENCE_BUGS: dict[str, str] = {
    name: switch.does for name, switch in BUGS.items() if switch.layer == "genome"
}


@dataclass(frozen=True, kw_only=True)
class CppnOperators:
    """The reference's MultiNEAT parameters (name in the comment; the values of
    pyrevolve/genotype/cppnneat/config.py, MultiNEAT's defaults where it sets none).

    The four operator probabilities are roulette weights: each mutation applies exactly one
    operator, and one that does not succeed is redrawn.
    """

    add_node: float = 0.01  # MutateAddNeuronProb
    add_connection: float = 0.08  # MutateAddLinkProb
    activation: float = 0.03  # MutateNeuronActivationTypeProb
    weights: float = 0.90  # MutateWeightsProb
    severe_weights: float = 0.25  # MutateWeightsSevereProb (MultiNEAT default)
    weight_mutation_rate: float = 1.0  # WeightMutationRate (MultiNEAT default)
    weight_perturb_half_range: float = 0.2  # WeightMutationMaxPower: w += U(−0.2, 0.2)
    weight_replace_rate: float = 0.2  # WeightReplacementRate (MultiNEAT default)
    weight_init_half_range: float = 1.0  # WeightReplacementMaxPower: new weights U(−1, 1)
    max_weight: float = 8.0  # MaxWeight: weights clamped to ±8
    initial_weight: float = 0.0  # the Genome constructor's input→output links
    min_activation_a: float = 0.05  # MinActivationA
    max_activation_a: float = 6.0  # MaxActivationA
    mutate_output_activation: bool = True  # 7f40de3 mutates outputs (no option to stop it)
    neuron_tries: int = 64  # NeuronTries (MultiNEAT default)
    link_tries: int = 32  # LinkTries (MultiNEAT default)
    max_attempts: int = 1000  # MultiNEAT redraws forever; give up (no-op) after this many

    def __post_init__(self) -> None:
        probs = (self.add_node, self.add_connection, self.activation, self.weights)
        if any(p < 0 for p in probs) or sum(probs) <= 0:
            raise InputError("CPPN operator probabilities must be >= 0 with a positive sum")
        for name in ("severe_weights", "weight_mutation_rate", "weight_replace_rate"):
            if not 0 <= getattr(self, name) <= 1:
                raise InputError(f"CPPN operator {name} must be in [0, 1]")
        if not 0 < self.min_activation_a <= self.max_activation_a:
            raise InputError("CPPN activation slopes need 0 < min_activation_a <= max")
        if min(self.neuron_tries, self.link_tries, self.max_attempts) < 1:
            raise InputError("CPPN operator tries must be >= 1")

    @property
    def output_slope(self) -> float:
        """A of every output node of a new genome: (MinActivationA + MaxActivationA) / 2."""
        return (self.min_activation_a + self.max_activation_a) / 2.0


# neat-python ships no type information, so its gene class is Any to mypy.
class CppnNodeGene(DefaultNodeGene):  # type: ignore[misc]
    """neat-python's node gene plus MultiNEAT's SplitY (``split_y``, the node's depth)."""

    _gene_attributes = [*DefaultNodeGene._gene_attributes, FloatAttribute("split_y")]


@contextmanager
def neat_random(state: RandomState) -> Iterator[list[RandomState]]:
    """Run a block with the global `random` module (neat-python's source) in ``state``.

    Yields a one-element list that holds the state after the block; the caller's own global
    random state is restored afterwards.
    """
    saved = random.getstate()
    random.setstate(state)
    out: list[RandomState] = [state]
    try:
        yield out
    finally:
        out[0] = random.getstate()
        random.setstate(saved)


def random_state_for(seed: int, stream: str) -> RandomState:
    """A `random.Random` state derived from a run seed and a stream name."""
    return random.Random(f"evomorph/{stream}/{seed}").getstate()


def state_to_json(state: RandomState) -> list[Any]:
    version, internal, gauss_next = state
    return [version, list(internal), gauss_next]


def state_from_json(data: Any) -> RandomState:
    version, internal, gauss_next = data
    return (int(version), tuple(int(v) for v in internal), gauss_next)


def _float_attribute(name: str, low: float, high: float, init: float) -> dict[str, str]:
    """Config items of a neat-python float attribute that neat-python never changes."""
    return {
        f"{name}_init_mean": repr(init),
        f"{name}_init_stdev": "0.0",
        f"{name}_init_type": "gaussian",
        f"{name}_replace_rate": "0.0",
        f"{name}_mutate_rate": "0.0",
        f"{name}_mutate_power": "0.0",
        f"{name}_max_value": repr(high),
        f"{name}_min_value": repr(low),
    }


def _genome_params(num_inputs: int, num_outputs: int, ops: CppnOperators) -> dict[str, Any]:
    # neat-python's own mutation is never called (CppnSpace.mutate is), so its rates are 0;
    # feed_forward makes its crossover drop links that would close a loop.
    return {
        "node_gene_type": CppnNodeGene,
        "connection_gene_type": DefaultConnectionGene,
        "num_inputs": str(num_inputs),
        "num_outputs": str(num_outputs),
        "num_hidden": "0",
        "feed_forward": "true",
        "initial_connection": "unconnected",
        "compatibility_disjoint_coefficient": "1.0",
        "compatibility_weight_coefficient": "0.5",
        "conn_add_prob": "0.0",
        "conn_delete_prob": "0.0",
        "node_add_prob": "0.0",
        "node_delete_prob": "0.0",
        **_float_attribute("bias", 0.0, 0.0, 0.0),
        **_float_attribute(
            "response", ops.min_activation_a, ops.max_activation_a, ops.output_slope
        ),
        **_float_attribute("split_y", 0.0, 1.0, 1.0),
        **_float_attribute("weight", -ops.max_weight, ops.max_weight, 0.0),
        "activation_default": OUTPUT_ACTIVATION,
        "activation_options": " ".join(HIDDEN_ACTIVATIONS),
        "activation_mutate_rate": "0.0",
        "aggregation_default": "sum",
        "aggregation_options": "sum",
        "aggregation_mutate_rate": "0.0",
        "enabled_default": "true",
        "enabled_mutate_rate": "0.0",
    }


def make_genome_config(
    num_inputs: int, num_outputs: int, ops: CppnOperators
) -> DefaultGenomeConfig:
    """A neat-python genome config for a CPPN with MultiNEAT's node attributes."""
    config = DefaultGenomeConfig(_genome_params(num_inputs, num_outputs, ops))
    config.innovation_tracker = InnovationTracker()
    return config


class CppnSpace:
    """One kind of CPPN (fixed inputs and outputs) and the operators on its genomes.

    ``reference_bugs``: names from `CPPN_REFERENCE_BUGS` to reproduce.
    """

    def __init__(
        self,
        *,
        name: str,
        num_inputs: int,
        num_outputs: int,
        ops: CppnOperators,
        reference_bugs: Collection[str] = (),
    ) -> None:
        unknown = sorted(set(reference_bugs) - CPPN_REFERENCE_BUGS.keys())
        if unknown:
            raise InputError(
                f"unknown CPPN reference bug(s) {unknown}; known: {', '.join(CPPN_REFERENCE_BUGS)}"
            )
        self.name = name
        self.ops = ops
        self.reference_bugs = frozenset(reference_bugs)
        self.one_step = "one_activation_step" in self.reference_bugs
        self.config = make_genome_config(num_inputs, num_outputs, ops)
        inputs = self.config.input_keys
        self.bias_key = inputs[-1] if "bias_is_last_input" in self.reference_bugs else inputs[0]
        self.initial_links = num_inputs * num_outputs
        self._outputs = frozenset(self.config.output_keys)
        self._operators = (
            ("add_node", ops.add_node, self._add_node),
            ("add_connection", ops.add_connection, self._add_connection),
            ("activation", ops.activation, self._mutate_activation),
            ("weights", ops.weights, self._mutate_weights),
        )
        self._total = sum(w for _, w, _ in self._operators)

    # -- tracker state ------------------------------------------------------------------

    def start_generation(self) -> None:
        """Forget this generation's innovations (identical mutations share numbers only
        within one generation, as in NEAT)."""
        self.config.innovation_tracker.reset_generation()

    def tracker_state(self) -> dict[str, Any]:
        """Innovation counter, this generation's innovations and the next node key."""
        tracker = self.config.innovation_tracker
        indexer = self.config.node_indexer
        next_node = None
        if indexer is not None:
            next_node = next(indexer)
            self.config.node_indexer = count(next_node)
        return {
            "global_counter": tracker.global_counter,
            "generation_innovations": [
                [i, o, kind, n] for (i, o, kind), n in tracker.generation_innovations.items()
            ],
            "next_node_key": next_node,
        }

    def restore_tracker(self, state: Mapping[str, Any]) -> None:
        tracker = self.config.innovation_tracker
        tracker.global_counter = int(state["global_counter"])
        tracker.generation_innovations = {
            (int(i), int(o), str(kind)): int(n) for i, o, kind, n in state["generation_innovations"]
        }
        nxt = state["next_node_key"]
        self.config.node_indexer = None if nxt is None else count(int(nxt))

    # -- genes --------------------------------------------------------------------------

    @staticmethod
    def _node(key: int, activation: str, slope: float, split_y: float) -> CppnNodeGene:
        node = CppnNodeGene(key)
        node.bias = 0.0
        node.response = slope
        node.activation = activation
        node.aggregation = "sum"
        node.time_constant = 1.0
        node.split_y = split_y
        return node

    def _link(self, genome: DefaultGenome, i: int, o: int, weight: float, kind: str) -> None:
        """Append the link i → o (innovation number from the tracker, by ``kind``)."""
        innovation = self.config.innovation_tracker.get_innovation_number(i, o, kind)
        link = DefaultConnectionGene((i, o), innovation=innovation)
        link.weight = weight
        link.enabled = True
        genome.connections[(i, o)] = link

    @staticmethod
    def _split_y(genome: DefaultGenome, key: int) -> float:
        return 0.0 if key < 0 else genome.nodes[key].split_y

    # -- operators (call inside `neat_random`) ------------------------------------------

    def new_genome(self, key: int, mutations: int) -> DefaultGenome:
        """MultiNEAT's initial genome: each output linked from every input (weight
        ``initial_weight``, output by output), outputs tanh with slope ``output_slope``;
        then ``mutations`` mutations."""
        genome = DefaultGenome(key)
        for o in self.config.output_keys:
            genome.nodes[o] = self._node(o, OUTPUT_ACTIVATION, self.ops.output_slope, 1.0)
        for o in self.config.output_keys:
            for i in self.config.input_keys:
                self._link(genome, i, o, self.ops.initial_weight, "initial_connection")
        for _ in range(mutations):
            self.mutate(genome)
        return genome

    def copy(self, genome: DefaultGenome, key: int) -> DefaultGenome:
        """A gene-by-gene copy under a new key (the reference's crossover)."""
        child = DefaultGenome(key)
        child.nodes = {k: ng.copy() for k, ng in genome.nodes.items()}
        child.connections = {k: cg.copy() for k, cg in genome.connections.items()}
        return child

    def crossover(
        self,
        parent1: DefaultGenome,
        fitness1: float,
        parent2: DefaultGenome,
        fitness2: float,
        key: int,
    ) -> DefaultGenome:
        """neat-python's NEAT crossover: matching genes from either parent at random,
        disjoint and excess genes from the fitter one (parent 2 on a tie)."""
        parent1.fitness, parent2.fitness = fitness1, fitness2
        child = DefaultGenome(key)
        child.configure_crossover(parent1, parent2, self.config)
        return child

    def mutate(self, genome: DefaultGenome) -> str:
        """MultiNEAT's ``Mutate``: one operator, chosen by roulette; redrawn while the chosen
        one does not succeed. Returns its name ("none" if none did within ``max_attempts``)."""
        for _ in range(self.ops.max_attempts):
            r = random.random() * self._total
            name, weight, apply = self._operators[-1]
            for candidate in self._operators:
                if r < candidate[1]:
                    name, weight, apply = candidate
                    break
                r -= candidate[1]
            if weight > 0 and apply(genome):
                return name
        return "none"

    def _add_node(self, genome: DefaultGenome) -> bool:
        """``Mutate_AddNeuron``: split a random link (never one from the bias neuron) into
        in → new (weight 1) and new → out (the old weight); the link itself is removed. The
        new node gets a random activation, A ~ U(MinActivationA, MaxActivationA) and the
        mean of the ends' SplitY."""
        keys = list(genome.connections)
        if not keys:
            return False
        tries = self.ops.neuron_tries
        for attempt in range(1, tries + 1):
            key = keys[0] if len(keys) == 1 else keys[random.randrange(len(keys))]
            found = key[0] != self.bias_key
            if not found and len(keys) == 1:
                return False
            if attempt >= tries:  # MultiNEAT counts this try before it looks at the result
                return False
            if found:
                break
        i, o = key
        split = genome.connections.pop(key)
        new = self.config.get_new_node_key(genome.nodes)
        ops = self.ops
        slope = random.uniform(ops.min_activation_a, ops.max_activation_a)
        activation = random.choice(HIDDEN_ACTIVATIONS)
        split_y = (self._split_y(genome, i) + self._split_y(genome, o)) / 2.0
        genome.nodes[new] = self._node(new, activation, slope, split_y)
        self._link(genome, i, new, 1.0, "add_node_in")
        self._link(genome, new, o, split.weight, "add_node_out")
        return True

    def _add_connection(self, genome: DefaultGenome) -> bool:
        """``Mutate_AddLink`` (no recurrent links, none forced from the bias): up to
        LinkTries − 1 random pairs (from: any node; to: an output or hidden node) until one
        runs forward (SplitY from ≤ to), does not exist, does not start at an output and is
        not a self-link; new weight U(−1, 1). Unless the reference's ``one_activation_step``
        is reproduced, a link that would close a loop is rejected too."""
        inputs = self.config.input_keys
        nodes = [*inputs, *genome.nodes]
        n_in = len(inputs)
        links = genome.connections
        y = self._split_y
        for _ in range(self.ops.link_tries - 1):
            i = nodes[random.randrange(len(nodes))]
            o = nodes[random.randrange(n_in, len(nodes))]
            yi, yo = y(genome, i), y(genome, o)
            if yi > yo or (i, o) in links or i in self._outputs or i == o:
                continue
            # Links go from lower to higher or equal SplitY, so only an equal one can loop.
            if not self.one_step and yi == yo and creates_cycle(links, (i, o)):
                continue
            h = self.ops.weight_init_half_range
            self._link(genome, i, o, random.uniform(-h, h), "add_connection")
            return True
        return False

    def _mutate_weights(self, genome: DefaultGenome) -> bool:
        """``Mutate_LinkWeights``: with probability MutateWeightsSevereProb a severe mutation
        (every link gets a new U(−1, 1) weight; the reference draws them and stores none);
        otherwise each link, with probability WeightMutationRate, is replaced by U(−1, 1)
        if it is among the links added last (index ≥ max(⌊0.8·n⌋, initial links) once the
        genome has more than its initial links) or with probability WeightReplacementRate,
        else perturbed by U(−0.2, 0.2); clamped to ±MaxWeight."""
        links = list(genome.connections.values())
        if not links:
            return False
        ops = self.ops
        rand, uniform = random.random, random.uniform
        h = ops.weight_init_half_range
        if rand() < ops.severe_weights:
            store = "discarded_severe_weights" not in self.reference_bugs
            for link in links:
                weight = uniform(-h, h)
                if store:
                    link.weight = weight
            return True
        n = len(links)
        tail = self.initial_links
        if n > tail:
            tail = max(int(n * 0.8), tail)
        power, top, rate = ops.weight_perturb_half_range, ops.max_weight, ops.weight_mutation_rate
        replace = ops.weight_replace_rate
        mutated = False
        for index, link in enumerate(links):
            if rand() < rate:
                if index >= tail or rand() < replace:
                    weight = uniform(-h, h)
                else:
                    weight = link.weight + uniform(-power, power)
                link.weight = max(min(weight, top), -top)
                mutated = True
        return mutated

    def _mutate_activation(self, genome: DefaultGenome) -> bool:
        """``Mutate_NeuronActivation_Type``: a random non-input node (outputs included in the
        reference's MultiNEAT) draws a random activation; fails if it drew its own."""
        keys = list(genome.nodes)
        node = genome.nodes[keys[random.randrange(len(keys))]]
        if node.key in self._outputs and not self.ops.mutate_output_activation:
            return False
        activation = random.choice(HIDDEN_ACTIVATIONS)
        if activation == node.activation:
            return False
        node.activation = activation
        return True

    # -- phenotype and JSON -------------------------------------------------------------

    def compile(self, genome: DefaultGenome) -> Cppn:
        """The genome as a fresh CPPN (one step per query with ``one_activation_step``)."""
        return Cppn(genome, self.config, one_step=self.one_step)

    @staticmethod
    def to_dict(genome: DefaultGenome) -> dict[str, Any]:
        """Readable JSON form; gene order is kept (it matters for exact replay).
        ``response`` is the node's slope A."""
        return {
            "nodes": [
                {
                    "key": k,
                    "activation": ng.activation,
                    "aggregation": ng.aggregation,
                    "bias": ng.bias,
                    "response": ng.response,
                    "time_constant": ng.time_constant,
                    "split_y": ng.split_y,
                }
                for k, ng in genome.nodes.items()
            ],
            "connections": [
                {
                    "in": i,
                    "out": o,
                    "innovation": cg.innovation,
                    "weight": cg.weight,
                    "enabled": cg.enabled,
                }
                for (i, o), cg in genome.connections.items()
            ],
        }

    def from_dict(self, data: Mapping[str, Any], key: int) -> DefaultGenome:
        """A genome from `to_dict`'s form; `InputError` if it does not fit this space."""
        genome = DefaultGenome(key)
        try:
            for n in data["nodes"]:
                if n["activation"] not in ACTIVATIONS:
                    raise InputError(f"unknown activation {n['activation']!r}")
                ng = self._node(
                    int(n["key"]), str(n["activation"]), float(n["response"]), float(n["split_y"])
                )
                ng.aggregation = str(n["aggregation"])
                ng.bias = float(n["bias"])
                ng.time_constant = float(n["time_constant"])
                genome.nodes[ng.key] = ng
            for c in data["connections"]:
                cg = DefaultConnectionGene(
                    (int(c["in"]), int(c["out"])), innovation=int(c["innovation"])
                )
                cg.weight = float(c["weight"])
                cg.enabled = bool(c["enabled"])
                genome.connections[cg.key] = cg
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"{self.name} genome: malformed genes: {exc!r}") from None
        missing = [k for k in self.config.output_keys if k not in genome.nodes]
        if missing:
            raise InputError(f"{self.name} genome: output nodes {missing} are missing")
        n_in = len(self.config.input_keys)
        for i, o in genome.connections:
            if i < -n_in or (i >= 0 and i not in genome.nodes) or o not in genome.nodes:
                raise InputError(f"{self.name} genome: connection ({i}, {o}) has no endpoint")
        return genome
