"""Physical layout of a body at rest: every module's boxes at their true sizes.

Grid frames are axis-aligned (all rolls are multiples of 90°), so every box is axis-aligned
in the world too. The core is centred at the origin; limbs attach at face centres. Boxes are
grouped into rigid groups (one MuJoCo body each): group 0 is the core's; each hinge servo and
each linear-actuator rod starts a new group, joined to its parent group by a joint.
Units: metres, kilograms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from evomorph.body.grid import Body, PlacedModule, Vec, neg
from evomorph.body.modules import DEFAULT_CATALOGUE, ModuleCatalogue, ModuleType


@dataclass(frozen=True, kw_only=True)
class PlacedBox:
    """An axis-aligned box of one module: world centre and half sizes (m), mass (kg)."""

    module: int
    part: str
    group: int
    center_m: tuple[float, float, float]
    half_size_m: tuple[float, float, float]
    mass_kg: float


@dataclass(frozen=True, kw_only=True)
class PlacedJoint:
    """A joint between a parent group and the group it moves: anchor (m) and unit axis.

    ``kind`` is "hinge" (revolute about the hinge's R axis) or "slide" (prismatic along the
    actuator's F axis, positive = extending).
    """

    module: int
    kind: str
    parent_group: int
    child_group: int
    anchor_m: tuple[float, float, float]
    axis: Vec


@dataclass(frozen=True, kw_only=True)
class BodyLayout:
    """All boxes and joints of a body at rest; ``group_parent[g]``: g's parent group (−1 for 0);
    ``module_parent[i]``: module i's parent module (−1 for the core)."""

    boxes: tuple[PlacedBox, ...]
    joints: tuple[PlacedJoint, ...]
    group_parent: tuple[int, ...]
    module_parent: tuple[int, ...] = ()

    @property
    def lowest_z_m(self) -> float:
        return min(b.center_m[2] - b.half_size_m[2] for b in self.boxes)

    def footprint_m(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the body's boxes."""
        x0 = min(b.center_m[0] - b.half_size_m[0] for b in self.boxes)
        x1 = max(b.center_m[0] + b.half_size_m[0] for b in self.boxes)
        y0 = min(b.center_m[1] - b.half_size_m[1] for b in self.boxes)
        y1 = max(b.center_m[1] + b.half_size_m[1] for b in self.boxes)
        return x0, x1, y0, y1


Point = tuple[float, float, float]


def _scaled(axis: Vec, distance: float) -> Point:
    """``axis·distance`` (m)."""
    return (axis[0] * distance, axis[1] * distance, axis[2] * distance)


def _along(start: Point, axis: Vec, distance: float) -> Point:
    """``start + axis·distance`` (m), in plain floats (numpy is slow for 3-vectors)."""
    return (
        start[0] + axis[0] * distance,
        start[1] + axis[1] * distance,
        start[2] + axis[2] * distance,
    )


def _half_size(part_size: tuple[float, float, float], f: Vec, r: Vec, u: Vec) -> Point:
    length, width, height = part_size

    def half(i: int) -> float:
        return abs(f[i]) * length / 2 + abs(r[i]) * width / 2 + abs(u[i]) * height / 2

    return (half(0), half(1), half(2))


def _segment(
    m: PlacedModule,
    part: str,
    group: int,
    start: Point,
    begin: float,
    size: Point,
    mass: float,
) -> PlacedBox:
    """A box of module m spanning [begin, begin + length] (m) along its F axis from ``start``."""
    return PlacedBox(
        module=m.index,
        part=part,
        group=group,
        center_m=_along(start, m.forward, begin + size[0] / 2),
        half_size_m=_half_size(size, m.forward, m.right, m.up),
        mass_kg=mass,
    )


def layout(body: Body, catalogue: ModuleCatalogue = DEFAULT_CATALOGUE) -> BodyLayout:
    """The physical layout of ``body`` at rest with the module sizes of ``catalogue``."""
    boxes: list[PlacedBox] = []
    joints: list[PlacedJoint] = []
    group_parent: list[int] = [-1]
    slot_points: dict[int, dict[str, Point]] = {}  # module -> slot -> world point (m)
    child_group: dict[int, int] = {}  # module -> the rigid group its children join

    for m in body.modules:
        f, r = m.forward, m.right

        def segment(
            part: str, group: int, start: Point, begin: float, size: Point, mass: float
        ) -> None:
            boxes.append(_segment(m, part, group, start, begin, size, mass))  # noqa: B023

        def moving_group(kind: str, parent_group: int, anchor: Point, axis: Vec) -> int:
            group = len(group_parent)
            group_parent.append(parent_group)
            joints.append(
                PlacedJoint(
                    module=m.index,  # noqa: B023
                    kind=kind,
                    parent_group=parent_group,
                    child_group=group,
                    anchor_m=anchor,
                    axis=axis,
                )
            )
            return group

        if m.type is ModuleType.CORE:
            core = catalogue.core.box
            length, width, _ = core.size_m
            back = _scaled(f, -length / 2)
            segment("core", 0, back, 0.0, core.size_m, core.mass_kg)
            slot_points[m.index] = {
                "front": _scaled(f, length / 2),
                "back": back,
                "right": _scaled(r, width / 2),
                "left": _scaled(r, -width / 2),
            }
            child_group[m.index] = 0
            continue

        assert m.parent is not None and m.slot is not None  # only the core has no parent
        start = slot_points[m.parent][m.slot]
        group = child_group[m.parent]
        if m.type is ModuleType.BRICK:
            brick = catalogue.brick.box
            length, width, _ = brick.size_m
            if catalogue.brick.slot_m is None:  # slots on the box's faces
                segment("brick", group, start, 0.0, brick.size_m, brick.mass_kg)
                center = _along(start, f, length / 2)
                front, side = _along(start, f, length), width / 2
            else:  # the box overhangs its slots
                slot = catalogue.brick.slot_m
                segment("brick", group, start, slot - length / 2, brick.size_m, brick.mass_kg)
                center = _along(start, f, slot)
                front, side = _along(start, f, 2 * slot), slot
            slot_points[m.index] = {
                "front": front,
                "right": _along(center, r, side),
                "left": _along(center, r, -side),
            }
            child_group[m.index] = group
        elif m.type is ModuleType.HINGE:
            hinge = catalogue.hinge
            segment("frame", group, start, 0.0, hinge.frame.size_m, hinge.frame.mass_kg)
            axis = neg(r) if hinge.axis_reversed else r
            moving = moving_group("hinge", group, _along(start, f, hinge.axis_offset_m), axis)
            servo_begin = hinge.length_m - hinge.servo.size_m[0]
            segment("servo", moving, start, servo_begin, hinge.servo.size_m, hinge.servo.mass_kg)
            if hinge.plate is not None:
                plate = hinge.plate
                plate_start = _along(start, axis, hinge.plate_offset_m)
                plate_begin = hinge.length_m - plate.size_m[0]
                segment("servo2", moving, plate_start, plate_begin, plate.size_m, plate.mass_kg)
            slot_points[m.index] = {"front": _along(start, f, hinge.length_m)}
            child_group[m.index] = moving
        else:
            la = catalogue.linear_actuator
            segment("frame", group, start, 0.0, la.frame.size_m, la.frame.mass_kg)
            if la.plate_gap_m is None:  # the plate ends at the child face, the rod behind it
                plate_begin = la.length_m - la.plate_size_m[0]
                rod_begin = plate_begin - la.rod.size_m[0]
            else:  # the rod ends at the child face, the plate beyond it
                rod_begin = la.length_m - la.rod.size_m[0]
                plate_begin = la.length_m + la.plate_gap_m
            moving = moving_group("slide", group, _along(start, f, rod_begin), f)
            plate_mass = la.rod.mass_kg * la.plate_mass_share
            segment("rod", moving, start, rod_begin, la.rod.size_m, la.rod.mass_kg - plate_mass)
            segment("plate", moving, start, plate_begin, la.plate_size_m, plate_mass)
            slot_points[m.index] = {"front": _along(start, f, la.length_m)}
            child_group[m.index] = moving
    return BodyLayout(
        boxes=tuple(boxes),
        joints=tuple(joints),
        group_parent=tuple(group_parent),
        module_parent=tuple(-1 if m.parent is None else m.parent for m in body.modules),
    )


def joined(body_layout: BodyLayout, g1: int, g2: int) -> bool:
    """Whether rigid groups ``g1`` and ``g2`` are one group or joined by a joint (one is the
    other's parent group)."""
    parent = body_layout.group_parent
    return g1 == g2 or parent[g1] == g2 or parent[g2] == g1


def overlapping_modules(
    body_layout: BodyLayout, *, tolerance_m: float = 1e-4, unjoined_only: bool = False
) -> list[tuple[int, int]]:
    """Pairs of distinct modules (indices) whose boxes interpenetrate by more than
    ``tolerance_m`` along every axis at rest. A module and its parent, which meet at a slot
    (face to face, or a brick overhanging its slot), do not count. ``unjoined_only``: count
    only boxes of rigid groups that no joint joins (`joined`), the reference's rule."""
    boxes = body_layout.boxes
    centers = np.array([b.center_m for b in boxes])
    halves = np.array([b.half_size_m for b in boxes])
    modules = np.array([b.module for b in boxes])
    depth = (halves[:, None, :] + halves[None, :, :]) - np.abs(
        centers[:, None, :] - centers[None, :, :]
    )
    hit = np.all(depth > tolerance_m, axis=2) & (modules[:, None] < modules[None, :])
    parent = body_layout.module_parent
    found = (
        (i, j)
        for i, j in zip(*np.nonzero(hit), strict=True)
        if parent[modules[j]] != modules[i] and parent[modules[i]] != modules[j]
    )
    if unjoined_only:
        found = (
            (i, j) for i, j in found if not joined(body_layout, boxes[i].group, boxes[j].group)
        )
    pairs = {(int(modules[i]), int(modules[j])) for i, j in found}
    return sorted(pairs)
