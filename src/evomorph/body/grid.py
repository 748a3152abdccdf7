"""Placing a body tree on the integer grid.

Convention: the core is at cell (0, 0, 0) with forward F = +y, up U = +z and right
R = F × U = +x. Slot directions: front = F, right = R, left = −R, back = −F (core only).
A child in the slot with direction D sits at parent cell + D with F' = D and U' = the
parent's U; orientation 90 then turns its up vector about F': U'' = F' × U'.
A hinge's axis is its R: horizontal → A1 (``hinges_horizontal``), vertical → A2.

Modules are numbered breadth first from the core, slots in growth order (docs/method.md §2);
actuators are numbered in that order too, and brains index them so.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

from evomorph.body.modules import ACTUATED_TYPES, ModuleType
from evomorph.body.tree import BodyError, BodyNode, child_path

Vec = tuple[int, int, int]

CORE_FORWARD: Vec = (0, 1, 0)
CORE_UP: Vec = (0, 0, 1)


def cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def add(a: Vec, b: Vec) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def neg(a: Vec) -> Vec:
    return (-a[0], -a[1], -a[2])


def slot_direction(slot: str, forward: Vec, up: Vec) -> Vec:
    """Grid direction of a slot of a module whose frame is (forward, up)."""
    right = cross(forward, up)
    match slot:
        case "front":
            return forward
        case "right":
            return right
        case "left":
            return neg(right)
        case "back":
            return neg(forward)
    raise ValueError(f"unknown slot {slot!r}")


@dataclass(frozen=True, kw_only=True)
class PlacedModule:
    """A module on the grid: its cell, frame (forward, up; right = forward × up) and tree links."""

    index: int
    type: ModuleType
    orientation: int
    path: str
    parent: int | None
    slot: str | None
    cell: Vec
    forward: Vec
    up: Vec
    children: tuple[int, ...]

    @property
    def right(self) -> Vec:
        return cross(self.forward, self.up)

    @property
    def is_actuator(self) -> bool:
        return self.type in ACTUATED_TYPES

    @property
    def is_horizontal_hinge(self) -> bool:
        """A1: a hinge whose axis (its R) is horizontal."""
        return self.type is ModuleType.HINGE and self.right[2] == 0


@dataclass(frozen=True, kw_only=True)
class Body:
    """A body tree laid on the grid. ``modules[0]`` is the core."""

    tree: BodyNode
    modules: tuple[PlacedModule, ...]

    @property
    def actuators(self) -> tuple[PlacedModule, ...]:
        """Hinges and linear actuators, in module (breadth-first) order: the CPG's oscillators."""
        return tuple(m for m in self.modules if m.is_actuator)

    def count(self, module_type: ModuleType) -> int:
        return sum(1 for m in self.modules if m.type is module_type)

    @property
    def cells(self) -> frozenset[Vec]:
        return frozenset(m.cell for m in self.modules)


def child_frame(node: BodyNode, direction: Vec, parent_up: Vec) -> tuple[Vec, Vec]:
    """(forward, up) of a child attached in ``direction`` to a parent whose up is ``parent_up``."""
    forward, up = direction, parent_up
    if node.orientation == 90:
        up = cross(forward, up)
    return forward, up


def place(tree: BodyNode) -> Body:
    """Lay a body tree on the grid, breadth first; two modules in one cell is a `BodyError`."""
    pending: deque[tuple[BodyNode, int | None, str | None, str, Vec, Vec, Vec]] = deque(
        [(tree, None, None, "", (0, 0, 0), CORE_FORWARD, CORE_UP)]
    )
    occupied: dict[Vec, str] = {}
    records: list[dict[str, Any]] = []
    while pending:
        node, parent, slot, path, cell, forward, up = pending.popleft()
        if cell in occupied:
            first = occupied[cell] or "the core"
            raise BodyError(f"{path}: cell {cell} is already taken by the module at {first}")
        occupied[cell] = path
        index = len(records)
        records.append(
            dict(
                index=index,
                type=node.type,
                orientation=node.orientation,
                path=path,
                parent=parent,
                slot=slot,
                cell=cell,
                forward=forward,
                up=up,
                children=[],
            )
        )
        if parent is not None:
            records[parent]["children"].append(index)
        for child_slot, child in node.children.items():
            direction = slot_direction(child_slot, forward, up)
            child_forward, child_up = child_frame(child, direction, up)
            pending.append(
                (
                    child,
                    index,
                    child_slot,
                    child_path(path, child_slot),
                    add(cell, direction),
                    child_forward,
                    child_up,
                )
            )
    modules = tuple(PlacedModule(**{**r, "children": tuple(r["children"])}) for r in records)
    return Body(tree=tree, modules=modules)
