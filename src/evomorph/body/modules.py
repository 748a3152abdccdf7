"""The module catalogue (docs/method.md §3): geometry, masses and actuator limits, as data.

Units: metres (m), kilograms (kg), radians (rad), seconds (s), newtons (N).
Box sizes are given as (length along the limb, width, height) in the module's own
frame: length along its forward axis F, width along its right axis R, height along
its up axis U.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Collection, Mapping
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


#: The reference hinge's third collision box, ``servo2`` (`evomorph.reference`,
#: ``hinge_plate``): massless, its child-side face the hinge's child face, offset
#: `HINGE_PLATE_OFFSET_M` along the joint axis.
HINGE_PLATE = BoxPart(size_m=(0.001, 0.034, 0.034), mass_kg=0.0)
HINGE_PLATE_OFFSET_M = 0.001


@dataclass(frozen=True, kw_only=True)
class ModulePlacement:
    """Where a module's parts sit along its limb, in m from its parent face: as the reference
    builds them (``module_geometry``, `REFERENCE_PLACEMENT`) or as evomorph's earlier model
    had them (`EARLIER_PLACEMENT`).

    ``brick_slot_m``: a brick's slots from its centre (its box overhangs a slot by the rest of
    its half size), or None for slots on its faces; ``hinge_length_m``: a hinge's parent face
    to child face; ``hinge_axis_m``: to its joint axis, which is the module's right axis R, or −R if
    ``hinge_axis_reversed``; ``la_length_m``: a retracted linear actuator's parent face to
    child face; ``la_plate_gap_m``: None if the end plate ends at the child face with the rod
    behind it, else the rod ends at the child face and the plate begins that far beyond it."""

    brick_slot_m: float | None
    hinge_length_m: float
    hinge_axis_m: float
    hinge_axis_reversed: bool
    la_length_m: float
    la_plate_gap_m: float | None


#: revolve_module.py at b4988940 (docs/reproduction.md, "module geometry").
REFERENCE_PLACEMENT = ModulePlacement(
    brick_slot_m=0.019,
    hinge_length_m=0.038775,
    hinge_axis_m=0.01565,
    hinge_axis_reversed=True,
    la_length_m=0.059,
    la_plate_gap_m=0.002,
)
EARLIER_PLACEMENT = ModulePlacement(
    brick_slot_m=None,
    hinge_length_m=0.038,
    hinge_axis_m=0.0175,
    hinge_axis_reversed=False,
    la_length_m=0.058,
    la_plate_gap_m=None,
)
#: The reference linear actuator's end plate, massless (``la_plate``); evomorph's earlier
#: model had `EARLIER_LA_PLATE_SIZE_M` carrying `EARLIER_LA_PLATE_MASS_SHARE` of the rod.
REFERENCE_LA_PLATE_SIZE_M = (0.001, 0.005, 0.005)
EARLIER_LA_PLATE_SIZE_M = (0.002, 0.02, 0.02)
EARLIER_LA_PLATE_MASS_SHARE = 0.2


@dataclass(frozen=True, kw_only=True)
class CoreSpec:
    """The core module C: holds the controller; four lateral slots on its faces."""

    box: BoxPart = BoxPart(size_m=(0.089, 0.089, 0.045), mass_kg=0.090)


@dataclass(frozen=True, kw_only=True)
class BrickSpec:
    """The fixed brick B: parent face plus front, right and left slots, each ``slot_m`` from
    its centre (None: on the box's faces)."""

    box: BoxPart = BoxPart(size_m=(0.041, 0.041, 0.0355), mass_kg=0.0102)
    slot_m: float | None = REFERENCE_PLACEMENT.brick_slot_m


@dataclass(frozen=True, kw_only=True)
class HingeSpec:
    """The active hinge A: a frame on the parent side, a servo on the child side, a revolute joint.

    ``length_m`` is the distance from the parent face to the child face; the frame starts at
    the parent face, the servo ends at the child face, and the joint axis (the module's R axis,
    or −R if ``axis_reversed``) passes ``axis_offset_m`` from the parent face, where frame and
    servo overlap. ``plate``: a third box on the servo's side whose child-side face is the
    module's child face, ``plate_offset_m`` along the joint axis (the reference's massless
    ``servo2``), or None.

    kp, damping and armature belong to evomorph's position servo; the velocity servo
    (`evomorph.reference`, ``velocity_servo``) has none, as the reference.
    """

    frame: BoxPart = BoxPart(size_m=(0.022, 0.03575, 0.010), mass_kg=0.0017)
    servo: BoxPart = BoxPart(size_m=(0.0245, 0.02575, 0.015), mass_kg=0.009)
    plate: BoxPart | None = HINGE_PLATE
    plate_offset_m: float = HINGE_PLATE_OFFSET_M
    length_m: float = REFERENCE_PLACEMENT.hinge_length_m
    axis_offset_m: float = REFERENCE_PLACEMENT.hinge_axis_m
    axis_reversed: bool = REFERENCE_PLACEMENT.hinge_axis_reversed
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
        plate = 0.0 if self.plate is None else self.plate.mass_kg
        return self.frame.mass_kg + self.servo.mass_kg + plate


@dataclass(frozen=True, kw_only=True)
class LinearActuatorSpec:
    """The linear actuator LA: a fixed frame and a rod sliding along the limb (prismatic joint).

    ``length_m`` is the retracted distance from the parent face to the child face. The rod
    extends by 0 … ``stroke_m``. The end plate carries ``plate_mass_share`` of the rod's
    mass; with ``plate_gap_m`` None it ends at the child face and the rod ends where it
    begins, otherwise the rod ends at the child face and the plate begins ``plate_gap_m``
    beyond it (the reference's layout). kp and armature belong to evomorph's position servo.
    """

    frame: BoxPart = BoxPart(size_m=(0.045, 0.01575, 0.015), mass_kg=0.0017)
    rod: BoxPart = BoxPart(size_m=(0.035, 0.005, 0.005), mass_kg=0.009)
    plate_size_m: tuple[float, float, float] = REFERENCE_LA_PLATE_SIZE_M
    plate_mass_share: float = 0.0
    plate_gap_m: float | None = REFERENCE_PLACEMENT.la_plate_gap_m
    length_m: float = REFERENCE_PLACEMENT.la_length_m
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


#: The modules as the reference built them (every body item of `evomorph.reference.PHYSICS`).
DEFAULT_CATALOGUE = ModuleCatalogue()


def catalogue_for(physics: Collection[str]) -> ModuleCatalogue:
    """The module catalogue with the body items of `evomorph.reference.PHYSICS` in ``physics``
    (``hinge_plate``, ``module_geometry``, ``la_plate``) as the reference built them and the
    others as evomorph's earlier model had them."""
    place = REFERENCE_PLACEMENT if "module_geometry" in physics else EARLIER_PLACEMENT
    brick = dataclasses.replace(DEFAULT_CATALOGUE.brick, slot_m=place.brick_slot_m)
    hinge = dataclasses.replace(
        DEFAULT_CATALOGUE.hinge,
        plate=HINGE_PLATE if "hinge_plate" in physics else None,
        length_m=place.hinge_length_m,
        axis_offset_m=place.hinge_axis_m,
        axis_reversed=place.hinge_axis_reversed,
    )
    la = dataclasses.replace(
        DEFAULT_CATALOGUE.linear_actuator,
        length_m=place.la_length_m,
        plate_gap_m=place.la_plate_gap_m,
    )
    if "la_plate" not in physics:
        la = dataclasses.replace(
            la,
            plate_size_m=EARLIER_LA_PLATE_SIZE_M,
            plate_mass_share=EARLIER_LA_PLATE_MASS_SHARE,
        )
    catalogue = dataclasses.replace(DEFAULT_CATALOGUE, brick=brick, hinge=hinge, linear_actuator=la)
    return DEFAULT_CATALOGUE if catalogue == DEFAULT_CATALOGUE else catalogue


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


def catalogue_agrees(catalogue: ModuleCatalogue, physics: Collection[str]) -> bool:
    """Whether ``catalogue``'s brick, hinge and linear-actuator layout are those
    `catalogue_for` gives for ``physics`` (its linear actuator may be resized)."""
    expected = catalogue_for(physics)
    la, want = catalogue.linear_actuator, expected.linear_actuator
    layout = ("plate_size_m", "plate_mass_share", "plate_gap_m")
    return (
        catalogue.brick == expected.brick
        and catalogue.hinge == expected.hinge
        and all(getattr(la, k) == getattr(want, k) for k in layout)
    )


def catalogue_with_linear_actuator(
    overrides: Mapping[str, float], base: ModuleCatalogue | None = None
) -> ModuleCatalogue:
    """``base`` (`DEFAULT_CATALOGUE` if None) with its linear actuator resized by
    ``overrides``, keyed as a condition's ``linear_actuator`` block is (the keys of
    `LA_OVERRIDES`); ``base`` itself for none. `InputError` for an unknown key or a value
    out of bounds."""
    base = DEFAULT_CATALOGUE if base is None else base
    fields = {o.key: o.field for o in LA_OVERRIDES}
    unknown = sorted(set(overrides) - fields.keys())
    if unknown:
        raise InputError(f"unknown linear actuator key(s) {unknown}; allowed: {', '.join(fields)}")
    if not overrides:
        return base
    return base.with_linear_actuator(**{fields[key]: value for key, value in overrides.items()})
