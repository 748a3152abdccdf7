"""The brain CPPN and its decoder (docs/method.md §9): genome + body → CPG weights.

Inputs (1, x1, y1, z1, x2, y2, z2): the reference's substrate coordinates of two actuators
(`evomorph.brain.weights.substrate`); one output c (tanh initially; MultiNEAT may mutate an
output's activation). Own weight w_i = 2·c(i, i) − 1, coupling w_ij = 2·c(i, j) − 1 for each
coupled pair (i, j), i before j in the reference's actuator order
(`evomorph.brain.weights.coupled_pairs`), as Revolve's ``DifferentialCPG`` maps its weights
(c·(range_ub − range_lb) + range_lb with range_ub = 1).
Queried in the reference's order (pyrevolve/genotype/cppnneat/brain/develop.py:45-79): every
own weight, then every coupled pair; the order matters only with the reference bug
``one_activation_step``, where each query sees the previous one's hidden values.
A NaN output (possible only with huge identity chains) becomes weight −1 (c = 0).
"""

from __future__ import annotations

import math
from collections.abc import Collection

from neat.genome import DefaultGenome

from evomorph.body.grid import Body
from evomorph.brain.weights import CpgWeights, coupled_pairs, sdf_order, substrate
from evomorph.genome.cppn import Cppn
from evomorph.genome.operators import CppnOperators, CppnSpace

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
    """CPG weights of ``body`` from a compiled brain CPPN, queried in the reference's order:
    own weights in `sdf_order`, then the couplings in `coupled_pairs` order."""
    cells = [substrate(m.cell) for m in body.actuators]
    own_of = {k: _weight(cppn, cells[k], cells[k]) for k in sdf_order(body)}
    own = tuple(own_of[k] for k in range(len(cells)))
    coupling = tuple((i, j, _weight(cppn, cells[i], cells[j])) for i, j in coupled_pairs(body))
    return CpgWeights(own=own, coupling=coupling)


def develop_brain(space: CppnSpace, genome: DefaultGenome, body: Body) -> CpgWeights:
    """Decode a brain genome of ``space`` for a placed body."""
    return develop_brain_cppn(space.compile(genome), body)
