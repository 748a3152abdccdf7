"""The brain CPPN and its decoder (SPEC.md §4–5): genome + body → CPG weights.

Inputs (1, x1, y1, z1, x2, y2, z2): the grid cells of two actuators; one tanh output c.
Own weight w_i = 2·c(i, i) − 1, coupling w_ij = 2·c(i, j) − 1 for each coupled pair i < j
(`evomorph.brain.weights.coupled_pairs`); actuators in `place(tree).actuators` order.
Queried in the reference's order (pyrevolve/genotype/cppnneat/brain/develop.py:45-79): every
own weight, then every coupled pair (i, j), i < j, lexicographically; the order matters only
with the reference bug ``one_activation_step``, where each query sees the previous one's
hidden values.
A NaN output (possible only with huge identity chains) becomes weight −1 (c = 0).
"""

from __future__ import annotations

import math
from collections.abc import Collection

from neat.genome import DefaultGenome

from evomorph.body.grid import Body
from evomorph.brain.weights import CpgWeights, coupled_pairs
from evomorph.genome.cppn import Cppn
from evomorph.genome.neat_config import CppnOperators, CppnSpace

BRAIN_INPUTS: tuple[str, ...] = ("bias", "x1", "y1", "z1", "x2", "y2", "z2")


def brain_space(
    ops: CppnOperators | None = None, *, reference_bugs: Collection[str] = ()
) -> CppnSpace:
    """The genome space of brain CPPNs."""
    return CppnSpace(
        name="brain",
        num_inputs=len(BRAIN_INPUTS),
        num_outputs=1,
        ops=ops or CppnOperators(),
        reference_bugs=reference_bugs,
    )


def _weight(cppn: Cppn, a: tuple[int, int, int], b: tuple[int, int, int]) -> float:
    c = cppn([1.0, float(a[0]), float(a[1]), float(a[2]), float(b[0]), float(b[1]), float(b[2])])[0]
    if math.isnan(c):
        c = 0.0
    return 2.0 * c - 1.0


def develop_brain_cppn(cppn: Cppn, body: Body) -> CpgWeights:
    """CPG weights of ``body`` from a compiled brain CPPN."""
    cells = [m.cell for m in body.actuators]
    own = tuple(_weight(cppn, c, c) for c in cells)
    coupling = tuple((i, j, _weight(cppn, cells[i], cells[j])) for i, j in coupled_pairs(body))
    return CpgWeights(own=own, coupling=coupling)


def develop_brain(space: CppnSpace, genome: DefaultGenome, body: Body) -> CpgWeights:
    """Decode a brain genome of ``space`` for a placed body."""
    return develop_brain_cppn(space.compile(genome), body)
