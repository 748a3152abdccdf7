"""Drawings of bodies at their true module sizes (matplotlib, 3D boxes, Agg backend).

Every box of `evomorph.body.geometry.layout` is drawn as a shaded 3D box coloured by module
type: core yellow, brick red, hinge green (servo darker), linear actuator cyan (rod darker).
Files are written with `evomorph.figure_style.save_figure` (atomically, with fixed metadata, so
that a rerun writes the same bytes).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d import Axes3D
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from evomorph.body.colors import part_color
from evomorph.body.geometry import PlacedBox, layout
from evomorph.body.grid import Body, place
from evomorph.body.load import load_body
from evomorph.body.modules import DEFAULT_CATALOGUE, ModuleCatalogue, ModuleType
from evomorph.body.tree import BodyNode
from evomorph.figure_style import save_figure

# The six faces of a box as indices into its eight corners (corner bit k = +half along axis k).
_FACES = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5))
_CORNER_SIGNS = np.array([[1 if i >> k & 1 else -1 for k in range(3)] for i in range(8)])
# Outward normal of each face in _FACES, for shading.
_NORMALS = np.array(
    [[0, 0, -1], [0, 0, 1], [0, -1, 0], [0, 1, 0], [-1, 0, 0], [1, 0, 0]], dtype=float
)
_LIGHT = np.array([-0.4, -0.6, 1.0]) / np.linalg.norm([-0.4, -0.6, 1.0])


def _as_body(body: Body | BodyNode) -> Body:
    return place(body) if isinstance(body, BodyNode) else body


def _bounds(boxes: Sequence[PlacedBox]) -> tuple[np.ndarray, np.ndarray]:
    centers = np.array([b.center_m for b in boxes])
    halves = np.array([b.half_size_m for b in boxes])
    return (centers - halves).min(axis=0), (centers + halves).max(axis=0)


def draw_body(
    ax: Axes3D,
    body: Body | BodyNode,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    *,
    elev: float = 28.0,
    azim: float = -58.0,
    edge_color: str = "0.15",
    line_width: float = 0.4,
    show_axes: bool = False,
    pad_m: float = 0.005,
    zoom: float = 1.25,
    span_m: tuple[float, float, float] | None = None,
) -> None:
    """Draw ``body`` (a tree or a placed body) on the 3D axes ``ax`` at true module sizes.

    Equal aspect (one metre is as long along x, y and z); the core's front (+y) points away
    from the viewer to the upper right at the default view. Axes are hidden unless
    ``show_axes``. ``span_m`` fixes the size of the drawn region (x, y, z extents in m, centred
    on the body) so that several panels share one scale; by default it fits the body.
    """
    placed = _as_body(body)
    boxes = layout(placed, catalogue).boxes
    la_modules = {m.index for m in placed.modules if m.type is ModuleType.LINEAR_ACTUATOR}

    faces: list[np.ndarray] = []
    colors: list[tuple[float, float, float]] = []
    for box in boxes:
        corners = np.asarray(box.center_m) + _CORNER_SIGNS * np.asarray(box.half_size_m)
        base = np.array(to_rgb(part_color(box.part, is_linear_actuator=box.module in la_modules)))
        for face, normal in zip(_FACES, _NORMALS, strict=True):
            faces.append(corners[list(face)])
            shade = 0.55 + 0.45 * max(0.0, float(normal @ _LIGHT))
            r, g, b = (float(c) for c in np.clip(base * shade, 0.0, 1.0))
            colors.append((r, g, b))
    # One collection for all faces, so that mplot3d depth-sorts faces across boxes.
    ax.add_collection3d(
        Poly3DCollection(
            faces, facecolors=colors, edgecolors=edge_color, linewidths=line_width, alpha=1.0
        )
    )

    low, high = _bounds(boxes)
    if span_m is not None:
        middle = (low + high) / 2
        half = np.maximum(np.asarray(span_m, dtype=float), high - low) / 2
        low, high = middle - half, middle + half
    low, high = low - pad_m, high + pad_m
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_zlim(low[2], high[2])
    ax.set_box_aspect(tuple(float(v) for v in high - low), zoom=zoom)
    ax.view_init(elev=elev, azim=azim)
    if show_axes:
        ax.set_xlabel("x (m)", fontsize=6)
        ax.set_ylabel("y (m)", fontsize=6)
        ax.set_zlabel("z (m)", fontsize=6)
        ax.tick_params(labelsize=5)
    else:
        ax.set_axis_off()


def draw_body_file(
    body_path: str | Path,
    out_path: str | Path,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    *,
    size_in: float = 4.0,
    dpi: int = 200,
) -> Path:
    """Load a body JSON, place it, draw it and save a PNG or PDF (by suffix) atomically.

    Bad input (unreadable or invalid body, grid collision, unknown suffix) is an `InputError`.
    """
    body = place(load_body(body_path))
    fig = Figure(figsize=(size_in, size_in))
    ax = fig.add_subplot(projection="3d")
    draw_body(ax, body, catalogue)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=1)
    return save_figure(fig, out_path, dpi=dpi)


def draw_bodies(
    bodies: Sequence[Body | BodyNode],
    titles: Sequence[str],
    out_path: str | Path,
    *,
    ncols: int = 5,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    panel_in: float = 2.2,
    dpi: int = 200,
    same_scale: bool = True,
) -> Path:
    """Several bodies in a grid of 3D panels (row by row), each with its title, saved
    atomically as PNG or PDF; e.g. the ten best morphologies of a condition. With
    ``same_scale`` every panel shows the same physical extent, so sizes compare truly."""
    if len(bodies) != len(titles):
        raise ValueError(f"{len(bodies)} bodies but {len(titles)} titles")
    if not bodies:
        raise ValueError("no bodies to draw")
    if ncols < 1:
        raise ValueError(f"ncols must be >= 1, got {ncols}")
    ncols = min(ncols, len(bodies))
    nrows = -(-len(bodies) // ncols)
    placed = [_as_body(b) for b in bodies]
    span = None
    if same_scale:
        extents = [np.subtract(*_bounds(layout(b, catalogue).boxes)[::-1]) for b in placed]
        sx, sy, sz = (float(v) for v in np.max(extents, axis=0))
        span = (sx, sy, sz)
    fig = Figure(figsize=(panel_in * ncols, panel_in * nrows))
    for i, (body, title) in enumerate(zip(placed, titles, strict=True)):
        ax = fig.add_subplot(nrows, ncols, i + 1, projection="3d")
        draw_body(ax, body, catalogue, span_m=span)
        ax.set_title(title, fontsize=8, pad=0)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.94, wspace=0.02, hspace=0.1)
    return save_figure(fig, out_path, dpi=dpi)
