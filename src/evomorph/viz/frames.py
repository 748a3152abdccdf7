"""Frames of a simulated robot from MuJoCo's own renderer, headless (EGL or OSMesa).

`FrameRenderer` draws the model that `evomorph.sim.evaluator.prepare` compiled, so the robot in
a picture is the simulated robot; it only reads the state it is given (a scratch copy), and
decorations (the target direction, the path so far, a ground grid on plain terrain) are drawn
into the scene, not added to the model. `View` says how frames look. Stills, videos and the
viewer build on it (`evomorph.viz.stills`, `evomorph.viz.video`, `evomorph.viz.viewer`).

Units: metres, seconds, degrees for camera angles, pixels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from evomorph.errors import InputError
from evomorph.files import atomic_path
from evomorph.robot import Robot
from evomorph.sim.evaluator import (
    TARGET_DISTANCE_M,
    PreparedRobot,
    SimulationSettings,
    prepare,
)
from evomorph.viz.gl import gl_context, require_backend

if TYPE_CHECKING:
    from evomorph.sim.terrain import Terrain

#: Largest frame side (px) accepted.
MAX_SIDE_PX = 4096
#: Colours (RGBA) of the decorations.
TARGET_RGBA = np.array([0.85, 0.1, 0.1, 1.0], dtype=np.float32)
TRAIL_RGBA = np.array([0.1, 0.2, 0.7, 1.0], dtype=np.float32)
GRID_RGBA = np.array([0.35, 0.35, 0.32, 1.0], dtype=np.float32)
#: Ground grid (plain terrain): line spacing and half-width of the drawn window (m).
GRID_SPACING_M = 0.25
GRID_HALF_M = 3.0
#: Decorations float this far above the ground (m).
LIFT_M = 0.003
#: Shadow map side (px) and half-width (m) of the box it covers around the robot.
SHADOW_SIZE_PX = 1024
SHADOW_CLIP_M = 1.5
#: Near and far clipping distances of the camera (m).
ZNEAR_M = 0.01
ZFAR_M = 60.0
#: Length (m) of the arrow beside the robot that points at the target.
ARROW_M = 0.2
#: The path is drawn with one segment per this many seconds.
TRAIL_STEP_S = 0.2
_EYE = np.eye(3).ravel()


@dataclass(frozen=True, kw_only=True)
class View:
    """How frames look: size (px), frame rate (Hz), camera (distance m, None = fitted to the
    robot; azimuth deg, None = behind the robot's start looking towards the target;
    elevation deg), whether to draw decorations, the time label and shadows, and the
    multisampling (MSAA samples; 0 keeps software rendering fast)."""

    width: int = 640
    height: int = 480
    fps: float = 30.0
    distance_m: float | None = None
    azimuth_deg: float | None = None
    elevation_deg: float = -28.0
    decorations: bool = True
    time_label: bool = True
    shadows: bool = True
    samples: int = 0

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise InputError(f"{name} must be an integer, got {value!r}")
            if not 16 <= value <= MAX_SIDE_PX:
                raise InputError(f"{name} must be 16 … {MAX_SIDE_PX} px, got {value}")
        if not (isinstance(self.fps, int | float) and math.isfinite(self.fps) and self.fps > 0):
            raise InputError(f"fps must be > 0, got {self.fps!r}")
        if isinstance(self.samples, bool) or self.samples not in (0, 1, 2, 4, 8, 16):
            raise InputError(f"samples (MSAA) must be 0, 1, 2, 4, 8 or 16, got {self.samples!r}")
        if self.distance_m is not None and not self.distance_m > 0:
            raise InputError(f"camera distance must be > 0 m, got {self.distance_m!r}")


def parse_size(text: str) -> tuple[int, int]:
    """``"640x480"`` → (640, 480); `InputError` otherwise."""
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise InputError(f"size must be WIDTHxHEIGHT in pixels (e.g. 640x480), got {text!r}")
    return int(parts[0]), int(parts[1])


def check_out(path: str | Path, suffixes: tuple[str, ...]) -> Path:
    """``path`` as a `Path`; `InputError` for another suffix or a missing folder."""
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise InputError(
            f"{p}: unsupported output format {p.suffix!r}; use {' or '.join(suffixes)}"
        )
    if not p.parent.is_dir():
        raise InputError(f"{p}: the folder {p.parent} does not exist")
    return p


class FrameRenderer:
    """Offscreen frames of one compiled robot model: a free camera whose look-at point
    follows the core, plus the target direction, the core's path and a ground grid."""

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        core_body_id: int,
        terrain: Terrain,
        view: View,
        target_angle_rad: float = math.pi / 3,
        extent_m: float = 0.3,
    ) -> None:
        self.backend = require_backend()
        self.model = model
        self.core = core_body_id
        self.terrain = terrain
        self.view = view
        self.target_angle_rad = target_angle_rad
        self.extent_m = extent_m
        w, h = view.width, view.height
        # Only visual settings (model.vis) are changed; they do not touch the physics.
        vis = model.vis
        vis.global_.offwidth = max(int(vis.global_.offwidth), w)
        vis.global_.offheight = max(int(vis.global_.offheight), h)
        vis.quality.offsamples = view.samples
        vis.quality.shadowsize = SHADOW_SIZE_PX
        # Clipping planes and the shadow box are relative to the model's extent, which a rough
        # terrain's border makes hundreds of metres: make them absolute.
        extent = max(float(model.stat.extent), 1e-6)
        vis.map.znear = ZNEAR_M / extent
        vis.map.zfar = ZFAR_M / extent
        vis.map.shadowclip = SHADOW_CLIP_M / extent
        self._gl = gl_context(w, h)
        self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self.scene = mujoco.MjvScene(model, maxgeom=model.ngeom + 2000)
        self.option = mujoco.MjvOption()
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = view.distance_m or max(0.6, 2.6 * extent_m)
        self.camera.azimuth = (
            math.degrees(target_angle_rad) - 35.0 if view.azimuth_deg is None else view.azimuth_deg
        )
        self.camera.elevation = view.elevation_deg
        self.viewport = mujoco.MjrRect(0, 0, w, h)
        self.pixels = np.empty((h, w, 3), dtype=np.uint8)
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = view.shadows
        # Frames are drawn from a scratch copy of the state, so rendering never writes into
        # the simulation's MjData (and shows qpos itself, not the previous step's kinematics).
        self.scratch = mujoco.MjData(model)
        self.start_xy: tuple[float, float] | None = None
        self.trail: list[np.ndarray] = []
        self._trail_t = -math.inf

    # -- decorations --
    def _add(self, kind: int, rgba: np.ndarray) -> mujoco.MjvGeom | None:
        scene = self.scene
        if scene.ngeom >= scene.maxgeom:
            return None
        g = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(g, kind, np.zeros(3), np.zeros(3), _EYE, rgba)
        g.category = mujoco.mjtCatBit.mjCAT_DECOR
        scene.ngeom += 1
        return g

    def _segment(self, a: np.ndarray, b: np.ndarray, rgba: np.ndarray, px: float) -> None:
        g = self._add(mujoco.mjtGeom.mjGEOM_LINE, rgba)
        if g is not None:
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_LINE, px, a, b)

    def _on_ground(self, x: float, y: float) -> np.ndarray:
        return np.array([x, y, self.terrain.height_at(x, y) + LIFT_M])

    def _decorate(self, core: np.ndarray) -> None:
        if self.start_xy is None:
            return
        sx, sy = self.start_xy
        beta = self.target_angle_rad
        tx = sx + TARGET_DISTANCE_M * math.cos(beta)
        ty = sy + TARGET_DISTANCE_M * math.sin(beta)
        if self.terrain.kind == "plain":  # a world-fixed grid gives the eye a sense of motion
            half, s = GRID_HALF_M, GRID_SPACING_M
            x0 = math.floor((core[0] - half) / s) * s
            y0 = math.floor((core[1] - half) / s) * s
            n = int(round(2 * half / s)) + 1
            for k in range(n):
                x, y = x0 + k * s, y0 + k * s
                self._segment(
                    np.array([x, y0, LIFT_M / 2]),
                    np.array([x, y0 + 2 * half, LIFT_M / 2]),
                    GRID_RGBA,
                    1,
                )
                self._segment(
                    np.array([x0, y, LIFT_M / 2]),
                    np.array([x0 + 2 * half, y, LIFT_M / 2]),
                    GRID_RGBA,
                    1,
                )
        # the target line from the start towards the target point, following the ground
        pieces = max(1, int(TARGET_DISTANCE_M / 0.125))
        prev = self._on_ground(sx, sy)
        for k in range(1, pieces + 1):
            f = k / pieces
            here = self._on_ground(sx + f * (tx - sx), sy + f * (ty - sy))
            self._segment(prev, here, TARGET_RGBA, 3)
            prev = here
        # the target point: a red pole
        g = self._add(mujoco.mjtGeom.mjGEOM_CYLINDER, TARGET_RGBA)
        if g is not None:
            base = self._on_ground(tx, ty)
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CYLINDER, 0.03, base, base + [0, 0, 0.5])
        # an arrow on the ground beside the core, pointing at the target point
        d = np.array([tx - core[0], ty - core[1]])
        norm = float(np.hypot(*d))
        if norm > 1e-6:
            d /= norm
            r0 = self.extent_m / 2 + 0.03  # start beside the body, not under it
            a = self._on_ground(core[0] + d[0] * r0, core[1] + d[1] * r0) + [0, 0, 0.01]
            b = a + np.array([d[0], d[1], 0.0]) * ARROW_M
            g = self._add(mujoco.mjtGeom.mjGEOM_ARROW, TARGET_RGBA)
            if g is not None:
                mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_ARROW, 0.008, a, b)
        # the core's path so far
        for p, q in zip(self.trail, self.trail[1:], strict=False):
            self._segment(p, q, TRAIL_RGBA, 2)
        if self.trail:
            self._segment(self.trail[-1], self._on_ground(core[0], core[1]), TRAIL_RGBA, 2)

    # -- frames --
    def frame(self, data: mujoco.MjData, t: float | None = None, *, label: str = "") -> np.ndarray:
        """The image (height, width, 3) of ``data`` now; ``t`` (s) is shown when given."""
        d = self.scratch
        d.time = data.time
        d.qpos[:] = data.qpos
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_camlight(self.model, d)
        core = np.array(d.xpos[self.core])
        if self.start_xy is None:
            self.start_xy = (float(core[0]), float(core[1]))
        if t is not None and t >= self._trail_t + TRAIL_STEP_S - 1e-9:
            self.trail.append(self._on_ground(core[0], core[1]))
            self._trail_t = t
        self.camera.lookat[:] = core
        mujoco.mjv_updateScene(
            self.model,
            d,
            self.option,
            None,
            self.camera,
            mujoco.mjtCatBit.mjCAT_ALL,
            self.scene,
        )
        for k in range(self.scene.nlight):  # keep the sun's shadow box over the robot
            light = self.scene.lights[k]
            if light.type == mujoco.mjtLightType.mjLIGHT_DIRECTIONAL:
                light.pos[:2] = core[:2]
        if self.view.decorations:
            self._decorate(core)
        mujoco.mjr_render(self.viewport, self.scene, self.context)
        font = mujoco.mjtFont.mjFONT_NORMAL
        if self.view.time_label and t is not None:
            mujoco.mjr_overlay(
                font,
                mujoco.mjtGridPos.mjGRID_BOTTOMLEFT,
                self.viewport,
                f"t = {t:5.2f} s",
                "",
                self.context,
            )
        if label:
            mujoco.mjr_overlay(
                font, mujoco.mjtGridPos.mjGRID_TOPLEFT, self.viewport, label, "", self.context
            )
        mujoco.mjr_readPixels(self.pixels, None, self.viewport, self.context)
        return np.flipud(self.pixels).copy()

    def close(self) -> None:
        """Release the GL resources."""
        self.context.free()
        if self._gl is not None:
            self._gl.free()
            self._gl = None

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def prepare_robot(robot: Robot, terrain: Terrain, settings: SimulationSettings) -> PreparedRobot:
    """The evaluator's compiled model of ``robot``; `InputError` when it cannot be simulated."""
    prepared = prepare(robot, terrain, settings)
    if isinstance(prepared, str):
        raise InputError(f"the robot cannot be simulated: {prepared}")
    return prepared


def _extent(prepared: PreparedRobot) -> float:
    x0, x1, y0, y1 = prepared.info.layout.footprint_m()
    return max(x1 - x0, y1 - y0, 0.1)


def robot_renderer(
    prepared: PreparedRobot, terrain: Terrain, settings: SimulationSettings, view: View
) -> FrameRenderer:
    """A renderer of a prepared robot, aimed along the target direction and fitted to its size."""
    return FrameRenderer(
        prepared.model,
        core_body_id=prepared.info.core_body_id,
        terrain=terrain,
        view=view,
        target_angle_rad=settings.target_angle_rad,
        extent_m=_extent(prepared),
    )


def write_png(out: Path, image: np.ndarray) -> None:
    """Write an RGB image (height, width, 3) as PNG, atomically."""
    import imageio.v3 as iio

    with atomic_path(out) as tmp:
        iio.imwrite(tmp, image, extension=".png")
