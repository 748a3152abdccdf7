"""MJCF models of robots on a terrain, written directly from the body layout (docs/method.md
§3, §4), with the reference behaviours of `evomorph.reference` that a study switches on.

One MuJoCo body per rigid group of `evomorph.body.geometry.layout` (the core's group carries
a free joint; every hinge servo and every linear-actuator rod is a child body joined by a
hinge or slide joint): the reference's links. Every module box becomes a box geom with its
true size and mass, so MuJoCo derives the inertia of each group from the real geometry.

* Servos: with ``velocity_servo``, the reference's joint motor (`MOTOR_ARMATURE`): a velocity
  constraint whose force is bounded by the effort limit, the velocity set by the evaluator at
  each control update; the joint has no damping and no armature, as in the reference.
  Otherwise evomorph's earlier position servo: a ``position`` actuator (kp, kv = 0)
  whose force is limited to ± the effort limit and whose control is clamped to the joint's
  range, with damping = effort limit / max speed and the armature on the joint. Linear
  actuators alike, with kp scaled with the force limit (`slide_kp`).
* Contacts: every robot-terrain geom pair, and with ``self_collision`` every pair of boxes of
  links that no joint joins, is an explicit ``<pair>``; no geom takes part in MuJoCo's dynamic
  (contype/conaffinity) collisions, so no step tests a geom pair that cannot touch. Friction
  1.0 on robot and ground.
* Plain terrain: an infinite plane at z = 0. Rough and reference terrains: a height field whose
  heights are the terrain grid (row i ↔ y, column j ↔ x, as MuJoCo stores height fields; its
  vertices at the grid's vertices, wherever the grid lies) padded with ``FLAT_MARGIN_M`` of
  flat ground at z = 0 on every side (the grid's border is flat at 0), and a floor plane
  ``FLOOR_GAP_M`` below the lowest terrain point beyond that, so that no robot can fall off the
  world (a plane at z = 0 would cover the field's hollows).
* Placement: core at the origin facing +y, the robot's lowest point 3 cm (``spawn_clearance``;
  else 2 cm) above the highest terrain point under its footprint, or above z = 0 with the bug
  ``spawn_ignores_terrain``.

Units: metres, kilograms, seconds, radians, newtons.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from evomorph.body.colors import part_color, rgba
from evomorph.body.geometry import (
    BodyLayout,
    PlacedBox,
    PlacedJoint,
    joined,
    layout,
    overlapping_modules,
)
from evomorph.body.grid import Body, PlacedModule
from evomorph.body.modules import (
    DEFAULT_CATALOGUE,
    LinearActuatorSpec,
    ModuleCatalogue,
    ModuleType,
)
from evomorph.reference import ReferenceSwitches
from evomorph.sim.terrain import FLAT_MARGIN_M, Terrain

_REFERENCE = ReferenceSwitches()

#: Gap (m) between the robot's lowest point and the ground at spawn: the reference's
#: (``spawn_clearance``) and evomorph's earlier one.
REFERENCE_CLEARANCE_M = 0.03
EARLIER_CLEARANCE_M = 0.02
#: The velocity servo (``velocity_servo``) is the reference's joint motor, a velocity
#: constraint whose force is bounded by the effort limit (ODE's dParamVel / dParamFMax). In
#: MuJoCo: a fixed tendon (joint − motor) with that effort as its friction loss, where the
#: motor is a world-fixed hinge of `MOTOR_ARMATURE` inertia (kg·m²) whose velocity the
#: evaluator sets at each control update. The friction constraint holds the tendon's velocity
#: at 0, so the joint turns at the motor's velocity unless that needs more than the effort
#: limit. It is made hard: impedance `MOTOR_SOLIMP` and damping 1/timestep (the velocity error
#: removed in one step). The motor's inertia is large enough that the effort limit slows it by
#: at most 0.17658 N·m × 0.125 s / 100 = 0.0002 rad/s in a control period, and small enough
#: that the constraint stays well conditioned (10⁶ made the joints chatter and a resting robot
#: creep by centimetres). A velocity actuator cannot stand in for it: MuJoCo integrates a
#: force-clamped actuator explicitly, and at the effort limit the joint velocity swings by
#: ±effort·step / inertia around the target (docs/reproduction.md, "servo law").
MOTOR_ARMATURE = 100.0
MOTOR_SOLIMP = "0.9999 0.9999 0.001"
#: Gap (m) between a rough terrain's lowest point and the floor plane beneath it.
FLOOR_GAP_M = 0.01
#: Name of the core's MuJoCo body.
CORE_BODY = "core"


@dataclass(frozen=True, kw_only=True)
class PhysicsOptions:
    """World and solver settings: time step (s), integrator, friction cone, impratio,
    friction coefficient (robot and ground), gravity (m/s², along z)."""

    timestep_s: float = 0.005
    integrator: str = "implicitfast"
    cone: str = "pyramidal"
    impratio: float = 1.0
    friction: float = 1.0
    gravity_m_s2: float = -9.8

    def __post_init__(self) -> None:
        if not self.timestep_s > 0:
            raise ValueError(f"timestep_s must be > 0, got {self.timestep_s!r}")
        if self.cone not in ("pyramidal", "elliptic"):
            raise ValueError(f"cone must be 'pyramidal' or 'elliptic', got {self.cone!r}")
        if self.integrator not in ("Euler", "implicit", "implicitfast", "RK4"):
            raise ValueError(f"unknown integrator {self.integrator!r}")
        if not self.impratio > 0:
            raise ValueError(f"impratio must be > 0, got {self.impratio!r}")


@dataclass(frozen=True, kw_only=True)
class ModelInfo:
    """What the controller and the evaluator need to know about a compiled robot model.

    Actuators are in oscillator order (the body's actuators in module order). The control
    of actuator i for CPG output o is ``ctrl_offset[i] + ctrl_gain[i]·o`` (hinge: o rad; LA:
    (o + 1)/2 · stroke m, or o m with ``la_target_metres``); MuJoCo clamps it to the
    actuator's ctrlrange. ``side[i]`` is the sign of the actuator's grid x (+1 right, −1
    left, 0 on the midline), used by steering.

    With the ``velocity_servo`` (no MuJoCo actuators), that control is the target (rad or m,
    not clamped) from which the evaluator computes the commanded velocity, reading each
    joint's position at ``servo_qpos_adr`` and setting the velocity of its motor at
    ``motor_dof_adr`` (`MOTOR_ARMATURE`).
    """

    xml: str
    layout: BodyLayout
    core_body_id: int
    core_qpos_adr: int
    spawn_z_m: float
    ctrl_gain: np.ndarray
    ctrl_offset: np.ndarray
    side: np.ndarray
    actuator_modules: tuple[int, ...]
    actuator_kinds: tuple[str, ...] = field(default=())
    velocity_servo: bool = False
    servo_qpos_adr: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.intp))
    motor_dof_adr: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.intp))


def slide_kp(spec: LinearActuatorSpec) -> float:
    """Servo stiffness (N/m) of a linear actuator: the catalogue's kp, scaled with the force
    limit relative to the reference actuator, so that every variant saturates at the same
    position error (reference: 0.17658 N / 35 N/m = 5 mm). Without this a 2 N override would
    never exceed 35 N/m × 3.5 cm stroke = 1.2 N."""
    return spec.kp_n_per_m * spec.max_force_n / LinearActuatorSpec.max_force_n


def body_problem(
    body: Body,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    *,
    body_layout: BodyLayout | None = None,
    reference: ReferenceSwitches = _REFERENCE,
) -> str | None:
    """Why ``body`` cannot be simulated (modules overlapping physically at rest; with
    ``joined_links_overlap``, only modules of links that no joint joins), or None.
    ``body_layout``: its layout, if already computed."""
    pairs = overlapping_modules(
        body_layout or layout(body, catalogue),
        unjoined_only=reference.on("joined_links_overlap"),
    )
    if not pairs:
        return None
    where = {m.index: (m.path or "core") for m in body.modules}
    text = "; ".join(f"module {i} ({where[i]}) and module {j} ({where[j]})" for i, j in pairs)
    return f"modules overlap at rest: {text}"


def _f(v: float) -> str:
    return repr(float(v))


def _vec(v: Iterable[float]) -> str:
    return " ".join([_f(x) for x in v])


@functools.lru_cache(maxsize=16)
def _part_rgba(part: str, is_linear_actuator: bool) -> str:
    """MJCF rgba of a box part (the drawings' colours)."""
    return _vec(rgba(part_color(part, is_linear_actuator=is_linear_actuator)))


@dataclass(frozen=True, kw_only=True)
class HeightField:
    """The MuJoCo height field of a terrain grid: the grid padded with `FLAT_MARGIN_M` of flat
    ground (z = 0) on every side. ``half_x_m``/``half_y_m``: half extents (m); the geom sits at
    (``centre_x_m``, ``centre_y_m``, ``base_z_m``) (the grid's centre; the lowest point) and
    spans ``elevation_m``; ``data``: heights normalised to 0 … 1, row-major, as
    ``MjModel.hfield_data`` takes them."""

    nrow: int
    ncol: int
    half_x_m: float
    half_y_m: float
    centre_x_m: float
    centre_y_m: float
    base_z_m: float
    elevation_m: float
    data: np.ndarray


@functools.lru_cache(maxsize=8)
def height_field(terrain: Terrain) -> HeightField:
    """The `HeightField` of a rough or reference ``terrain``, computed once per terrain (every
    robot evaluated on it uses the same one)."""
    pad = math.ceil(FLAT_MARGIN_M / float(terrain.spacing_m) - 1e-9)
    heights = np.pad(np.asarray(terrain.heights_m, dtype=float), pad)
    lo, hi = float(heights.min()), float(heights.max())
    elevation = max(hi - lo, 1e-6)
    data = ((heights - lo) / elevation).ravel()
    data.setflags(write=False)
    ny, nx = heights.shape
    sp = float(terrain.spacing_m)
    return HeightField(
        nrow=ny,
        ncol=nx,
        half_x_m=(nx - 1) * sp / 2.0,
        half_y_m=(ny - 1) * sp / 2.0,
        centre_x_m=terrain.origin_x_m + terrain.extent_m[0] / 2.0,
        centre_y_m=terrain.origin_y_m + terrain.extent_m[1] / 2.0,
        base_z_m=lo,
        elevation_m=elevation,
        data=data,
    )


def _terrain_xml(terrain: Terrain, *, heights: bool) -> tuple[str, str, tuple[str, ...]]:
    """(asset XML, worldbody XML, names of the ground geoms) for ``terrain``; a height field's
    heights in its ``elevation`` if ``heights`` (else `build_model` fills them in)."""
    look = 'contype="0" conaffinity="0" rgba="0.55 0.55 0.5 1"'
    if terrain.kind == "plain":
        return "", f'<geom name="ground" type="plane" size="0 0 1" {look}/>', ("ground",)
    hf = height_field(terrain)
    base = 0.1
    asset = (
        f'<asset><hfield name="terrain" nrow="{hf.nrow}" ncol="{hf.ncol}" '
        f'size="{_f(hf.half_x_m)} {_f(hf.half_y_m)} {_f(hf.elevation_m)} {_f(base)}"'
        # MuJoCo reads the elevation attribute's rows from +y down, as an image is stored
        + (
            f' elevation="{_vec(hf.data.reshape(hf.nrow, hf.ncol)[::-1].ravel())}"'
            if heights
            else ""
        )
        + "/></asset>"
    )
    lo = hf.base_z_m
    centre = f"{_f(hf.centre_x_m)} {_f(hf.centre_y_m)} {_f(lo)}"
    world = (
        f'<geom name="field" type="hfield" hfield="terrain" pos="{centre}" {look}/>'
        f'<geom name="floor" type="plane" size="0 0 1" pos="0 0 {_f(lo - FLOOR_GAP_M)}" {look}/>'
    )
    return asset, world, ("field", "floor")


def spawn_height(
    body_layout: BodyLayout, terrain: Terrain, reference: ReferenceSwitches = _REFERENCE
) -> float:
    """z (m) of the core's centre so that the lowest point is the clearance (3 cm with
    ``spawn_clearance``, else 2 cm) above the highest terrain point under the footprint, or
    above z = 0 with the bug ``spawn_ignores_terrain``."""
    clearance = REFERENCE_CLEARANCE_M if reference.on("spawn_clearance") else EARLIER_CLEARANCE_M
    if reference.on("spawn_ignores_terrain"):
        ground = 0.0
    else:
        x0, x1, y0, y1 = body_layout.footprint_m()
        ground = float(terrain.max_height_m(x0, x1, y0, y1))
    return ground + clearance - body_layout.lowest_z_m


def _joint_xml(j: PlacedJoint, catalogue: ModuleCatalogue, *, velocity_servo: bool) -> str:
    """The MJCF joint of ``j``: limited, with the position servo's damping and armature (none
    for the velocity servo, as in the reference)."""
    if j.kind == "hinge":
        hinge = catalogue.hinge
        r = hinge.range_rad
        head = (
            f'<joint name="j{j.module}" type="hinge" axis="{_vec(j.axis)}" '
            f'range="{_f(-r)} {_f(r)}" limited="true"'
        )
        damping, armature = hinge.damping_nms_per_rad, hinge.armature_kg_m2
    else:
        la = catalogue.linear_actuator
        head = (
            f'<joint name="j{j.module}" type="slide" axis="{_vec(j.axis)}" '
            f'range="0 {_f(la.stroke_m)}" limited="true"'
        )
        damping, armature = la.damping_ns_per_m, la.armature_kg
    if velocity_servo:
        return f"{head}/>"
    return f'{head} damping="{_f(damping)}" armature="{_f(armature)}"/>'


def _effort_limit(m: PlacedModule, catalogue: ModuleCatalogue) -> float:
    """The effort limit (N·m or N) of actuated module ``m``."""
    if m.type is ModuleType.HINGE:
        return catalogue.hinge.max_torque_nm
    return catalogue.linear_actuator.max_force_n


def _actuator_xml(m: PlacedModule, catalogue: ModuleCatalogue) -> str:
    """The MJCF position servo of actuated module ``m``: control = the target (rad or m,
    clamped to the joint's range), force limited to ± the effort limit."""
    if m.type is ModuleType.HINGE:
        hinge = catalogue.hinge
        kp, low, high = hinge.kp_nm_per_rad, _f(-hinge.range_rad), _f(hinge.range_rad)
    else:
        la = catalogue.linear_actuator
        kp, low, high = slide_kp(la), "0", _f(la.stroke_m)
    effort = _effort_limit(m, catalogue)
    return (
        f'<position name="a{m.index}" joint="j{m.index}" kp="{_f(kp)}" '
        f'ctrlrange="{low} {high}" ctrllimited="true" '
        f'forcerange="{_f(-effort)} {_f(effort)}" forcelimited="true"/>'
    )


def _motor_xml(
    m: PlacedModule, catalogue: ModuleCatalogue, physics: PhysicsOptions
) -> tuple[str, str]:
    """(worldbody XML, tendon XML) of the velocity servo of actuated module ``m``: its motor
    hinge ``motor{i}`` and the tendon ``servo{i}`` whose friction loss is the effort limit
    (see `MOTOR_ARMATURE`)."""
    i = m.index
    motor = (
        f'<body name="motor{i}"><joint name="motor{i}" type="hinge" axis="0 0 1" '
        f'armature="{_f(MOTOR_ARMATURE)}"/>'
        '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>'
    )
    tendon = (
        f'<fixed name="servo{i}" frictionloss="{_f(_effort_limit(m, catalogue))}" '
        f'solreffriction="-1e-09 {_f(-1.0 / physics.timestep_s)}" '
        f'solimpfriction="{MOTOR_SOLIMP}">'
        f'<joint joint="j{i}" coef="1"/><joint joint="motor{i}" coef="-1"/></fixed>'
    )
    return motor, tendon


def _contact_xml(
    lay: BodyLayout, ground_geoms: tuple[str, ...], physics: PhysicsOptions, *, self_collision: bool
) -> str:
    """Every geom pair that can collide, as explicit ``<pair>``: each robot box with each
    ground geom, and with ``self_collision`` each two boxes of rigid groups that no joint
    joins (`evomorph.body.geometry.joined`)."""
    # condim 3 and friction (sliding, sliding, torsion, rolling, rolling) as geom friction
    # "μ 0.005 0.0001" on both sides would give; solref/solimp stay MuJoCo's defaults.
    mu = _f(physics.friction)
    friction = f'condim="3" friction="{mu} {mu} 0.005 0.0001 0.0001"'
    pairs = [
        f'<pair geom1="{g}" geom2="m{b.module}_{b.part}" {friction}/>'
        for b in lay.boxes
        for g in ground_geoms
    ]
    if self_collision:
        boxes = lay.boxes
        pairs += [
            f'<pair geom1="m{a.module}_{a.part}" geom2="m{b.module}_{b.part}" {friction}/>'
            for i, a in enumerate(boxes)
            for b in boxes[i + 1 :]
            if not joined(lay, a.group, b.group)
        ]
    return "".join(pairs)


def _bodies_xml(
    lay: BodyLayout,
    z0: float,
    catalogue: ModuleCatalogue,
    la_modules: set[int],
    *,
    velocity_servo: bool,
) -> str:
    """The robot's MuJoCo bodies, nested from the core's (which carries the free joint, its
    centre at (0, 0, ``z0``)): one per rigid group, at its joint's anchor, with its boxes."""
    # Group origins in the world: core at (0, 0, z0); each moving group at its joint's anchor.
    # (Adding 0.0 turns a −0.0 into 0.0, so the text stays what it always was.)
    origin: dict[int, tuple[float, float, float]] = {0: (0.0, 0.0, z0)}
    joint_of: dict[int, PlacedJoint] = {}
    for j in lay.joints:
        x, y, z = j.anchor_m
        origin[j.child_group] = (x + 0.0, y + 0.0, z + z0)
        joint_of[j.child_group] = j
    children: dict[int, list[int]] = {g: [] for g in range(len(lay.group_parent))}
    for g, p in enumerate(lay.group_parent):
        if p >= 0:
            children[p].append(g)
    boxes_of: dict[int, list[PlacedBox]] = {g: [] for g in children}
    for b in lay.boxes:
        boxes_of[b.group].append(b)

    def emit(g: int, parent_origin: tuple[float, float, float]) -> str:
        name = CORE_BODY if g == 0 else f"g{g}"
        o = origin[g]
        pos = (o[0] - parent_origin[0], o[1] - parent_origin[1], o[2] - parent_origin[2])
        parts = [f'<body name="{name}" pos="{_vec(pos)}">']
        if g == 0:
            parts.append('<freejoint name="root"/>')
        else:
            parts.append(_joint_xml(joint_of[g], catalogue, velocity_servo=velocity_servo))
        for b in boxes_of[g]:
            x, y, z = b.center_m
            c = (x + 0.0 - o[0], y + 0.0 - o[1], z + z0 - o[2])
            color = _part_rgba(b.part, b.module in la_modules)
            parts.append(
                f'<geom name="m{b.module}_{b.part}" type="box" pos="{_vec(c)}" '
                f'size="{_vec(b.half_size_m)}" mass="{_f(b.mass_kg)}" '
                f'contype="0" conaffinity="0" rgba="{color}"/>'
            )
        for child in children[g]:
            parts.append(emit(child, origin[g]))
        parts.append("</body>")
        return "".join(parts)

    return emit(0, (0.0, 0.0, 0.0))


def mjcf_xml(
    body: Body,
    terrain: Terrain,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    *,
    physics: PhysicsOptions = PhysicsOptions(),
    body_layout: BodyLayout | None = None,
    reference: ReferenceSwitches = _REFERENCE,
    heights: bool = False,
) -> tuple[str, BodyLayout, float]:
    """(MJCF text, layout, spawn z of the core) of ``body`` on ``terrain``, with the
    simulation items of ``reference`` (self-collision, the velocity servo, the spawn).
    ``heights``: write a height field's heights into the text (a model that stands alone);
    else `build_model` sets them after compiling."""
    lay = body_layout or layout(body, catalogue)
    z0 = spawn_height(lay, terrain, reference)
    asset, ground, ground_geoms = _terrain_xml(terrain, heights=heights)
    velocity_servo = reference.on("velocity_servo")
    la_modules = {m.index for m in body.modules if m.type is ModuleType.LINEAR_ACTUATOR}
    bodies = _bodies_xml(lay, z0, catalogue, la_modules, velocity_servo=velocity_servo)
    pairs = _contact_xml(lay, ground_geoms, physics, self_collision=reference.on("self_collision"))
    motors = tendons = actuators = ""
    if velocity_servo:
        parts = [_motor_xml(m, catalogue, physics) for m in body.actuators]
        motors = "".join(p[0] for p in parts)
        tendons = f"<tendon>{''.join(p[1] for p in parts)}</tendon>" if parts else ""
    else:
        actuators = "".join(_actuator_xml(m, catalogue) for m in body.actuators)
    xml = (
        '<mujoco model="robot"><compiler angle="radian" autolimits="true"/>'
        f'<option timestep="{_f(physics.timestep_s)}" integrator="{physics.integrator}" '
        f'cone="{physics.cone}" impratio="{_f(physics.impratio)}" '
        f'gravity="0 0 {_f(physics.gravity_m_s2)}">'
        # Island discovery only splits the constraint problem, and a robot is one island: off,
        # the results are bit-identical and the step faster (bench/evaluator.py's models).
        '<flag island="disable"/></option>'
        '<visual><global offwidth="1280" offheight="720"/></visual>'
        f"{asset}<worldbody>"
        '<light name="sun" pos="0 0 5" dir="0 0 -1" directional="true"/>'
        f"{ground}{bodies}{motors}</worldbody>"
        f"<contact>{pairs}</contact>{tendons}<actuator>{actuators}</actuator></mujoco>"
    )
    return xml, lay, z0


def build_model(
    body: Body,
    terrain: Terrain,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    *,
    physics: PhysicsOptions = PhysicsOptions(),
    body_layout: BodyLayout | None = None,
    reference: ReferenceSwitches = _REFERENCE,
) -> tuple[mujoco.MjModel, ModelInfo]:
    """Compile ``body`` on ``terrain``: the MuJoCo model (height field data filled in) and its
    `ModelInfo`. Does not check for overlapping modules (see `body_problem`).

    The bug ``la_target_metres`` reproduces the reference's LA control: its motor takes the
    output o as the target in metres, as for a hinge in radians, so a 3.5 cm stroke sits
    at one of its stops unless 0 ≤ o ≤ 0.035."""
    xml, lay, z0 = mjcf_xml(
        body, terrain, catalogue, physics=physics, body_layout=body_layout, reference=reference
    )
    model = mujoco.MjModel.from_xml_string(xml)
    if terrain.kind != "plain":
        model.hfield_data[:] = height_field(terrain).data
    la_target_metres = reference.on("la_target_metres")
    gains, offsets, side, kinds = [], [], [], []
    stroke = catalogue.linear_actuator.stroke_m
    for m in body.actuators:
        if m.type is ModuleType.HINGE:
            gains.append(1.0)
            offsets.append(0.0)
            kinds.append("hinge")
        else:
            gains.append(1.0 if la_target_metres else stroke / 2.0)
            offsets.append(0.0 if la_target_metres else stroke / 2.0)
            kinds.append("linear_actuator")
        side.append(float(np.sign(m.cell[0])))
    core_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, CORE_BODY)
    velocity_servo = reference.on("velocity_servo")
    joint = mujoco.mjtObj.mjOBJ_JOINT
    joints = [mujoco.mj_name2id(model, joint, f"j{m.index}") for m in body.actuators]
    motors = (
        [mujoco.mj_name2id(model, joint, f"motor{m.index}") for m in body.actuators]
        if velocity_servo
        else []
    )
    info = ModelInfo(
        xml=xml,
        layout=lay,
        core_body_id=int(core_id),
        core_qpos_adr=int(model.jnt_qposadr[model.body_jntadr[core_id]]),
        spawn_z_m=z0,
        ctrl_gain=np.array(gains, dtype=float),
        ctrl_offset=np.array(offsets, dtype=float),
        side=np.array(side, dtype=float),
        actuator_modules=tuple(m.index for m in body.actuators),
        actuator_kinds=tuple(kinds),
        velocity_servo=velocity_servo,
        servo_qpos_adr=np.array([model.jnt_qposadr[j] for j in joints], dtype=np.intp),
        motor_dof_adr=np.array([model.jnt_dofadr[j] for j in motors], dtype=np.intp),
    )
    return model, info
