"""The one hill-shade (`evomorph.viz.hillshade`): hand-made grids, and the terrain map that
``evomorph terrain`` writes coloured as the environments figure colours the same terrain."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.image import imread

from evomorph.cli import main
from evomorph.viz.figures import plot_environments
from evomorph.viz.hillshade import hillshade


def _dominant_colour(png: Path) -> tuple[int, ...]:
    """The most frequent colour of a PNG, white (the background) left out, as 0-255 RGB."""
    pixels = np.round(imread(png)[..., :3] * 255).astype(int).reshape(-1, 3)
    pixels = pixels[~np.all(pixels == 255, axis=1)]
    colours, counts = np.unique(pixels, axis=0, return_counts=True)
    return tuple(int(c) for c in colours[np.argmax(counts)])


def test_a_grid_without_relief_is_coloured_only() -> None:
    rgb, cmap, _ = hillshade(np.full((3, 3), 0.5), 0.0, 1.0)
    assert np.array_equal(rgb, np.broadcast_to(cmap(0.5)[:3], (3, 3, 3)))
    row, cmap, _ = hillshade(np.arange(5.0).reshape(1, 5), 0.0, 4.0)  # one row: no slope
    assert np.allclose(row[0], [cmap(v / 4)[:3] for v in range(5)])


def test_the_light_comes_from_the_north_west() -> None:
    rising_east = np.tile(np.arange(6.0), (6, 1))  # a plane facing west, towards the light
    lit, *_ = hillshade(rising_east, 0.0, 5.0)
    away, *_ = hillshade(rising_east[:, ::-1], 0.0, 5.0)  # the same heights, facing east
    assert lit.mean() > away.mean() + 0.02


def test_the_terrain_map_and_the_environments_figure_share_one_hillshade(tmp_path) -> None:
    npz = tmp_path / "plain.npz"
    assert main(["terrain", "--spec", '{"kind": "plain"}', str(npz)]) == 0
    figure = tmp_path / "environments.png"
    plot_environments([("plain", npz)], [figure], renderer="matplotlib")
    flat, *_ = hillshade(np.zeros((1, 1)), 0.0, 1.0)  # a plain terrain's colour on either
    expected = flat[0, 0] * 255
    for png in (npz.with_suffix(".png"), figure):  # within PNG rounding (1 of 255)
        assert np.abs(np.subtract(_dominant_colour(png), expected)).max() <= 1.5, png.name
