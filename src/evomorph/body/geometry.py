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

from evomorph.body.grid import Body, Vec
from evomorph.body.modules import DEFAULT_CATALOGUE, BoxPart, ModuleCatalogue, ModuleType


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
    """All boxes and joints of a body at rest; ``group_parent[g]``: g's parent group (−1 for 0)."""

    boxes: tuple[PlacedBox, ...]
    joints: tuple[PlacedJoint, ...]
    group_parent: tuple[int, ...]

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


def _half_size(part_size: tuple[float, float, float], f: Vec, r: Vec, u: Vec) -> np.ndarray:
    length, width, height = part_size
    return (
        np.abs(np.array(f)) * length / 2
        + np.abs(np.array(r)) * width / 2
        + np.abs(np.array(u)) * height / 2
    )


def layout(body: Body, catalogue: ModuleCatalogue = DEFAULT_CATALOGUE) -> BodyLayout:
    """The physical layout of ``body`` at rest with the module sizes of ``catalogue``."""
    boxes: list[PlacedBox] = []
    joints: list[PlacedJoint] = []
    group_parent: list[int] = [-1]
    # For each module: the world point of each of its child slots and the group children join.
    slot_points: dict[int, dict[str, np.ndarray]] = {}
    child_group: dict[int, int] = {}

    def add_box(
        module: int, part: str, group: int, center: np.ndarray, half: np.ndarray, mass: float
    ) -> None:
        boxes.append(
            PlacedBox(
                module=module,
                part=part,
                group=group,
                center_m=tuple(float(v) for v in center),
                half_size_m=tuple(float(v) for v in half),
                mass_kg=mass,
            )
        )

    def along(
        start: np.ndarray,
        f: np.ndarray,
        begin: float,
        part: BoxPart | tuple,
        m,
        group,
        name,
        r,
        u,
        mass=None,
    ) -> None:
        size = part.size_m if isinstance(part, BoxPart) else part
        center = start + f * (begin + size[0] / 2)
        add_box(
            m.index,
            name,
            group,
            center,
            _half_size(size, m.forward, r, u),
            part.mass_kg if mass is None else mass,
        )

    for m in body.modules:
        f = np.array(m.forward, dtype=float)
        r = np.array(m.right, dtype=float)
        if m.type is ModuleType.CORE:
            size = catalogue.core.box.size_m
            add_box(
                m.index,
                "core",
                0,
                np.zeros(3),
                _half_size(size, m.forward, m.right, m.up),
                catalogue.core.box.mass_kg,
            )
            half_l, half_w = size[0] / 2, size[1] / 2
            slot_points[m.index] = {
                "front": f * half_l,
                "back": -f * half_l,
                "right": r * half_w,
                "left": -r * half_w,
            }
            child_group[m.index] = 0
            continue
        start = slot_points[m.parent][m.slot]
        group = child_group[m.parent]
        if m.type is ModuleType.BRICK:
            spec = catalogue.brick.box
            along(start, f, 0.0, spec, m, group, "brick", m.right, m.up)
            center = start + f * spec.size_m[0] / 2
            slot_points[m.index] = {
                "front": start + f * spec.size_m[0],
                "right": center + r * spec.size_m[1] / 2,
                "left": center - r * spec.size_m[1] / 2,
            }
            child_group[m.index] = group
        elif m.type is ModuleType.HINGE:
            spec = catalogue.hinge
            along(start, f, 0.0, spec.frame, m, group, "frame", m.right, m.up)
            moving = len(group_parent)
            group_parent.append(group)
            along(
                start,
                f,
                spec.length_m - spec.servo.size_m[0],
                spec.servo,
                m,
                moving,
                "servo",
                m.right,
                m.up,
            )
            joints.append(
                PlacedJoint(
                    module=m.index,
                    kind="hinge",
                    parent_group=group,
                    child_group=moving,
                    anchor_m=tuple(float(v) for v in start + f * spec.axis_offset_m),
                    axis=m.right,
                )
            )
            slot_points[m.index] = {"front": start + f * spec.length_m}
            child_group[m.index] = moving
        else:
            spec = catalogue.linear_actuator
            along(start, f, 0.0, spec.frame, m, group, "frame", m.right, m.up)
            moving = len(group_parent)
            group_parent.append(group)
            plate = spec.plate_size_m[0]
            rod_begin = spec.length_m - plate - spec.rod.size_m[0]
            plate_mass = spec.rod.mass_kg * 0.2
            along(
                start,
                f,
                rod_begin,
                spec.rod,
                m,
                moving,
                "rod",
                m.right,
                m.up,
                mass=spec.rod.mass_kg - plate_mass,
            )
            along(
                start,
                f,
                spec.length_m - plate,
                spec.plate_size_m,
                m,
                moving,
                "plate",
                m.right,
                m.up,
                mass=plate_mass,
            )
            joints.append(
                PlacedJoint(
                    module=m.index,
                    kind="slide",
                    parent_group=group,
                    child_group=moving,
                    anchor_m=tuple(float(v) for v in start + f * rod_begin),
                    axis=m.forward,
                )
            )
            slot_points[m.index] = {"front": start + f * spec.length_m}
            child_group[m.index] = moving
    return BodyLayout(boxes=tuple(boxes), joints=tuple(joints), group_parent=tuple(group_parent))


def overlapping_modules(
    body_layout: BodyLayout, *, tolerance_m: float = 1e-4
) -> list[tuple[int, int]]:
    """Pairs of distinct modules (indices) whose boxes interpenetrate by more than
    ``tolerance_m`` along every axis at rest. Touching faces (parent and child) do not count."""
    boxes = body_layout.boxes
    centers = np.array([b.center_m for b in boxes])
    halves = np.array([b.half_size_m for b in boxes])
    modules = np.array([b.module for b in boxes])
    depth = (halves[:, None, :] + halves[None, :, :]) - np.abs(
        centers[:, None, :] - centers[None, :, :]
    )
    hit = np.all(depth > tolerance_m, axis=2) & (modules[:, None] < modules[None, :])
    pairs = {(int(modules[i]), int(modules[j])) for i, j in zip(*np.nonzero(hit), strict=True)}
    return sorted(pairs)
