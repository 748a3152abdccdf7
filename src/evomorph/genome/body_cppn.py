"""The body CPPN and its decoder: genome → body tree, grown breadth first as the reference's
pyrevolve/genotype/cppnneat/body/develop.py does.

Inputs (1, x, y, z, d): the candidate cell in the reference's grid frame and its depth d
from the core (core 0). The reference's core faces −y where evomorph's faces +y
(`evomorph.body.grid`: x right, y forward, z up), so a cell (x, y, z) of evomorph's grid is
queried as (−x, −y, z): the same genome grows the same body tree in both.

Outputs: "empty", then brick and hinge where the condition allows them, then (rot0, rot90),
then linear_actuator where allowed; so (empty, brick, hinge, rot0, rot90) by default and
(empty, brick, hinge, rot0, rot90, linear_actuator) with LAs, the reference's two layouts.
Type = the choice with the *smallest* output, in the order (empty, brick, hinge,
linear_actuator); orientation 90 if rot90 < rot0: the reference's
``list.index(min(list))``, so ties go to the first and NaN wins only in the first place.

Growth: a FIFO queue from the core; slots in the order of `evomorph.body.modules.SLOTS`
(core back, front, right, left — the reference's slot indices 0–3; brick front, right, left;
hinge/LA front). For each slot, while the body has fewer than `MAX_MODULES` modules: compute
the cell; if occupied skip it; otherwise mark it occupied (even if the CPPN then says
"empty", as the reference does), query the CPPN and place the module.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Collection, Sequence
from dataclasses import dataclass

from neat.genome import DefaultGenome

from evomorph.body.grid import CORE_FORWARD, CORE_UP, Vec, add, child_frame, slot_direction
from evomorph.body.modules import MAX_MODULES, SLOTS, ModuleType
from evomorph.body.tree import BodyNode
from evomorph.errors import InputError
from evomorph.genome.cppn import Cppn
from evomorph.genome.operators import CppnOperators, CppnSpace

#: Module types a body may contain besides the core, in the order of the type choices.
BODY_MODULE_ORDER: tuple[ModuleType, ...] = (
    ModuleType.BRICK,
    ModuleType.HINGE,
    ModuleType.LINEAR_ACTUATOR,
)
#: Types whose outputs come after (rot0, rot90), as the reference's LA output (its index 5).
_AFTER_ROTATION = frozenset({ModuleType.LINEAR_ACTUATOR})
BODY_INPUTS: tuple[str, ...] = ("bias", "x", "y", "z", "depth")


def body_choices(modules: Sequence[ModuleType]) -> tuple[ModuleType | None, ...]:
    """The module choices of a body CPPN for the allowed ``modules``: None (empty) first."""
    allowed = {ModuleType(m) for m in modules}
    if ModuleType.CORE in allowed:
        raise InputError("the core is not a module the body CPPN can place")
    if not allowed:
        raise InputError("a condition must allow at least one module type")
    return (None, *(m for m in BODY_MODULE_ORDER if m in allowed))


def _name(choice: ModuleType | None) -> str:
    return "empty" if choice is None else str(choice)


def body_output_names(modules: Sequence[ModuleType]) -> tuple[str, ...]:
    """Output names of the body CPPN, in output-key order."""
    choices = body_choices(modules)
    first = [_name(c) for c in choices if c not in _AFTER_ROTATION]
    last = [_name(c) for c in choices if c in _AFTER_ROTATION]
    return (*first, "rot0", "rot90", *last)


def _layout(modules: Sequence[ModuleType]) -> tuple[tuple[int, ...], int]:
    """The output index of each of `body_choices`, and the index of rot0."""
    names = body_output_names(modules)
    return tuple(names.index(_name(c)) for c in body_choices(modules)), names.index("rot0")


def body_space(
    modules: Sequence[ModuleType],
    ops: CppnOperators | None = None,
    *,
    reference_bugs: Collection[str] = (),
) -> CppnSpace:
    """The genome space of body CPPNs for a condition that allows ``modules``."""
    return CppnSpace(
        name="body",
        num_inputs=len(BODY_INPUTS),
        num_outputs=len(body_output_names(modules)),
        ops=ops or CppnOperators(),
        reference_bugs=reference_bugs,
    )


def _argmin(values: Sequence[float]) -> int:
    """``values.index(min(values))``: ties keep the first; NaN wins only in the first place."""
    best, best_value = 0, values[0]
    for i in range(1, len(values)):
        if values[i] < best_value:
            best, best_value = i, values[i]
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
    index, rot0 = _layout(modules)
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
            out = cppn([1.0, float(-cell[0]), float(-cell[1]), float(cell[2]), float(depth)])
            kind = choices[_argmin([out[n] for n in index])]
            if kind is None:
                continue
            orientation = 90 * _argmin(out[rot0 : rot0 + 2])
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
