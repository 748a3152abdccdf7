"""How far the simulated reference terrain lies from the study's mesh surface, between vertices.

    python bench/reference_surface.py [--points 200000] [--seed 0]

The mesh (the shipped ``hills_scaled.dae``, as `height_grid_from_collada` reads it) is a
surface of triangles through its vertices, some of them jittered sideways, each cell split
along the diagonal the exporter chose. The terrain kind ``reference`` keeps each vertex's
height at its nominal grid node, and MuJoCo's height field splits every cell along the same
diagonal (`Terrain.height_at`). This prints, as one JSON object, |mesh − height field| (m):

* ``at_nodes``: the mesh surface at the grid nodes against the vertex heights (the jitter);
* ``between``: at ``--points`` uniform random points over the mesh's extent, and within 1 m
  of the start (max, rms, 99th percentile);
* for comparison, ``resampled_0.0625``: a grid of half the step sampled from the mesh surface
  (what a finer height field would give).
"""

from __future__ import annotations

import argparse
import json
import lzma
from importlib import resources

import numpy as np
from matplotlib.tri import LinearTriInterpolator, Triangulation

from evomorph.sim.collada import height_grid_from_collada
from evomorph.sim.terrain import REFERENCE_MESH


def _height_field(heights, x0, y0, step, x, y):
    """Heights (m) at points (x, y) of a grid split along (i, j)–(i+1, j+1), vectorised."""
    ny, nx = heights.shape
    u, v = (x - x0) / step, (y - y0) / step
    j = np.clip(np.floor(u).astype(int), 0, nx - 2)
    i = np.clip(np.floor(v).astype(int), 0, ny - 2)
    a, b = u - j, v - i
    h00, h01 = heights[i, j], heights[i, j + 1]
    h10, h11 = heights[i + 1, j], heights[i + 1, j + 1]
    lower = h00 + a * (h01 - h00) + b * (h11 - h01)
    upper = h00 + b * (h10 - h00) + a * (h11 - h10)
    return np.where(a >= b, lower, upper)


def _summary(d: np.ndarray) -> dict[str, float]:
    return {
        "max_m": round(float(d.max()), 5),
        "rms_m": round(float(np.sqrt(np.mean(d * d))), 5),
        "p99_m": round(float(np.percentile(d, 99)), 5),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    text = lzma.decompress(resources.files("evomorph").joinpath(REFERENCE_MESH).read_bytes())
    grid = height_grid_from_collada(text)
    v = grid.vertices_m
    mesh = LinearTriInterpolator(Triangulation(v[:, 0], v[:, 1], grid.triangles), v[:, 2])
    ny, nx = grid.heights_m.shape
    x0, y0, step = grid.origin_x_m, grid.origin_y_m, grid.spacing_m
    nodes_x, nodes_y = np.meshgrid(x0 + step * np.arange(nx), y0 + step * np.arange(ny))
    at_nodes = np.abs(np.asarray(mesh(nodes_x, nodes_y)) - grid.heights_m)
    rng = np.random.default_rng(args.seed)
    x = rng.uniform(x0, x0 + step * (nx - 1), args.points)
    y = rng.uniform(y0, y0 + step * (ny - 1), args.points)
    surface = mesh(x, y)
    keep = ~np.ma.getmaskarray(surface)
    x, y, surface = x[keep], y[keep], np.asarray(surface)[keep]
    near = np.hypot(x, y) <= 1.0
    out: dict = {
        "points": int(keep.sum()),
        "jittered_vertices": grid.jittered,
        "cells_main_diagonal": grid.cells_main_diagonal,
        "cells": (nx - 1) * (ny - 1),
        "at_nodes": _summary(at_nodes),
    }
    d = np.abs(_height_field(grid.heights_m, x0, y0, step, x, y) - surface)
    out["between"] = {"all": _summary(d), "within_1_m": _summary(d[near])}
    fine = step / 2
    fx, fy = np.meshgrid(x0 + fine * np.arange(2 * nx - 1), y0 + fine * np.arange(2 * ny - 1))
    resampled = np.asarray(mesh(fx, fy))
    d = np.abs(_height_field(resampled, x0, y0, fine, x, y) - surface)
    out[f"resampled_{fine:g}"] = {"all": _summary(d), "within_1_m": _summary(d[near])}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
