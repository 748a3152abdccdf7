"""The eight morphological descriptors of Miras et al. (2018), as in the reference's
``MeasureBody3D`` (docs/method.md §11), plus module counts and grid extents.

m = number of modules (core and linear actuators included); w, h, d = extents of the
bounding box of occupied grid cells along x, y, z (max − min + 1).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from evomorph.body.grid import Body
from evomorph.body.modules import ModuleType

#: Descriptor names, as `evomorph describe` and the records name them.
DESCRIPTOR_NAMES: tuple[str, ...] = (
    "branching",
    "coverage",
    "joints",
    "limbs",
    "length_of_limbs",
    "proportion",
    "size",
    "symmetry",
)
#: Module counts recorded next to the descriptors.
COUNT_NAMES: tuple[str, ...] = (
    "bricks",
    "hinges_horizontal",
    "hinges_vertical",
    "linear_actuators",
)


@dataclass(frozen=True, kw_only=True)
class Description:
    """Descriptors (dimensionless, in [0, 1] except ``size``), counts and grid extents (cells)."""

    branching: float
    coverage: float
    joints: float
    limbs: float
    length_of_limbs: float
    proportion: float
    size: int
    symmetry: float
    bricks: int
    hinges_horizontal: int
    hinges_vertical: int
    linear_actuators: int
    extent_x: int
    extent_y: int
    extent_z: int

    def to_dict(self) -> dict[str, float | int]:
        return asdict(self)


def max_limbs(m: int) -> int:
    """l_max: the most modules with no children that a body of m modules can have."""
    if m < 6:
        return m - 1
    return 2 * ((m - 6) // 3) + (m - 6) % 3 + 4


def _mirror_share(cells: frozenset[tuple[int, int, int]], axis: int) -> float:
    off_plane = [c for c in cells if c[axis] != 0]
    if not off_plane:
        return 0.0
    mirrored = sum(
        1 for c in off_plane if tuple(-v if i == axis else v for i, v in enumerate(c)) in cells
    )
    return mirrored / len(off_plane)


def describe(body: Body) -> Description:
    """All descriptors, counts and extents of a placed body."""
    modules = body.modules
    m = len(modules)
    cells = body.cells
    extents = [max(c[i] for c in cells) - min(c[i] for c in cells) + 1 for i in range(3)]
    w, h, d = extents

    core = modules[0]
    b = sum(1 for x in modules if x.type is ModuleType.BRICK and len(x.children) == 3)
    b += 1 if len(core.children) == 4 else 0
    branching = 0.0 if b == 0 or m < 5 else b / ((m - 2) // 3)

    j = sum(1 for x in modules if x.type is ModuleType.HINGE and x.children)
    joints = 0.0 if j == 0 or m < 3 else j / (m - 2)

    non_core = modules[1:]
    leaves = sum(1 for x in non_core if not x.children)
    limbs = 0.0 if leaves == 0 else leaves / max_limbs(m)

    e = sum(1 for x in non_core if len(x.children) == 1)
    length_of_limbs = 0.0 if m < 3 else e / (m - 2)

    hinges = [x for x in modules if x.type is ModuleType.HINGE]
    horizontal = sum(1 for x in hinges if x.is_horizontal_hinge)
    return Description(
        branching=branching,
        coverage=m / (w * h * d),
        joints=joints,
        limbs=limbs,
        length_of_limbs=length_of_limbs,
        proportion=min(w, h) / max(w, h),
        size=m,
        symmetry=max(_mirror_share(cells, 0), _mirror_share(cells, 1)),
        bricks=body.count(ModuleType.BRICK),
        hinges_horizontal=horizontal,
        hinges_vertical=len(hinges) - horizontal,
        linear_actuators=body.count(ModuleType.LINEAR_ACTUATOR),
        extent_x=w,
        extent_y=h,
        extent_z=d,
    )
