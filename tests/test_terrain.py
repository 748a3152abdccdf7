"""Terrains: the reference mesh and its converter, the procedural field's statistics against the
reference within 0.5, 1, 2 m, the disc and the whole field, MuJoCo's height field, files, CLI,
config."""

from __future__ import annotations

import hashlib
import json
import lzma
import os
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np
import pytest

from evomorph.body.grid import place
from evomorph.body.tree import parse_body
from evomorph.cli import main
from evomorph.config import config_schema, load_study_config, study_config_from_dict
from evomorph.errors import InputError
from evomorph.sim.collada import height_grid_from_collada
from evomorph.sim.mjcf import FLOOR_GAP_M, REFERENCE_CLEARANCE_M, build_model
from evomorph.sim.terrain import (
    FLAT_MARGIN_M,
    REFERENCE_MESH,
    REFERENCE_MESH_SHA256,
    Terrain,
    TerrainSpec,
    load_terrain,
    plain_terrain,
    reference_terrain,
    region_statistics,
    rough_terrain,
    save_terrain,
    terrain_from_argument,
    terrain_statistics,
)
from evomorph.viz import gl

#: The spec of a hand-made grid (the grid's own spacing and shape are the test's).
ROUGH = TerrainSpec(kind="rough", seed=0)

ROOT = Path(__file__).resolve().parents[1]
SEEDS = range(8)
REGIONS = ("0.5", "1", "2", "disc", "whole")


def _original_mesh() -> Path | None:
    """The mesh as copied from the reference repository, where the environment names it
    (EVOMORPH_REFERENCE_MESH) or a checkout has it beside itself (``../shared/reference``);
    the shipped copy is what counts."""
    named = os.environ.get("EVOMORPH_REFERENCE_MESH")
    candidates = [Path(named)] if named else []
    candidates.append(ROOT.parent / "shared" / "reference" / "hills_scaled.dae")
    return next((p for p in candidates if p.is_file()), None)


def _region(stats: dict, name: str) -> dict:
    return stats if name == "whole" else stats["within"][name]


# --- the converter on a hand-made mesh ---------------------------------------------------------

#: 3 × 2 vertices, unit spacing 0.5; the node maps x → 2x − 1, y → 2y, z → 10z (grid step 1 m).
#: Vertex 4 is jittered by +0.05 units in x (0.1 m). Cell (0, 0) is split along 0–4 (the main
#: diagonal), cell (0, 1) along 2–4.
HAND_VERTICES = [
    (0.0, 0.0, 0.0),
    (0.5, 0.0, 0.01),
    (1.0, 0.0, 0.0),
    (0.0, 0.5, 0.02),
    (0.55, 0.5, 0.005),
    (1.0, 0.5, -0.003),
]
HAND_TRIANGLES = [(0, 1, 4), (0, 4, 3), (1, 2, 4), (2, 5, 4)]
MATRIX = "<matrix>2 0 0 -1 0 2 0 0 0 0 10 0 0 0 0 1</matrix>"


def _dae(
    vertices=HAND_VERTICES,
    triangles=HAND_TRIANGLES,
    *,
    transform: str = MATRIX,
    up: str = "Z_UP",
    meter: str = "1",
    scene: bool = True,
) -> str:
    """A minimal COLLADA document: one mesh, placed by one node with ``transform``."""
    positions = " ".join(f"{v:g}" for vertex in vertices for v in vertex)
    # the index list interleaves a (dummy) normal index, as exporters write it
    index = " ".join(f"{i} 0" for tri in triangles for i in tri)
    nodes = (
        f'<visual_scene id="S"><node id="P">{transform}'
        '<instance_geometry url="#G"/></node></visual_scene>'
        if scene
        else '<visual_scene id="S"/>'
    )
    return (
        '<?xml version="1.0"?>'
        '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">'
        f'<asset><unit name="u" meter="{meter}"/><up_axis>{up}</up_axis></asset>'
        '<library_geometries><geometry id="G"><mesh>'
        f'<source id="pos"><float_array id="pa" count="{3 * len(vertices)}">{positions}'
        f'</float_array><technique_common><accessor source="#pa" count="{len(vertices)}" '
        'stride="3"/></technique_common></source>'
        '<source id="nor"><float_array id="na" count="3">0 0 1</float_array></source>'
        '<vertices id="V"><input semantic="POSITION" source="#pos"/></vertices>'
        f'<triangles count="{len(triangles)}"><input semantic="VERTEX" source="#V" offset="0"/>'
        f'<input semantic="NORMAL" source="#nor" offset="1"/><p>{index}</p></triangles>'
        "</mesh></geometry></library_geometries>"
        f"<library_visual_scenes>{nodes}</library_visual_scenes></COLLADA>"
    )


def test_converter_on_a_hand_made_mesh() -> None:
    grid = height_grid_from_collada(_dae())
    assert grid.spacing_m == 1.0 and (grid.origin_x_m, grid.origin_y_m) == (-1.0, 0.0)
    # heights are the vertices' z × 10, at their nominal nodes (vertex 4's jitter dropped)
    np.testing.assert_allclose(grid.heights_m, [[0.0, 0.1, 0.0], [0.2, 0.05, -0.03]], atol=1e-12)
    assert grid.jitter_max_m == pytest.approx(0.1) and grid.jittered == 1
    assert grid.cells_main_diagonal == 1
    assert not grid.heights_m.flags.writeable
    assert grid.vertices_m.shape == (6, 3) and grid.triangles.shape == (4, 3)


def test_converter_composes_nested_transforms_and_the_unit() -> None:
    nested = "<translate>-1 0 0</translate><scale>2 2 10</scale>"
    a = height_grid_from_collada(_dae(transform=nested))
    np.testing.assert_array_equal(a.heights_m, height_grid_from_collada(_dae()).heights_m)
    half = height_grid_from_collada(_dae(meter="0.5"))
    assert half.spacing_m == 0.5 and half.origin_x_m == -0.5
    np.testing.assert_allclose(half.heights_m, a.heights_m / 2, atol=1e-12)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("<COLLADA", "not an XML document"),
        ("<mesh/>", "not a COLLADA document"),
        (_dae(up="Y_UP"), "Z_UP"),
        (_dae(transform="<rotate>0 0 1 90</rotate>"), "<rotate>"),
        (_dae(scene=False), "no geometry is placed"),
        # vertex 5 moved onto vertex 4's node
        (_dae([*HAND_VERTICES[:5], (0.5, 0.5, 0.0)]), "two vertices on grid node"),
        # vertex 4 pushed 0.45 steps off its node
        (_dae([*HAND_VERTICES[:4], (0.725, 0.5, 0.0), HAND_VERTICES[5]]), "nearest grid node"),
        (_dae(triangles=[(0, 2, 5), (0, 4, 3), (1, 2, 4), (2, 5, 4)]), "one grid cell"),
        (_dae(triangles=HAND_TRIANGLES[:3]), "exactly twice"),
        (_dae(triangles=[(0, 1, 9)]), "does not exist"),
    ],
)
def test_converter_rejects_what_is_not_a_height_grid(text: str, message: str) -> None:
    with pytest.raises(InputError, match=message):
        height_grid_from_collada(text, source="hills.dae")


# --- the shipped reference mesh ----------------------------------------------------------------


def _shipped_text() -> bytes:
    return lzma.decompress(resources.files("evomorph").joinpath(REFERENCE_MESH).read_bytes())


def test_shipped_mesh_is_the_reference_repositorys_file() -> None:
    text = _shipped_text()
    assert hashlib.sha256(text).hexdigest() == REFERENCE_MESH_SHA256
    # git's blob id of the file in soudy/revolve@9a6f981d (data/NOTICE.md)
    blob = hashlib.sha1(b"blob %d\0" % len(text) + text).hexdigest()
    assert blob == "a15aa243d04c90abfa26c98e0b703d1db31d4ded"
    notice = resources.files("evomorph").joinpath("data/NOTICE.md").read_text()
    for fact in (
        "soudy/revolve",
        "9a6f981d125c8a5e57eeaaa6c7c074dc1d8b22b9",
        "Apache License 2.0",
        REFERENCE_MESH_SHA256,
    ):
        assert fact in notice
    licence = resources.files("evomorph").joinpath("data/LICENSE-Apache-2.0.txt").read_text()
    assert "Apache License" in licence and "Version 2.0, January 2004" in licence


def test_converter_on_the_shipped_mesh() -> None:
    grid = height_grid_from_collada(_shipped_text())
    assert grid.heights_m.shape == (64, 63)  # y × x
    assert grid.spacing_m == 0.125
    assert (grid.origin_x_m, grid.origin_y_m) == (-3.875, -3.875)
    assert grid.origin_x_m + 62 * 0.125 == 3.875 and grid.origin_y_m + 63 * 0.125 == 4.0
    assert float(grid.heights_m.min()) == pytest.approx(-0.0740349, abs=1e-9)
    assert float(grid.heights_m.max()) == pytest.approx(0.13567205, abs=1e-9)
    assert grid.jitter_max_m == pytest.approx(0.04527, abs=1e-5) and grid.jittered == 2119
    assert grid.cells_main_diagonal == 1174  # of 62 × 63 = 3906 cells
    h = grid.heights_m
    for edge in (h[0], h[-1], h[:, 0], h[:, -1]):  # flat at z = 0 all round
        assert np.all(edge == 0.0)
    # every vertex's z lands, unchanged, on its nominal node
    rows = np.rint((grid.vertices_m[:, 1] + 3.875) / 0.125).astype(int)
    cols = np.rint((grid.vertices_m[:, 0] + 3.875) / 0.125).astype(int)
    np.testing.assert_array_equal(h[rows, cols], grid.vertices_m[:, 2])


def test_converter_on_the_original_file_where_present() -> None:
    path = _original_mesh()
    if path is None:
        pytest.skip("the reference repository's hills_scaled.dae is not beside this checkout")
    text = path.read_bytes()
    assert hashlib.sha256(text).hexdigest() == REFERENCE_MESH_SHA256
    original = height_grid_from_collada(text)
    np.testing.assert_array_equal(original.heights_m, reference_terrain().heights_m)


def test_reference_terrain_is_the_mesh_on_its_own_grid() -> None:
    t = reference_terrain()
    assert t is reference_terrain()  # one object: its height field is built once
    assert t.kind == "reference" and t.seed is None and t.roughness == 1.0
    assert t.shape == (64, 63) and t.spacing_m == 0.125
    assert t.origin_m == (-3.875, -3.875) and t.extent_m == (7.75, 7.875)
    np.testing.assert_array_equal(t.heights_m, height_grid_from_collada(_shipped_text()).heights_m)
    assert t.height_at(0.0, 0.0) == t.heights_m[31, 31]  # the start is vertex (31, 31)
    assert t.height_at(3.9, 0.0) == 0.0 and t.height_at(0.0, 4.01) == 0.0  # beyond: flat


def test_reference_statistics_are_the_measured_ones() -> None:
    st = terrain_statistics(reference_terrain())
    assert st["flat_fraction"] == pytest.approx(0.454, abs=0.001)  # the square's corners
    assert st["std_height_m"] == pytest.approx(0.0267, abs=0.0001)
    near = st["within"]["1"]
    assert near["vertices"] == 197 and near["flat_fraction"] == pytest.approx(0.010, abs=0.001)
    assert near["std_height_m"] == pytest.approx(0.0273, abs=0.0001)
    assert near["max_height_m"] == pytest.approx(0.1227, abs=0.0001)
    assert st["within"]["disc"]["radius_m"] == 3.3
    assert st["within"]["disc"]["flat_fraction"] < 0.07


# --- statistics on hand-computed grids ---------------------------------------------------------


def test_region_statistics_on_a_hand_computed_grid() -> None:
    heights = np.zeros((5, 5))
    heights[2, 2] = 0.05  # the start: a peak
    heights[2, 3] = 0.01
    heights[0, 0] = -0.02
    t = Terrain(spec=ROUGH, heights_m=heights, spacing_m=1.0)
    near = region_statistics(t, 1.0)  # the start and its 4 neighbours
    assert near["vertices"] == 5 and near["area_m2"] == 5.0
    assert near["mean_height_m"] == pytest.approx(0.012)
    assert near["max_height_m"] == 0.05 and near["min_height_m"] == 0.0
    assert near["flat_fraction"] == pytest.approx(0.6)
    assert near["peaks"] == 1 and near["median_peak_height_m"] == 0.05
    whole = region_statistics(t)
    assert whole["vertices"] == 25 and whole["min_height_m"] == -0.02
    assert whole["flat_fraction"] == pytest.approx(22 / 25)


def test_autocorrelation_half_lag_of_a_checkerboard() -> None:
    # correlation 1 at lag 0 and -1 at lag 1: it crosses 0.5 a quarter of the way
    heights = 0.01 * (np.indices((9, 9)).sum(axis=0) % 2 * 2 - 1)
    t = Terrain(spec=ROUGH, heights_m=heights, spacing_m=0.5)
    assert region_statistics(t)["autocorrelation_half_m"] == pytest.approx(0.125)
    assert region_statistics(t, 1.5)["autocorrelation_half_m"] == pytest.approx(0.125)


def test_plain_terrain():
    t = plain_terrain()
    assert t.kind == "plain" and t.shape == (1, 1) and t.seed is None
    assert t.origin_m == (0.0, 0.0) and t.size_m == 0.0
    st = terrain_statistics(t)
    assert st["max_height_m"] == 0.0 and st["median_peak_height_m"] is None
    assert "disc" not in st["within"] and st["within"]["0.5"]["flat_fraction"] == 1.0


# --- the procedural field against the reference ------------------------------------------------


@pytest.fixture(scope="module")
def seed_statistics() -> list[dict]:
    return [terrain_statistics(rough_terrain(seed=s)) for s in SEEDS]


@pytest.fixture(scope="module")
def reference_statistics() -> dict:
    return terrain_statistics(reference_terrain())


#: Allowed |mean over SEEDS − reference| per region and statistic (8 × 8 m, roughness 1.0,
#: disc 3.3 m). The generator is fitted inside the disc; nearer the start the reference is a
#: single sample of a few dozen vertices (49 within 0.5 m, where it lies in a hollow), so the
#: bounds widen. The flat share inside the disc is not compared: the reference's flat
#: vertices there lie at its ragged edge (3.0–3.3 m), which a smooth fade does not have.
TOLERANCES = {
    "0.5": {
        "flat_fraction": 0.03,
        "mean_height_m": 0.025,
        "std_height_m": 0.012,
        "max_height_m": 0.045,
        "peaks_per_m2": 3.0,
        "autocorrelation_half_m": 0.06,
        "slope_median_deg": 2.5,
        "slope_p90_deg": 3.0,
        "slope_p99_deg": 3.0,
    },
    "1": {
        "flat_fraction": 0.03,
        "mean_height_m": 0.005,
        "std_height_m": 0.005,
        "max_height_m": 0.02,
        "peaks_per_m2": 3.0,
        "median_peak_height_m": 0.02,
        "autocorrelation_half_m": 0.05,
        "slope_median_deg": 1.0,
        "slope_p90_deg": 2.5,
        "slope_p99_deg": 3.0,
    },
    "2": {
        "flat_fraction": 0.03,
        "mean_height_m": 0.005,
        "std_height_m": 0.005,
        "min_height_m": 0.035,
        "max_height_m": 0.015,
        "peaks_per_m2": 1.5,
        "median_peak_height_m": 0.01,
        "autocorrelation_half_m": 0.05,
        "slope_median_deg": 1.0,
        "slope_p90_deg": 2.5,
        "slope_p99_deg": 2.0,
    },
    "disc": {
        "mean_height_m": 0.006,
        "std_height_m": 0.002,
        "min_height_m": 0.02,
        "max_height_m": 0.01,
        "peaks_per_m2": 0.5,
        "median_peak_height_m": 0.005,
        "autocorrelation_half_m": 0.03,
        "slope_median_deg": 0.8,
        "slope_p90_deg": 1.0,
        "slope_p99_deg": 3.0,
    },
    "whole": {
        "flat_fraction": 0.06,
        "mean_height_m": 0.005,
        "std_height_m": 0.003,
        "min_height_m": 0.02,
        "max_height_m": 0.01,
        "peaks_per_m2": 0.3,
        "median_peak_height_m": 0.005,
        "autocorrelation_half_m": 0.12,
        "slope_median_deg": 0.5,
        "slope_p90_deg": 1.0,
        "slope_p99_deg": 2.0,
    },
}


@pytest.mark.parametrize(
    ("region", "key"), [(r, k) for r in REGIONS for k in sorted(TOLERANCES[r])]
)
def test_statistics_match_the_reference(seed_statistics, reference_statistics, region, key):
    values = [_region(st, region)[key] for st in seed_statistics]
    assert all(v is not None for v in values)
    expected = _region(reference_statistics, region)[key]
    assert float(np.mean(values)) == pytest.approx(expected, abs=TOLERANCES[region][key])


def test_every_seed_is_rough_around_the_start(seed_statistics):
    """No lottery: each seed is rough where the robots walk (the old generator's seed 4 was 94 %
    flat within 0.5 m, its seed 1 35 % within 1 m)."""
    for st in seed_statistics:
        for region, min_std in (("0.5", 0.015), ("1", 0.02), ("2", 0.025)):
            near = st["within"][region]
            assert near["flat_fraction"] < 0.05
            assert near["std_height_m"] > min_std
            assert near["slope_median_deg"] > 6.0
        assert st["within"]["disc"]["std_height_m"] == pytest.approx(0.029, abs=0.0015)


def test_disc_radius_bounds_the_rough_ground():
    t = rough_terrain(seed=2, disc_radius_m=1.5)
    xx, yy = t.vertex_xy_m()
    r = np.hypot(xx, yy)
    edge = t.hills.edge_m
    assert np.all(t.heights_m[r >= 1.5 + edge / 2] == 0.0)  # flat beyond the fade
    assert np.count_nonzero(t.heights_m[r <= 1.5 - edge / 2] == 0.0) == 0  # rough inside
    assert t.disc_radius_m == 1.5 and terrain_statistics(t)["within"]["disc"]["radius_m"] == 1.5
    # a disc larger than the field: rough to the border, which fades to 0
    small = rough_terrain(seed=2, size_m=2.0)
    assert np.all(small.heights_m[0] == 0.0) and np.mean(small.heights_m[3:-3, 3:-3] != 0) == 1.0


def test_same_seed_same_array_different_seed_different_array():
    a, b = rough_terrain(seed=7), rough_terrain(seed=7)
    assert np.array_equal(a.heights_m, b.heights_m)
    assert not np.array_equal(a.heights_m, rough_terrain(seed=8).heights_m)


def test_grid_layout_centred_on_origin_with_flat_border():
    t = rough_terrain(seed=3, size_m=5.0)
    assert t.shape == (41, 41) and t.size_m == 5.0 and t.spacing_m == 0.125
    assert (t.origin_x_m, t.origin_y_m) == (-2.5, -2.5)
    h = t.heights_m
    assert not h.flags.writeable
    for edge in (h[0], h[-1], h[:, 0], h[:, -1]):  # meets the surrounding plane at z = 0
        assert np.all(edge == 0.0)
    assert rough_terrain(seed=3).shape == (65, 65)  # 8 × 8 m by default


def test_roughness_scales_heights():
    base = rough_terrain(seed=2)
    half = rough_terrain(seed=2, roughness=0.5)
    assert np.allclose(half.heights_m, 0.5 * base.heights_m, rtol=0, atol=1e-15)
    flat = rough_terrain(seed=2, roughness=0.0)
    assert np.all(flat.heights_m == 0.0)
    st = terrain_statistics(flat)
    assert st["flat_fraction"] == 1.0 and st["peaks"] == 0 and st["slope_p99_deg"] == 0.0


def test_finer_spacing_resamples_the_same_surface():
    coarse = rough_terrain(seed=4, size_m=4.0)
    fine = rough_terrain(seed=4, size_m=4.0, spacing_m=0.0625)
    assert fine.shape == (65, 65)
    assert np.array_equal(fine.heights_m[::2, ::2], coarse.heights_m)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"size_m": -1.0},
        {"size_m": 0.0},
        {"roughness": -0.5},
        {"spacing_m": 0.0},
        {"spacing_m": 0.25},
        {"size_m": 10.05},
        {"seed": -1},
        {"disc_radius_m": 0.0},
        {"disc_radius_m": -2.0},
    ],
)
def test_bad_arguments_raise_input_error(kwargs):
    with pytest.raises(InputError):
        rough_terrain(**{"seed": 0, **kwargs})


def test_max_height_over_rectangles():
    heights = np.zeros((5, 5))
    heights[2, 3] = 0.05  # x = 0.125, y = 0
    heights[0, 0] = -0.02  # x = y = −0.25, a dip in the corner
    t = Terrain(spec=ROUGH, heights_m=heights, spacing_m=0.125)
    assert t.max_height_m(0.1, 0.15, -0.01, 0.01) == pytest.approx(0.05)
    assert t.max_height_m(0.0, 0.0, 0.0, 0.0) == 0.0
    # the cell touching the dip only: highest vertex of that cell is 0
    assert t.max_height_m(-0.25, -0.2, -0.25, -0.2) == 0.0
    assert t.max_height_m(3.0, 4.0, 3.0, 4.0) == 0.0  # outside the grid
    assert t.max_height_m(-10, 10, -10, 10) == pytest.approx(0.05)
    assert plain_terrain().max_height_m(-1, 1, -1, 1) == 0.0
    with pytest.raises(ValueError):
        t.max_height_m(1.0, 0.0, 0.0, 1.0)
    # a grid off the origin: the same heights shifted by its origin
    moved = Terrain(spec=ROUGH, heights_m=heights, spacing_m=0.125, origin_m=(1.0, 2.0))
    assert moved.max_height_m(1.35, 1.4, 2.24, 2.26) == pytest.approx(0.05)
    assert moved.max_height_m(0.1, 0.15, -0.01, 0.01) == 0.0


def test_height_at_splits_cells_along_the_main_diagonal():
    heights = np.array([[1.0, 0.0], [0.0, 0.0]])  # (i, j) = (0, 0) raised
    t = Terrain(spec=ROUGH, heights_m=heights, spacing_m=1.0, origin_m=(0.0, 0.0))
    assert t.height_at(0.5, 0.5) == 0.5  # on the (0, 0)–(1, 1) diagonal
    assert t.height_at(0.75, 0.25) == pytest.approx(0.25)
    assert t.height_at(0.25, 0.75) == pytest.approx(0.25)
    anti = Terrain(spec=ROUGH, heights_m=heights[::-1], spacing_m=1.0, origin_m=(0.0, 0.0))
    assert anti.height_at(0.5, 0.5) == 0.0  # (1, 0) raised: the diagonal stays at 0
    assert t.height_at(-0.1, 0.5) == 0.0 and plain_terrain().height_at(0.3, 0.2) == 0.0


# --- MuJoCo's height field -----------------------------------------------------------------------


def _compiled(terrain: Terrain):
    body = place(parse_body({"type": "core"}))
    model, info = build_model(body, terrain)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data, info


def _ray_down(model, data, x: float, y: float, exclude: int) -> tuple[float, str]:
    geom = np.array([-1], dtype=np.int32)
    top = 1.0
    dist = mujoco.mj_ray(
        model, data, np.array([x, y, top]), np.array([0.0, 0.0, -1.0]), None, 1, exclude, geom
    )
    return top - dist, model.geom(geom[0]).name


def test_reference_height_field_reproduces_every_vertex_and_its_extent():
    t = reference_terrain()
    model, data, info = _compiled(t)
    xx, yy = t.vertex_xy_m()
    worst = 0.0
    for (i, j), h in np.ndenumerate(t.heights_m):  # all 4,032 vertices
        z, name = _ray_down(model, data, xx[i, j], yy[i, j], info.core_body_id)
        assert name == "field"
        worst = max(worst, abs(z - h))
    assert worst < 1e-6  # float32 normalisation of a 0.21 m range: ~1e-8 m
    # the mesh's extent, then flat ground at z = 0 out to FLAT_MARGIN_M, then the floor
    for x, y in (
        (3.9, 0.0),
        (-3.9, 0.3),
        (0.2, 4.03),
        (-1.0, -3.9),
        (3.875 + FLAT_MARGIN_M - 0.1, 4),
    ):
        assert _ray_down(model, data, x, y, info.core_body_id) == (
            pytest.approx(0.0, abs=1e-7),
            "field",
        )
    z, name = _ray_down(model, data, 4.0 + FLAT_MARGIN_M + 0.5, 0.0, info.core_body_id)
    assert name == "floor" and z == pytest.approx(float(t.heights_m.min()) - FLOOR_GAP_M)
    # the robot starts at the origin, clear of the mesh under it
    x0, x1, y0, y1 = info.layout.footprint_m()
    assert data.qpos[0] == 0.0 and data.qpos[1] == 0.0
    assert info.spawn_z_m + info.layout.lowest_z_m == pytest.approx(
        t.max_height_m(x0, x1, y0, y1) + REFERENCE_CLEARANCE_M
    )


@pytest.mark.parametrize("which", ["reference", "rough"])
def test_height_field_between_vertices_is_height_at(which: str):
    t = reference_terrain() if which == "reference" else rough_terrain(seed=5, size_m=4.0)
    model, data, info = _compiled(t)
    rng = np.random.default_rng(1)
    x0, y0 = t.origin_m
    width, depth = t.extent_m
    xs, ys = rng.uniform(x0, x0 + width, 300), rng.uniform(y0, y0 + depth, 300)
    for x, y in zip(xs, ys, strict=True):
        z, _ = _ray_down(model, data, float(x), float(y), info.core_body_id)
        assert z == pytest.approx(t.height_at(float(x), float(y)), abs=1e-6)


# --- files, identity, CLI, config, pictures ---------------------------------------------------


def test_save_load_round_trip(tmp_path):
    t = rough_terrain(seed=11, size_m=3.0, roughness=0.7, disc_radius_m=1.0)
    out = tmp_path / "sub" / "hills.npz"
    stats = save_terrain(t, out)
    assert sorted(p.name for p in out.parent.iterdir()) == ["hills.npz"]  # no temps
    back = load_terrain(out)
    assert np.array_equal(back.heights_m, t.heights_m)
    assert (back.kind, back.spacing_m, back.size_m, back.roughness, back.seed) == (
        "rough",
        0.125,
        3.0,
        0.7,
        11,
    )
    assert back.hills == t.hills and back.disc_radius_m == 1.0 and back.origin_m == t.origin_m
    with np.load(out) as data:
        assert json.loads(str(data["statistics"])) == stats
    plain_out = tmp_path / "plain.npz"
    save_terrain(plain_terrain(), plain_out)
    assert load_terrain(plain_out).kind == "plain"


def test_reference_round_trip_keeps_its_origin(tmp_path):
    out = tmp_path / "reference.npz"
    stats = save_terrain(reference_terrain(), out)
    assert stats["kind"] == "reference" and set(stats["within"]) == {"0.5", "1", "2", "disc"}
    back = load_terrain(out)
    assert back.kind == "reference" and back.origin_m == (-3.875, -3.875)
    assert np.array_equal(back.heights_m, reference_terrain().heights_m)
    assert back.identity() == reference_terrain().identity()


def test_terrain_identity_names_kind_origin_and_heights():
    ref = reference_terrain().identity()
    assert ref["kind"] == "reference" and ref["origin_m"] == [-3.875, -3.875]
    assert ref["heights_sha256"] == reference_terrain().heights_sha256()
    rough = rough_terrain(seed=1).identity()
    assert rough["disc_radius_m"] == 3.3 and rough["heights_sha256"] != ref["heights_sha256"]
    assert rough_terrain(seed=1, disc_radius_m=3.0).identity() != rough


def test_the_identity_of_a_run_is_unchanged_by_the_terrain_spec():
    """The identity a run's state holds: the same keys, order and values as before
    `TerrainSpec` (so that earlier states resume)."""
    rough = rough_terrain(size_m=2.0, seed=3, roughness=1.5, disc_radius_m=1.0).identity()
    assert list(rough) == [
        "kind", "spacing_m", "size_m", "origin_m", "roughness", "seed", "disc_radius_m",
        "shape", "heights_sha256",
    ]  # fmt: skip
    assert {k: rough[k] for k in list(rough)[:8]} == {
        "kind": "rough", "spacing_m": 0.125, "size_m": 2.0, "origin_m": [-1.0, -1.0],
        "roughness": 1.5, "seed": 3, "disc_radius_m": 1.0, "shape": [17, 17],
    }  # fmt: skip
    plain = plain_terrain().identity()
    assert (plain["roughness"], plain["seed"], plain["disc_radius_m"]) == (0.0, None, None)
    ref = reference_terrain().identity()
    assert (ref["roughness"], ref["seed"], ref["disc_radius_m"]) == (1.0, None, 3.3)


def test_a_spec_fills_the_schemas_defaults_and_checks_its_parameters():
    spec = TerrainSpec.from_dict({"kind": "rough", "seed": 4})
    assert spec.to_dict() == {
        "kind": "rough", "size_m": 8.0, "roughness": 1.0, "spacing_m": 0.125, "seed": 4,
        "disc_radius_m": 3.3,
    }  # fmt: skip
    assert TerrainSpec.from_dict(spec.to_dict()) == spec
    assert TerrainSpec.from_dict({"kind": "plain"}).to_dict() == {"kind": "plain"}
    with pytest.raises(InputError, match="kind 'plain' \\(a flat plane\\) takes no seed"):
        TerrainSpec(kind="plain", seed=2)
    with pytest.raises(InputError, match="unknown terrain key 'hills'; allowed: kind, size_m"):
        TerrainSpec.from_dict({"kind": "rough", "hills": 2})
    with pytest.raises(InputError, match="roughness: -1 is not allowed"):
        TerrainSpec(kind="rough", roughness=-1)
    with pytest.raises(InputError, match="seed: 1.5 is not allowed; allowed: an integer"):
        TerrainSpec(kind="rough", seed=1.5)
    with pytest.raises(InputError, match=r"size_m \(4.03\) must be a multiple"):
        TerrainSpec(kind="rough", size_m=4.03)


def test_the_specs_defaults_and_bounds_are_the_schemas():
    """Each parameter: the config schema's default and bounds are the dataclass's."""
    from dataclasses import fields

    schema = config_schema()["$defs"]["terrain"]["then"]["properties"]
    parameters = [f for f in fields(TerrainSpec) if f.name != "kind"]
    assert [f.name for f in parameters] == list(schema)
    for f in parameters:
        node, bound = schema[f.name], TerrainSpec.bound(f.name)
        assert node["default"] == f.metadata["default"], f.name
        assert node["type"] == ("integer" if bound.integer else "number"), f.name
        low = node.get("exclusiveMinimum", node.get("minimum"))
        high = node.get("exclusiveMaximum", node.get("maximum"))
        assert (low, "exclusiveMinimum" in node) == (bound.low, bound.open_low), f.name
        assert (high, "exclusiveMaximum" in node) == (bound.high, bound.open_high), f.name


def test_bad_files_raise_input_error_naming_the_file(tmp_path):
    missing = tmp_path / "missing.npz"
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes(b"not a zip file")
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, heights_m=np.zeros((2, 2)), spacing_m=0.1)
    wrong_format = tmp_path / "wrong.npz"
    np.savez(
        wrong_format,
        heights_m=np.zeros((2, 2)),
        spacing_m=0.1,
        metadata=np.array(json.dumps({"format": "other"})),
    )
    for path in (missing, corrupt, foreign, wrong_format):
        with pytest.raises(InputError, match=path.name):
            load_terrain(path)


def test_cli_writes_files_and_prints_statistics(tmp_path, capsys):
    out = tmp_path / "rough.npz"
    argv = ["terrain", "--spec", '{"kind": "rough", "size_m": 4, "seed": 5}', str(out)]
    assert main(argv) == 0
    stats = json.loads(capsys.readouterr().out.strip())
    assert stats["shape"] == [33, 33] and stats["seed"] == 5
    assert set(stats["within"]) == {"0.5", "1", "2", "disc"}
    assert out.is_file() and out.with_suffix(".png").is_file()
    assert np.array_equal(load_terrain(out).heights_m, rough_terrain(seed=5, size_m=4).heights_m)
    assert main(["terrain", "--spec", '{"kind": "plain"}', str(tmp_path / "plain.npz")]) == 0
    disc = tmp_path / "disc.npz"
    spec = '{"kind": "rough", "seed": 5, "disc_radius_m": 2}'
    assert main(["terrain", "--spec", spec, str(disc)]) == 0
    assert load_terrain(disc).disc_radius_m == 2.0


def test_cli_writes_the_reference_terrain(tmp_path, capsys):
    out = tmp_path / "reference.npz"
    assert main(["terrain", "--spec", '{"kind": "reference"}', str(out)]) == 0
    stats = json.loads(capsys.readouterr().out.strip())
    assert stats["kind"] == "reference" and stats["shape"] == [64, 63]
    assert np.array_equal(load_terrain(out).heights_m, reference_terrain().heights_m)
    bad = ["terrain", "--spec", '{"kind": "reference", "seed": 3}', str(tmp_path / "r.npz")]
    assert main(bad) == 2
    assert "--spec: kind 'reference' (the study's hills mesh) takes no seed" in (
        capsys.readouterr().err
    )
    assert not (tmp_path / "r.npz").exists()


@pytest.mark.parametrize(
    ("spec", "named"),
    [
        ('{"kind": "rough", "size_m": -2}', "--spec: size_m: -2 is not allowed"),
        ('{"kind": "rough", "roughness": -1}', "--spec: roughness: -1 is not allowed"),
        ('{"kind": "rough", "spacing_m": -0.1}', "--spec: spacing_m: -0.1 is not allowed"),
        ('{"kind": "rough", "disc_radius_m": -1}', "--spec: disc_radius_m: -1 is not allowed"),
        ('{"kind": "rough", "seed": "1"}', "--spec: seed: '1' is not allowed"),
        ('{"seed": 1}', "--spec: a terrain spec is an object with the key kind"),
        ('{"kind": "rough",', "--spec: malformed JSON"),
    ],
)
def test_cli_rejects_a_bad_spec(tmp_path, capsys, spec, named):
    argv = ["terrain", "--spec", spec, str(tmp_path / "t.npz")]
    assert main(argv) == 2
    assert named in capsys.readouterr().err
    assert not (tmp_path / "t.npz").exists()


def test_a_terrain_file_of_an_earlier_evomorph_says_how_to_remake_it(tmp_path):
    old = tmp_path / "old.npz"
    meta = {"format": "evomorph.terrain/1", "kind": "plain"}
    np.savez(old, heights_m=np.zeros((1, 1)), spacing_m=0.125, metadata=np.array(json.dumps(meta)))
    with pytest.raises(InputError, match="earlier evomorph .* evomorph terrain --spec"):
        load_terrain(old)


def test_terrain_from_argument_takes_plain_reference_or_a_file(tmp_path) -> None:
    assert terrain_from_argument("plain").kind == "plain"
    assert terrain_from_argument("reference") is reference_terrain()
    path = tmp_path / "rough.npz"
    save_terrain(rough_terrain(seed=3, size_m=2.0), path)
    loaded = terrain_from_argument(str(path))
    assert loaded.kind == "rough" and loaded.seed == 3
    with pytest.raises(InputError, match="unknown terrain 'hills'"):
        terrain_from_argument("hills")


@pytest.mark.parametrize("name", ["config.yaml", "paper.yaml"])
def test_the_configs_rough_terrain_is_the_reference(name: str) -> None:
    study = load_study_config(ROOT / "config" / name)
    assert study.terrains["rough"].kind == "reference"
    assert study.terrain_of("rough_nola") is reference_terrain()


def _config(terrain: dict) -> dict:
    return {
        "seeds": [1],
        "terrains": {"hills": terrain},
        "conditions": {"a": {"terrain": "hills"}, "b": {"terrain": "hills", "modules": ["brick"]}},
        "experiments": {"e": {"conditions": ["a", "b"]}},
    }


def test_config_terrain_kinds_and_the_disc_radius() -> None:
    rough = study_config_from_dict(_config({"kind": "rough", "seed": 4}))
    entry = rough.terrains["hills"]
    assert (entry.size_m, entry.disc_radius_m, entry.spacing_m) == (8.0, 3.3, 0.125)
    disc = study_config_from_dict(_config({"kind": "rough", "disc_radius_m": 2.0}))
    assert disc.terrain_of("a").disc_radius_m == 2.0
    ref = study_config_from_dict(_config({"kind": "reference"}))
    assert ref.terrains["hills"].seed is None and ref.terrain_of("a").kind == "reference"
    with pytest.raises(InputError, match=r"terrains.hills: unknown key \('seed' was unexpected\)"):
        study_config_from_dict(_config({"kind": "reference", "seed": 2}))
    with pytest.raises(InputError, match="terrains.hills.disc_radius_m"):
        study_config_from_dict(_config({"kind": "rough", "disc_radius_m": 0}))
    with pytest.raises(InputError, match="terrains.hills.kind"):
        study_config_from_dict(_config({"kind": "hills"}))


@pytest.mark.skipif(not gl.gl_available(), reason=f"no headless GL: {gl.unavailable_reason()}")
def test_render_terrain_still_of_the_reference(tmp_path) -> None:
    from evomorph.viz.stills import render_terrain_still

    out = tmp_path / "reference.png"
    image = render_terrain_still(reference_terrain(), out, width=320, height=240)
    assert image.shape == (240, 320, 3) and out.is_file()
    assert image.std() > 10  # not blank: lit hills, not a uniform plane
