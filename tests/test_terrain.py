"""Terrains (SPEC.md §7): generator statistics vs the reference mesh, determinism, files, CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from evomorph.cli import main
from evomorph.errors import InputError
from evomorph.sim.terrain import (
    REFERENCE_STATISTICS,
    Terrain,
    load_terrain,
    plain_terrain,
    rough_terrain,
    save_terrain,
    terrain_statistics,
)

SEEDS = range(5)
#: Allowed |mean over SEEDS − reference| per statistic (10 × 10 m, roughness 1.0). The
#: autocorrelation half-lag and the lowest dip vary most between seeds (sd ≈ 0.08 m, 1.4 cm).
TOLERANCES = {
    "min_height_m": 0.025,
    "max_height_m": 0.01,
    "std_height_m": 0.004,
    "flat_fraction": 0.03,
    "peaks_per_reference_area": 20.0,
    "median_peak_height_m": 0.008,
    "autocorrelation_half_m": 0.08,
    "slope_median_deg": 0.3,
    "slope_p90_deg": 1.5,
    "slope_p99_deg": 2.0,
}


@pytest.fixture(scope="module")
def seed_statistics() -> list[dict]:
    return [terrain_statistics(rough_terrain(seed=s)) for s in SEEDS]


@pytest.mark.parametrize("key", sorted(TOLERANCES))
def test_statistics_match_the_reference_mesh(seed_statistics, key):
    mean = float(np.mean([st[key] for st in seed_statistics]))
    assert mean == pytest.approx(REFERENCE_STATISTICS[key], abs=TOLERANCES[key])


def test_every_seed_has_hills_and_flat_ground(seed_statistics):
    for st in seed_statistics:
        assert 0.40 < st["flat_fraction"] < 0.50
        assert 0.02 < st["std_height_m"] < 0.03
        assert st["peaks"] > 150  # on 10 × 10 m
        assert st["max_height_m"] < 0.15 and st["min_height_m"] > -0.10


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
    ],
)
def test_bad_arguments_raise_input_error(kwargs):
    with pytest.raises(InputError):
        rough_terrain(**{"seed": 0, **kwargs})


def test_max_height_over_rectangles():
    heights = np.zeros((5, 5))
    heights[2, 3] = 0.05  # x = 0.125, y = 0
    heights[0, 0] = -0.02  # x = y = −0.25, a dip in the corner
    t = Terrain(kind="rough", heights_m=heights, spacing_m=0.125, size_m=0.5, roughness=1.0, seed=0)
    assert t.max_height_m(0.1, 0.15, -0.01, 0.01) == pytest.approx(0.05)
    assert t.max_height_m(0.0, 0.0, 0.0, 0.0) == 0.0
    # the cell touching the dip only: highest vertex of that cell is 0
    assert t.max_height_m(-0.25, -0.2, -0.25, -0.2) == 0.0
    assert t.max_height_m(3.0, 4.0, 3.0, 4.0) == 0.0  # outside the grid
    assert t.max_height_m(-10, 10, -10, 10) == pytest.approx(0.05)
    assert plain_terrain().max_height_m(-1, 1, -1, 1) == 0.0
    with pytest.raises(ValueError):
        t.max_height_m(1.0, 0.0, 0.0, 1.0)


def test_plain_terrain():
    t = plain_terrain()
    assert t.kind == "plain" and t.shape == (1, 1) and t.seed is None
    st = terrain_statistics(t)
    assert st["max_height_m"] == 0.0 and st["median_peak_height_m"] is None


def test_save_load_round_trip(tmp_path):
    t = rough_terrain(seed=11, size_m=3.0, roughness=0.7)
    out = tmp_path / "sub" / "hills.npz"
    stats = save_terrain(t, out)
    assert out.is_file() and (tmp_path / "sub" / "hills.png").is_file()
    assert sorted(p.name for p in out.parent.iterdir()) == ["hills.npz", "hills.png"]  # no temps
    back = load_terrain(out)
    assert np.array_equal(back.heights_m, t.heights_m)
    assert (back.kind, back.spacing_m, back.size_m, back.roughness, back.seed) == (
        "rough",
        0.125,
        3.0,
        0.7,
        11,
    )
    assert back.hills == t.hills
    with np.load(out) as data:
        assert json.loads(str(data["statistics"])) == stats
    plain_out = tmp_path / "plain.npz"
    save_terrain(plain_terrain(), plain_out)
    assert load_terrain(plain_out).kind == "plain"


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
    argv = ["terrain", "--kind", "rough", "--size", "4", "--seed", "5", str(out)]
    assert main(argv) == 0
    stats = json.loads(capsys.readouterr().out.strip())
    assert stats["shape"] == [33, 33] and stats["seed"] == 5
    assert out.is_file() and out.with_suffix(".png").is_file()
    assert np.array_equal(load_terrain(out).heights_m, rough_terrain(seed=5, size_m=4).heights_m)
    assert main(["terrain", "--kind", "plain", str(tmp_path / "plain.npz")]) == 0


@pytest.mark.parametrize(
    ("option", "value"), [("--size", "-2"), ("--roughness", "-1"), ("--spacing", "-0.1")]
)
def test_cli_rejects_negative_options(tmp_path, capsys, option, value):
    argv = ["terrain", "--kind", "rough", "--seed", "1", option, value, str(tmp_path / "t.npz")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert option in err and "error" in err
    assert not (tmp_path / "t.npz").exists()


def test_cli_rough_needs_a_seed(tmp_path, capsys):
    assert main(["terrain", "--kind", "rough", str(tmp_path / "t.npz")]) == 2
    assert "--seed" in capsys.readouterr().err


def test_terrain_from_argument_takes_plain_or_a_file(tmp_path) -> None:
    from evomorph.sim.terrain import terrain_from_argument

    assert terrain_from_argument("plain").kind == "plain"
    path = tmp_path / "rough.npz"
    save_terrain(rough_terrain(seed=3, size_m=2.0), path)
    loaded = terrain_from_argument(str(path))
    assert loaded.kind == "rough" and loaded.seed == 3
    with pytest.raises(InputError, match="unknown terrain 'hills'"):
        terrain_from_argument("hills")
