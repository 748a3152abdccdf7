"""Pictures and videos of robots with MuJoCo's own renderer, headless (EGL or OSMesa).

The rendered robot is the simulated robot: a video runs `evaluator.run_episode` on the model
that `evaluator.prepare` compiled, with frame events added to its schedule
(`make_schedule(frame_hz=fps)`); the physics is the evaluator's, step for step, and each frame
only reads the state at its time (frame events split the C stepping calls, which does not
change the result). Decorations — the target direction, the path so far, a ground grid on
plain terrain — are drawn into the scene, not added to the model.

* `render_video`: an H.264 mp4 (yuv420p, fixed fps), camera following the core.
* `render_still`: the robot's starting pose as a PNG.
* `render_contact_sheet`: a PNG grid, one row per robot, one column per moment of its run.
* `render_terrain_still` / `render_module_set`: images for the environment and module figures.
* `view_robot`: MuJoCo's interactive viewer where a display exists.

Units: metres, seconds, degrees for camera angles, pixels.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from evomorph.body.grid import place
from evomorph.body.modules import DEFAULT_CATALOGUE, ModuleCatalogue
from evomorph.body.tree import BodyNode, parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.errors import InputError
from evomorph.files import atomic_path, read_json
from evomorph.sim.evaluator import (
    TARGET_DISTANCE_M,
    EvaluationResult,
    PreparedRobot,
    Robot,
    SimulationSettings,
    make_schedule,
    prepare,
    robot_from_dict,
    run_episode,
)
from evomorph.sim.gl import gl_available, gl_context, require_backend
from evomorph.sim.mjcf import build_model

if TYPE_CHECKING:
    from evomorph.sim.terrain import Terrain

__all__ = [
    "FrameRenderer",
    "RankedRobot",
    "RenderResult",
    "View",
    "gl_available",
    "load_ranked_robots",
    "parse_size",
    "rank",
    "render_contact_sheet",
    "render_module_set",
    "render_still",
    "render_terrain_still",
    "render_video",
    "view_robot",
]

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


@dataclass(frozen=True, kw_only=True)
class RenderResult:
    """What a render produced: the file, frame count and size, the frame times (s), the
    core's position (m) in each frame's data, the evaluator's result, wall time (s)."""

    path: Path
    frames: int
    width: int
    height: int
    fps: float
    frame_times_s: np.ndarray
    core_xyz: np.ndarray
    evaluation: EvaluationResult
    wall_s: float
    backend: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "out": str(self.path),
            "frames": self.frames,
            "size": [self.width, self.height],
            "fps": self.fps,
            "backend": self.backend,
            "wall_s": round(self.wall_s, 3),
            **self.evaluation.to_dict(),
        }


# --- inputs --------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class RankedRobot:
    """A robot read from a file, with its recorded fitness (−inf when unknown/invalid)."""

    robot: Robot
    fitness: float
    source: str
    label: str = ""


def _fitness_of(entry: dict, where: str) -> float:
    value = entry.get("fitness")
    if value is None:
        return -math.inf
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}: 'fitness' must be a number or null, got {value!r}")
    return float(value)


def _robot_of(entry: Any, where: str) -> Robot:
    if not isinstance(entry, dict) or "body" not in entry or "brain" not in entry:
        raise InputError(f"{where}: a robot needs 'body' and 'brain' keys")
    try:
        return robot_from_dict({"body": entry["body"], "brain": entry["brain"]})
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def load_ranked_robots(paths: Sequence[str | Path]) -> list[RankedRobot]:
    """Robots from robot JSON files (``{"body", "brain"}``, optional ``fitness``) or from runs'
    ``final_population.json`` (its ``best``, else its fittest individual), in input order."""
    out = []
    for path in map(Path, paths):
        data = read_json(path)
        if isinstance(data, dict) and "individuals" in data:
            entry = data.get("best")
            where = f"{path}: best"
            if entry is None:
                people = data["individuals"]
                if not isinstance(people, list) or not people:
                    raise InputError(f"{path}: 'individuals' must be a non-empty list")
                scores = [_fitness_of(p, f"{path}: individuals[{i}]") for i, p in enumerate(people)]
                index = int(np.argmax(scores))
                entry, where = people[index], f"{path}: individuals[{index}]"
        else:
            entry, where = data, str(path)
        if not isinstance(entry, dict):
            raise InputError(f"{where}: a robot must be a JSON object")
        out.append(
            RankedRobot(
                robot=_robot_of(entry, where), fitness=_fitness_of(entry, where), source=str(path)
            )
        )
    return out


def rank(robots: Sequence[RankedRobot]) -> list[RankedRobot]:
    """Fittest first; ties keep input order."""
    order = sorted(range(len(robots)), key=lambda i: (-robots[i].fitness, i))
    return [robots[i] for i in order]


# --- the renderer --------------------------------------------------------------------------


def _check_out(path: str | Path, suffixes: tuple[str, ...]) -> Path:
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


def _prepared(robot: Robot, terrain: Terrain, settings: SimulationSettings) -> PreparedRobot:
    prepared = prepare(robot, terrain, settings)
    if isinstance(prepared, str):
        raise InputError(f"the robot cannot be simulated: {prepared}")
    return prepared


def _extent(prepared: PreparedRobot) -> float:
    x0, x1, y0, y1 = prepared.info.layout.footprint_m()
    return max(x1 - x0, y1 - y0, 0.1)


def _renderer(
    prepared: PreparedRobot, terrain: Terrain, settings: SimulationSettings, view: View
) -> FrameRenderer:
    return FrameRenderer(
        prepared.model,
        core_body_id=prepared.info.core_body_id,
        terrain=terrain,
        view=view,
        target_angle_rad=settings.target_angle_rad,
        extent_m=_extent(prepared),
    )


def _check_fps(settings: SimulationSettings, view: View) -> None:
    if view.fps * settings.timestep_s > 1.0 + 1e-9:
        raise InputError(
            f"fps {view.fps} is higher than the physics rate ({1 / settings.timestep_s:g} Hz)"
        )


def _write_png(out: Path, image: np.ndarray) -> None:
    import imageio.v3 as iio

    with atomic_path(out) as tmp:
        iio.imwrite(tmp, image, extension=".png")


def render_video(
    robot: Robot,
    terrain: Terrain,
    out: str | Path,
    *,
    settings: SimulationSettings | None = None,
    view: View | None = None,
    crf: int = 23,
) -> RenderResult:
    """Simulate ``robot`` exactly as the evaluator does and write an H.264 mp4 (yuv420p) of it
    walking: one frame per 1/fps s of simulated time, t = 0 and the end included."""
    settings = settings or SimulationSettings()
    view = view or View()
    path = _check_out(out, (".mp4",))
    if view.width % 2 or view.height % 2:
        raise InputError(f"video size must be even for yuv420p, got {view.width}x{view.height}")
    _check_fps(settings, view)
    try:
        import imageio_ffmpeg
    except ImportError:
        raise InputError("video needs imageio-ffmpeg: pip install -e '.[render]'") from None
    started = time.perf_counter()
    backend = require_backend()  # before any work: one line saying what to install
    prepared = _prepared(robot, terrain, settings)
    schedule = make_schedule(settings, frame_hz=view.fps)
    times: list[float] = []
    cores: list[np.ndarray] = []
    result: list[EvaluationResult] = []

    def write(tmp: Path) -> None:
        with _renderer(prepared, terrain, settings, view) as renderer:
            writer = imageio_ffmpeg.write_frames(
                str(tmp),
                (view.width, view.height),
                fps=view.fps,
                codec="libx264",
                pix_fmt_in="rgb24",
                pix_fmt_out="yuv420p",
                quality=None,
                bitrate=None,
                macro_block_size=1,
                output_params=["-crf", str(crf), "-preset", "veryfast", "-movflags", "+faststart"],
                ffmpeg_log_level="error",
            )
            writer.send(None)

            def on_frame(model: mujoco.MjModel, data: mujoco.MjData, t: float) -> None:
                image = renderer.frame(data, t)
                times.append(t)
                cores.append(np.array(renderer.scratch.xpos[prepared.info.core_body_id]))
                writer.send(image)

            try:
                result.append(run_episode(prepared, settings, schedule=schedule, on_frame=on_frame))
            finally:
                writer.close()

    with atomic_path(path) as tmp:
        write(tmp)
    return RenderResult(
        path=path,
        frames=len(times),
        width=view.width,
        height=view.height,
        fps=view.fps,
        frame_times_s=np.array(times),
        core_xyz=np.array(cores),
        evaluation=result[0],
        wall_s=time.perf_counter() - started,
        backend=backend,
    )


def still_image(
    robot: Robot,
    terrain: Terrain,
    *,
    settings: SimulationSettings | None = None,
    view: View | None = None,
    label: str = "",
) -> np.ndarray:
    """The robot's starting pose (t = 0, before any step) as an image array."""
    settings = settings or SimulationSettings()
    view = view or View()
    prepared = _prepared(robot, terrain, settings)
    data = mujoco.MjData(prepared.model)
    mujoco.mj_forward(prepared.model, data)
    with _renderer(prepared, terrain, settings, view) as renderer:
        return renderer.frame(data, None, label=label)


def render_still(
    robot: Robot,
    terrain: Terrain,
    out: str | Path,
    *,
    settings: SimulationSettings | None = None,
    view: View | None = None,
    label: str = "",
) -> Path:
    """Write the robot's starting pose as a PNG."""
    path = _check_out(out, (".png",))
    _write_png(path, still_image(robot, terrain, settings=settings, view=view, label=label))
    return path


def _tile_row(
    robot: Robot,
    terrain: Terrain,
    settings: SimulationSettings,
    view: View,
    columns: int,
    label: str,
) -> tuple[list[np.ndarray], EvaluationResult]:
    prepared = _prepared(robot, terrain, settings)
    hz = (columns - 1) / settings.seconds if columns > 1 else 1.0 / (2 * settings.seconds)
    schedule = make_schedule(settings, frame_hz=hz)
    tiles: list[np.ndarray] = []
    with _renderer(prepared, terrain, settings, view) as renderer:

        def on_frame(model: mujoco.MjModel, data: mujoco.MjData, t: float) -> None:
            tiles.append(renderer.frame(data, t, label=label if not tiles else ""))

        result = run_episode(prepared, settings, schedule=schedule, on_frame=on_frame)
    return tiles[:columns], result


def render_contact_sheet(
    robots: Sequence[tuple[Robot, str]],
    terrain: Terrain,
    out: str | Path,
    *,
    settings: SimulationSettings | None = None,
    view: View | None = None,
    columns: int = 6,
    gap_px: int = 4,
) -> tuple[Path, list[EvaluationResult]]:
    """A PNG grid: one row per (robot, label), ``columns`` stills at equal times from the
    start to the end of its (evaluator-identical) run."""
    settings = settings or SimulationSettings()
    view = view or View(width=320, height=240)
    path = _check_out(out, (".png",))
    if not robots:
        raise InputError("no robots for the contact sheet")
    if isinstance(columns, bool) or not isinstance(columns, int) or not 1 <= columns <= 24:
        raise InputError(f"contact sheet columns must be 1 … 24, got {columns!r}")
    w, h, g = view.width, view.height, gap_px
    sheet = np.full((len(robots) * (h + g) + g, columns * (w + g) + g, 3), 255, dtype=np.uint8)
    results = []
    for r, (robot, label) in enumerate(robots):
        tiles, result = _tile_row(robot, terrain, settings, view, columns, label)
        results.append(result)
        for c, tile in enumerate(tiles):
            y, x = g + r * (h + g), g + c * (w + g)
            sheet[y : y + h, x : x + w] = tile
    _write_png(path, sheet)
    return path, results


# --- figures: terrains and modules ------------------------------------------------------------


def render_terrain_still(
    terrain: Terrain,
    out: str | Path | None = None,
    *,
    width: int = 800,
    height: int = 600,
    elevation_deg: float = -35.0,
    azimuth_deg: float = 15.0,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
) -> np.ndarray:
    """An oblique overview of ``terrain`` with a bare core at the start and the target line
    (the environment figure); written as PNG when ``out`` is given. Returns the image."""
    settings = SimulationSettings(catalogue=catalogue)
    tree = parse_body({"type": "core"})
    robot = Robot(tree, CpgWeights.random(place(tree), np.random.default_rng(0)))
    size = float(terrain.size_m) if terrain.kind != "plain" else 4.0
    view = View(
        width=width,
        height=height,
        distance_m=max(1.5, 1.1 * size),
        azimuth_deg=azimuth_deg,
        elevation_deg=elevation_deg,
        time_label=False,
    )
    image = still_image(robot, terrain, settings=settings, view=view)
    if out is not None:
        _write_png(_check_out(out, (".png",)), image)
    return image


def render_module_set(
    bodies: Sequence[BodyNode],
    *,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    width: int = 320,
    height: int = 240,
    distance_m: float = 0.35,
) -> list[np.ndarray]:
    """Close-ups of each body's starting pose on plain ground, one image per body, all with
    the same camera distance (one scale), without decorations (the module figure)."""
    from evomorph.sim.terrain import plain_terrain

    terrain = plain_terrain()
    view = View(
        width=width,
        height=height,
        distance_m=distance_m,
        azimuth_deg=-60.0,  # from in front of the core, where the modules are attached
        elevation_deg=-30.0,
        decorations=False,
        time_label=False,
        shadows=False,  # at close range the shadow map repeats the robot's shadow at its edge
    )
    images = []
    for tree in bodies:
        body = place(tree)
        model, info = build_model(body, terrain, catalogue)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        renderer = FrameRenderer(model, core_body_id=info.core_body_id, terrain=terrain, view=view)
        with renderer:
            # centre the camera on the body, not on the core
            x0, x1, y0, y1 = info.layout.footprint_m()
            renderer.camera.lookat[:] = ((x0 + x1) / 2, (y0 + y1) / 2, info.spawn_z_m)
            images.append(renderer.frame(data, None))
    return images


# --- the interactive viewer ----------------------------------------------------------------


class _ViewerClosed(Exception):
    pass


def display_problem() -> str | None:
    """Why no interactive viewer can open here (no display), or None."""
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        return "no display (DISPLAY and WAYLAND_DISPLAY are unset); use `evomorph render` instead"
    return None


def view_robot(
    robot: Robot, terrain: Terrain, *, settings: SimulationSettings | None = None
) -> EvaluationResult | None:
    """Open MuJoCo's viewer on the robot and run its episode in real time (as the evaluator
    does), then keep the window open until it is closed. `InputError` without a display."""
    settings = settings or SimulationSettings()
    problem = display_problem()
    if problem is not None:
        raise InputError(problem)
    import mujoco.viewer

    prepared = _prepared(robot, terrain, settings)
    data = mujoco.MjData(prepared.model)
    try:
        handle = mujoco.viewer.launch_passive(prepared.model, data)
    except Exception as exc:  # no usable display / GLFW, or macOS without mjpython
        raise InputError(f"cannot open the viewer: {exc}") from None
    schedule = make_schedule(settings, frame_hz=60.0)
    started = time.perf_counter()
    result = None
    with handle as viewer:

        def on_frame(model: mujoco.MjModel, d: mujoco.MjData, t: float) -> None:
            if not viewer.is_running():
                raise _ViewerClosed
            viewer.sync()
            lag = t - (time.perf_counter() - started)
            if lag > 0:
                time.sleep(lag)

        try:
            result = run_episode(
                prepared, settings, schedule=schedule, on_frame=on_frame, data=data
            )
        except _ViewerClosed:
            return None
        while viewer.is_running():
            viewer.sync()
            time.sleep(1 / 30)
    return result
