"""The body CPPN and its decoder (SPEC.md §5): genome → body tree, grown breadth first.

Inputs (1, x, y, z, d): the candidate grid cell (core at the origin, x right, y forward,
z up, as in `evomorph.body.grid`) and its depth d from the core (core 0). Outputs: one per
module choice — "empty", then each module type the condition allows in the order brick,
hinge, linear actuator (so (empty, brick, hinge) by default, plus LA where allowed) — and
then (rot0, rot90). Type = argmax of the choice outputs, orientation = argmax of
(rot0, rot90) (ties: the first; NaN counts as −∞).

Growth: a FIFO queue from the core; slots in the order of `evomorph.body.modules.SLOTS`
(core front, right, back, left; brick front, right, left; hinge/LA front). For each slot,
while the body has fewer than `MAX_MODULES` modules: compute the cell; if occupied skip it;
otherwise mark it occupied (even if the CPPN then says "empty", as the reference does),
query the CPPN and place the module.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from neat.genome import DefaultGenome

from evomorph.body.grid import CORE_FORWARD, CORE_UP, Vec, add, child_frame, slot_direction
from evomorph.body.modules import MAX_MODULES, SLOTS, ModuleType
from evomorph.body.tree import BodyNode
from evomorph.errors import InputError
from evomorph.genome.cppn import Cppn
from evomorph.genome.neat_config import CppnOperators, CppnSpace

#: Module types a body may contain besides the core, in the order of the CPPN's outputs.
BODY_MODULE_ORDER: tuple[ModuleType, ...] = (
    ModuleType.BRICK,
    ModuleType.HINGE,
    ModuleType.LINEAR_ACTUATOR,
)
BODY_INPUTS: tuple[str, ...] = ("bias", "x", "y", "z", "depth")


def body_choices(modules: Sequence[ModuleType]) -> tuple[ModuleType | None, ...]:
    """The module choices of a body CPPN for the allowed ``modules``: None (empty) first."""
    allowed = {ModuleType(m) for m in modules}
    if ModuleType.CORE in allowed:
        raise InputError("the core is not a module the body CPPN can place")
    if not allowed:
        raise InputError("a condition must allow at least one module type")
    return (None, *(m for m in BODY_MODULE_ORDER if m in allowed))


def body_output_names(modules: Sequence[ModuleType]) -> tuple[str, ...]:
    """Output names of the body CPPN, in output-key order."""
    choices = body_choices(modules)
    return (*("empty" if c is None else str(c) for c in choices), "rot0", "rot90")


def body_space(modules: Sequence[ModuleType], ops: CppnOperators | None = None) -> CppnSpace:
    """The genome space of body CPPNs for a condition that allows ``modules``."""
    return CppnSpace(
        name="body",
        num_inputs=len(BODY_INPUTS),
        num_outputs=len(body_output_names(modules)),
        ops=ops or CppnOperators(),
    )


def _argmax(values: Sequence[float]) -> int:
    best, best_value = 0, -math.inf
    for i, v in enumerate(values):
        if v > best_value:  # NaN never wins; ties keep the first
            best, best_value = i, v
    return best


@dataclass
class _Growing:
    type: ModuleType
    orientation: int
    cell: Vec
    forward: Vec
    up: Vec
    depth: int
    children: dict[str, _Growing]

    def freeze(self) -> BodyNode:
        return BodyNode(
            type=self.type,
            orientation=self.orientation,
            children={slot: c.freeze() for slot, c in self.children.items()},
        )


def develop_cppn(cppn: Cppn, modules: Sequence[ModuleType]) -> BodyNode:
    """Grow a body from a compiled body CPPN (see the module docstring)."""
    choices = body_choices(modules)
    n_choice = len(choices)
    core = _Growing(ModuleType.CORE, 0, (0, 0, 0), CORE_FORWARD, CORE_UP, 0, {})
    occupied = {core.cell}
    queue = deque([core])
    parts = 1
    while queue:
        module = queue.popleft()
        for slot in SLOTS[module.type]:
            if parts >= MAX_MODULES:
                break
            direction = slot_direction(slot, module.forward, module.up)
            cell = add(module.cell, direction)
            if cell in occupied:
                continue
            occupied.add(cell)
            depth = module.depth + 1
            out = cppn([1.0, float(cell[0]), float(cell[1]), float(cell[2]), float(depth)])
            kind = choices[_argmax(out[:n_choice])]
            if kind is None:
                continue
            orientation = 90 * _argmax(out[n_choice : n_choice + 2])
            probe = BodyNode(type=kind, orientation=orientation)
            forward, up = child_frame(probe, direction, module.up)
            child = _Growing(kind, orientation, cell, forward, up, depth, {})
            module.children[slot] = child
            queue.append(child)
            parts += 1
    return core.freeze()


def develop_body(
    space: CppnSpace, genome: DefaultGenome, modules: Sequence[ModuleType]
) -> BodyNode:
    """Decode a body genome of ``space`` into a body tree (at most `MAX_MODULES` modules)."""
    return develop_cppn(space.compile(genome), modules)
