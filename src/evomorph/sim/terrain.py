"""Terrains: the plain ground, the reference study's hills mesh, and a seeded procedural field.

A `Terrain` is a height grid in metres: ``heights_m[i, j]`` is the height at
x = origin_x_m + j·spacing_m, y = origin_y_m + i·spacing_m. Between vertices the surface is
piecewise linear, each cell split along its (i, j)–(i+1, j+1) diagonal, as MuJoCo's height
field (`Terrain.height_at`); outside the grid the ground is the plane z = 0. The robot starts
at the world origin.

* ``plain``: a flat plane (a 1 × 1 zero grid).
* ``reference``: the hills mesh of the reference study (Revolve's
  ``models/hills_scaled/meshes/hills_scaled.dae``, shipped in ``evomorph/data`` with its
  NOTICE), its vertex heights on their 0.125 m grid (`evomorph.sim.collada`): x ∈ [−3.875,
  3.875] m, y ∈ [−3.875, 4.0] m, rough over a disc of radius ≈ 3.3 m around the start and
  flat beyond. No parameters.
* ``rough``: a procedural field for sweeps, rough over a disc of radius ``disc_radius_m``
  around the start and flat beyond, with the reference's statistics inside the disc. Built on
  a 0.125 m lattice, all randomness from ``np.random.default_rng(seed)``: a smooth field
  (σ = ``hill_sigma_m``) and a fine one (σ = ``bump_sigma_m``) are mixed (share
  ``bump_share`` of the fine one) and rank-mapped onto an exact standard normal u over the
  vertices where the ground is rough, so every seed has the same distribution of heights
  there; then h = base + cap·tanh(a·u₊^p / cap) − b·u₋^q (u₊ = max(u, 0), u₋ = max(−u, 0)),
  faded to 0 over ``edge_m`` across the disc's edge (half inside, half outside) and over
  ``border_m`` at the field's border, and multiplied by ``roughness``. The parameters were
  fitted to the reference inside its disc (bench/tune_terrain.py); tests/test_terrain.py
  checks the statistics within 0.5, 1 and 2 m, the disc and the whole field.

`terrain_statistics` describes a terrain over its whole grid and within those radii of the
start. Grids finer than 0.125 m resample the procedural surface (linear interpolation), so a
seed means the same hills at any spacing.
"""

from __future__ import annotations

import functools
import hashlib
import lzma
import math
import os
import struct
import zipfile
import zlib
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage, special

from evomorph import limits
from evomorph.errors import InputError
from evomorph.files import atomic_output, dumps_json, parse_json

#: Flat ground (m) added to a rough terrain's grid on every side, in the same height field.
FLAT_MARGIN_M = 10.0

#: The lattice (m) on which the procedural hills are defined (the reference mesh's grid step).
LATTICE_M = 0.125
#: A peak is a grid vertex that is ≥ its 8 neighbours and higher than this (m).
PEAK_MIN_HEIGHT_M = 0.02
#: A vertex is flat when |height| is below this (m).
FLAT_TOLERANCE_M = 1e-4
#: Radii (m) around the start within which `terrain_statistics` also describes the ground.
STATISTICS_RADII_M = (0.5, 1.0, 2.0)
#: Radius (m) of the reference mesh's rough disc around the start (measured; the default disc
#: of the procedural field).
REFERENCE_DISC_RADIUS_M = 3.3
#: The shipped reference mesh (xz-compressed COLLADA) in the package's data folder.
REFERENCE_MESH = "data/hills_scaled.dae.xz"
#: SHA-256 of the decompressed mesh, as in the reference repository (data/NOTICE.md).
REFERENCE_MESH_SHA256 = "af8e502ce72b6387a66d8f5923cfcf04626b380594ab09a5ec4c1db52b5c54fe"
#: The first key and value of a terrain .npz file's metadata.
FILE_FORMAT = "evomorph.terrain/1"

TerrainKind = Literal["plain", "rough", "reference"]
TERRAIN_KINDS: tuple[str, ...] = get_args(TerrainKind)


@dataclass(frozen=True, kw_only=True)
class HillParameters:
    """Parameters of the procedural generator (see the module docstring); lengths in m."""

    hill_sigma_m: float = 0.1605
    bump_sigma_m: float = 0.0666
    bump_share: float = 0.415
    base_m: float = 0.0242
    up_gain_m: float = 0.0339
    up_exponent: float = 1.2987
    cap_m: float = 0.1323
    down_gain_m: float = 0.0234
    down_exponent: float = 1.0082
    edge_m: float = 0.5
    border_m: float = 0.25


DEFAULT_HILLS = HillParameters()


@dataclass(frozen=True, kw_only=True, eq=False)
class Terrain:
    """A height grid (m); see the module docstring.

    ``heights_m``: (ny, nx) read-only float array; ``spacing_m``: grid step (m);
    ``origin_m``: (x, y) of vertex [0, 0] (m), None: the grid is centred on the world origin;
    ``roughness``: height scale (1.0 = reference); ``seed``: the generator seed (None: not
    procedural); ``hills``: the generator's parameters; ``disc_radius_m``: radius (m) of the
    rough disc around the start (None for plain).
    """

    kind: TerrainKind
    heights_m: NDArray[np.float64]
    spacing_m: float
    origin_m: tuple[float, float] | None = None
    roughness: float = 0.0
    seed: int | None = None
    hills: HillParameters | None = field(default=None)
    disc_radius_m: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in TERRAIN_KINDS:
            allowed = ", ".join(repr(k) for k in TERRAIN_KINDS)
            raise InputError(f"terrain kind must be one of {allowed}, got {self.kind!r}")
        heights = np.array(self.heights_m, dtype=np.float64)
        if heights.ndim != 2 or min(heights.shape) < 1:
            raise InputError(f"terrain heights must be a non-empty 2-D grid, got {heights.shape}")
        if not np.all(np.isfinite(heights)):
            raise InputError("terrain heights contain NaN or infinite values")
        if not (math.isfinite(self.spacing_m) and self.spacing_m > 0):
            raise InputError(f"terrain spacing must be positive, got {self.spacing_m!r} m")
        heights.setflags(write=False)
        object.__setattr__(self, "heights_m", heights)
        if self.origin_m is None:
            ny, nx = heights.shape
            centred = (-(nx - 1) * self.spacing_m / 2 + 0.0, -(ny - 1) * self.spacing_m / 2 + 0.0)
            object.__setattr__(self, "origin_m", centred)
        else:
            x, y = (float(v) for v in self.origin_m)
            if not (math.isfinite(x) and math.isfinite(y)):
                raise InputError(f"terrain origin must be finite, got {self.origin_m!r} m")
            object.__setattr__(self, "origin_m", (x, y))

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx) grid vertices."""
        return (int(self.heights_m.shape[0]), int(self.heights_m.shape[1]))

    @property
    def origin_x_m(self) -> float:
        """x of column 0 (m)."""
        assert self.origin_m is not None  # __post_init__ sets it
        return self.origin_m[0]

    @property
    def origin_y_m(self) -> float:
        """y of row 0 (m)."""
        assert self.origin_m is not None  # __post_init__ sets it
        return self.origin_m[1]

    @property
    def extent_m(self) -> tuple[float, float]:
        """Extent of the grid along x and y, (n − 1)·spacing (m; 0 for plain)."""
        ny, nx = self.shape
        return ((nx - 1) * self.spacing_m, (ny - 1) * self.spacing_m)

    @property
    def size_m(self) -> float:
        """The larger side of the grid (m; 0 for plain)."""
        return max(self.extent_m)

    @property
    def height_range_m(self) -> tuple[float, float]:
        """(lowest, highest) height of the grid (m), e.g. to normalise a MuJoCo hfield."""
        return (float(self.heights_m.min()), float(self.heights_m.max()))

    def vertex_xy_m(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """x and y (m) of every vertex, two (ny, nx) arrays."""
        ny, nx = self.shape
        x = self.origin_x_m + self.spacing_m * np.arange(nx)
        y = self.origin_y_m + self.spacing_m * np.arange(ny)
        xx, yy = np.meshgrid(x, y)
        return xx, yy

    def height_at(self, x: float, y: float) -> float:
        """The surface height (m) at (x, y) (m): linear on the two triangles of each cell,
        split along the (i, j)–(i+1, j+1) diagonal as MuJoCo's height field; 0 outside."""
        return float(self.heights_at(np.array([x]), np.array([y]))[0])

    def heights_at(self, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
        """`height_at` of each point (x[k], y[k]) (m), as an array."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        ny, nx = self.shape
        if nx < 2 or ny < 2:
            return np.zeros(np.broadcast(x, y).shape)
        u = (x - self.origin_x_m) / self.spacing_m
        v = (y - self.origin_y_m) / self.spacing_m
        inside = (u >= 0.0) & (u <= nx - 1) & (v >= 0.0) & (v <= ny - 1)
        u, v = np.where(inside, u, 0.0), np.where(inside, v, 0.0)
        j = np.minimum(u.astype(np.intp), nx - 2)
        i = np.minimum(v.astype(np.intp), ny - 2)
        a, b = u - j, v - i
        h = self.heights_m
        h00, h01, h10, h11 = h[i, j], h[i, j + 1], h[i + 1, j], h[i + 1, j + 1]
        upper = h00 + a * (h01 - h00) + b * (h11 - h01)  # a >= b: (i, j), (i, j+1), (i+1, j+1)
        lower = h00 + b * (h10 - h00) + a * (h11 - h10)  # a < b: (i, j), (i+1, j), (i+1, j+1)
        return np.where(inside, np.where(a >= b, upper, lower), 0.0)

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

    def heights_sha256(self) -> str:
        """SHA-256 of the height grid (little-endian float64, row-major)."""
        heights = np.ascontiguousarray(self.heights_m, dtype="<f8")
        return hashlib.sha256(heights.tobytes()).hexdigest()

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
            "disc_radius_m": self.disc_radius_m,
            "hills": asdict(self.hills) if self.hills is not None else None,
        }


def plain_terrain() -> Terrain:
    """The plain ground: a 1 × 1 zero grid (the simulator uses a plane)."""
    return Terrain(kind="plain", heights_m=np.zeros((1, 1)), spacing_m=LATTICE_M)


@functools.cache
def reference_terrain() -> Terrain:
    """The reference study's hills mesh as a terrain: its vertex heights on its grid (one
    object per process, so the simulator builds its height field once)."""
    from evomorph.sim.collada import height_grid_from_collada

    where = resources.files("evomorph").joinpath(REFERENCE_MESH)
    try:
        text = lzma.decompress(where.read_bytes())
    except (OSError, lzma.LZMAError) as exc:
        raise InputError(f"the reference mesh {REFERENCE_MESH} cannot be read: {exc}") from None
    digest = hashlib.sha256(text).hexdigest()
    if digest != REFERENCE_MESH_SHA256:
        raise InputError(
            f"the reference mesh {REFERENCE_MESH} is not the study's (SHA-256 {digest}, "
            f"expected {REFERENCE_MESH_SHA256}); reinstall evomorph"
        )
    grid = height_grid_from_collada(text, source=REFERENCE_MESH)
    return Terrain(
        kind="reference",
        heights_m=grid.heights_m,
        spacing_m=grid.spacing_m,
        origin_m=(grid.origin_x_m, grid.origin_y_m),
        roughness=1.0,
        disc_radius_m=REFERENCE_DISC_RADIUS_M,
    )


def grid_memory_bytes(nx: int, ny: int, spacing_m: float) -> int:
    """Memory (bytes) a terrain grid of nx × ny vertices spaced ``spacing_m`` (m) needs,
    with its simulator height field (`evomorph.limits.terrain_memory_bytes`)."""
    pad = math.ceil(FLAT_MARGIN_M / spacing_m - 1e-9)
    return limits.terrain_memory_bytes(
        vertices=nx * ny, padded_vertices=(nx + 2 * pad) * (ny + 2 * pad)
    )


def check_grid_size(nx: int, ny: int, spacing_m: float) -> None:
    """`InputError` for a grid with more than `evomorph.limits.MAX_GRID_VERTICES` vertices or
    one that would need more memory than `evomorph.limits.MEMORY_LIMIT_BYTES`."""
    if nx * ny > limits.MAX_GRID_VERTICES:
        raise InputError(
            f"the grid would have {nx} × {ny} vertices, more than the limit of "
            f"{limits.MAX_GRID_VERTICES}; use a smaller size or a coarser spacing"
        )
    limits.check_memory(
        grid_memory_bytes(nx, ny, spacing_m),
        f"a terrain grid of {nx} × {ny} vertices spaced {spacing_m:g} m",
        "use a smaller size or a coarser spacing",
    )


def check_rough_parameters(
    *,
    size_m: float,
    roughness: float,
    seed: int,
    spacing_m: float,
    disc_radius_m: float,
) -> int:
    """Check the parameters of `rough_terrain` without generating it (the bounds of
    `evomorph.limits`, size a multiple of spacing, the grid's vertices and memory); the
    number of vertices along each side. `InputError` naming the parameter."""
    limits.check("terrains.*.size_m", size_m, "size_m")
    limits.check("terrains.*.roughness", roughness, "roughness")
    limits.check("terrains.*.spacing_m", spacing_m, "spacing_m")
    limits.check("terrains.*.disc_radius_m", disc_radius_m, "disc_radius_m")
    if isinstance(seed, np.integer):
        seed = int(seed)
    limits.check("terrains.*.seed", seed, "seed")
    cells = size_m / spacing_m
    if abs(cells - round(cells)) > 1e-6 or round(cells) < 2:
        raise InputError(
            f"size_m ({size_m}) must be a multiple (>= 2) of spacing_m ({spacing_m}); "
            f"e.g. {max(2, round(cells)) * spacing_m:g}"
        )
    n = int(round(cells)) + 1
    check_grid_size(n, n, float(spacing_m))
    return n


def _smoothed_noise(rng: np.random.Generator, n: int, sigma_cells: float) -> NDArray[np.float64]:
    """An (n, n) Gaussian-smoothed white-noise field with variance ≈ 1."""
    pad = int(math.ceil(4 * sigma_cells))
    white = rng.standard_normal((n + 2 * pad, n + 2 * pad))
    smooth = ndimage.gaussian_filter(white, sigma_cells, mode="wrap")
    core = smooth[pad : pad + n, pad : pad + n] if pad else smooth
    return core * math.sqrt(4 * math.pi * sigma_cells**2)


def _smoothstep(t: NDArray[np.float64]) -> NDArray[np.float64]:
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _fade(n: int, disc_radius_m: float, hills: HillParameters) -> NDArray[np.float64]:
    """(n, n) weights 0 … 1 on the lattice centred on the origin: 1 inside the disc, falling to
    0 across its edge (over ``edge_m``, centred on the radius) and at the field's border."""
    coords = (np.arange(n) - (n - 1) / 2) * LATTICE_M
    r = np.hypot(coords[None, :], coords[:, None])
    edge = max(hills.edge_m, 1e-9)
    disc = _smoothstep((disc_radius_m + edge / 2 - r) / edge)
    idx = np.arange(n)
    border = max(hills.border_m, 1e-9)
    ramp = _smoothstep(np.minimum(idx, n - 1 - idx) * LATTICE_M / border)
    return disc * ramp[:, None] * ramp[None, :]


def _hills_on_lattice(
    n: int, seed: int, disc_radius_m: float, hills: HillParameters
) -> NDArray[np.float64]:
    """Reference-roughness heights (m) on an (n, n) lattice of step `LATTICE_M`."""
    rng = np.random.default_rng(seed)
    coarse = _smoothed_noise(rng, n, hills.hill_sigma_m / LATTICE_M)
    fine = _smoothed_noise(rng, n, hills.bump_sigma_m / LATTICE_M)
    weight = _fade(n, disc_radius_m, hills)
    rough = weight > 0
    u = np.zeros((n, n))
    if rough.any():
        # Rank-mapped onto an exact standard normal where the ground is rough, so that every
        # seed has the same distribution of heights there (only their layout varies).
        mixed = (1 - hills.bump_share) * coarse[rough] + hills.bump_share * fine[rough]
        ranks = np.argsort(np.argsort(mixed, kind="stable"), kind="stable")
        u[rough] = special.ndtri((ranks + 0.5) / ranks.size)
    up = hills.up_gain_m * np.maximum(u, 0.0) ** hills.up_exponent
    down = hills.down_gain_m * np.maximum(-u, 0.0) ** hills.down_exponent
    h = hills.base_m + hills.cap_m * np.tanh(up / hills.cap_m) - down
    return h * weight + 0.0  # no negative zeros


def rough_terrain(
    *,
    size_m: float = 8.0,
    roughness: float = 1.0,
    seed: int,
    spacing_m: float = LATTICE_M,
    disc_radius_m: float = REFERENCE_DISC_RADIUS_M,
    hills: HillParameters = DEFAULT_HILLS,
) -> Terrain:
    """A seeded procedural field, ``size_m`` × ``size_m`` (m) centred on the start, rough over
    a disc of radius ``disc_radius_m`` (m) around it (clipped by the field's border).

    ``roughness`` scales every height (1.0 = the reference statistics, 0 = flat);
    ``spacing_m`` ≤ 0.125 m must divide ``size_m``; bounds: `check_rough_parameters`.
    Same arguments → identical array.
    """
    n = check_rough_parameters(
        size_m=size_m,
        roughness=roughness,
        seed=seed,
        spacing_m=spacing_m,
        disc_radius_m=disc_radius_m,
    )
    spacing, rough, radius = float(spacing_m), float(roughness), float(disc_radius_m)
    extent = (n - 1) * spacing
    n_lat = int(math.ceil(extent / LATTICE_M - 1e-9)) + 1
    lattice = _hills_on_lattice(n_lat, int(seed), radius, hills)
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
        roughness=rough,
        seed=int(seed),
        hills=hills,
        disc_radius_m=radius,
    )


def _autocorrelation_half_m(
    heights: NDArray[np.float64], inside: NDArray[np.bool_], spacing_m: float
) -> float | None:
    """Lag (m) where the height autocorrelation along the grid axes, over vertex pairs that
    are both ``inside``, first drops to 0.5 (mean and variance of the heights inside)."""
    values = heights[inside]
    if values.size < 3:
        return None
    centred = np.where(inside, heights - values.mean(), 0.0)
    var = float(np.mean(values * values) - values.mean() ** 2)
    ny, nx = heights.shape
    if var <= 1e-18 or min(nx, ny) < 3:
        return None
    previous = 1.0
    for k in range(1, min(nx, ny) // 2 + 1):
        sums, pairs = 0.0, 0
        for a, b, both in (
            (centred[:, :-k], centred[:, k:], inside[:, :-k] & inside[:, k:]),
            (centred[:-k], centred[k:], inside[:-k] & inside[k:]),
        ):
            sums += float(np.sum(a * b))
            pairs += int(np.count_nonzero(both))
        if pairs == 0:
            return None
        current = sums / pairs / var
        if current <= 0.5:
            return spacing_m * (k - 1 + (previous - 0.5) / (previous - current))
        previous = current
    return None


def region_statistics(terrain: Terrain, radius_m: float | None = None) -> dict[str, Any]:
    """Statistics of the terrain's grid vertices within ``radius_m`` (m) of the start (the
    world origin), or of all of them (None).

    ``vertices``, ``area_m2`` (vertices × spacing²); mean/min/max/std of the height (m,
    population std); ``flat_fraction``: vertices with |h| < 0.1 mm; ``peaks``: vertices ≥ all
    8 neighbours (missing neighbours outside the grid ignored) and higher than 2 cm, also per
    m²; ``median_peak_height_m``; ``autocorrelation_half_m``: the lag where the mean-removed
    height autocorrelation along the grid axes (pairs of vertices both in the region) falls to
    0.5 (linear interpolation between lags); slopes: the angle of the gradient from central
    finite differences on the whole grid (one-sided at its border), median / 90th / 99th
    percentile in degrees. Undefined values (e.g. no peaks) are None.
    """
    h = terrain.heights_m
    ny, nx = h.shape
    s = terrain.spacing_m
    if radius_m is None:
        inside = np.ones(h.shape, dtype=bool)
    else:
        xx, yy = terrain.vertex_xy_m()
        inside = np.hypot(xx, yy) <= radius_m + 1e-9
    if min(nx, ny) >= 2:
        gy, gx = np.gradient(h, s)
        slope = np.degrees(np.arctan(np.hypot(gx, gy)))
    else:
        slope = np.zeros_like(h)
    neighbourhood = ndimage.maximum_filter(h, size=3, mode="constant", cval=-np.inf)
    values = h[inside]
    area = values.size * s * s
    if values.size == 0:  # a region between vertices: the ground is the plane z = 0 there
        values, slopes = np.zeros(1), np.zeros(1)
    else:
        slopes = slope[inside]
    peak_heights = h[inside & (h >= neighbourhood) & (h > PEAK_MIN_HEIGHT_M)]
    n_peaks = int(peak_heights.size)
    return {
        "radius_m": radius_m,
        "vertices": int(np.count_nonzero(inside)),
        "area_m2": area,
        "mean_height_m": float(values.mean()),
        "min_height_m": float(values.min()),
        "max_height_m": float(values.max()),
        "std_height_m": float(values.std()),
        "flat_fraction": float(np.mean(np.abs(values) < FLAT_TOLERANCE_M)),
        "peaks": n_peaks,
        "peaks_per_m2": n_peaks / area if area > 0 else 0.0,
        "median_peak_height_m": float(np.median(peak_heights)) if n_peaks else None,
        "autocorrelation_half_m": _autocorrelation_half_m(h, inside, s),
        "slope_median_deg": float(np.median(slopes)),
        "slope_p90_deg": float(np.percentile(slopes, 90)),
        "slope_p99_deg": float(np.percentile(slopes, 99)),
    }


def terrain_statistics(terrain: Terrain) -> dict[str, Any]:
    """The terrain's parameters and `region_statistics` over the whole grid, plus ``within``:
    the same within each of `STATISTICS_RADII_M` of the start (keys "0.5", "1", "2") and
    within its rough disc ("disc", where it has one)."""
    within = {f"{r:g}": region_statistics(terrain, r) for r in STATISTICS_RADII_M}
    if terrain.disc_radius_m is not None:
        within["disc"] = region_statistics(terrain, terrain.disc_radius_m)
    return {
        "kind": terrain.kind,
        "size_m": terrain.size_m,
        "extent_m": list(terrain.extent_m),
        "spacing_m": terrain.spacing_m,
        "roughness": terrain.roughness,
        "seed": terrain.seed,
        "disc_radius_m": terrain.disc_radius_m,
        "shape": list(terrain.shape),
        "origin_m": [terrain.origin_x_m, terrain.origin_y_m],
        **region_statistics(terrain),
        "within": within,
    }


def save_terrain(terrain: Terrain, path: str | os.PathLike[str]) -> dict[str, Any]:
    """Write ``path`` (.npz: heights, spacing, metadata and statistics), atomically (temporary
    file, then rename). Returns the statistics. (``evomorph terrain`` writes the hill-shaded map
    beside it: `evomorph.viz.hillshade.save_terrain_map`.)
    """
    out = Path(path)
    if out.suffix != ".npz":
        raise InputError(f"terrain output {out} must end in .npz")
    stats = terrain_statistics(terrain)
    with atomic_output(out, make_parents=True) as handle:
        np.savez_compressed(
            handle,
            heights_m=np.asarray(terrain.heights_m, dtype=np.float64),
            spacing_m=np.float64(terrain.spacing_m),
            metadata=np.array(dumps_json(terrain.metadata())),
            statistics=np.array(dumps_json(stats)),
        )
    return stats


def _metadata_number(meta: dict[str, Any], key: str, where: str) -> float:
    value = meta.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}: metadata {key} must be a number, got {value!r}")
    return value


def _check_metadata(
    meta: Any, heights: NDArray[np.float64], spacing: float, where: str
) -> dict[str, Any]:
    """The `Terrain` keywords of a terrain file's metadata, checked against its grid."""
    if not isinstance(meta, dict) or meta.get("format") != FILE_FORMAT:
        raise InputError(f"{where}: not an evomorph terrain (format {FILE_FORMAT!r})")
    kind = meta.get("kind")
    if kind not in TERRAIN_KINDS:
        allowed = ", ".join(TERRAIN_KINDS)
        raise InputError(f"{where}: metadata kind must be one of {allowed}, got {kind!r}")
    if heights.ndim != 2:
        raise InputError(f"{where}: heights_m must be a 2-D grid, got shape {heights.shape}")
    ny, nx = heights.shape
    if not np.all(np.isfinite(heights)):
        raise InputError(f"{where}: heights_m contains NaN or infinite values")
    if not math.isfinite(spacing) or spacing <= 0:
        raise InputError(f"{where}: spacing_m must be a finite number > 0, got {spacing!r}")
    if kind == "plain":
        if heights.shape != (1, 1) or heights[0, 0] != 0:
            raise InputError(f"{where}: a plain terrain is the 1 × 1 zero grid")
    else:
        if ny < 2 or nx < 2:
            raise InputError(f"{where}: heights_m must be at least 2 × 2, got {ny} × {nx}")
        limits.check("terrains.*.spacing_m", spacing, f"{where}: spacing_m")
        check_grid_size(nx, ny, spacing)
        peak = float(np.max(np.abs(heights)))
        if peak > limits.MAX_TERRAIN_HEIGHT_M:
            raise InputError(
                f"{where}: heights_m reaches {peak:g} m; allowed: |height| <= "
                f"{limits.MAX_TERRAIN_HEIGHT_M:g} m"
            )
    if meta.get("shape") != [ny, nx]:
        raise InputError(
            f"{where}: metadata shape {meta.get('shape')!r} does not match heights_m {[ny, nx]}"
        )
    recorded = _metadata_number(meta, "spacing_m", where)
    if not math.isclose(recorded, spacing, rel_tol=1e-12):
        raise InputError(f"{where}: metadata spacing_m {recorded!r} is not spacing_m {spacing!r}")
    size = _metadata_number(meta, "size_m", where)
    expected = spacing * (max(nx, ny) - 1)
    if not math.isclose(size, expected, rel_tol=1e-9, abs_tol=1e-12):
        raise InputError(
            f"{where}: metadata size_m {size!r} does not match the grid: spacing × (n − 1) = "
            f"{expected!r} m"
        )
    origin = meta.get("origin_m")
    if origin is not None and (
        not isinstance(origin, list)
        or len(origin) != 2
        or not all(
            isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
            for v in origin
        )
    ):
        raise InputError(f"{where}: metadata origin_m must be [x, y] in m, got {origin!r}")
    roughness = _metadata_number(meta, "roughness", where)
    limits.check("terrains.*.roughness", roughness, f"{where}: metadata roughness")
    seed = meta.get("seed")
    if seed is not None:
        limits.check("terrains.*.seed", seed, f"{where}: metadata seed")
    radius = None
    if meta.get("disc_radius_m") is not None:
        radius = _metadata_number(meta, "disc_radius_m", where)
    if radius is not None:
        limits.check("terrains.*.disc_radius_m", radius, f"{where}: metadata disc_radius_m")
    hills_data = meta.get("hills")
    hills = None
    if hills_data is not None:
        fields = set(HillParameters.__dataclass_fields__)
        if (
            not isinstance(hills_data, dict)
            or set(hills_data) != fields
            or not all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                for v in hills_data.values()
            )
        ):
            raise InputError(
                f"{where}: metadata hills must give the numbers {', '.join(sorted(fields))}"
            )
        hills = HillParameters(**hills_data)
    return {
        "kind": kind,
        "origin_m": None if origin is None else (float(origin[0]), float(origin[1])),
        "roughness": float(roughness),
        "seed": seed,
        "hills": hills,
        "disc_radius_m": None if radius is None else float(radius),
    }


#: What numpy and zipfile raise on a damaged .npz.
_CORRUPT_NPZ = (
    OSError,
    ValueError,
    EOFError,
    zipfile.BadZipFile,
    zlib.error,
    struct.error,
    KeyError,
    TypeError,
    NotImplementedError,
    OverflowError,
)


def load_terrain(path: str | os.PathLike[str]) -> Terrain:
    """Read a terrain written by `save_terrain`, checked: its arrays present, a grid of at
    least 2 × 2 (plain: the 1 × 1 zero grid) within `evomorph.limits`' size and memory,
    finite heights within ±`evomorph.limits.MAX_TERRAIN_HEIGHT_M`, and metadata that match
    the grid (shape, spacing, size = spacing × (n − 1)). `InputError` naming the file."""
    src = Path(path)
    where = f"terrain file {src}"
    if not src.is_file():
        raise InputError(f"{where}: not found" if not src.exists() else f"{where}: not a file")
    try:
        with np.load(src, allow_pickle=False) as data:
            missing = {"heights_m", "spacing_m", "metadata"} - set(data.files)
            if missing:
                raise InputError(f"{where}: not an evomorph terrain (missing {sorted(missing)})")
            heights = np.array(data["heights_m"], dtype=np.float64)
            spacing_array = np.asarray(data["spacing_m"])
            if spacing_array.shape != ():
                raise InputError(f"{where}: spacing_m must be one number")
            spacing = float(spacing_array)
            meta_text = data["metadata"]
            if meta_text.shape != () or meta_text.dtype.kind != "U":
                raise InputError(f"{where}: metadata must be one JSON text")
            meta = parse_json(str(meta_text))
    except InputError as exc:
        if str(exc).startswith(where):
            raise
        raise InputError(f"{where}: {exc}") from None
    except _CORRUPT_NPZ as exc:
        raise InputError(f"{where}: unreadable or corrupt ({type(exc).__name__}: {exc})") from None
    keywords = _check_metadata(meta, heights, spacing, where)
    try:
        return Terrain(heights_m=heights, spacing_m=spacing, **keywords)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def terrain_from_argument(text: str) -> Terrain:
    """The terrain named on a command line: ``plain``, ``reference`` (the study's hills mesh)
    or the path of a terrain .npz."""
    if text == "plain":
        return plain_terrain()
    if text == "reference":
        return reference_terrain()
    if not Path(text).is_file():
        raise InputError(
            f"unknown terrain {text!r}: give 'plain', 'reference' or the path of a terrain .npz"
        )
    return load_terrain(text)
