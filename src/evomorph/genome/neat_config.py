"""neat-python genome configuration and the reference's (MultiNEAT) operators on top of it.

`CppnSpace` holds one neat-python `DefaultGenomeConfig` (one per CPPN: body, brain) with its
innovation tracker and node-key counter, and offers the operators the EA needs: a random
initial genome (inputs fully connected to outputs, then ``initial_mutations`` mutations),
MultiNEAT-style mutation (one operator per call, chosen by roulette over the reference's
probabilities, retried until one applies), NEAT crossover (neat-python's), copy, and a JSON
form of genomes and of the tracker state for exact resumption.

neat-python draws its random numbers from the global `random` module; `neat_random` runs a
block with that module set to a run's own state and hands the new state back, so a run's
stream is independent of anything else in the process and can be saved and restored.
"""

from __future__ import annotations

import random
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import count
from typing import Any

from neat.genes import DefaultConnectionGene, DefaultNodeGene
from neat.genome import DefaultGenome, DefaultGenomeConfig
from neat.innovation import InnovationTracker

from evomorph.errors import InputError
from evomorph.genome.cppn import ACTIVATIONS, HIDDEN_ACTIVATIONS, OUTPUT_ACTIVATION, Cppn

RandomState = tuple[Any, ...]


@dataclass(frozen=True, kw_only=True)
class CppnOperators:
    """Mutation settings of SPEC.md §5 (MultiNEAT names in brackets; see docs/reproduction.md).

    The five operator probabilities are roulette weights: each mutation applies exactly one.
    """

    add_node: float = 0.01  # MutateAddNeuronProb
    add_connection: float = 0.08  # MutateAddLinkProb
    remove_connection: float = 0.02  # MutateRemLinkProb
    weights: float = 0.90  # MutateWeightsProb
    activation: float = 0.03  # MutateNeuronActivationTypeProb
    weight_perturb_sigma: float = 0.2  # WeightMutationMaxPower (uniform ±0.2 in MultiNEAT)
    weight_replace_rate: float = 0.2  # WeightReplacementRate
    weight_init_half_range: float = 1.0  # WeightReplacementMaxPower: new weights U(−1, 1)
    max_weight: float = 8.0  # MaxWeight
    initial_weight: float = 0.0  # MultiNEAT's Genome constructor links inputs to outputs at 0
    max_attempts: int = 100  # give up (no-op) after this many operators that cannot apply

    def __post_init__(self) -> None:
        probs = (self.add_node, self.add_connection, self.remove_connection)
        probs += (self.weights, self.activation)
        if any(p < 0 for p in probs) or sum(probs) <= 0:
            raise InputError("CPPN operator probabilities must be >= 0 with a positive sum")
        if not 0 <= self.weight_replace_rate <= 1:
            raise InputError("weight_replace_rate must be in [0, 1]")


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


def _genome_params(num_inputs: int, num_outputs: int, ops: CppnOperators) -> dict[str, str]:
    half = ops.weight_init_half_range
    return {
        "num_inputs": str(num_inputs),
        "num_outputs": str(num_outputs),
        "num_hidden": "0",
        "feed_forward": "true",
        "initial_connection": "full_direct",
        "compatibility_disjoint_coefficient": "1.0",
        "compatibility_weight_coefficient": "0.5",
        # neat-python's own structural probabilities; `CppnSpace.mutate` uses the roulette
        # weights of `CppnOperators` instead and calls neat-python's single operators.
        "conn_add_prob": repr(ops.add_connection),
        "conn_delete_prob": repr(ops.remove_connection),
        "node_add_prob": repr(ops.add_node),
        "node_delete_prob": "0.0",
        "single_structural_mutation": "true",
        "structural_mutation_surer": "false",
        # No biases: the CPPN's bias is its constant input 1 (as in MultiNEAT).
        "bias_init_mean": "0.0",
        "bias_init_stdev": "0.0",
        "bias_replace_rate": "0.0",
        "bias_mutate_rate": "0.0",
        "bias_mutate_power": "0.0",
        "bias_max_value": "0.0",
        "bias_min_value": "0.0",
        "response_init_mean": "1.0",
        "response_init_stdev": "0.0",
        "response_replace_rate": "0.0",
        "response_mutate_rate": "0.0",
        "response_mutate_power": "0.0",
        "response_max_value": "1.0",
        "response_min_value": "1.0",
        "activation_default": "random",
        "activation_options": " ".join(HIDDEN_ACTIVATIONS),
        "activation_mutate_rate": repr(ops.activation),
        "aggregation_default": "sum",
        "aggregation_options": "sum",
        "aggregation_mutate_rate": "0.0",
        # uniform init over [mean − 2σ, mean + 2σ] = U(−half, half)
        "weight_init_type": "uniform",
        "weight_init_mean": "0.0",
        "weight_init_stdev": repr(half / 2.0),
        "weight_max_value": repr(ops.max_weight),
        "weight_min_value": repr(-ops.max_weight),
        "weight_mutate_rate": repr(1.0 - ops.weight_replace_rate),
        "weight_replace_rate": repr(ops.weight_replace_rate),
        "weight_mutate_power": repr(ops.weight_perturb_sigma),
        "enabled_default": "true",
        "enabled_mutate_rate": "0.0",
    }


def make_genome_config(
    num_inputs: int, num_outputs: int, ops: CppnOperators
) -> DefaultGenomeConfig:
    """A neat-python genome config for a feed-forward CPPN with our activations."""
    config = DefaultGenome.parse_config(_genome_params(num_inputs, num_outputs, ops))
    for name, func in ACTIVATIONS.items():
        config.add_activation(name, func)
    config.innovation_tracker = InnovationTracker()
    return config


class CppnSpace:
    """One kind of CPPN (fixed inputs and outputs) and the operators on its genomes."""

    def __init__(self, *, name: str, num_inputs: int, num_outputs: int, ops: CppnOperators):
        self.name = name
        self.ops = ops
        self.config = make_genome_config(num_inputs, num_outputs, ops)
        self._weights = (
            ("add_node", ops.add_node),
            ("add_connection", ops.add_connection),
            ("remove_connection", ops.remove_connection),
            ("weights", ops.weights),
            ("activation", ops.activation),
        )
        self._total = sum(w for _, w in self._weights)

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

    # -- operators (call inside `neat_random`) ------------------------------------------

    def new_genome(self, key: int, mutations: int) -> DefaultGenome:
        """Inputs fully connected to outputs (weights ``initial_weight``), no hidden nodes,
        outputs tanh; then ``mutations`` mutations."""
        genome = DefaultGenome(key)
        genome.configure_new(self.config)
        for k in self.config.output_keys:
            genome.nodes[k].activation = OUTPUT_ACTIVATION
        for cg in genome.connections.values():
            cg.weight = self.ops.initial_weight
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
        """Apply one operator, chosen by roulette; retry while the chosen one cannot apply.
        Returns the operator's name ("none" if none applied within ``max_attempts``)."""
        for _ in range(self.ops.max_attempts):
            r = random.random() * self._total
            name = self._weights[-1][0]
            for candidate, weight in self._weights:
                if r < weight:
                    name = candidate
                    break
                r -= weight
            if self._apply(genome, name):
                return name
        return "none"

    def _apply(self, genome: DefaultGenome, name: str) -> bool:
        config = self.config
        if name == "add_node":
            if not genome.connections:
                return False
            genome.mutate_add_node(config)
            return True
        if name == "add_connection":
            before = len(genome.connections)
            genome.mutate_add_connection(config)
            return len(genome.connections) > before
        if name == "remove_connection":
            if not genome.connections:
                return False
            genome.mutate_delete_connection()
            return True
        if name == "weights":
            if not genome.connections:
                return False
            self._mutate_weights(genome)
            return True
        if name == "activation":
            hidden = [k for k in genome.nodes if k not in config.output_keys]
            if not hidden:
                return False
            node = genome.nodes[random.choice(hidden)]
            others = [a for a in config.activation_options if a != node.activation]
            node.activation = random.choice(others)
            return True
        raise ValueError(f"unknown operator {name!r}")

    def _mutate_weights(self, genome: DefaultGenome) -> None:
        """neat-python's `FloatAttribute.mutate_value` for every weight, inlined (the hot
        path of mutation): perturb with probability ``weight_mutate_rate`` by N(0, σ),
        else replace with probability ``weight_replace_rate`` by a new U(−h, h) weight;
        clamp to ±``max_weight``. Same draws from the same stream as neat-python."""
        c = self.config
        mutate_rate, replace_rate = c.weight_mutate_rate, c.weight_replace_rate
        power, lo, hi = c.weight_mutate_power, c.weight_min_value, c.weight_max_value
        init_lo = max(lo, c.weight_init_mean - 2 * c.weight_init_stdev)
        init_hi = min(hi, c.weight_init_mean + 2 * c.weight_init_stdev)
        rand, gauss, uniform = random.random, random.gauss, random.uniform
        for cg in genome.connections.values():
            r = rand()
            if r < mutate_rate:
                cg.weight = max(min(cg.weight + gauss(0.0, power), hi), lo)
            elif r < replace_rate + mutate_rate:
                cg.weight = uniform(init_lo, init_hi)

    # -- phenotype and JSON -------------------------------------------------------------

    def compile(self, genome: DefaultGenome) -> Cppn:
        return Cppn(genome, self.config)

    @staticmethod
    def to_dict(genome: DefaultGenome) -> dict[str, Any]:
        """Readable JSON form; gene order is kept (it matters for exact replay)."""
        return {
            "nodes": [
                {
                    "key": k,
                    "activation": ng.activation,
                    "aggregation": ng.aggregation,
                    "bias": ng.bias,
                    "response": ng.response,
                    "time_constant": ng.time_constant,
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
                ng = DefaultNodeGene(int(n["key"]))
                if n["activation"] not in ACTIVATIONS:
                    raise InputError(f"unknown activation {n['activation']!r}")
                ng.activation = str(n["activation"])
                ng.aggregation = str(n["aggregation"])
                ng.bias = float(n["bias"])
                ng.response = float(n["response"])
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
