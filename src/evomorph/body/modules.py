"""The module catalogue (docs/method.md §3): geometry, masses and actuator limits, as data.

Units: metres (m), kilograms (kg), radians (rad), seconds (s), newtons (N).
Box sizes are given as (length along the limb, width, height) in the module's own
frame: length along its forward axis F, width along its right axis R, height along
its up axis U.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from evomorph import limits
from evomorph.errors import InputError


class ModuleType(StrEnum):
    """The four module types, spelled as in the body JSON."""

    CORE = "core"
    BRICK = "brick"
    HINGE = "hinge"
    LINEAR_ACTUATOR = "linear_actuator"


ACTUATED_TYPES = frozenset({ModuleType.HINGE, ModuleType.LINEAR_ACTUATOR})

#: Child slots of each module type, in the order in which bodies grow: the reference's slot
#: indices (pyrevolve/revolve_bot/revolve_module.py:26-30, BACK 0, FORWARD 1, RIGHT 2,
#: LEFT 3; its body decoder visits the core's 0–3 and a brick's 1–3).
SLOTS: dict[ModuleType, tuple[str, ...]] = {
    ModuleType.CORE: ("back", "front", "right", "left"),
    ModuleType.BRICK: ("front", "right", "left"),
    ModuleType.HINGE: ("front",),
    ModuleType.LINEAR_ACTUATOR: ("front",),
}

#: Orientations a non-core module may have: a roll about its attachment axis, in degrees.
ORIENTATIONS: tuple[int, ...] = (0, 90)

#: At most this many modules in a body, the core included.
MAX_MODULES = 10


@dataclass(frozen=True, kw_only=True)
class BoxPart:
    """A rigid box: size (length along F, width along R, height along U) in m, mass in kg."""

    size_m: tuple[float, float, float]
    mass_kg: float


@dataclass(frozen=True, kw_only=True)
class CoreSpec:
    """The core module C: holds the controller; four lateral slots."""

    box: BoxPart = BoxPart(size_m=(0.089, 0.089, 0.045), mass_kg=0.090)


@dataclass(frozen=True, kw_only=True)
class BrickSpec:
    """The fixed brick B: parent face plus front, right and left slots."""

    box: BoxPart = BoxPart(size_m=(0.041, 0.041, 0.0355), mass_kg=0.0102)


@dataclass(frozen=True, kw_only=True)
class HingeSpec:
    """The active hinge A: a frame on the parent side, a servo on the child side, a revolute joint.

    ``length_m`` is the distance from the parent face to the child face; the frame starts at
    the parent face, the servo ends at the child face, and the joint axis (the module's R axis)
    passes ``axis_offset_m`` from the parent face, where frame and servo overlap.
    """

    frame: BoxPart = BoxPart(size_m=(0.022, 0.03575, 0.010), mass_kg=0.0017)
    servo: BoxPart = BoxPart(size_m=(0.0245, 0.02575, 0.015), mass_kg=0.009)
    length_m: float = 0.038
    axis_offset_m: float = 0.0175
    range_rad: float = 0.785
    max_torque_nm: float = 0.17658
    max_speed_rad_s: float = 5.236
    kp_nm_per_rad: float = 3.0
    armature_kg_m2: float = 2e-4

    @property
    def damping_nms_per_rad(self) -> float:
        """Joint damping (N·m·s/rad) = max torque / max speed, which imposes the speed limit."""
        return self.max_torque_nm / self.max_speed_rad_s

    @property
    def mass_kg(self) -> float:
        return self.frame.mass_kg + self.servo.mass_kg


@dataclass(frozen=True, kw_only=True)
class LinearActuatorSpec:
    """The linear actuator LA: a fixed frame and a rod sliding along the limb (prismatic joint).

    ``length_m`` is the retracted distance from the parent face to the child face (the rod's
    end plate). The rod extends by 0 … ``stroke_m``. The end plate is part of the rod's mass.
    """

    frame: BoxPart = BoxPart(size_m=(0.045, 0.01575, 0.015), mass_kg=0.0017)
    rod: BoxPart = BoxPart(size_m=(0.035, 0.005, 0.005), mass_kg=0.009)
    plate_size_m: tuple[float, float, float] = (0.002, 0.02, 0.02)
    plate_mass_share: float = 0.2
    length_m: float = 0.058
    stroke_m: float = 0.035
    max_force_n: float = 0.17658
    max_speed_m_s: float = 5.236
    kp_n_per_m: float = 35.0
    armature_kg: float = 2e-4

    @property
    def damping_ns_per_m(self) -> float:
        """Slider damping (N·s/m) = max force / max speed, which imposes the speed limit."""
        return self.max_force_n / self.max_speed_m_s

    @property
    def mass_kg(self) -> float:
        return self.frame.mass_kg + self.rod.mass_kg

    def resized(
        self,
        *,
        length_m: float | None = None,
        stroke_m: float | None = None,
        mass_kg: float | None = None,
        max_force_n: float | None = None,
    ) -> LinearActuatorSpec:
        """A variant (e.g. the 10 cm LA of the paper's future work): the frame and rod scale with
        the length, the mass is split between frame and rod in the reference ratio. Bounds:
        `evomorph.limits` (a stroke of at most the length); `InputError` otherwise."""
        length = self.length_m if length_m is None else length_m
        stroke = self.stroke_m if stroke_m is None else stroke_m
        mass = self.mass_kg if mass_kg is None else mass_kg
        force = self.max_force_n if max_force_n is None else max_force_n
        values = {"length_m": length, "stroke_m": stroke, "mass_kg": mass, "max_force_n": force}
        for o in LA_OVERRIDES:
            limits.check(o.bound_key, values[o.field], f"linear actuator {o.field}")
        if stroke > length:
            raise InputError(
                f"linear actuator stroke_m: {stroke!r} m is longer than its length_m "
                f"{length!r} m; allowed: a stroke of at most the actuator's length"
            )
        scale = length / self.length_m
        frame_share = self.frame.mass_kg / self.mass_kg
        fl, fw, fh = self.frame.size_m
        rl, rw, rh = self.rod.size_m
        return dataclasses.replace(
            self,
            frame=BoxPart(size_m=(fl * scale, fw, fh), mass_kg=mass * frame_share),
            rod=BoxPart(size_m=(rl * scale, rw, rh), mass_kg=mass * (1 - frame_share)),
            length_m=length,
            stroke_m=stroke,
            max_force_n=force,
        )


@dataclass(frozen=True, kw_only=True)
class ModuleCatalogue:
    """The full module set. Conditions may override the linear actuator (length, stroke, mass,
    force); everything else is fixed by the reference (RoboGen / Revolve)."""

    core: CoreSpec = CoreSpec()
    brick: BrickSpec = BrickSpec()
    hinge: HingeSpec = HingeSpec()
    linear_actuator: LinearActuatorSpec = LinearActuatorSpec()

    def with_linear_actuator(self, **overrides: Any) -> ModuleCatalogue:
        """This catalogue with its linear actuator resized; see `LinearActuatorSpec.resized`."""
        return dataclasses.replace(self, linear_actuator=self.linear_actuator.resized(**overrides))

    def mass_kg(self, module_type: ModuleType) -> float:
        """Total mass (kg) of one module of this type."""
        match module_type:
            case ModuleType.CORE:
                return self.core.box.mass_kg
            case ModuleType.BRICK:
                return self.brick.box.mass_kg
            case ModuleType.HINGE:
                return self.hinge.mass_kg
            case ModuleType.LINEAR_ACTUATOR:
                return self.linear_actuator.mass_kg
        raise ValueError(f"unknown module type {module_type!r}")


DEFAULT_CATALOGUE = ModuleCatalogue()


@dataclass(frozen=True, kw_only=True)
class LinearActuatorOverride:
    """A parameter of the linear actuator that a condition may set: its key in a condition's
    ``linear_actuator`` block of a study config, the `LinearActuatorSpec` field (and
    `LinearActuatorSpec.resized` keyword) it sets, the ``evomorph`` flag that gives it, and
    what it is (its unit: `evomorph.limits.BOUNDS` at `bound_key`)."""

    key: str
    field: str
    flag: str
    description: str

    @property
    def bound_key(self) -> str:
        """Its key in `evomorph.limits.BOUNDS`."""
        return f"conditions.*.linear_actuator.{self.key}"


#: The one mapping of the linear actuator's overrides: config key, spec field, CLI flag.
LA_OVERRIDES: tuple[LinearActuatorOverride, ...] = (
    LinearActuatorOverride(
        key="length_m", field="length_m", flag="--la-length", description="length"
    ),
    LinearActuatorOverride(
        key="stroke_m", field="stroke_m", flag="--la-stroke", description="stroke"
    ),
    LinearActuatorOverride(key="mass_kg", field="mass_kg", flag="--la-mass", description="mass"),
    LinearActuatorOverride(
        key="force_n", field="max_force_n", flag="--la-force", description="force limit"
    ),
)


def catalogue_with_linear_actuator(overrides: Mapping[str, float]) -> ModuleCatalogue:
    """`DEFAULT_CATALOGUE` with its linear actuator resized by ``overrides``, keyed as a
    condition's ``linear_actuator`` block is (the keys of `LA_OVERRIDES`); `DEFAULT_CATALOGUE`
    itself for none. `InputError` for an unknown key or a value out of bounds."""
    fields = {o.key: o.field for o in LA_OVERRIDES}
    unknown = sorted(set(overrides) - fields.keys())
    if unknown:
        raise InputError(f"unknown linear actuator key(s) {unknown}; allowed: {', '.join(fields)}")
    if not overrides:
        return DEFAULT_CATALOGUE
    return DEFAULT_CATALOGUE.with_linear_actuator(
        **{fields[key]: value for key, value in overrides.items()}
    )
