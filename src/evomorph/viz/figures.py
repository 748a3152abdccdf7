"""Figures that picture robots and terrains (docs/method.md §13.3), in PNG and PDF with fixed
metadata so reruns write the same bytes: the best morphologies, the environments and the module
set. Each is drawn with MuJoCo's renderer where a headless GL backend works, or with matplotlib
(see `use_renderer`); in seaborn's style, like the statistical figures of
`evomorph.analysis.figures`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure

from evomorph.body.modules import DEFAULT_CATALOGUE, ModuleCatalogue, ModuleType
from evomorph.body.tree import BodyNode, parse_body
from evomorph.errors import InputError
from evomorph.figure_style import check_outputs, figure_style, save_figures
from evomorph.robot import read_recorded_robot
from evomorph.viz.drawing import draw_bodies, draw_body
from evomorph.viz.hillshade import height_range_cm, hillshade


@dataclass(frozen=True, kw_only=True)
class BestRun:
    """The best robot of one run (`evomorph.robot.BEST_RULE`): its body, its recorded fitness
    (−inf: invalid) and the run's seed."""

    seed: int
    fitness: float
    body: BodyNode


def load_best(path: str | Path, seed: int) -> BestRun:
    """The best robot of a run from its ``final_population.json`` (the fittest of the final
    generation, the lower id on a tie; `evomorph.robot.read_recorded_robot`), or a robot JSON
    with a ``fitness`` key (``{"body": ..., "brain": ..., "fitness": ...}``)."""
    recorded = read_recorded_robot(path)
    return BestRun(seed=seed, fitness=recorded.fitness, body=recorded.body)


def plot_best_bodies(
    best: Sequence[BestRun],
    out: Sequence[str | Path],
    *,
    count: int,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    ncols: int = 5,
) -> list[Path]:
    """The ``count`` fittest of the runs' best individuals (ties: lower seed first), drawn at
    true size on one scale, each titled with its seed and fitness."""
    paths = check_outputs(out)
    if not best:
        raise InputError("no best individuals to draw")
    if count < 1:
        raise InputError(f"count must be >= 1, got {count}")
    ranked = sorted(best, key=lambda b: (-b.fitness if np.isfinite(b.fitness) else np.inf, b.seed))
    chosen = ranked[:count]
    titles = [f"seed {b.seed}: f = {b.fitness:.3g}" for b in chosen]
    for path in paths:
        draw_bodies([b.body for b in chosen], titles, path, ncols=ncols, catalogue=catalogue)
    return paths


def use_renderer(renderer: str) -> bool:
    """Whether a figure is drawn with MuJoCo's renderer: ``renderer`` is "mujoco" (required),
    "matplotlib" (never) or "auto" (when a headless GL backend works here)."""
    from evomorph.viz.gl import gl_available, require_backend

    if renderer == "matplotlib":
        return False
    if renderer == "mujoco":
        require_backend()
        return True
    if renderer == "auto":
        return gl_available()
    raise InputError(f"renderer must be auto, mujoco or matplotlib, got {renderer!r}")


def plot_environments(
    terrains: Sequence[tuple[str, str | Path]],
    out: Sequence[str | Path],
    *,
    renderer: str = "auto",
) -> list[Path]:
    """Each terrain as a map (x, y in m) coloured by height (cm) and hill-shaded, side by
    side on one colour scale; a plain terrain is drawn at the size of the largest field.
    With MuJoCo's renderer (see `use_renderer`) an oblique view of each terrain as simulated,
    a core at the start and the target line, is added below its map."""
    from evomorph.sim.terrain import load_terrain

    paths = check_outputs(out)
    rendered = use_renderer(renderer)
    if not terrains:
        raise InputError("no terrains to draw")
    loaded = [(name, load_terrain(path)) for name, path in terrains]
    grids = [np.asarray(t.heights_m, dtype=float) * 100 for _, t in loaded]
    vmin, vmax = height_range_cm(grids)
    largest = max(
        [float(t.spacing_m) * (np.asarray(t.heights_m).shape[1] - 1) for _, t in loaded] + [0.0]
    )
    with figure_style():
        rows = 2 if rendered else 1
        fig = Figure(figsize=(3.4 * len(loaded) + 0.8, 3.6 * rows))
        grid = np.atleast_2d(fig.subplots(rows, len(loaded), squeeze=False))
        axes = grid[0]
        if rendered:
            from evomorph.viz.stills import render_terrain_still

            for ax, (name, terrain) in zip(grid[1], loaded, strict=True):
                ax.imshow(render_terrain_still(terrain, width=640, height=480))
                ax.set_axis_off()
                ax.set_title(f"{name}: as simulated (MuJoCo)", fontsize=8)
        for ax, (name, terrain), heights in zip(axes, loaded, grids, strict=True):
            ny, nx = heights.shape
            if heights.size <= 1:
                half = (largest or 10.0) / 2
                extent = (-half, half, -half, half)
            else:
                step = float(terrain.spacing_m)
                x0, y0 = terrain.origin_x_m, terrain.origin_y_m
                extent = (x0, x0 + (nx - 1) * step, y0, y0 + (ny - 1) * step)
            rgb, cmap, norm = hillshade(heights, vmin, vmax)
            ax.imshow(rgb, origin="lower", extent=extent, interpolation="nearest")
            ax.grid(False)
            low, high = float(heights.min()), float(heights.max())
            ax.set_title(f"{name} ({terrain.kind})\nheights {low:.1f} … {high:.1f} cm", fontsize=8)
            ax.set_xlabel("x (m)")
            ax.plot([0], [0], marker="^", color="k", markersize=5)
        axes[0].set_ylabel("y (m)")
        fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=list(axes), label="height (cm)")
    return save_figures(fig, paths)


#: The module set, each drawn attached to a core's front face for scale.
MODULE_PANELS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("C: core", {"type": "core"}),
    ("B: brick", {"type": "core", "children": {"front": {"type": "brick"}}}),
    ("A1: hinge (0°)", {"type": "core", "children": {"front": {"type": "hinge"}}}),
    (
        "A2: hinge (90°)",
        {"type": "core", "children": {"front": {"type": "hinge", "orientation": 90}}},
    ),
    ("LA: linear actuator", {"type": "core", "children": {"front": {"type": "linear_actuator"}}}),
)


def plot_modules(
    out: Sequence[str | Path],
    *,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    include_linear_actuator: bool = True,
    renderer: str = "auto",
) -> list[Path]:
    """The module set (C, B, A1, A2, LA), each on a core's front face, on one scale: rendered
    by MuJoCo from the simulated models, or drawn with matplotlib (see `use_renderer`)."""
    paths = check_outputs(out)
    rendered = use_renderer(renderer)
    panels = [
        (t, parse_body(b))
        for t, b in MODULE_PANELS
        if include_linear_actuator or ModuleType.LINEAR_ACTUATOR.value not in json.dumps(b)
    ]
    fig = Figure(figsize=(2.2 * len(panels), 2.4))
    if rendered:
        from evomorph.viz.stills import render_module_set

        images = render_module_set([body for _, body in panels], catalogue=catalogue)
        for i, ((title, _), image) in enumerate(zip(panels, images, strict=True)):
            ax = fig.add_subplot(1, len(panels), i + 1)
            ax.imshow(image)
            ax.set_axis_off()
            ax.set_title(title, fontsize=8, pad=2)
    for i, (title, body) in enumerate(panels if not rendered else ()):
        ax = fig.add_subplot(1, len(panels), i + 1, projection="3d")
        draw_body(ax, body, catalogue, span_m=(0.1, 0.2, 0.06), azim=50.0)
        ax.set_title(title, fontsize=8, pad=0)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.92, wspace=0.02)
    return save_figures(fig, paths)
