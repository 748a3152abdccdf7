"""Random robots for benchmarks and convergence tests (not the evolutionary genotype).

`random_body` grows a body tree by attaching random modules to random free slots until it
has the requested number of modules; cells taken twice and physically overlapping bodies are
rejected, so every result can be simulated.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from evomorph.body.grid import place
from evomorph.body.modules import DEFAULT_CATALOGUE, SLOTS, ModuleCatalogue, ModuleType
from evomorph.body.tree import BodyError, BodyNode, parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.sim.mjcf import body_problem

_LIMB_TYPES = (ModuleType.BRICK, ModuleType.HINGE, ModuleType.LINEAR_ACTUATOR)


def random_body(
    rng: np.random.Generator,
    *,
    modules: int = 10,
    types: Sequence[ModuleType] = _LIMB_TYPES,
    probabilities: Sequence[float] | None = None,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    max_tries: int = 1000,
) -> BodyNode:
    """A random valid body of exactly ``modules`` modules (core included) drawn from ``rng``:
    non-core module types from ``types`` (with ``probabilities``), orientation 0 or 90."""
    if not 1 <= modules <= 10:
        raise ValueError(f"modules must be in 1..10, got {modules}")
    for _ in range(max_tries):
        tree: dict[str, Any] = {"type": "core"}
        free: list[tuple[dict[str, Any], str]] = [(tree, s) for s in SLOTS[ModuleType.CORE]]
        count = 1
        while count < modules and free:
            parent, slot = free.pop(int(rng.integers(len(free))))
            kind = ModuleType(types[int(rng.choice(len(types), p=probabilities))])
            node: dict[str, Any] = {"type": kind.value, "orientation": int(rng.choice([0, 90]))}
            parent.setdefault("children", {})[slot] = node
            try:
                place(parse_body(tree))
            except BodyError:
                del parent["children"][slot]
                continue
            count += 1
            free.extend((node, s) for s in SLOTS[kind])
        if count < modules:
            continue
        body = parse_body(tree)
        if body_problem(place(body), catalogue) is None:
            return body
    raise RuntimeError(f"no valid {modules}-module body in {max_tries} tries")


def random_robot_parts(
    rng: np.random.Generator, *, modules: int = 10, **kwargs: Any
) -> tuple[BodyNode, CpgWeights]:
    """A random valid body and random CPG weights for it (`CpgWeights.random`)."""
    body = random_body(rng, modules=modules, **kwargs)
    return body, CpgWeights.random(place(body), rng)
