"""What every evaluation records about its physics, and the validity rule that reads it
(docs/method.md §4.6).

Per episode (`Probe`): MuJoCo's warning counts; the deepest penetration of any contact,
robot–terrain and robot–robot apart (a contact's distance below 0, as a positive depth, m);
how deep the start pose lies in the terrain (`start_depth_m`: geometric, since MuJoCo's
contact depth of a box buried in a height field is far less than the overlap); the peak
speed of the actuated joints (hinges rad/s, linear actuators m/s) and of the core (m/s).
Contacts and speeds are read at the 8 Hz control ticks (every 25 physics steps of 5 ms)
and at the end, between the evaluator's ``mj_step`` calls: the contacts of the step before
the tick, the speeds at the tick. A peak between two ticks is not seen. The probe only
reads the simulation, so fitness does not change with it.

`ValidityRule`: an evaluation with a MuJoCo warning or a penetration deeper than
``max_penetration_m`` is *flagged* (`flag`), always; it is invalid only when the rule is
``enabled``. The reference had no such rule (``config/as_run.yaml`` turns it off and keeps
the count).

Units: metres, seconds, radians.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from evomorph import limits
from evomorph.errors import InputError

if TYPE_CHECKING:
    from evomorph.sim.terrain import Terrain

#: Points per side of the grid on which `start_depth_m` reads the terrain under each box.
_FOOTPRINT_POINTS = 5

#: MuJoCo's warnings (`mujoco.mjtWarning`) by name without the ``mjWARN_`` prefix, in index
#: order.
WARNING_NAMES: tuple[str, ...] = tuple(
    name.removeprefix("mjWARN_")
    for name, _ in sorted(
        ((n, int(v)) for n, v in mujoco.mjtWarning.__members__.items() if n != "mjNWARNING"),
        key=lambda item: item[1],
    )
)

#: The record columns of `Diagnostics` (`row`), with their kind: ``str`` or ``float``.
COLUMNS: tuple[tuple[str, type], ...] = (
    ("flagged", str),
    ("warnings", str),
    ("start_penetration_m", float),
    ("terrain_penetration_m", float),
    ("self_penetration_m", float),
    ("peak_hinge_speed_rad_s", float),
    ("peak_la_speed_m_s", float),
    ("peak_core_speed_m_s", float),
)


@dataclass(frozen=True, kw_only=True)
class ValidityRule:
    """When an evaluation is flagged, and whether a flagged one is invalid (``enabled``):
    a MuJoCo warning, or a contact deeper than ``max_penetration_m`` (m), robot–terrain
    (the start pose included) or robot–robot."""

    enabled: bool = True
    max_penetration_m: float = 0.02

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise InputError(
                f"simulation.validity.enabled must be true or false, got {self.enabled!r}"
            )
        key = "simulation.validity.max_penetration_m"
        limits.check(key, self.max_penetration_m, key)

    def flag(self, diagnostics: Diagnostics) -> str:
        """Why ``diagnostics`` break the rule ("" when they do not), e.g. "starts 0.055 m
        inside the terrain (bound 0.02 m)"."""
        bound = self.max_penetration_m
        why = []
        if diagnostics.warnings:
            counts = ", ".join(f"{n} ×{c}" for n, c in diagnostics.warnings.items())
            why.append(f"MuJoCo warning {counts}")
        if diagnostics.start_penetration_m > bound:
            why.append(f"starts {diagnostics.start_penetration_m:.3g} m inside the terrain")
        elif diagnostics.terrain_penetration_m > bound:
            why.append(f"robot–terrain penetration {diagnostics.terrain_penetration_m:.3g} m")
        if diagnostics.self_penetration_m > bound:
            why.append(f"robot–robot penetration {diagnostics.self_penetration_m:.3g} m")
        if len(why) > int(bool(diagnostics.warnings)):
            why.append(f"bound {bound:g} m")
        return "; ".join(why)


@dataclass(frozen=True, kw_only=True)
class Diagnostics:
    """One episode's physics diagnostics (see the module docstring): ``warnings`` maps the
    name of each MuJoCo warning that occurred to its count; depths are ≥ 0 (m); peak speeds
    are NaN where the robot has no such joint."""

    warnings: Mapping[str, int] = field(default_factory=dict)
    start_penetration_m: float = 0.0
    terrain_penetration_m: float = 0.0
    self_penetration_m: float = 0.0
    peak_hinge_speed_rad_s: float = math.nan
    peak_la_speed_m_s: float = math.nan
    peak_core_speed_m_s: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: non-finite numbers become None."""
        out: dict[str, Any] = {"warnings": dict(self.warnings)}
        for name, _ in COLUMNS[2:]:
            value = getattr(self, name)
            out[name] = float(value) if math.isfinite(value) else None
        return out

    def row(self, flagged: str) -> list[Any]:
        """The record's values in `COLUMNS` order, with the rule's ``flagged`` reason."""
        return [
            flagged,
            json.dumps(dict(self.warnings), separators=(",", ":")),
            *(float(getattr(self, name)) for name, _ in COLUMNS[2:]),
        ]


#: The record of an evaluation that never ran (a body or brain rejected before the episode).
NOT_RUN_ROW: tuple[Any, ...] = ("", "{}", *(math.nan for _ in COLUMNS[2:]))


def start_depth_m(model: mujoco.MjModel, terrain: Terrain) -> float:
    """How deep (m, ≥ 0) the robot's start pose (the model's qpos0) lies in ``terrain``: the
    most that the terrain under any robot box rises above the box's lowest point, read at
    5 × 5 points of each box's footprint (at the start every box is axis-aligned; within
    1 mm of the exact depth on the reference hills' 12.5 cm grid). 0: the pose is clear."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    boxes = np.flatnonzero(
        (np.asarray(model.geom_bodyid) > 0) & (model.geom_type == int(mujoco.mjtGeom.mjGEOM_BOX))
    )
    if not boxes.size:
        return 0.0
    xmat = np.abs(data.geom_xmat[boxes].reshape(-1, 3, 3))
    half = np.einsum("bij,bj->bi", xmat, model.geom_size[boxes])  # (boxes, 3) half extents
    centre = data.geom_xpos[boxes]
    steps = np.linspace(-1.0, 1.0, _FOOTPRINT_POINTS)
    u, v = (g.ravel() for g in np.meshgrid(steps, steps))
    x = centre[:, :1] + u * half[:, :1]  # (boxes, points)
    y = centre[:, 1:2] + v * half[:, 1:2]
    ground = terrain.heights_at(x, y).max(axis=1)
    return float(max(0.0, (ground - (centre[:, 2] - half[:, 2])).max()))


class Probe:
    """Collects `Diagnostics` during one episode of ``model``: `sample` at each control
    tick and at the end, then `result`. ``core_dof`` is the core's free
    joint's first velocity address; ``hinge_dofs`` and ``la_dofs`` are those of the actuated
    joints; ``start_depth`` is `start_depth_m` of the start pose (m); ``samples`` the most
    calls of `sample`."""

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        core_dof: int,
        hinge_dofs: np.ndarray,
        la_dofs: np.ndarray,
        start_depth: float,
        samples: int,
    ) -> None:
        #: the terrain's geoms are the world body's, which come first in MuJoCo's geom order
        self.world_geoms = int(np.count_nonzero(np.asarray(model.geom_bodyid) == 0))
        if np.any(np.asarray(model.geom_bodyid)[: self.world_geoms] != 0):
            raise ValueError("the world body's geoms are not the first geoms of the model")
        #: MuJoCo lists the contacts of explicit pairs in pair order. When every contact comes
        #: from a pair (no geom collides dynamically), the pairs with the terrain come first
        #: and MuJoCo puts a plane or height field first in a contact with a box, a list whose
        #: last contact is a terrain contact has no robot–robot contact.
        pairs = np.minimum(model.pair_geom1, model.pair_geom2) < self.world_geoms
        dynamic = np.any(model.geom_contype) or np.any(model.geom_conaffinity)
        self.terrain_first = bool(
            not dynamic
            and np.all(pairs[:-1] >= pairs[1:])
            and np.all(model.geom_type[: self.world_geoms] < int(mujoco.mjtGeom.mjGEOM_BOX))
        )
        #: the velocity addresses read at each sample: the hinges, the linear actuators and
        #: the core's free joint's linear velocity (world frame)
        core = np.arange(core_dof, core_dof + 3, dtype=np.intp)
        self.watch = np.concatenate([hinge_dofs, la_dofs, core]).astype(np.intp)
        self.n_hinges = len(hinge_dofs)
        self.n_joints = len(hinge_dofs) + len(la_dofs)
        self.terrain = 0.0
        self.self = 0.0
        self.shallower = 0.0  # min(terrain, self)
        self.start_depth = start_depth
        #: the velocities at ``watch`` of each sample so far (rows ``taken``)
        self.speeds = np.empty((samples, len(self.watch)))
        self.taken = 0

    def _contacts(self, data: mujoco.MjData) -> None:
        if not data.ncon:
            return
        contact = data.contact
        dist = contact.dist.tolist()
        deepest = -min(dist)
        if deepest <= self.shallower:
            return  # nothing deeper than both depths so far
        world = self.world_geoms
        if self.terrain_first and contact.geom1[-1] < world:  # robot–terrain contacts only
            if deepest > self.terrain:
                self.terrain = deepest
        else:
            terrain, inside = self.terrain, self.self
            for d, (g1, g2) in zip(dist, contact.geom.tolist(), strict=True):
                if g1 < world or g2 < world:  # one geom is the terrain's
                    if -d > terrain:
                        terrain = -d
                elif -d > inside:
                    inside = -d
            self.terrain, self.self = terrain, inside
        self.shallower = min(self.terrain, self.self)

    def sample(self, data: mujoco.MjData) -> None:
        """Read the contacts of the last step and the speeds now (at most ``samples`` times)."""
        self._contacts(data)
        data.qvel.take(self.watch, out=self.speeds[self.taken])
        self.taken += 1

    def result(self, data: mujoco.MjData) -> Diagnostics:
        """The diagnostics so far, with ``data``'s warning counts."""
        warnings = {
            name: int(data.warning[i].number)
            for i, name in enumerate(WARNING_NAMES)
            if data.warning[i].number > 0
        }
        speeds = np.abs(self.speeds[: self.taken])
        nh, nj = self.n_hinges, self.n_joints
        hinge = la = math.nan
        if nh:
            hinge = float(speeds[:, :nh].max(initial=0.0))
        if nj > nh:
            la = float(speeds[:, nh:nj].max(initial=0.0))
        core = float(np.sqrt((speeds[:, nj:] ** 2).sum(axis=1)).max(initial=0.0))
        return Diagnostics(
            warnings=warnings,
            start_penetration_m=self.start_depth,
            terrain_penetration_m=self.terrain,
            self_penetration_m=self.self,
            peak_hinge_speed_rad_s=hinge,
            peak_la_speed_m_s=la,
            peak_core_speed_m_s=core,
        )
