"""Compiled CPPNs: a neat-python genome as a small feed-forward function, and the
MultiNEAT-style activation functions our CPPNs use (SPEC.md §5).

The network semantics are neat-python's `neat.nn.FeedForwardNetwork` (enabled connections
only, nodes ordered by `neat.graphs.feed_forward_layers`, node value =
activation(bias + response · Σ w·input)); only the activation functions differ: they are
MultiNEAT's, with slope 1 (see docs/reproduction.md, "Genomes and evolution").
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from neat.genome import DefaultGenome, DefaultGenomeConfig
from neat.graphs import feed_forward_layers


def tanh(z: float) -> float:
    """MultiNEAT TANH, slope 1: tanh(z)."""
    return math.tanh(z)


def signed_step(z: float) -> float:
    """MultiNEAT SIGNED_STEP: +1 for z > 0, else −1."""
    return 1.0 if z > 0.0 else -1.0


def signed_gauss(z: float) -> float:
    """MultiNEAT SIGNED_GAUSS, slope 1: 2·exp(−2z²) − 1, in (−1, 1]."""
    return 2.0 * math.exp(-2.0 * z * z) - 1.0


def signed_sine(z: float) -> float:
    """MultiNEAT SIGNED_SINE, frequency 1: sin(z)."""
    return math.sin(z)


def linear(z: float) -> float:
    """MultiNEAT LINEAR: z."""
    return z


#: Activation functions by the names the genomes store (SPEC.md §5: tanh, signed step,
#: gauss, sin, identity).
ACTIVATIONS: dict[str, Callable[[float], float]] = {
    "tanh": tanh,
    "signed_step": signed_step,
    "gauss": signed_gauss,
    "sin": signed_sine,
    "identity": linear,
}
#: Activations a hidden node may have (and that activation mutation chooses from).
HIDDEN_ACTIVATIONS: tuple[str, ...] = ("tanh", "signed_step", "gauss", "sin", "identity")
#: Activation of every output node (never mutated).
OUTPUT_ACTIVATION = "tanh"

_Node = tuple[int, Callable[[float], float], float, float, tuple[tuple[int, float], ...]]


class Cppn:
    """A genome compiled for fast repeated queries: ``cppn(inputs) -> outputs``."""

    __slots__ = ("_n_inputs", "_n_values", "_nodes", "_outputs")

    def __init__(self, genome: DefaultGenome, config: DefaultGenomeConfig) -> None:
        enabled = [key for key, cg in genome.connections.items() if cg.enabled]
        layers, _ = feed_forward_layers(config.input_keys, config.output_keys, enabled)
        # Value slots: inputs first, then nodes in evaluation order.
        slot = {k: i for i, k in enumerate(config.input_keys)}
        order = [key for layer in layers for key in sorted(layer)]
        for key in order:
            slot[key] = len(slot)
        # Same link selection as neat.nn.FeedForwardNetwork: every enabled link into a node of
        # a layer from an input or a computed node, in the genome's connection order.
        incoming: dict[int, list[tuple[int, float]]] = {key: [] for key in order}
        for i, o in enabled:
            if o in incoming and i in slot:
                incoming[o].append((slot[i], genome.connections[(i, o)].weight))
        nodes: list[_Node] = []
        for key in order:
            ng = genome.nodes[key]
            act = ACTIVATIONS[ng.activation]
            nodes.append((slot[key], act, ng.bias, ng.response, tuple(incoming[key])))
        self._nodes = tuple(nodes)
        self._n_inputs = len(config.input_keys)
        self._n_values = len(slot) + 1  # the last slot stays 0.0: outputs never computed
        self._outputs = tuple(slot.get(k, len(slot)) for k in config.output_keys)

    def __call__(self, inputs: Sequence[float]) -> list[float]:
        if len(inputs) != self._n_inputs:
            raise ValueError(f"expected {self._n_inputs} inputs, got {len(inputs)}")
        values = [0.0] * self._n_values
        values[: self._n_inputs] = inputs
        for index, act, bias, response, links in self._nodes:
            s = 0
            for i, w in links:
                s += values[i] * w
            values[index] = act(bias + response * s)
        return [values[i] for i in self._outputs]
