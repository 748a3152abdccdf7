"""Terrains: the plain ground and a seeded procedural field of small hills (SPEC.md §7).

A `Terrain` is a height grid in metres: ``heights_m[i, j]`` is the height at
x = origin_x_m + j·spacing_m, y = origin_y_m + i·spacing_m, with the grid centred on
the world origin. Between vertices the surface is piecewise linear (as MuJoCo's height
field); outside the grid the ground is the plane z = 0.

The rough terrain ("random smooth hills on flat ground") is built on a 0.125 m lattice
from two Gaussian-smoothed white-noise fields, all randomness from
``np.random.default_rng(seed)``:

* g1, a smooth field (σ = ``hill_sigma_m``) whose excursions above ``hill_threshold``
  are the hills and whose excursions below −``dip_threshold`` are shallow dips; between
  them the ground is exactly flat (0);
* g2, a fine field (σ = ``bump_sigma_m``) that makes each hill lumpy, with several tops,
  as the reference Blender mesh;

h = H·tanh(a·u^p·max(1 + β·g2, 0) / H) − b·v^p with u = max(g1 − c_up, 0),
v = max(−g1 − c_dn, 0); then h fades to 0 over ``edge_m`` at the border (so that the
surrounding plane meets it without a step) and is multiplied by ``roughness``.
The parameters were tuned so that `terrain_statistics` at roughness 1.0 on 10 × 10 m
matches `REFERENCE_STATISTICS` (tests/test_terrain.py checks it). Grids finer than
0.125 m resample the same surface (linear interpolation), so a seed means the same hills
at any spacing.
"""

from __future__ import annotations

import json
import math
import os
import zipfile
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage, special

from evomorph.errors import InputError
from evomorph.files import atomic_output

#: The lattice (m) on which the hills are defined and the statistics are measured.
LATTICE_M = 0.125
#: A peak is a grid vertex that is ≥ its 8 neighbours and higher than this (m).
PEAK_MIN_HEIGHT_M = 0.02
#: A vertex is flat when |height| is below this (m).
FLAT_TOLERANCE_M = 1e-4
#: Area of the reference hills mesh (≈ 7.8 × 7.9 m), to compare peak counts (m²).
REFERENCE_AREA_M2 = 7.8 * 7.9
#: Statistics of the reference hills mesh (SPEC.md §7), in the units of `terrain_statistics`.
REFERENCE_STATISTICS: Mapping[str, float] = {
    "min_height_m": -0.074,
    "max_height_m": 0.136,
    "std_height_m": 0.027,
    "flat_fraction": 0.45,
    "peaks_per_reference_area": 140.0,
    "median_peak_height_m": 0.063,
    "autocorrelation_half_m": 0.3,
    "slope_median_deg": 1.3,
    "slope_p90_deg": 14.0,
    "slope_p99_deg": 27.0,
}
#: The first key and value of a terrain .npz file's metadata.
FILE_FORMAT = "evomorph.terrain/1"

TerrainKind = Literal["plain", "rough"]


@dataclass(frozen=True, kw_only=True)
class HillParameters:
    """Parameters of the rough-terrain generator (see the module docstring); lengths in m."""

    hill_sigma_m: float = 0.6539
    bump_sigma_m: float = 0.0501
    bump_gain: float = 1.7915
    hill_threshold: float = 0.001
    hill_gain_m: float = 0.0223
    exponent: float = 1.4708
    hill_cap_m: float = 0.1356
    dip_threshold: float = 0.7037
    dip_gain_m: float = 0.0159
    edge_m: float = 0.25


DEFAULT_HILLS = HillParameters()


@dataclass(frozen=True, kw_only=True, eq=False)
class Terrain:
    """A height grid (m) centred on the world origin; see the module docstring.

    ``heights_m``: (ny, nx) read-only float array; ``spacing_m``: grid step (m);
    ``size_m``: extent of the grid along x and y, (n − 1)·spacing (m; 0 for plain);
    ``roughness``: height scale (1.0 = reference); ``seed``: the generator seed (None: plain).
    """

    kind: TerrainKind
    heights_m: NDArray[np.float64]
    spacing_m: float
    size_m: float
    roughness: float = 0.0
    seed: int | None = None
    hills: HillParameters | None = field(default=None)

    def __post_init__(self) -> None:
        if self.kind not in ("plain", "rough"):
            raise InputError(f"terrain kind must be 'plain' or 'rough', got {self.kind!r}")
        heights = np.array(self.heights_m, dtype=np.float64)
        if heights.ndim != 2 or min(heights.shape) < 1:
            raise InputError(f"terrain heights must be a non-empty 2-D grid, got {heights.shape}")
        if not np.all(np.isfinite(heights)):
            raise InputError("terrain heights contain NaN or infinite values")
        if not (math.isfinite(self.spacing_m) and self.spacing_m > 0):
            raise InputError(f"terrain spacing must be positive, got {self.spacing_m!r} m")
        heights.setflags(write=False)
        object.__setattr__(self, "heights_m", heights)

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx) grid vertices."""
        return (int(self.heights_m.shape[0]), int(self.heights_m.shape[1]))

    @property
    def origin_x_m(self) -> float:
        """x of column 0 (m)."""
        return -(self.shape[1] - 1) * self.spacing_m / 2

    @property
    def origin_y_m(self) -> float:
        """y of row 0 (m)."""
        return -(self.shape[0] - 1) * self.spacing_m / 2

    @property
    def height_range_m(self) -> tuple[float, float]:
        """(lowest, highest) height of the grid (m), e.g. to normalise a MuJoCo hfield."""
        return (float(self.heights_m.min()), float(self.heights_m.max()))

    def max_height_m(self, x0: float, x1: float, y0: float, y1: float) -> float:
        """Highest terrain point (m) over the rectangle [x0, x1] × [y0, y1] (m); 0 outside the grid.

        Conservative by at most one cell: it is the highest vertex of every grid cell the
        rectangle touches (the surface is linear within a cell), and 0 when the rectangle
        reaches beyond the grid. Use it to place a robot clear of the ground.
        """
        if not (x0 <= x1 and y0 <= y1):
            raise ValueError(f"need x0 <= x1 and y0 <= y1, got x {x0}..{x1}, y {y0}..{y1}")
        ny, nx = self.shape
        s = self.spacing_m
        j0 = math.floor((x0 - self.origin_x_m) / s + 1e-9)
        j1 = math.ceil((x1 - self.origin_x_m) / s - 1e-9)
        i0 = math.floor((y0 - self.origin_y_m) / s + 1e-9)
        i1 = math.ceil((y1 - self.origin_y_m) / s - 1e-9)
        outside = j0 < 0 or i0 < 0 or j1 > nx - 1 or i1 > ny - 1
        j0, j1 = max(j0, 0), min(j1, nx - 1)
        i0, i1 = max(i0, 0), min(i1, ny - 1)
        best = -math.inf
        if j0 <= j1 and i0 <= i1:
            best = float(self.heights_m[i0 : i1 + 1, j0 : j1 + 1].max())
        if outside:
            best = max(best, 0.0)
        return best

    def metadata(self) -> dict[str, Any]:
        """JSON-ready description of the terrain (everything but the heights)."""
        return {
            "format": FILE_FORMAT,
            "kind": self.kind,
            "size_m": self.size_m,
            "spacing_m": self.spacing_m,
            "roughness": self.roughness,
            "seed": self.seed,
            "shape": list(self.shape),
            "origin_m": [self.origin_x_m, self.origin_y_m],
            "hills": asdict(self.hills) if self.hills is not None else None,
        }


def plain_terrain() -> Terrain:
    """The plain ground: a 1 × 1 zero grid (the simulator uses a plane)."""
    return Terrain(kind="plain", heights_m=np.zeros((1, 1)), spacing_m=LATTICE_M, size_m=0.0)


def _check_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InputError(f"{name} must be {bound}, got {value!r}")
    return v


def _smoothed_noise(rng: np.random.Generator, n: int, sigma_cells: float) -> NDArray[np.float64]:
    """An (n, n) Gaussian-smoothed white-noise field with variance ≈ 1."""
    pad = int(math.ceil(4 * sigma_cells))
    white = rng.standard_normal((n + 2 * pad, n + 2 * pad))
    smooth = ndimage.gaussian_filter(white, sigma_cells, mode="wrap")
    core = smooth[pad : pad + n, pad : pad + n] if pad else smooth
    return core * math.sqrt(4 * math.pi * sigma_cells**2)


def _hills_on_lattice(n: int, seed: int, hills: HillParameters) -> NDArray[np.float64]:
    """Reference-roughness heights (m) on an (n, n) lattice of step `LATTICE_M`."""
    rng = np.random.default_rng(seed)
    # g1 is rank-mapped onto an exact standard normal and g2 standardised, so that every
    # realisation has the same share of hills and flat ground (only their layout varies).
    g1 = _smoothed_noise(rng, n, hills.hill_sigma_m / LATTICE_M)
    ranks = np.argsort(np.argsort(g1, axis=None, kind="stable"), kind="stable")
    g1 = special.ndtri((ranks + 0.5) / ranks.size).reshape(g1.shape)
    g2 = _smoothed_noise(rng, n, hills.bump_sigma_m / LATTICE_M)
    g2 = (g2 - g2.mean()) / g2.std()
    up = np.maximum(g1 - hills.hill_threshold, 0.0) ** hills.exponent
    raw = hills.hill_gain_m * up * np.maximum(1.0 + hills.bump_gain * g2, 0.0)
    down = np.maximum(-g1 - hills.dip_threshold, 0.0) ** hills.exponent
    h = hills.hill_cap_m * np.tanh(raw / hills.hill_cap_m) - hills.dip_gain_m * down
    if hills.edge_m > 0:  # fade to the surrounding plane: smoothstep over edge_m
        idx = np.arange(n)
        dist = np.minimum(idx, n - 1 - idx) * LATTICE_M / hills.edge_m
        ramp = np.clip(dist, 0.0, 1.0)
        ramp = ramp * ramp * (3 - 2 * ramp)
        h = h * ramp[:, None] * ramp[None, :]
    return h + 0.0  # no negative zeros


def rough_terrain(
    *,
    size_m: float = 10.0,
    roughness: float = 1.0,
    seed: int,
    spacing_m: float = LATTICE_M,
    hills: HillParameters = DEFAULT_HILLS,
) -> Terrain:
    """A seeded field of small hills, ``size_m`` × ``size_m`` (m), centred on the origin.

    ``roughness`` scales every height (1.0 = the reference statistics, 0 = flat);
    ``spacing_m`` ≤ 0.125 m must divide ``size_m``. Same arguments → identical array.
    """
    size = _check_positive("size_m", size_m)
    rough = _check_positive("roughness", roughness, allow_zero=True)
    spacing = _check_positive("spacing_m", spacing_m)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    if spacing > LATTICE_M + 1e-12:
        raise InputError(f"spacing_m must be <= {LATTICE_M} m (the hills' lattice), got {spacing}")
    cells = size / spacing
    if abs(cells - round(cells)) > 1e-6 or round(cells) < 2:
        raise InputError(
            f"size_m ({size}) must be a multiple (>= 2) of spacing_m ({spacing}); "
            f"e.g. {max(2, round(cells)) * spacing:g}"
        )
    n = int(round(cells)) + 1
    extent = (n - 1) * spacing
    n_lat = int(math.ceil(extent / LATTICE_M - 1e-9)) + 1
    lattice = _hills_on_lattice(n_lat, int(seed), hills)
    if n_lat == n and abs(spacing - LATTICE_M) < 1e-12:
        heights = lattice
    else:  # resample the lattice surface (both centred on the origin) linearly
        lat_origin = -(n_lat - 1) * LATTICE_M / 2
        coords = (-extent / 2 + spacing * np.arange(n) - lat_origin) / LATTICE_M
        ii, jj = np.meshgrid(coords, coords, indexing="ij")
        heights = ndimage.map_coordinates(lattice, [ii, jj], order=1, mode="nearest")
    return Terrain(
        kind="rough",
        heights_m=rough * heights + 0.0,
        spacing_m=spacing,
        size_m=extent,
        roughness=rough,
        seed=int(seed),
        hills=hills,
    )


def _autocorrelation_half_m(heights: NDArray[np.float64], spacing_m: float) -> float | None:
    """Lag (m) where the height autocorrelation along the grid axes first drops to 0.5."""
    centred = heights - heights.mean()
    var = float(np.mean(centred * centred))
    ny, nx = heights.shape
    if var <= 0 or min(nx, ny) < 3:
        return None
    previous = 1.0
    for k in range(1, min(nx, ny) // 2 + 1):
        along_x = float(np.mean(centred[:, :-k] * centred[:, k:]))
        along_y = float(np.mean(centred[:-k] * centred[k:]))
        current = 0.5 * (along_x + along_y) / var
        if current <= 0.5:
            return spacing_m * (k - 1 + (previous - 0.5) / (previous - current))
        previous = current
    return None


def terrain_statistics(terrain: Terrain) -> dict[str, Any]:
    """Statistics of a terrain's height grid, comparable with `REFERENCE_STATISTICS`.

    Over all grid vertices: min/max/std of the height (m, population std); ``flat_fraction``:
    vertices with |h| < 0.1 mm; ``peaks``: vertices ≥ all 8 neighbours (missing neighbours
    outside the grid ignored) and higher than 2 cm, also per m² and scaled to the
    reference mesh's 7.8 × 7.9 m (``peaks_per_reference_area``); ``median_peak_height_m``;
    ``autocorrelation_half_m``: the lag where the mean-removed height autocorrelation,
    averaged over the x and y grid axes, falls to 0.5 (linear interpolation between
    lags); slopes: the angle of the gradient from central finite differences on the grid
    (one-sided at the border), median / 90th / 99th percentile in degrees.
    Undefined values (e.g. no peaks) are None.
    """
    h = terrain.heights_m
    ny, nx = h.shape
    s = terrain.spacing_m
    area = (nx - 1) * (ny - 1) * s * s
    if min(nx, ny) >= 2:
        gy, gx = np.gradient(h, s)
        slope = np.degrees(np.arctan(np.hypot(gx, gy)))
    else:
        slope = np.zeros_like(h)
    neighbourhood = ndimage.maximum_filter(h, size=3, mode="constant", cval=-np.inf)
    peak_heights = h[(h >= neighbourhood) & (h > PEAK_MIN_HEIGHT_M)]
    n_peaks = int(peak_heights.size)
    per_m2 = n_peaks / area if area > 0 else 0.0
    return {
        "kind": terrain.kind,
        "size_m": terrain.size_m,
        "spacing_m": s,
        "roughness": terrain.roughness,
        "seed": terrain.seed,
        "shape": [ny, nx],
        "min_height_m": float(h.min()),
        "max_height_m": float(h.max()),
        "std_height_m": float(h.std()),
        "flat_fraction": float(np.mean(np.abs(h) < FLAT_TOLERANCE_M)),
        "peaks": n_peaks,
        "peaks_per_m2": per_m2,
        "peaks_per_reference_area": per_m2 * REFERENCE_AREA_M2,
        "median_peak_height_m": float(np.median(peak_heights)) if n_peaks else None,
        "autocorrelation_half_m": _autocorrelation_half_m(h, s),
        "slope_median_deg": float(np.median(slope)),
        "slope_p90_deg": float(np.percentile(slope, 90)),
        "slope_p99_deg": float(np.percentile(slope, 99)),
    }


def _hillshade_png(terrain: Terrain, handle: Any) -> None:
    """Write a hill-shaded map of the terrain (heights in cm as colour) to a binary handle."""
    from matplotlib import colors
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.figure import Figure

    h_cm = terrain.heights_m * 100
    span = max(float(np.abs(h_cm).max()), 1.0)
    norm = colors.TwoSlopeNorm(vmin=-span, vcenter=0.0, vmax=span)
    cmap = "BrBG_r"
    fig = Figure(figsize=(6, 5), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    half_x = (terrain.shape[1] - 1) * terrain.spacing_m / 2
    half_y = (terrain.shape[0] - 1) * terrain.spacing_m / 2
    if min(terrain.shape) >= 2:
        light = colors.LightSource(azdeg=315, altdeg=45)
        rgb = light.shade(
            h_cm,
            cmap=_colormap(cmap),
            norm=norm,
            vert_exag=3.0,  # heights and grid step both in cm
            dx=terrain.spacing_m * 100,
            dy=terrain.spacing_m * 100,
            blend_mode="overlay",
        )
        ax.imshow(rgb, origin="lower", extent=(-half_x, half_x, -half_y, half_y))
    else:
        half_x = half_y = 5.0
        ax.imshow(_colormap(cmap)(norm(h_cm)), origin="lower", extent=(-5, 5, -5, 5))
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    title = f"{terrain.kind} terrain"
    if terrain.kind == "rough":
        title += f", roughness {terrain.roughness:g}, seed {terrain.seed}"
    ax.set_title(title)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="height (cm)")
    fig.savefig(handle, format="png")


def _colormap(name: str) -> Any:
    from matplotlib import colormaps

    return colormaps[name]


def png_path(path: str | os.PathLike[str]) -> Path:
    """The hill-shade PNG written next to a terrain file (OUT.npz → OUT.png)."""
    return Path(path).with_suffix(".png")


def save_terrain(terrain: Terrain, path: str | os.PathLike[str]) -> dict[str, Any]:
    """Write ``path`` (.npz: heights, spacing, metadata and statistics) and its PNG hill-shade.

    Both files are written atomically (temporary file, then rename). Returns the statistics.
    """
    out = Path(path)
    if out.suffix != ".npz":
        raise InputError(f"terrain output {out} must end in .npz")
    stats = terrain_statistics(terrain)
    arrays = {
        "heights_m": np.asarray(terrain.heights_m, dtype=np.float64),
        "spacing_m": np.float64(terrain.spacing_m),
        "metadata": np.array(json.dumps(terrain.metadata())),
        "statistics": np.array(json.dumps(stats)),
    }
    with atomic_output(out, make_parents=True) as handle:
        np.savez_compressed(handle, **arrays)
    with atomic_output(png_path(out), make_parents=True) as handle:
        _hillshade_png(terrain, handle)
    return stats


def load_terrain(path: str | os.PathLike[str]) -> Terrain:
    """Read a terrain written by `save_terrain`; `InputError` naming the file if it is not one."""
    src = Path(path)
    if not src.is_file():
        raise InputError(f"terrain file {src}: not found")
    try:
        with np.load(src, allow_pickle=False) as data:
            missing = {"heights_m", "spacing_m", "metadata"} - set(data.files)
            if missing:
                raise InputError(
                    f"terrain file {src}: not an evomorph terrain (missing {sorted(missing)})"
                )
            heights = np.array(data["heights_m"], dtype=np.float64)
            spacing = float(data["spacing_m"])
            meta = json.loads(str(data["metadata"]))
    except InputError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError, TypeError) as exc:
        raise InputError(f"terrain file {src}: unreadable or corrupt ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != FILE_FORMAT:
        raise InputError(f"terrain file {src}: not an evomorph terrain (format {FILE_FORMAT!r})")
    try:
        hills = HillParameters(**meta["hills"]) if meta.get("hills") else None
        return Terrain(
            kind=meta["kind"],
            heights_m=heights,
            spacing_m=spacing,
            size_m=float(meta["size_m"]),
            roughness=float(meta["roughness"]),
            seed=None if meta["seed"] is None else int(meta["seed"]),
            hills=hills,
        )
    except InputError as exc:
        raise InputError(f"terrain file {src}: {exc}") from None
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"terrain file {src}: bad metadata ({exc})") from None


def terrain_from_argument(text: str) -> Terrain:
    """The terrain named on a command line: ``plain`` or the path of a terrain .npz."""
    if text == "plain":
        return plain_terrain()
    if not Path(text).is_file():
        raise InputError(f"unknown terrain {text!r}: give 'plain' or the path of a terrain .npz")
    return load_terrain(text)
