"""Videos and contact sheets of a robot's run: `evomorph.sim.evaluator.run_episode` on the model
that `prepare` compiled, with frame events added to its schedule (`make_schedule(frame_hz=)`);
the physics is the evaluator's, step for step, and each frame only reads the state at its time
(frame events split the C stepping calls, which does not change the result).

* `render_video`: an H.264 mp4 (yuv420p, fixed fps), camera following the core.
* `render_contact_sheet`: a PNG grid, one row per robot, one column per moment of its run.

Units: seconds, pixels, frames per second.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from evomorph.errors import InputError
from evomorph.files import atomic_path
from evomorph.robot import Robot
from evomorph.sim.evaluator import (
    EvaluationResult,
    SimulationSettings,
    make_schedule,
    run_episode,
)
from evomorph.viz.frames import View, check_out, prepare_robot, robot_renderer, write_png
from evomorph.viz.gl import require_backend

if TYPE_CHECKING:
    from evomorph.sim.terrain import Terrain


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


def _check_fps(settings: SimulationSettings, view: View) -> None:
    if view.fps * settings.timestep_s > 1.0 + 1e-9:
        raise InputError(
            f"fps {view.fps} is higher than the physics rate ({1 / settings.timestep_s:g} Hz)"
        )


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
    path = check_out(out, (".mp4",))
    if view.width % 2 or view.height % 2:
        raise InputError(f"video size must be even for yuv420p, got {view.width}x{view.height}")
    _check_fps(settings, view)
    try:
        import imageio_ffmpeg
    except ImportError:
        raise InputError("video needs imageio-ffmpeg: pip install -e '.[render]'") from None
    started = time.perf_counter()
    backend = require_backend()  # before any work: one line saying what to install
    prepared = prepare_robot(robot, terrain, settings)
    schedule = make_schedule(settings, frame_hz=view.fps)
    times: list[float] = []
    cores: list[np.ndarray] = []
    result: list[EvaluationResult] = []

    def write(tmp: Path) -> None:
        with robot_renderer(prepared, terrain, settings, view) as renderer:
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


def _tile_row(
    robot: Robot,
    terrain: Terrain,
    settings: SimulationSettings,
    view: View,
    columns: int,
    label: str,
) -> tuple[list[np.ndarray], EvaluationResult]:
    prepared = prepare_robot(robot, terrain, settings)
    hz = (columns - 1) / settings.seconds if columns > 1 else 1.0 / (2 * settings.seconds)
    schedule = make_schedule(settings, frame_hz=hz)
    tiles: list[np.ndarray] = []
    with robot_renderer(prepared, terrain, settings, view) as renderer:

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
    path = check_out(out, (".png",))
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
    write_png(path, sheet)
    return path, results
