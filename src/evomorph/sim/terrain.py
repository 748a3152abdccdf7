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

What a terrain is, is one `TerrainSpec` (its kind and the procedural parameters): parsed once
from a config entry or ``evomorph terrain --spec``, held by the `Terrain` made from it, written
into the terrain file's metadata and read back, and part of a run's identity
(`Terrain.identity`).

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
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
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
FILE_FORMAT = "evomorph.terrain/2"
#: The format of terrain files written before `TerrainSpec` (refused, with how to remake them).
EARLIER_FILE_FORMATS = ("evomorph.terrain/1",)
#: The height scale of the reference mesh (the procedural field's 1.0).
REFERENCE_ROUGHNESS = 1.0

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


def _parameter(default: float, bound: limits.Bound) -> Any:
    """A rough terrain's parameter: None for plain and reference; ``default`` (the config
    schema's) where a rough spec leaves it out; held to ``bound``."""
    return field(default=None, metadata={"default": default, "bound": bound})


@dataclass(frozen=True, kw_only=True)
class TerrainSpec:
    """The one description of a terrain: a config entry, ``evomorph terrain --spec``, a
    terrain file's metadata and a run's identity all hold it (`to_dict`, `from_dict`).

    ``kind``: see the module docstring. The other fields are the procedural generator's
    parameters (module docstring; lengths in m): None for plain and reference; for rough,
    their default (the config schema's) where not given, each within its bound, the size a
    multiple (>= 2) of the spacing and the grid within `evomorph.limits`' vertices and memory;
    `InputError` naming the parameter. A new parameter is a field here (with its default and
    bound), a key of the config schema's terrain and a line of docs/method.md; the generator
    (`rough_terrain`) reads it from the spec.
    """

    kind: TerrainKind
    #: side of the square field (m)
    size_m: float | None = _parameter(
        8.0, limits.Bound(low=0, open_low=True, high=limits.MAX_TERRAIN_SIZE_M, unit="m")
    )
    #: height scale (1.0 = the reference statistics, 0 = flat)
    roughness: float | None = _parameter(1.0, limits.Bound(low=0, high=limits.MAX_ROUGHNESS))
    #: grid step (m); finer than the 0.125 m lattice resamples it
    spacing_m: float | None = _parameter(
        LATTICE_M, limits.Bound(low=limits.MIN_SPACING_M, high=limits.MAX_SPACING_M, unit="m")
    )
    #: the generator's seed
    seed: int | None = _parameter(1, limits.Bound(integer=True, low=0))
    #: radius (m) of the rough disc around the start
    disc_radius_m: float | None = _parameter(
        REFERENCE_DISC_RADIUS_M,
        limits.Bound(low=0, open_low=True, high=limits.MAX_TERRAIN_SIZE_M, unit="m"),
    )

    def __post_init__(self) -> None:
        if self.kind not in TERRAIN_KINDS:
            allowed = ", ".join(repr(k) for k in TERRAIN_KINDS)
            raise InputError(f"terrain kind must be one of {allowed}, got {self.kind!r}")
        if self.kind != "rough":
            given = [f.name for f in _PARAMETERS if getattr(self, f.name) is not None]
            if given:
                raise InputError(
                    f"kind {self.kind!r} ({_WHAT[self.kind]}) takes no {', '.join(given)}; "
                    "only 'rough' has parameters"
                )
            return
        for f in _PARAMETERS:
            value = getattr(self, f.name)
            value = f.metadata["default"] if value is None else value
            if isinstance(value, np.integer | np.floating):
                value = value.item()
            bound: limits.Bound = f.metadata["bound"]
            bound.check(value, f.name)
            object.__setattr__(self, f.name, value if bound.integer else float(value))
        _ = self.grid_side

    @staticmethod
    def bound(name: str) -> limits.Bound:
        """The allowed values of the parameter ``name``."""
        bound: limits.Bound = _FIELDS[name].metadata["bound"]
        return bound

    @classmethod
    def from_dict(cls, data: Any) -> TerrainSpec:
        """The spec that `to_dict` wrote: ``kind`` and, for rough, any of the parameters;
        `InputError` for anything else."""
        names = list(_FIELDS)
        if not isinstance(data, Mapping) or "kind" not in data:
            raise InputError(
                f"a terrain spec is an object with the key kind (one of "
                f"{', '.join(TERRAIN_KINDS)}) and, for rough, any of {', '.join(names[1:])}"
            )
        unknown = [repr(k) for k in data if k not in _FIELDS]
        if unknown:
            raise InputError(
                f"unknown terrain key {', '.join(unknown)}; allowed: {', '.join(names)}"
            )
        return cls(**data)

    def parameters(self) -> dict[str, Any]:
        """The generator's parameters by name (none for plain and reference)."""
        if self.kind != "rough":
            return {}
        return {f.name: getattr(self, f.name) for f in _PARAMETERS}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``kind`` and the parameters."""
        return {"kind": self.kind, **self.parameters()}

    def describe(self) -> str:
        """The terrain in words, e.g. "rough terrain, roughness 1, seed 3"."""
        if self.kind == "rough":
            return f"rough terrain, roughness {self.roughness:g}, seed {self.seed}"
        return f"{self.kind} terrain" + (
            " (the study's hills mesh)" if self.kind == "reference" else ""
        )

    @property
    def grid_side(self) -> int:
        """Vertices along each side of a rough spec's square grid (size / spacing + 1)."""
        size, spacing = self.size_m, self.spacing_m
        assert size is not None and spacing is not None, "only a rough spec has a grid"
        cells = size / spacing
        if abs(cells - round(cells)) > 1e-6 or round(cells) < 2:
            raise InputError(
                f"size_m ({size}) must be a multiple (>= 2) of spacing_m ({spacing}); "
                f"e.g. {max(2, round(cells)) * spacing:g}"
            )
        n = int(round(cells)) + 1
        check_grid_size(n, n, spacing)
        return n

    def build(self) -> Terrain:
        """The terrain this spec describes (a rough one generated from its seed)."""
        if self.kind == "plain":
            return plain_terrain()
        if self.kind == "reference":
            return reference_terrain()
        return rough_terrain(self)


_FIELDS = {f.name: f for f in fields(TerrainSpec)}
#: The generator's parameters, in the order of the fields.
_PARAMETERS = tuple(f for f in _FIELDS.values() if f.name != "kind")
_WHAT = {"plain": "a flat plane", "reference": "the study's hills mesh"}


@dataclass(frozen=True, kw_only=True, eq=False)
class Terrain:
    """A height grid (m) and the spec it was made from; see the module docstring.

    ``spec``: what the terrain is (`TerrainSpec`); ``heights_m``: (ny, nx) read-only float
    array; ``spacing_m``: grid step (m); ``origin_m``: (x, y) of vertex [0, 0] (m), None: the
    grid is centred on the world origin; ``hills``: the generator's parameters (rough only).
    """

    spec: TerrainSpec
    heights_m: NDArray[np.float64]
    spacing_m: float
    origin_m: tuple[float, float] | None = None
    hills: HillParameters | None = field(default=None)

    def __post_init__(self) -> None:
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
    def kind(self) -> TerrainKind:
        """The spec's kind."""
        return self.spec.kind

    @property
    def roughness(self) -> float:
        """Height scale: the spec's for rough, the reference's 1.0, 0 for plain."""
        if self.spec.roughness is not None:
            return self.spec.roughness
        return REFERENCE_ROUGHNESS if self.kind == "reference" else 0.0

    @property
    def seed(self) -> int | None:
        """The generator's seed (None: not procedural)."""
        return self.spec.seed

    @property
    def disc_radius_m(self) -> float | None:
        """Radius (m) of the rough disc around the start (None for plain)."""
        if self.spec.disc_radius_m is not None:
            return self.spec.disc_radius_m
        return REFERENCE_DISC_RADIUS_M if self.kind == "reference" else None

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

    def identity(self) -> dict[str, Any]:
        """What a run's state must match: the grid's kind, spacing, size and origin, the
        height scale, seed and disc radius, any other parameter of the spec, the shape and a
        SHA-256 of the heights."""
        described = {
            "kind": self.kind,
            "spacing_m": float(self.spacing_m),
            "size_m": float(self.size_m),
            "origin_m": [self.origin_x_m, self.origin_y_m],
            "roughness": float(self.roughness),
            "seed": self.seed,
            "disc_radius_m": self.disc_radius_m,
        }
        others = {k: v for k, v in self.spec.parameters().items() if k not in described}
        return {
            **described,
            **others,
            "shape": list(self.shape),
            "heights_sha256": self.heights_sha256(),
        }

    def metadata(self) -> dict[str, Any]:
        """JSON-ready description of the terrain (everything but the heights)."""
        return {
            "format": FILE_FORMAT,
            "spec": self.spec.to_dict(),
            "shape": list(self.shape),
            "origin_m": [self.origin_x_m, self.origin_y_m],
            "hills": asdict(self.hills) if self.hills is not None else None,
        }


def plain_terrain() -> Terrain:
    """The plain ground: a 1 × 1 zero grid (the simulator uses a plane)."""
    return Terrain(spec=TerrainSpec(kind="plain"), heights_m=np.zeros((1, 1)), spacing_m=LATTICE_M)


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
        spec=TerrainSpec(kind="reference"),
        heights_m=grid.heights_m,
        spacing_m=grid.spacing_m,
        origin_m=(grid.origin_x_m, grid.origin_y_m),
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
    spec: TerrainSpec | None = None, /, *, hills: HillParameters = DEFAULT_HILLS, **parameters: Any
) -> Terrain:
    """The seeded procedural field of a rough ``spec`` (or of the `TerrainSpec` that
    ``parameters`` give, e.g. ``rough_terrain(size_m=4.0, seed=3)``): a square centred on the
    start, rough over a disc around it (clipped by the field's border). Same spec → identical
    array.
    """
    if spec is None:
        spec = TerrainSpec(kind="rough", **parameters)
    elif parameters or spec.kind != "rough":
        raise ValueError("rough_terrain takes one rough spec, or its parameters")
    n, spacing = spec.grid_side, spec.spacing_m
    assert spacing is not None and spec.seed is not None and spec.disc_radius_m is not None
    assert spec.roughness is not None
    extent = (n - 1) * spacing
    n_lat = int(math.ceil(extent / LATTICE_M - 1e-9)) + 1
    lattice = _hills_on_lattice(n_lat, spec.seed, spec.disc_radius_m, hills)
    if n_lat == n and abs(spacing - LATTICE_M) < 1e-12:
        heights = lattice
    else:  # resample the lattice surface (both centred on the origin) linearly
        lat_origin = -(n_lat - 1) * LATTICE_M / 2
        coords = (-extent / 2 + spacing * np.arange(n) - lat_origin) / LATTICE_M
        ii, jj = np.meshgrid(coords, coords, indexing="ij")
        heights = ndimage.map_coordinates(lattice, [ii, jj], order=1, mode="nearest")
    return Terrain(
        spec=spec, heights_m=spec.roughness * heights + 0.0, spacing_m=spacing, hills=hills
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


def _check_format(meta: Any, where: str) -> None:
    """`InputError` unless ``meta`` is a terrain file's metadata of this format."""
    found = meta.get("format") if isinstance(meta, dict) else None
    if found in EARLIER_FILE_FORMATS:
        raise InputError(
            f"{where}: written by an earlier evomorph (format {found!r}, not {FILE_FORMAT!r}); "
            "write it again with evomorph terrain --spec"
        )
    if found != FILE_FORMAT:
        raise InputError(f"{where}: not an evomorph terrain (format {FILE_FORMAT!r})")


def _spec_of(meta: dict[str, Any], where: str) -> TerrainSpec:
    try:
        return TerrainSpec.from_dict(meta.get("spec"))
    except InputError as exc:
        raise InputError(f"{where}: metadata spec: {exc}") from None


def _check_grid(heights: NDArray[np.float64], spacing: float, kind: str, where: str) -> None:
    """The height grid of a ``kind`` terrain: 2-D, finite, a positive spacing; plain: the
    1 × 1 zero grid; else at least 2 × 2 within `evomorph.limits` (vertices, memory, height)."""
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
        return
    if ny < 2 or nx < 2:
        raise InputError(f"{where}: heights_m must be at least 2 × 2, got {ny} × {nx}")
    TerrainSpec.bound("spacing_m").check(spacing, f"{where}: spacing_m")
    check_grid_size(nx, ny, spacing)
    peak = float(np.max(np.abs(heights)))
    if peak > limits.MAX_TERRAIN_HEIGHT_M:
        raise InputError(
            f"{where}: heights_m reaches {peak:g} m; allowed: |height| <= "
            f"{limits.MAX_TERRAIN_HEIGHT_M:g} m"
        )


def _check_spec_matches_grid(
    spec: TerrainSpec,
    meta: dict[str, Any],
    heights: NDArray[np.float64],
    spacing: float,
    where: str,
) -> None:
    """The metadata's shape is the grid's, and a rough spec's grid (side and step) is it."""
    ny, nx = heights.shape
    if meta.get("shape") != [ny, nx]:
        raise InputError(
            f"{where}: metadata shape {meta.get('shape')!r} does not match heights_m {[ny, nx]}"
        )
    if spec.kind != "rough":
        return
    n, step = spec.grid_side, spec.spacing_m
    assert step is not None
    if (ny, nx) != (n, n) or not math.isclose(step, spacing, rel_tol=1e-12):
        raise InputError(
            f"{where}: metadata spec describes a {n} × {n} grid spaced {step!r} m, but heights_m "
            f"is {ny} × {nx} spaced {spacing!r} m"
        )


def _finite_numbers(values: Any) -> bool:
    return all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in values
    )


def _origin_of(meta: dict[str, Any], where: str) -> tuple[float, float] | None:
    origin = meta.get("origin_m")
    if origin is None:
        return None
    if not isinstance(origin, list) or len(origin) != 2 or not _finite_numbers(origin):
        raise InputError(f"{where}: metadata origin_m must be [x, y] in m, got {origin!r}")
    if any(abs(float(v)) > limits.MAX_TERRAIN_ORIGIN_M for v in origin):
        raise InputError(
            f"{where}: metadata origin_m {origin!r} m: allowed: x and y within "
            f"±{limits.MAX_TERRAIN_ORIGIN_M:g} m of the world origin, where the robots start"
        )
    return (float(origin[0]), float(origin[1]))


def _hills_of(meta: dict[str, Any], where: str) -> HillParameters | None:
    data = meta.get("hills")
    if data is None:
        return None
    names = set(HillParameters.__dataclass_fields__)
    if not isinstance(data, dict) or set(data) != names or not _finite_numbers(data.values()):
        raise InputError(
            f"{where}: metadata hills must give the numbers {', '.join(sorted(names))}"
        )
    return HillParameters(**data)


def _terrain_of_file(
    meta: Any, heights: NDArray[np.float64], spacing: float, where: str
) -> Terrain:
    """The terrain of a file's metadata and arrays, each checked against the others."""
    _check_format(meta, where)
    spec = _spec_of(meta, where)
    _check_grid(heights, spacing, spec.kind, where)
    _check_spec_matches_grid(spec, meta, heights, spacing, where)
    return Terrain(
        spec=spec,
        heights_m=heights,
        spacing_m=spacing,
        origin_m=_origin_of(meta, where),
        hills=_hills_of(meta, where),
    )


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
    the grid (its shape; a rough spec's side and step). `InputError` naming the file."""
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
    try:
        return _terrain_of_file(meta, heights, spacing, where)
    except InputError as exc:
        if str(exc).startswith(where):
            raise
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
