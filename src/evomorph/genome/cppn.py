"""Compiled CPPNs: a genome as a small function, evaluated as MultiNEAT evaluates the
reference's CPPNs (ci-group/MultiNEAT at 7f40de3, src/NeuralNetwork.cpp).

A node's value is f(x, A) with x = Σ w·v(source) over its enabled incoming links, in the
genome's link order; there is no bias term (the CPPN's bias is its constant input 1) and
MultiNEAT's second parameter B is 0. The slope A is per node, carried by neat-python's
``response`` attribute. The functions:

    tanh          tanh(A·x)                   TANH
    signed_step   +1 if x > 0 else −1         SIGNED_STEP (no A)
    gauss         (exp(−A·x²) − 0.5)·2        SIGNED_GAUSS
    sin           sin(A·x)                    SIGNED_SINE
    identity      x                           LINEAR (no A)

A node without incoming links has the value f(0, A) (signed_step −1, gauss 1).

MultiNEAT's ``Activate()`` is one synchronous step: every link carries its source's value
from before the call, then every non-input node takes f of its sum. Two ways to query:

* feed-forward (default): each query computes every node once, in topological order; this is
  the state the network reaches after as many ``Activate()`` calls as it is deep.
* one step per query (``one_step=True``; reference bug ``one_activation_step``): the
  reference calls ``Input(); Activate(); Output()`` once per query and never flushes the
  network in between, so each query advances every node by one step from the values the
  previous query left behind (all 0 when compiled). Inputs take the query's values first,
  so a link from an input carries the current query; a hidden node's value is the previous
  query's. The network may contain loops in this mode.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from neat.genome import DefaultGenome, DefaultGenomeConfig

#: f(x, A) of one node.
Activation = Callable[[float, float], float]


def tanh(x: float, a: float) -> float:
    """MultiNEAT TANH: tanh(A·x)."""
    return math.tanh(x * a)


def signed_step(x: float, a: float) -> float:
    """MultiNEAT SIGNED_STEP (threshold B = 0; no slope): +1 for x > 0, else −1."""
    return 1.0 if x > 0.0 else -1.0


def signed_gauss(x: float, a: float) -> float:
    """MultiNEAT SIGNED_GAUSS: (exp(−A·x²) − 0.5)·2, in (−1, 1]."""
    return (math.exp(-a * x * x) - 0.5) * 2.0


def signed_sine(x: float, a: float) -> float:
    """MultiNEAT SIGNED_SINE: sin(A·x)."""
    return math.sin(x * a)


def linear(x: float, a: float) -> float:
    """MultiNEAT LINEAR (no slope): x."""
    return x


#: Activation functions by the names the genomes store.
ACTIVATIONS: dict[str, Activation] = {
    "tanh": tanh,
    "signed_step": signed_step,
    "gauss": signed_gauss,
    "sin": signed_sine,
    "identity": linear,
}
#: The functions a node may get (each with probability 1 in the reference's
#: ``ActivationFunction_*_Prob``): a new hidden node draws one, activation mutation another.
HIDDEN_ACTIVATIONS: tuple[str, ...] = ("tanh", "signed_step", "gauss", "sin", "identity")
#: Activation of the output nodes of a new genome (Revolve passes TANH).
OUTPUT_ACTIVATION = "tanh"

_Node = tuple[int, Activation, float, tuple[tuple[int, float], ...]]


def _needed(links: Sequence[tuple[int, int, float]], outputs: Sequence[int]) -> set[int]:
    """The outputs and every node with a path to one."""
    sources: dict[int, list[int]] = {}
    for i, o, _ in links:
        sources.setdefault(o, []).append(i)
    needed = set(outputs)
    stack = list(outputs)
    while stack:
        for i in sources.get(stack.pop(), ()):
            if i not in needed:
                needed.add(i)
                stack.append(i)
    return needed


def _topological(nodes: Sequence[int], links: Sequence[tuple[int, int, float]]) -> list[int]:
    """``nodes`` ordered so that every link among them goes forward (Kahn's algorithm, ties
    in ``nodes`` order); ValueError on a loop."""
    member = set(nodes)
    pending = {k: 0 for k in nodes}
    targets: dict[int, list[int]] = {}
    for i, o, _ in links:
        if i in member and o in member:
            pending[o] += 1
            targets.setdefault(i, []).append(o)
    ready = [k for k in nodes if pending[k] == 0]
    order: list[int] = []
    while ready:
        k = ready.pop(0)
        order.append(k)
        for o in targets.get(k, ()):
            pending[o] -= 1
            if pending[o] == 0:
                ready.append(o)
    if len(order) != len(nodes):
        raise ValueError("the genome's links form a loop; a feed-forward CPPN cannot have one")
    return order


class Cppn:
    """A genome compiled for fast repeated queries: ``cppn(inputs) -> outputs``.

    With ``one_step`` the object holds the network's state between queries (see the module
    docstring); compile a fresh one for each decoding.
    """

    __slots__ = ("_n_inputs", "_nodes", "_one_step", "_outputs", "_values")

    def __init__(
        self, genome: DefaultGenome, config: DefaultGenomeConfig, *, one_step: bool = False
    ) -> None:
        links = [(i, o, cg.weight) for (i, o), cg in genome.connections.items() if cg.enabled]
        inputs = list(config.input_keys)
        needed = _needed(links, config.output_keys)
        order = [k for k in genome.nodes if k in needed]
        if not one_step:
            order = _topological(order, links)
        slot = {k: n for n, k in enumerate(inputs)}
        for k in order:
            slot[k] = len(slot)
        incoming: dict[int, list[tuple[int, float]]] = {k: [] for k in order}
        for i, o, w in links:
            if o in incoming:
                incoming[o].append((slot[i], w))
        nodes: list[_Node] = []
        for k in order:
            ng = genome.nodes[k]
            nodes.append((slot[k], ACTIVATIONS[ng.activation], ng.response, tuple(incoming[k])))
        self._nodes = tuple(nodes)
        self._n_inputs = len(inputs)
        self._outputs = tuple(slot[k] for k in config.output_keys)
        self._one_step = one_step
        self._values = [0.0] * len(slot)

    def __call__(self, inputs: Sequence[float]) -> list[float]:
        if len(inputs) != self._n_inputs:
            raise ValueError(f"expected {self._n_inputs} inputs, got {len(inputs)}")
        values = self._values
        values[: self._n_inputs] = inputs
        if self._one_step:
            new = values[:]
            for index, act, a, links in self._nodes:
                x = 0.0
                for i, w in links:
                    x += values[i] * w
                new[index] = act(x, a)
            self._values = values = new
        else:
            for index, act, a, links in self._nodes:
                x = 0.0
                for i, w in links:
                    x += values[i] * w
                values[index] = act(x, a)
        return [values[i] for i in self._outputs]
