"""`evomorph describe` and `evomorph draw` as subprocesses, and the drawing functions."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from named_bodies import GRID_COLLISION, SPIDER

from evomorph.body.colors import PART_COLORS
from evomorph.body.tree import parse_body
from evomorph.errors import InputError
from evomorph.viz.drawing import draw_bodies, draw_body

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "evomorph.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
    )


def _write(tmp_path, name: str, content) -> str:
    path = tmp_path / name
    path.write_text(content if isinstance(content, str) else json.dumps(content))
    return str(path)


def test_describe_spider(tmp_path):
    result = _run("describe", _write(tmp_path, "spider.json", SPIDER))
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    out = json.loads(result.stdout)
    assert list(out) == [
        "branching",
        "coverage",
        "joints",
        "limbs",
        "length_of_limbs",
        "proportion",
        "size",
        "symmetry",
        "bricks",
        "hinges_horizontal",
        "hinges_vertical",
        "linear_actuators",
        "extent_x",
        "extent_y",
        "extent_z",
    ]
    # hand values (see test_descriptors.py): b = 1 / ⌊7/3⌋; 9 / 25; j = 4 / 7; l = 4 / 6;
    # e = 4 / 7; 5 / 5; m = 9; fully mirrored
    assert out["branching"] == 0.5
    assert out["coverage"] == pytest.approx(0.36)
    assert out["joints"] == pytest.approx(4 / 7)
    assert out["limbs"] == pytest.approx(2 / 3)
    assert out["length_of_limbs"] == pytest.approx(4 / 7)
    assert out["proportion"] == 1.0
    assert out["size"] == 9
    assert out["symmetry"] == 1.0
    assert (out["bricks"], out["hinges_horizontal"], out["hinges_vertical"]) == (4, 4, 0)
    assert (out["linear_actuators"], out["extent_x"], out["extent_y"], out["extent_z"]) == (
        0,
        5,
        5,
        1,
    )


def _eleven_bricks() -> dict:
    chain: dict = {"type": "brick"}
    for _ in range(9):
        chain = {"type": "brick", "children": {"front": chain}}
    return {"type": "core", "children": {"front": chain}}


BAD_INPUTS = {
    # name: (body JSON text or object, strings the message must contain)
    "unknown_type": (
        {
            "type": "core",
            "children": {"front": {"type": "hinge", "children": {"front": {"type": "wheel"}}}},
        },
        ["children.front.children.front", "'wheel'"],
    ),
    "unknown_slot": (
        {
            "type": "core",
            "children": {"front": {"type": "hinge", "children": {"left": {"type": "brick"}}}},
        },
        ["children.front.children.left", "'left'"],
    ),
    "bad_orientation": (
        {"type": "core", "children": {"right": {"type": "brick", "orientation": 45}}},
        ["children.right", "orientation must be 0 or 90", "45"],
    ),
    "orientation_on_core": (
        {"type": "core", "orientation": 90, "children": {"front": {"type": "brick"}}},
        ["the root", "core has no orientation"],
    ),
    "too_many_modules": (_eleven_bricks(), ["11 modules", "at most 10"]),
    "grid_collision": (
        GRID_COLLISION,
        ["children.front.children.right.children.right", "(1, 0, 0)"],
    ),
    "malformed_json": ('{"type": "core", "children": {', ["malformed JSON", "line 1"]),
}


@pytest.mark.parametrize("name", sorted(BAD_INPUTS))
def test_describe_rejects_bad_input(tmp_path, name):
    content, needles = BAD_INPUTS[name]
    path = _write(tmp_path, f"{name}.json", content)
    result = _run("describe", path)
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("evomorph describe: error: ")
    assert path in lines[0]  # every error names the file, grid collisions included
    for needle in needles:
        assert needle in lines[0]


def test_describe_missing_file(tmp_path):
    result = _run("describe", tmp_path / "nope.json")
    assert result.returncode == 2
    assert result.stdout == ""
    assert "nope.json" in result.stderr and "cannot read" in result.stderr


# --- drawing -------------------------------------------------------------------------------


def test_draw_writes_a_png_and_reruns_are_identical(tmp_path):
    body = _write(tmp_path, "spider.json", SPIDER)
    out = tmp_path / "spider.png"
    result = _run("draw", body, out)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "" and result.stderr == ""
    first = out.read_bytes()
    assert first.startswith(PNG_MAGIC) and len(first) > 1000
    assert _run("draw", body, out).returncode == 0
    assert out.read_bytes() == first
    # no temp files left behind
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spider.json", "spider.png"]


def test_draw_rejects_bad_body_and_bad_suffix(tmp_path):
    bad = _write(tmp_path, "bad.json", {"type": "core", "children": {"up": {"type": "brick"}}})
    result = _run("draw", bad, tmp_path / "bad.png")
    assert result.returncode == 2 and result.stdout == ""
    assert "children.up" in result.stderr
    assert not (tmp_path / "bad.png").exists()

    from evomorph.viz.drawing import draw_body_file

    good = _write(tmp_path, "spider.json", SPIDER)
    with pytest.raises(InputError, match=r"\.gif"):
        draw_body_file(good, tmp_path / "spider.gif")
    with pytest.raises(InputError, match="does not exist"):
        draw_body_file(good, tmp_path / "missing" / "spider.png")


def test_draw_pdf_is_reproducible(tmp_path):
    from evomorph.viz.drawing import draw_body_file

    good = _write(tmp_path, "spider.json", SPIDER)
    draw_body_file(good, tmp_path / "a.pdf")
    draw_body_file(good, tmp_path / "b.pdf")
    a = (tmp_path / "a.pdf").read_bytes()
    assert a.startswith(b"%PDF") and a == (tmp_path / "b.pdf").read_bytes()


def test_draw_body_one_box_of_six_faces_per_part():
    # spider: core + 4 bricks + 4 hinges of 3 boxes (frame, servo, plate) = 17 boxes → 102 faces
    # in one collection
    fig = Figure()
    ax = fig.add_subplot(projection="3d")
    draw_body(ax, parse_body(SPIDER))
    FigureCanvasAgg(fig).draw()
    (collection,) = ax.collections
    assert len(collection.get_paths()) == 17 * 6
    # equal aspect: the box aspect follows the drawn extents (x and y equal for the spider)
    aspect = ax.get_box_aspect()
    assert aspect[0] == pytest.approx(aspect[1])
    assert aspect[2] < aspect[0]


def test_colours_by_type():
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(PART_COLORS["core"])
    assert r > 0.8 and g > 0.6 and b < 0.2  # yellow
    r, g, b = to_rgb(PART_COLORS["brick"])
    assert r > 0.7 and g < 0.3 and b < 0.3  # red
    r, g, b = to_rgb(PART_COLORS["frame"])
    assert g > r and g > b  # green
    r, g, b = to_rgb(PART_COLORS["la_frame"])
    assert g > 0.6 and b > 0.6 and r < 0.3  # cyan


def test_draw_bodies_grid(tmp_path):
    bodies = [
        parse_body(SPIDER),
        parse_body({"type": "core"}),
        parse_body({"type": "core", "children": {"front": {"type": "linear_actuator"}}}),
    ]
    out = draw_bodies(bodies, ["spider", "core", "LA"], tmp_path / "best.png", ncols=2)
    data = out.read_bytes()
    assert data.startswith(PNG_MAGIC)
    with pytest.raises(ValueError, match="titles"):
        draw_bodies(bodies, ["one"], tmp_path / "x.png")
