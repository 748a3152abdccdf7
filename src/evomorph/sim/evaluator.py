"""The batch evaluator: many robots on one terrain, 30 s each, with directed-locomotion fitness.

Per robot, everything is prepared once (docs/method.md §4, §5): the body is placed and checked for
physical overlaps, the MJCF model compiled, the CPG's open-loop outputs for every control
tick computed with numpy, and an integer schedule of control ticks (8 Hz) and position
samples (5 Hz) laid out in physics steps. The episode loop then alternates a few array
operations in Python with `mujoco.mj_step(model, data, nstep=k)` in C.

Steering reads the core's pose (free-joint qpos) once per control tick. A robot whose state
becomes NaN/inf or explodes (MuJoCo warnings BADQACC/BADQPOS/BADQVEL, after which MuJoCo
silently resets the state; or a core leaving the plausible region) is invalid with fitness
−inf and a reason that quotes MuJoCo's warning; the batch goes on. MuJoCo's warnings go to the
log (`evomorph.sim.mjlog`), never to a ``MUJOCO_LOG.TXT`` in the current directory.
Evaluation is deterministic, so the results do not depend on the number of workers.

Units: seconds, metres, radians.
"""

from __future__ import annotations

import ctypes
import functools
import math
import multiprocessing
import os
import signal
import sys
import xml.dom.minidom as xml_dom
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
from threadpoolctl import ThreadpoolController, threadpool_limits

from evomorph import limits
from evomorph.body.geometry import layout
from evomorph.body.grid import Body, place
from evomorph.body.modules import (
    ACTUATED_TYPES,
    DEFAULT_CATALOGUE,
    MAX_MODULES,
    ModuleCatalogue,
    catalogue_agrees,
)
from evomorph.body.tree import BodyError
from evomorph.brain.cpg import control_ticks, cpg_outputs, heading_error, steering_factor
from evomorph.errors import InputError
from evomorph.fitness import directed_locomotion, path_length_m
from evomorph.reference import ReferenceSwitches
from evomorph.robot import Robot
from evomorph.sim.diagnostics import Diagnostics, Probe, ValidityRule, start_depth_m
from evomorph.sim.mjcf import ModelInfo, PhysicsOptions, body_problem, build_model, mjcf_xml
from evomorph.sim.mjlog import route_warnings
from evomorph.sim.timers import timers_off

if TYPE_CHECKING:
    from evomorph.sim.terrain import Terrain

#: Distance (m) of the steering target point from the start, along the target direction.
TARGET_DISTANCE_M = 10.0
#: A core farther than this (m) from the origin, or this far below the terrain, has exploded.
EXPLODED_M = 100.0
#: The reference servo's proportional gain on the position error, and its clamp (rad or m)
#: of gain × error before dividing by the control period (`VelocityServo`).
SERVO_GAIN = 0.9
SERVO_STEP_LIMIT = 1.0

_BAD_WARNINGS = (
    ("BADQACC", mujoco.mjtWarning.mjWARN_BADQACC),
    ("BADQPOS", mujoco.mjtWarning.mjWARN_BADQPOS),
    ("BADQVEL", mujoco.mjtWarning.mjWARN_BADQVEL),
    ("CONTACTFULL", mujoco.mjtWarning.mjWARN_CONTACTFULL),
    ("CNSTRFULL", mujoco.mjtWarning.mjWARN_CNSTRFULL),
)


@dataclass(frozen=True, kw_only=True)
class SimulationSettings:
    """How robots are simulated: duration (s), physics step (s), control and sampling rates
    (Hz), target direction β0 (rad from +x), steering on/off, fitness cap, module catalogue,
    friction cone and impratio (see docs/reproduction.md for the choice), and ``reference``:
    the reference behaviours and bugs the model and controller reproduce
    (`evomorph.reference`; the catalogue's body items must agree with its physics, see
    `evomorph.body.modules.catalogue_for`); ``validity``: which evaluations are flagged, and
    whether a flagged one is invalid (`evomorph.sim.diagnostics.ValidityRule`)."""

    seconds: float = 30.0
    timestep_s: float = 0.005
    control_hz: float = 8.0
    sample_hz: float = 5.0
    target_angle_rad: float = math.pi / 3
    steering: bool = True
    fitness_cap: float | None = 50.0
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE
    cone: str = "pyramidal"
    impratio: float = 1.0
    reference: ReferenceSwitches = field(default_factory=ReferenceSwitches)
    validity: ValidityRule = field(default_factory=ValidityRule)

    def __post_init__(self) -> None:
        if not catalogue_agrees(self.catalogue, self.reference.physics):
            raise InputError(
                "simulation catalogue: its hinge and linear-actuator geometry do not agree with "
                f"reference physics {sorted(self.reference.physics)}; build it with "
                "evomorph.body.modules.catalogue_for"
            )
        for name in ("seconds", "timestep_s", "control_hz", "sample_hz"):
            limits.check(f"simulation.{name}", getattr(self, name), f"simulation.{name}")
        for name in ("target_angle_rad", "impratio"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"simulation.{name} must be a number, got {value!r}")
            if not math.isfinite(value) or (name == "impratio" and value <= 0):
                raise InputError(f"simulation.{name}: {value!r} is not allowed")
        if self.fitness_cap is not None:
            limits.check("simulation.fitness_cap", self.fitness_cap, "simulation.fitness_cap")
        step_hz = 1.0 / self.timestep_s
        for name in ("control_hz", "sample_hz"):
            rate = getattr(self, name)
            if rate > step_hz * (1 + 1e-9):
                raise InputError(
                    f"simulation.{name}: {rate!r} Hz is faster than the physics steps; allowed: "
                    f"at most 1 / timestep_s = {step_hz:g} Hz (timestep_s {self.timestep_s!r})"
                )
        if self.cone not in ("pyramidal", "elliptic"):
            raise InputError(
                f"simulation cone must be 'pyramidal' or 'elliptic', got {self.cone!r}"
            )
        self.check_memory()

    def memory_bytes(self, *, frame_hz: float | None = None) -> int:
        """Memory (bytes) one episode needs at most (a body of `MAX_MODULES` modules), with
        ``frame_hz`` frames a second for a renderer (`evomorph.limits.episode_memory_bytes`)."""
        frames = 0 if frame_hz is None else math.floor(self.seconds * frame_hz) + 1
        return limits.episode_memory_bytes(
            ticks=control_ticks(self.seconds, self.control_hz),
            samples=self.samples,
            actuators=MAX_MODULES - 1,
            frames=frames,
        )

    def check_memory(self, *, frame_hz: float | None = None) -> None:
        """`InputError` when an episode would need more memory than the limit
        (`evomorph.limits.MEMORY_LIMIT_BYTES`)."""
        limits.check_memory(
            self.memory_bytes(frame_hz=frame_hz),
            f"an episode of {self.seconds:g} s with control_hz {self.control_hz:g} "
            f"and sample_hz {self.sample_hz:g}"
            + (f" and {frame_hz:g} frames a second" if frame_hz is not None else ""),
            "lower seconds or the rates",
        )

    @property
    def physics(self) -> PhysicsOptions:
        """The MuJoCo options these settings imply."""
        return PhysicsOptions(timestep_s=self.timestep_s, cone=self.cone, impratio=self.impratio)

    @property
    def total_steps(self) -> int:
        """Physics steps in one episode."""
        return max(1, round(self.seconds / self.timestep_s))

    @property
    def samples(self) -> int:
        """Core position samples per episode, t = 0 included (151 for 30 s at 5 Hz)."""
        return math.floor(self.seconds * self.sample_hz + 1e-9) + 1


@dataclass(frozen=True, kw_only=True)
class EvaluationResult:
    """The outcome of one evaluation. Positions are the core's XY (m); ``trajectory_xy`` has one
    row per 5 Hz sample from t = 0. Invalid robots have fitness −inf and a ``reason``.
    ``diagnostics`` are the episode's physics (None when it did not run) and ``flagged`` why
    the validity rule flags it ("" if it does not), whether or not the rule is enabled."""

    fitness: float
    valid: bool
    reason: str = ""
    flagged: str = ""
    diagnostics: Diagnostics | None = None
    start_xy: tuple[float, float] = (math.nan, math.nan)
    end_xy: tuple[float, float] = (math.nan, math.nan)
    path_length_m: float = math.nan
    trajectory_xy: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))

    @classmethod
    def invalid(
        cls,
        reason: str,
        trajectory_xy: np.ndarray | None = None,
        *,
        flagged: str = "",
        diagnostics: Diagnostics | None = None,
    ) -> EvaluationResult:
        return cls(
            fitness=-math.inf,
            valid=False,
            reason=reason,
            flagged=flagged,
            diagnostics=diagnostics,
            trajectory_xy=np.empty((0, 2)) if trajectory_xy is None else trajectory_xy,
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no trajectory); non-finite numbers become None."""

        def num(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        return {
            "fitness": num(self.fitness),
            "start": [num(v) for v in self.start_xy],
            "end": [num(v) for v in self.end_xy],
            "path_length": num(self.path_length_m),
            "valid": self.valid,
            "reason": self.reason,
            "flagged": self.flagged,
            "diagnostics": None if self.diagnostics is None else self.diagnostics.to_dict(),
        }


@dataclass(frozen=True, kw_only=True)
class Schedule:
    """Events of one episode in physics steps: at event e, record sample ``sample[e]`` (or −1),
    apply control tick ``tick[e]`` (or −1), call ``frame`` callbacks if ``frame[e]``, then step
    ``nstep[e]`` times."""

    nstep: tuple[int, ...]
    tick: tuple[int, ...]
    sample: tuple[int, ...]
    frame: tuple[bool, ...]
    time_s: tuple[float, ...]


def make_schedule(settings: SimulationSettings, *, frame_hz: float | None = None) -> Schedule:
    """The event schedule of an episode; ``frame_hz`` adds frame events (for rendering)."""
    return _schedule(settings, frame_hz)


@functools.lru_cache(maxsize=64)
def _schedule(settings: SimulationSettings, frame_hz: float | None) -> Schedule:
    dt = settings.timestep_s
    total = settings.total_steps
    ticks = control_ticks(settings.seconds, settings.control_hz)
    tick_at = {min(total, round(k / settings.control_hz / dt)): k for k in range(ticks)}
    sample_at = {min(total, round(j / settings.sample_hz / dt)): j for j in range(settings.samples)}
    frames: set[int] = set()
    if frame_hz is not None:
        n_frames = math.floor(settings.seconds * frame_hz + 1e-9) + 1
        frames = {min(total, round(j / frame_hz / dt)) for j in range(n_frames)}
    steps = sorted(set(tick_at) | set(sample_at) | frames | {0, total})
    nstep = [b - a for a, b in zip(steps, steps[1:], strict=False)] + [0]
    return Schedule(
        nstep=tuple(nstep),
        tick=tuple(tick_at.get(s, -1) for s in steps),
        sample=tuple(sample_at.get(s, -1) for s in steps),
        frame=tuple(s in frames for s in steps),
        time_s=tuple(s * dt for s in steps),
    )


@dataclass(frozen=True, kw_only=True)
class PreparedRobot:
    """A compiled robot ready to run: model, its `ModelInfo`, and per tick the controls
    without steering (``base``, shape (ticks, n)) and the parts steering may scale on the
    right (``right``) and left (``left``) sides: ctrl = base − (1 − s)·side_part;
    ``start_depth_m``: how deep the start pose lies in the terrain
    (`evomorph.sim.diagnostics.start_depth_m`)."""

    model: mujoco.MjModel
    info: ModelInfo
    base: np.ndarray
    right: np.ndarray
    left: np.ndarray
    start_depth_m: float


def prepare(robot: Robot, terrain: Terrain, settings: SimulationSettings) -> PreparedRobot | str:
    """Compile ``robot`` on ``terrain`` and precompute its controls, or say why it is invalid
    (overlapping modules, a model MuJoCo's compiler refuses, CPG outputs that overflow)."""
    try:
        body = place(robot.body)
    except BodyError as exc:  # two modules in one grid cell: they would overlap physically
        return f"modules overlap: {exc}"
    lay = layout(body, settings.catalogue)
    problem = body_problem(body, settings.catalogue, body_layout=lay, reference=settings.reference)
    if problem is not None:
        return problem
    robot.brain.check_matches(body)
    try:
        model, info = build_model(
            body,
            terrain,
            settings.catalogue,
            physics=settings.physics,
            body_layout=lay,
            reference=settings.reference,
        )
    except ValueError as exc:  # MuJoCo's compiler refused the model
        return f"MuJoCo cannot compile the robot: {' '.join(str(exc).split())}"
    n = len(info.actuator_modules)
    ticks = control_ticks(settings.seconds, settings.control_hz)
    if n:
        o = cpg_outputs(robot.brain, seconds=settings.seconds, control_hz=settings.control_hz)
    else:
        o = np.zeros((ticks, 0))
    if not np.all(np.isfinite(o)):
        return "CPG outputs became NaN/inf (weights too large for RK4 at the control rate)"
    scaled = o * info.ctrl_gain
    base = info.ctrl_offset + scaled
    right = scaled * (info.side > 0)
    left = scaled * (info.side < 0)
    return PreparedRobot(
        model=model,
        info=info,
        base=base,
        right=right,
        left=left,
        start_depth_m=start_depth_m(model, terrain),
    )


def model_xml(body: Body, terrain: Terrain, settings: SimulationSettings) -> str:
    """The MJCF that an evaluation of ``body`` on ``terrain`` with ``settings`` compiles, with
    the height field's heights written in and a comment saying how the evaluator drives it,
    indented: a model that MuJoCo's own viewer opens (``evomorph mjcf``)."""
    xml, _, _ = mjcf_xml(
        body,
        terrain,
        settings.catalogue,
        physics=settings.physics,
        reference=settings.reference,
        heights=True,
    )
    ref = settings.reference.to_dict()
    if settings.reference.on("velocity_servo"):
        drive = (
            f"at {settings.control_hz:g} Hz the evaluator sets the velocity of each motorN "
            f"hinge to clamp(clamp({SERVO_GAIN}*(target - q), +-{SERVO_STEP_LIMIT}) / "
            f"{1 / settings.control_hz:g} s, +-max speed); tendon servoN holds joint jN at "
            "that velocity with at most its frictionloss (the effort limit)"
        )
    else:
        drive = f"at {settings.control_hz:g} Hz the evaluator sets each actuator aN's target"
    note = (
        f"<!-- evomorph: reference physics {ref['physics']}, bugs {ref['bugs']}; {drive}; "
        f"the episode lasts {settings.seconds:g} s -->"
    )
    pretty = xml_dom.parseString(xml.replace("<mujoco", f"{note}<mujoco", 1))
    return pretty.toprettyxml(indent="  ")


FrameCallback = Callable[[mujoco.MjModel, mujoco.MjData, float], None]


def run_episode(
    prepared: PreparedRobot,
    settings: SimulationSettings,
    *,
    controls: np.ndarray | None = None,
    schedule: Schedule | None = None,
    on_frame: FrameCallback | None = None,
    data: mujoco.MjData | None = None,
) -> EvaluationResult:
    """Simulate one prepared robot for ``settings.seconds`` and score it.

    ``controls`` (shape (ticks, n)) replaces the CPG's controls (then steering is off): e.g.
    to hold outputs fixed. ``on_frame(model, data, t)`` is called at the schedule's frame
    events (see `make_schedule(frame_hz=)`): the hook a renderer uses.
    """
    route_warnings()
    model = prepared.model
    info = prepared.info
    if data is None:
        data = mujoco.MjData(model)
    if schedule is None:
        schedule = make_schedule(settings)
    qpos = data.qpos
    ctrl = data.ctrl
    a = info.core_qpos_adr
    traj = np.full((settings.samples, 3), np.nan)
    base = prepared.base if controls is None else np.asarray(controls, dtype=float)
    steer = settings.steering and controls is None and bool(np.any(info.side != 0) and np.any(base))
    right, left = prepared.right, prepared.left
    tmp = np.empty(base.shape[1])
    beta = settings.target_angle_rad
    target_x = TARGET_DISTANCE_M * math.cos(beta) + float(qpos[a])
    target_y = TARGET_DISTANCE_M * math.sin(beta) + float(qpos[a + 1])
    step = mujoco.mj_step
    multiply, subtract = np.multiply, np.subtract
    pose = qpos[a : a + 7]  # views into the MjData buffers, made once
    position = qpos[a : a + 3]
    base_rows, left_rows, right_rows = list(base), list(left), list(right)
    servo = VelocityServo(info, settings) if info.velocity_servo else None
    target = ctrl if servo is None else np.empty(base.shape[1])
    probe = _probe(prepared, samples=sum(k >= 0 for k in schedule.tick) + 1)
    sample_physics = probe.sample
    for nstep, tick, sample, frame, t in zip(
        schedule.nstep,
        schedule.tick,
        schedule.sample,
        schedule.frame,
        schedule.time_s,
        strict=True,
    ):
        if sample >= 0:
            traj[sample] = position
        if tick >= 0:
            sample_physics(data)  # the contacts of the step before and the speeds now
            if steer:
                px, py, _, qw, qx, qy, qz = pose.tolist()  # Python floats: cheaper arithmetic
                fx = 2.0 * (qx * qy - qw * qz)  # core forward (+y body axis) in world XY
                fy = 1.0 - 2.0 * (qx * qx + qz * qz)
                theta = heading_error(fx, fy, target_x - px, target_y - py)  # > 0: to the left
                s = steering_factor(theta)
                multiply(left_rows[tick] if theta > 0 else right_rows[tick], 1.0 - s, out=tmp)
                subtract(base_rows[tick], tmp, out=target)
            else:
                target[:] = base_rows[tick]
            if servo is not None:
                servo.command(target, qpos, data.qvel)
        if frame and on_frame is not None:
            on_frame(model, data, t)
        if nstep:
            step(model, data, nstep)
    sample_physics(data)
    return _score(data, traj, settings, probe.result(data))


def _probe(prepared: PreparedRobot, *, samples: int) -> Probe:
    """The diagnostics probe of a prepared robot, for ``samples`` samples: its core's and
    actuated joints' velocity addresses and its start pose's depth in the terrain."""
    model, info = prepared.model, prepared.info
    joint = mujoco.mjtObj.mjOBJ_JOINT
    dofs = np.array(
        [model.jnt_dofadr[mujoco.mj_name2id(model, joint, f"j{m}")] for m in info.actuator_modules],
        dtype=np.intp,
    )
    kinds = np.array(info.actuator_kinds)
    return Probe(
        model,
        core_dof=int(model.jnt_dofadr[model.body_jntadr[info.core_body_id]]),
        hinge_dofs=dofs[kinds == "hinge"] if dofs.size else dofs,
        la_dofs=dofs[kinds == "linear_actuator"] if dofs.size else dofs,
        start_depth=prepared.start_depth_m,
        samples=samples,
    )


class VelocityServo:
    """The reference's servo law (`evomorph.reference`, ``velocity_servo``): at each control
    update, the velocity that would close ``SERVO_GAIN`` of the position error within one
    control period, v = clamp(clamp(gain·(target − q), ±1) / Δt, ±max speed) (rad/s or m/s),
    held until the next update by the joint's motor, whose force is limited to the effort
    limit (`evomorph.sim.mjcf.MOTOR_ARMATURE`). As in the reference, the target is not
    clamped to the joint's range: a target beyond a stop drives the joint into it."""

    def __init__(self, info: ModelInfo, settings: SimulationSettings) -> None:
        self.adr = info.servo_qpos_adr
        self.motor = info.motor_dof_adr
        self.period_s = 1.0 / settings.control_hz
        speeds = {
            "hinge": settings.catalogue.hinge.max_speed_rad_s,
            "linear_actuator": settings.catalogue.linear_actuator.max_speed_m_s,
        }
        self.max_speed = np.array([speeds[k] for k in info.actuator_kinds], dtype=float)
        self.error = np.empty(len(self.adr))

    def command(self, target: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Set the motors' velocities in ``qvel`` so that they drive the joints (positions in
        ``qpos``) toward ``target``."""
        error = self.error
        np.subtract(target, qpos[self.adr], out=error)
        error *= SERVO_GAIN
        np.clip(error, -SERVO_STEP_LIMIT, SERVO_STEP_LIMIT, out=error)
        error /= self.period_s
        np.clip(error, -self.max_speed, self.max_speed, out=error)
        qvel[self.motor] = error


def _score(
    data: mujoco.MjData,
    traj: np.ndarray,
    settings: SimulationSettings,
    diagnostics: Diagnostics,
) -> EvaluationResult:
    flagged = settings.validity.flag(diagnostics)
    bad = [
        f"{name}: {mujoco.mju_warningText(w, data.warning[w].lastinfo)}"
        for name, w in _BAD_WARNINGS
        if data.warning[w].number > 0
    ]
    if bad:
        return EvaluationResult.invalid(
            f"physics blew up (MuJoCo warning {'; '.join(bad)})",
            traj[:, :2].copy(),
            flagged=flagged,
            diagnostics=diagnostics,
        )
    if not np.all(np.isfinite(traj)):
        return EvaluationResult.invalid(
            "core position became NaN/inf",
            traj[:, :2].copy(),
            flagged=flagged,
            diagnostics=diagnostics,
        )
    if np.max(np.abs(traj)) > EXPLODED_M:
        return EvaluationResult.invalid(
            f"core left the world (|position| > {EXPLODED_M} m)",
            traj[:, :2].copy(),
            flagged=flagged,
            diagnostics=diagnostics,
        )
    if flagged and settings.validity.enabled:
        return EvaluationResult.invalid(
            f"flagged by the validity rule: {flagged}",
            traj[:, :2].copy(),
            flagged=flagged,
            diagnostics=diagnostics,
        )
    xy = traj[:, :2].copy()
    fitness = directed_locomotion(
        xy, target_angle_rad=settings.target_angle_rad, cap=settings.fitness_cap
    )
    return EvaluationResult(
        fitness=float(fitness),
        valid=True,
        start_xy=(float(xy[0, 0]), float(xy[0, 1])),
        end_xy=(float(xy[-1, 0]), float(xy[-1, 1])),
        path_length_m=path_length_m(xy),
        trajectory_xy=xy,
        flagged=flagged,
        diagnostics=diagnostics,
    )


def evaluate_robot(
    robot: Robot, terrain: Terrain, settings: SimulationSettings
) -> EvaluationResult:
    """Prepare and simulate one robot; bad bodies/physics give an invalid result."""
    prepared = prepare(robot, terrain, settings)
    if isinstance(prepared, str):
        return EvaluationResult.invalid(prepared)
    return run_episode(prepared, settings)


def _cost_estimate(robot: Robot) -> int:
    """Relative cost of evaluating ``robot``: modules plus actuators (a hinge or linear actuator
    is two boxes and a joint), which tracks the physics cost of a step (correlation 0.87 with
    the measured cost over the benchmark's 10-module robots)."""
    return sum(1 + (node.type in ACTUATED_TYPES) for node in robot.body.walk())


#: Per-process state of an evaluator worker: (terrain, settings), set by `_init_worker`.
_worker_context: tuple[Terrain, SimulationSettings] | None = None


_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>


def _die_with_parent(parent_pid: int) -> None:
    """Have the kernel kill this worker when the process that forked it dies (Linux; a no-op
    elsewhere), so that a killed evaluator leaves no workers that hold its stdout and stderr
    open. Exits at once if that process is already gone."""
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent_pid:  # it died before the line above took effect
        os._exit(1)


def _init_worker(terrain: Terrain, settings: SimulationSettings, parent_pid: int) -> None:
    global _worker_context
    _die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler (evomorph.cli)
    _worker_context = (terrain, settings)
    threadpool_limits(limits=1, user_api="blas")


def _evaluate_in_worker(robot: Robot) -> EvaluationResult:
    assert _worker_context is not None, "evaluator worker used before its initializer ran"
    with timers_off():
        return evaluate_robot(robot, *_worker_context)


def _worker_context_method() -> multiprocessing.context.BaseContext:
    """fork where there is one (Linux, macOS is excluded by CPython's own advice): workers start
    in milliseconds and do not re-import the caller's ``__main__``, so a script without an
    ``if __name__ == "__main__"`` guard still works; spawn elsewhere."""
    if sys.platform.startswith("linux"):
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


class Evaluator:
    """Evaluates batches of robots on one terrain with ``threads`` workers.

    One worker evaluates in this process. More workers are separate processes (a pool forked
    on first use and reused): MuJoCo releases the GIL while stepping, but the
    per-tick Python work of several threads still contends for it (measured here: 2 threads
    1.57×, 2 processes 1.78× one worker). Results come back in input order and are
    bit-identical for any number of workers. Use as a context manager (or call `close`).

    The workers die with this process, even when it is killed (on Linux by the kernel's
    parent-death signal, which fires when the thread that first called `evaluate` ends: call
    it from a thread that lives as long as the evaluator). Evaluation keeps BLAS to one thread:
    its matrices are tiny, and the idle threads of a BLAS pool otherwise spin on the cores the
    other workers need. It runs without MuJoCo's profiling timers (`evomorph.sim.timers`):
    11 % of a step, and nothing reads them.
    """

    def __init__(
        self, terrain: Terrain, settings: SimulationSettings | None = None, threads: int = 1
    ) -> None:
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise InputError(f"threads must be an integer >= 1, got {threads!r}")
        self.terrain = terrain
        self.settings = SimulationSettings() if settings is None else settings
        self.threads = threads
        self._pool: ProcessPoolExecutor | None = None
        self._blas: ThreadpoolController | None = None

    def _one(self, robot: Robot) -> EvaluationResult:
        return evaluate_robot(robot, self.terrain, self.settings)

    def evaluate(self, robots: Iterable[Robot]) -> list[EvaluationResult]:
        """Evaluate ``robots`` (order preserved)."""
        batch: Sequence[Robot] = list(robots)
        if self.threads == 1 or len(batch) <= 1:
            if self._blas is None:  # inspecting the loaded libraries costs ~0.7 ms: once
                self._blas = ThreadpoolController()
            with self._blas.limit(limits=1, user_api="blas"), timers_off():
                return [self._one(r) for r in batch]
        if self._pool is None:
            self._pool = ProcessPoolExecutor(
                max_workers=self.threads,
                mp_context=_worker_context_method(),
                initializer=_init_worker,
                initargs=(self.terrain, self.settings, os.getpid()),
            )
        # Longest first, so that no worker is left with a long robot while the others idle.
        order = sorted(range(len(batch)), key=lambda i: -_cost_estimate(batch[i]))
        done = self._pool.map(_evaluate_in_worker, [batch[i] for i in order])
        results = dict(zip(order, done, strict=True))
        return [results[i] for i in range(len(batch))]

    def close(self) -> None:
        """Shut the worker processes down."""
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)  # none left, unless interrupted
            self._pool = None

    def __enter__(self) -> Evaluator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
