"""The hill-shade, the one way terrains are drawn as maps: heights (cm) coloured on one scale
(seaborn's ``crest_r``) and lit from the north-west. The environments figure
(`evomorph.viz.figures.plot_environments`) and the map written beside each terrain file
(`save_terrain_map`, by ``evomorph terrain``) both use it."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import seaborn as sns
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Colormap, LightSource, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from evomorph.figure_style import save_figure

if TYPE_CHECKING:
    from evomorph.sim.terrain import Terrain

#: The colour map of heights (seaborn's name).
COLORMAP = "crest_r"
#: Direction of the light: azimuth (degrees clockwise from north) and altitude (degrees).
LIGHT_AZIMUTH_DEG = 315.0
LIGHT_ALTITUDE_DEG = 45.0
#: Vertical exaggeration of the shading (heights in cm per grid step).
VERTICAL_EXAGGERATION = 0.5
#: Resolution (dots per inch) of the terrain map.
MAP_DPI = 120


def height_range_cm(grids: Sequence[np.ndarray]) -> tuple[float, float]:
    """One colour scale (cm) for several height grids (cm): it always spans 0 … 1 cm at least."""
    low = min(0.0, *(float(g.min()) for g in grids))
    high = max(1.0, *(float(g.max()) for g in grids))
    return low, high


def hillshade(
    heights_cm: np.ndarray, vmin: float, vmax: float
) -> tuple[np.ndarray, Colormap, Normalize]:
    """RGB (ny, nx, 3) of a height grid (cm) coloured on the scale ``vmin`` … ``vmax`` (cm) and
    lightly hill-shaded (a grid without relief is coloured only); with its colour map and norm,
    for a colour bar."""
    cmap = sns.color_palette(COLORMAP, as_cmap=True)
    norm = Normalize(vmin=vmin, vmax=vmax)
    if min(np.shape(heights_cm)) < 2 or np.ptp(heights_cm) == 0:
        return cmap(norm(heights_cm))[..., :3], cmap, norm
    light = LightSource(azdeg=LIGHT_AZIMUTH_DEG, altdeg=LIGHT_ALTITUDE_DEG)
    rgb = light.shade(
        heights_cm, cmap=cmap, norm=norm, blend_mode="soft", vert_exag=VERTICAL_EXAGGERATION
    )
    return rgb, cmap, norm


def png_path(path: str | os.PathLike[str]) -> Path:
    """The map written next to a terrain file (OUT.npz → OUT.png)."""
    return Path(path).with_suffix(".png")


def terrain_map(terrain: Terrain) -> Figure:
    """A map of the terrain (x east, y north, m) hill-shaded by `hillshade`, with its start
    (a triangle at the origin), its rough disc (dotted) and a colour bar of heights (cm)."""
    h_cm = np.asarray(terrain.heights_m, dtype=float) * 100
    rgb, cmap, norm = hillshade(h_cm, *height_range_cm([h_cm]))
    fig = Figure(figsize=(6, 5), dpi=MAP_DPI)
    ax = fig.add_subplot()
    if min(terrain.shape) >= 2:
        width, depth = terrain.extent_m
        x0, y0 = terrain.origin_x_m, terrain.origin_y_m
        half = terrain.spacing_m / 2  # each pixel is centred on its vertex
        extent = (x0 - half, x0 + width + half, y0 - half, y0 + depth + half)
    else:
        extent = (-5, 5, -5, 5)
    ax.imshow(rgb, origin="lower", extent=extent)
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    title = terrain.spec.describe()
    if terrain.disc_radius_m is not None:
        disc = Circle((0, 0), terrain.disc_radius_m, fill=False, linestyle=":", color="0.3")
        ax.add_patch(disc)
    ax.plot([0], [0], marker="^", color="k", markersize=5)
    ax.set_title(title)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="height (cm)")
    return fig


def save_terrain_map(terrain: Terrain, path: str | os.PathLike[str]) -> Path:
    """Write `terrain_map` as a PNG (or PDF, by suffix), atomically and byte-stable."""
    return save_figure(terrain_map(terrain), path, dpi=MAP_DPI)
