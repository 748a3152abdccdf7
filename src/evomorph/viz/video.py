"""Videos and contact sheets of a robot's run: `evomorph.sim.evaluator.run_episode` on the model
that `prepare` compiled, with frame events added to its schedule (`make_schedule(frame_hz=)`);
the physics is the evaluator's, step for step, and each frame only reads the state at its time
(frame events split the C stepping calls, which does not change the result).

* `render_video`: an H.264 mp4 (yuv420p, fixed fps) or an animated lossy WebP (every frame at
  the requested fps, for Markdown pages, which show images but not videos), camera following
  the core.
* `render_contact_sheet`: a PNG grid, one row per robot, one column per moment of its run.

Units: seconds, pixels, frames per second.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from evomorph import limits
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

#: Lossy quality (0–100) of an animated WebP: 30 s at 320x240 and 8 frames a second is then
#: well under 1 MB (docs/rendering.md).
WEBP_QUALITY = 40
#: libwebp's effort (0 fast … 6 small); 4 is its default.
WEBP_METHOD = 4
#: Bytes of memory per pixel of a frame held for a WebP (Pillow keeps RGB as 32-bit pixels).
WEBP_BYTES_PER_PIXEL = 4

#: Where a render sends each frame (an RGB array, (height, width, 3)).
FrameSink = Callable[[np.ndarray], None]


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


def webp_memory_bytes(frames: int, view: View) -> int:
    """Memory (bytes) the frames of an animated WebP of ``frames`` frames of ``view``'s size
    need, all held until it is encoded."""
    return frames * view.width * view.height * WEBP_BYTES_PER_PIXEL


@contextlib.contextmanager
def _mp4_sink(tmp: Path, view: View, crf: int) -> Iterator[FrameSink]:
    """Frames piped to ffmpeg (H.264, yuv420p) as they come; ffmpeg is closed either way."""
    import imageio_ffmpeg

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
    try:
        yield writer.send
    finally:
        writer.close()


@contextlib.contextmanager
def _webp_sink(tmp: Path, view: View) -> Iterator[FrameSink]:
    """Frames held, then written as one animated lossy WebP (looping) once all have come."""
    from PIL import Image

    frames: list[Image.Image] = []
    yield lambda image: frames.append(Image.fromarray(image))  # a copy: the renderer reuses
    # frame k shows from round(1000 k / fps) ms: whole milliseconds, the length kept exact
    starts = [round(1000 * k / view.fps) for k in range(len(frames) + 1)]
    frames[0].save(
        tmp,
        format="WEBP",
        save_all=True,
        append_images=frames[1:],
        duration=[b - a for a, b in zip(starts, starts[1:], strict=False)],
        loop=0,
        quality=WEBP_QUALITY,
        method=WEBP_METHOD,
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
    """Simulate ``robot`` exactly as the evaluator does and write a video of it walking: one
    frame per 1/fps s of simulated time, t = 0 and the end included; ``out`` ending in .mp4:
    H.264 (yuv420p, ``crf``), .webp: an animated lossy WebP (`WEBP_QUALITY`), its frames held
    in memory until the end (`webp_memory_bytes`, at most `evomorph.limits.MEMORY_LIMIT_BYTES`)."""
    settings = settings or SimulationSettings()
    view = view or View()
    path = check_out(out, (".mp4", ".webp"))
    webp = path.suffix.lower() == ".webp"
    if not webp and (view.width % 2 or view.height % 2):
        raise InputError(f"video size must be even for yuv420p, got {view.width}x{view.height}")
    _check_fps(settings, view)
    schedule = make_schedule(settings, frame_hz=view.fps)
    if webp:
        n_frames = sum(schedule.frame)
        limits.check_memory(
            webp_memory_bytes(n_frames, view),
            f"{path}: an animated WebP of {n_frames} frames ({settings.seconds:g} s at "
            f"{view.fps:g} frames a second, {view.width}x{view.height} px)",
            "lower the size, the fps or the seconds",
        )
    else:
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise InputError("video needs imageio-ffmpeg: pip install -e '.[render]'") from None
    started = time.perf_counter()
    backend = require_backend()  # before any work: one line saying what to install
    prepared = prepare_robot(robot, terrain, settings)
    times: list[float] = []
    cores: list[np.ndarray] = []
    result: list[EvaluationResult] = []

    def write(tmp: Path) -> None:
        sink = _webp_sink(tmp, view) if webp else _mp4_sink(tmp, view, crf)
        with robot_renderer(prepared, terrain, settings, view) as renderer, sink as send:

            def on_frame(model: mujoco.MjModel, data: mujoco.MjData, t: float) -> None:
                image = renderer.frame(data, t)
                times.append(t)
                cores.append(np.array(renderer.scratch.xpos[prepared.info.core_body_id]))
                send(image)

            result.append(run_episode(prepared, settings, schedule=schedule, on_frame=on_frame))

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
