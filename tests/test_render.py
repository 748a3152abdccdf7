"""Rendering (docs/rendering.md): a 1 s clip of a known robot (frame count, size, frames not
blank and changing), the rendered robot is the simulated robot, stills, contact sheets, the
CLI's input errors, and the viewer's one-line refusal without a display. Tests that draw are
skipped, with the reason, where no headless GL backend works."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from evomorph.cli import main
from evomorph.sim.evaluator import SimulationSettings, evaluate_robot
from evomorph.sim.terrain import plain_terrain, rough_terrain
from evomorph.viz import gl

DATA = Path(__file__).parent / "data"
WALKER = DATA / "render_walker.json"

needs_gl = pytest.mark.skipif(
    not gl.gl_available(), reason=f"no headless GL backend: {gl.unavailable_reason()}"
)


def _robot():
    from evomorph.viz.ranking import load_ranked_robots

    return load_ranked_robots([WALKER])[0].robot


@needs_gl
def test_one_second_clip(tmp_path: Path) -> None:
    iio = pytest.importorskip("imageio.v3", reason="the render extra (imageio) is not installed")
    pytest.importorskip("imageio_ffmpeg", reason="the render extra (imageio-ffmpeg) is missing")
    from evomorph.viz.frames import View
    from evomorph.viz.video import render_video

    out = tmp_path / "clip.mp4"
    settings = SimulationSettings(seconds=1.0)
    result = render_video(
        _robot(), plain_terrain(), out, settings=settings, view=View(width=160, height=120)
    )
    assert result.frames == 31  # t = 0, 1/30, ..., 1 s
    frames = iio.imread(out, index=None)
    assert frames.shape == (31, 120, 160, 3)
    assert all(f.std() > 5 for f in frames)  # not blank
    moved = np.abs(np.diff(frames.astype(int), axis=0)).mean(axis=(1, 2, 3))
    assert (moved > 0).sum() >= 20  # frames change over time
    assert np.abs(frames[-1].astype(int) - frames[0]).mean() > 0.5
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    reader.close()
    assert meta["codec"].startswith("h264") and meta["pix_fmt"].startswith("yuv420p")
    assert meta["fps"] == 30 and tuple(meta["size"]) == (160, 120)
    assert not list(tmp_path.glob(".*"))  # the temp file was renamed into place


@needs_gl
@pytest.mark.parametrize("terrain", ["plain", "rough"])
def test_rendered_robot_is_the_simulated_robot(tmp_path: Path, terrain: str) -> None:
    """The core position in the last frame's data is the evaluator's end position."""
    pytest.importorskip("imageio_ffmpeg", reason="the render extra (imageio-ffmpeg) is missing")
    from evomorph.viz.frames import View
    from evomorph.viz.video import render_video

    ground = plain_terrain() if terrain == "plain" else rough_terrain(size_m=4.0, seed=1)
    settings = SimulationSettings(seconds=2.0)
    robot = _robot()
    result = render_video(
        robot, ground, tmp_path / "v.mp4", settings=settings, view=View(width=64, height=48)
    )
    evaluated = evaluate_robot(robot, ground, settings)
    assert evaluated.valid and result.evaluation.valid
    assert result.frame_times_s[-1] == pytest.approx(2.0)
    np.testing.assert_array_equal(result.core_xyz[-1, :2], np.array(evaluated.end_xy))
    assert result.evaluation.fitness == evaluated.fitness
    np.testing.assert_array_equal(result.evaluation.trajectory_xy, evaluated.trajectory_xy)


@needs_gl
def test_webp_clip_is_the_mp4_episode(tmp_path: Path, capsys) -> None:
    """1 s at 5 fps: an animated WebP of 6 frames (t = 0, 0.2, ..., 1 s), 200 ms each, of the
    episode the mp4 shows and the evaluator scores."""
    from PIL import Image

    pytest.importorskip("imageio_ffmpeg", reason="the render extra (imageio-ffmpeg) is missing")
    out, mp4 = tmp_path / "clip.webp", tmp_path / "clip.mp4"
    common = [str(WALKER), "--seconds", "1", "--fps", "5", "--size", "64x48"]
    assert main(["render", *common, str(out)]) == 0
    webp_summary = json.loads(capsys.readouterr().out)
    assert main(["render", *common, str(mp4)]) == 0
    mp4_summary = json.loads(capsys.readouterr().out)
    with Image.open(out) as image:
        assert image.format == "WEBP" and image.is_animated and image.n_frames == 6
        assert image.size == (64, 48) and image.info["loop"] == 0
        durations = []
        for k in range(image.n_frames):
            image.seek(k)
            image.load()
            durations.append(image.info["duration"])
            assert np.asarray(image.convert("RGB")).std() > 5  # not blank
    assert durations == [200] * 6
    assert webp_summary["frames"] == mp4_summary["frames"] == 6
    evaluated = evaluate_robot(_robot(), plain_terrain(), SimulationSettings(seconds=1.0))
    assert webp_summary["fitness"] == mp4_summary["fitness"] == evaluated.fitness
    assert webp_summary["end"] == mp4_summary["end"] == list(evaluated.end_xy)
    assert not list(tmp_path.glob(".*"))  # the temp file was renamed into place


def test_webp_frames_held_in_memory_are_bounded(tmp_path: Path) -> None:
    """640x480 at 30 fps: 30 s is 901 frames of 640 * 480 * 4 bytes, 1.107e9 bytes, over the
    1 GiB limit (1.074e9), checked before anything is simulated; 29 s (871 frames) is not."""
    from evomorph.errors import InputError
    from evomorph.viz.frames import View
    from evomorph.viz.video import render_video, webp_memory_bytes

    view = View(width=640, height=480, fps=30)
    assert webp_memory_bytes(901, view) == 1_107_148_800
    assert webp_memory_bytes(871, view) == 1_070_284_800 < 1024**3
    out = tmp_path / "long.webp"
    with pytest.raises(InputError) as error:
        render_video(_robot(), plain_terrain(), out, settings=SimulationSettings(), view=view)
    message = str(error.value)
    assert "901 frames (30 s at 30 frames a second, 640x480 px)" in message
    assert "lower the size, the fps or the seconds" in message and "\n" not in message
    assert not out.exists()


@needs_gl
def test_still_and_contact_sheet_cli(tmp_path: Path, capsys) -> None:
    iio = pytest.importorskip("imageio.v3", reason="the render extra (imageio) is not installed")
    still = tmp_path / "still.png"
    assert main(["render", str(WALKER), "--size", "96x64", str(still)]) == 0
    image = iio.imread(still)
    assert image.shape == (64, 96, 3) and image.std() > 5
    other = tmp_path / "other.json"
    data = json.loads(WALKER.read_text())
    other.write_text(json.dumps({**data, "fitness": -1.0}))
    sheet = tmp_path / "sheet.png"
    args = ["render", str(other), str(WALKER), "--sheet", "3", "--top", "2", "--seconds", "1"]
    assert main([*args, "--size", "64x48", str(sheet)]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["robots"] == [str(WALKER), str(other)]  # fittest first
    assert iio.imread(sheet).shape == (2 * (48 + 4) + 4, 3 * (64 + 4) + 4, 3)


def test_render_input_errors(tmp_path: Path, capsys) -> None:
    cases = [
        [str(WALKER), str(tmp_path / "out.gif")],
        [str(WALKER)],
        [str(tmp_path / "missing.json"), str(tmp_path / "out.png")],
        [str(WALKER), "--size", "640by480", str(tmp_path / "out.png")],
        [str(WALKER), "--rank", "2", str(tmp_path / "out.png")],
        [str(WALKER), "--terrain", "nowhere.npz", str(tmp_path / "out.png")],
        [str(WALKER), "--fps", "0", str(tmp_path / "out.mp4")],
    ]
    for argv in cases:
        code = main(["render", *argv])
        err = capsys.readouterr().err.strip()
        if not gl.gl_available() and code == 2 and "GL" in err:
            continue  # without a backend every render stops at once, with the install hint
        assert code == 2, argv
        assert len(err.splitlines()) == 1 and err.startswith("evomorph render: error:"), err


def test_no_backend_is_one_clear_line(monkeypatch, capsys) -> None:
    gl._choose.cache_clear()
    monkeypatch.setenv("MUJOCO_GL", "osmesa-nonexistent")
    try:
        assert not gl.gl_available()
        assert main(["render", "--check-gl"]) == 2
    finally:
        gl._choose.cache_clear()
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "MUJOCO_GL" in err


def test_view_without_display_exits_2(monkeypatch, capsys) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    assert main(["view", str(WALKER)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "no display" in err


@needs_gl
def test_module_figure_uses_the_renderer_and_falls_back_to_matplotlib(tmp_path: Path) -> None:
    iio = pytest.importorskip("imageio.v3", reason="the render extra (imageio) is not installed")
    from evomorph.viz.figures import plot_modules

    rendered, drawn = tmp_path / "rendered.png", tmp_path / "drawn.png"
    plot_modules([rendered], renderer="mujoco")
    plot_modules([drawn], renderer="matplotlib")
    a, b = iio.imread(rendered), iio.imread(drawn)
    assert a.shape == b.shape  # same figure layout
    assert not np.array_equal(a, b)  # but one is MuJoCo's image, the other matplotlib's
    # The rendered panels have MuJoCo's grey ground behind the robot; matplotlib's are white.
    centre = a[a.shape[0] // 2, :, :3].astype(int)
    assert np.mean(np.all(centre > 245, axis=1)) < 0.5
    plot_modules([tmp_path / "again.png"], renderer="mujoco")
    assert (tmp_path / "again.png").read_bytes() == rendered.read_bytes()  # reruns: same bytes


def test_unknown_renderer_is_an_input_error(tmp_path: Path) -> None:
    from evomorph.errors import InputError
    from evomorph.viz.figures import plot_modules

    with pytest.raises(InputError, match="renderer must be auto, mujoco or matplotlib"):
        plot_modules([tmp_path / "x.png"], renderer="povray")


def test_frame_label_names_the_robot_and_its_recorded_fitness() -> None:
    from evomorph.cli.render import robot_label
    from evomorph.viz.ranking import RankedRobot

    def label(source: str, fitness: float) -> str:
        return robot_label(RankedRobot(robot=None, fitness=fitness, source=source))

    assert label("runs/plain_3/best.json", 1.23456) == "plain_3  f = 1.23"
    assert label("robots/snake.json", float("-inf")) == "snake"  # nothing recorded
