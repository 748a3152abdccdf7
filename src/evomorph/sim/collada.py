"""A COLLADA (.dae) terrain mesh as a regular height grid (the study's hills mesh, converted).

`height_grid_from_collada` reads the mesh with the standard library's XML parser: every
visual-scene node that instances a geometry contributes that geometry's vertex positions,
transformed by the node's transforms (``matrix``, ``translate``, ``scale``, composed down the
node tree, as Gazebo's COLLADA loader applies them) and by the document's ``unit`` (metres per
unit). The vertices must form a complete rectangular grid in x and y:

* the grid step is the median over the triangles' edges of max(|Δx|, |Δy|), rounded to 1 µm
  (unless given); the grid nodes are the multiples of the step (the world origin is a node);
* each vertex belongs to the grid node nearest to it; two vertices on one node, an empty
  node, or a vertex 0.4 steps or more away from its node are errors;
* the height of a node is its vertex's z. A vertex off its node ("jitter": an exporter's or
  sculptor's small sideways move) keeps its height and loses the sideways move:
  `MeshGrid.jitter_max_m` is the largest such move, reported, not corrected.

The triangles are checked too: each must join three vertices of one grid cell, and every
cell must be covered by exactly two. ``MeshGrid.cells_main_diagonal`` counts the cells split
along (i, j)–(i+1, j+1), the diagonal a MuJoCo height field always uses; the others are
split along the other diagonal, so between vertices the two surfaces differ
(docs/reproduction.md measures by how much). Lengths in metres.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from evomorph.errors import InputError

#: A vertex at least this many grid steps from its node is not a height-grid vertex.
MAX_JITTER_STEPS = 0.4


@dataclass(frozen=True, kw_only=True, eq=False)
class MeshGrid:
    """A mesh's vertex heights on a regular grid: ``heights_m[i, j]`` is the height (m) of the
    vertex at x = origin_x_m + j·spacing_m, y = origin_y_m + i·spacing_m. ``jitter_max_m``:
    the largest horizontal distance (m) of a vertex from its node; ``jittered``: how many
    vertices are off their node by more than 1e-6 m; ``cells_main_diagonal``: cells split
    along (i, j)–(i+1, j+1), out of (ny − 1)(nx − 1); ``vertices_m`` (n, 3) and ``triangles``
    (m, 3 vertex indices): the mesh itself, in world coordinates (m)."""

    heights_m: NDArray[np.float64]
    spacing_m: float
    origin_x_m: float
    origin_y_m: float
    jitter_max_m: float
    jittered: int
    cells_main_diagonal: int
    vertices_m: NDArray[np.float64]
    triangles: NDArray[np.int64]


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _children(element: ET.Element, name: str) -> list[ET.Element]:
    return [c for c in element if _local(c.tag) == name]


def _floats(element: ET.Element, what: str, source: str) -> NDArray[np.float64]:
    try:
        return np.array((element.text or "").split(), dtype=np.float64)
    except ValueError:
        raise InputError(f"{source}: {what} holds a value that is not a number") from None


def _node_transform(node: ET.Element, source: str) -> NDArray[np.float64]:
    """The 4 × 4 transform of one node's own transform elements, in document order."""
    transform = np.eye(4)
    for child in node:
        name = _local(child.tag)
        if name == "matrix":
            values = _floats(child, "a <matrix>", source)
            if values.size != 16:
                raise InputError(f"{source}: a <matrix> needs 16 numbers, got {values.size}")
            step = values.reshape(4, 4)
        elif name == "translate":
            values = _floats(child, "a <translate>", source)
            if values.size != 3:
                raise InputError(f"{source}: a <translate> needs 3 numbers, got {values.size}")
            step = np.eye(4)
            step[:3, 3] = values
        elif name == "scale":
            values = _floats(child, "a <scale>", source)
            if values.size != 3:
                raise InputError(f"{source}: a <scale> needs 3 numbers, got {values.size}")
            step = np.diag([*values, 1.0])
        elif name in ("rotate", "lookat", "skew"):
            raise InputError(
                f"{source}: node {node.get('id')!r} has a <{name}> transform; "
                "a height grid allows only matrix, translate and scale"
            )
        else:
            continue
        transform = transform @ step
    return transform


def _geometry_nodes(root: ET.Element, source: str) -> list[tuple[str, NDArray[np.float64]]]:
    """(geometry id, world transform) of every geometry instanced in the visual scenes."""
    found: list[tuple[str, NDArray[np.float64]]] = []

    def walk(node: ET.Element, parent: NDArray[np.float64]) -> None:
        transform = parent @ _node_transform(node, source)
        for child in node:
            name = _local(child.tag)
            if name == "instance_geometry":
                found.append((child.get("url", "").lstrip("#"), transform))
            elif name == "node":
                walk(child, transform)

    for scenes in root.iter():
        if _local(scenes.tag) == "visual_scene":
            for node in _children(scenes, "node"):
                walk(node, np.eye(4))
    return found


def _by_id(root: ET.Element) -> dict[str, ET.Element]:
    return {e.get("id", ""): e for e in root.iter() if e.get("id")}


def _positions_and_triangles(
    geometry: ET.Element, ids: dict[str, ET.Element], source: str
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Vertex positions (n, 3) and triangles (m, 3) of one <geometry>'s <mesh>."""
    meshes = _children(geometry, "mesh")
    if len(meshes) != 1:
        raise InputError(f"{source}: geometry {geometry.get('id')!r} is not one <mesh>")
    mesh = meshes[0]
    vertices = _children(mesh, "vertices")
    if len(vertices) != 1:
        raise InputError(f"{source}: mesh of {geometry.get('id')!r} needs one <vertices>")
    inputs = {i.get("semantic"): i.get("source", "").lstrip("#") for i in vertices[0]}
    position = ids.get(inputs.get("POSITION", ""))
    if position is None:
        raise InputError(f"{source}: <vertices> of {geometry.get('id')!r} has no POSITION")
    arrays = _children(position, "float_array")
    accessors = [a for a in position.iter() if _local(a.tag) == "accessor"]
    if len(arrays) != 1 or not accessors:
        raise InputError(f"{source}: position source {position.get('id')!r} is malformed")
    values = _floats(arrays[0], "a position array", source)
    stride = int(accessors[0].get("stride", "3"))
    count = int(accessors[0].get("count", "0"))
    if stride < 3 or values.size < stride * count:
        raise InputError(f"{source}: position source {position.get('id')!r} is too short")
    positions = values[: stride * count].reshape(count, stride)[:, :3]
    triangles = []
    for element in mesh:
        name = _local(element.tag)
        if name in ("lines", "linestrips", "source", "vertices", "extra"):
            continue
        if name != "triangles":
            raise InputError(f"{source}: <{name}> in a mesh; only <triangles> are read")
        offsets = [int(i.get("offset", "0")) for i in _children(element, "input")]
        vertex = [
            int(i.get("offset", "0"))
            for i in _children(element, "input")
            if i.get("semantic") == "VERTEX"
        ]
        if len(vertex) != 1:
            raise InputError(f"{source}: a <triangles> without one VERTEX input")
        width = max(offsets) + 1
        index = np.array(
            " ".join(p.text or "" for p in _children(element, "p")).split(), dtype=np.int64
        )
        n = int(element.get("count", "0"))
        if index.size != 3 * n * width:
            raise InputError(
                f"{source}: a <triangles> of count {n} holds {index.size} indices, "
                f"not {3 * n * width}"
            )
        triangles.append(index.reshape(n, 3, width)[:, :, vertex[0]])
    if not triangles:
        raise InputError(f"{source}: mesh of {geometry.get('id')!r} has no triangles")
    tri = np.concatenate(triangles)
    if tri.size and (tri.min() < 0 or tri.max() >= count):
        raise InputError(f"{source}: a triangle refers to a vertex that does not exist")
    return positions, tri


def height_grid_from_collada(
    text: str | bytes, *, source: str = "mesh", spacing_m: float | None = None
) -> MeshGrid:
    """The height grid of a COLLADA document (its text); see the module docstring.

    ``source`` names the file in errors; ``spacing_m`` fixes the grid step (m) instead of
    measuring it. `InputError` when the document is not a height grid."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise InputError(f"{source}: not an XML document ({exc})") from None
    if _local(root.tag) != "COLLADA":
        raise InputError(f"{source}: not a COLLADA document (root <{_local(root.tag)}>)")
    metres = 1.0
    for asset in _children(root, "asset"):
        for unit in _children(asset, "unit"):
            metres = float(unit.get("meter", "1"))
        for up in _children(asset, "up_axis"):
            if (up.text or "").strip() != "Z_UP":
                raise InputError(f"{source}: up axis {up.text!r}; a height grid needs Z_UP")
    ids = _by_id(root)
    parts_xyz, parts_tri = [], []
    offset = 0
    for geometry_id, transform in _geometry_nodes(root, source):
        geometry = ids.get(geometry_id)
        if geometry is None or _local(geometry.tag) != "geometry":
            raise InputError(f"{source}: instanced geometry {geometry_id!r} is not defined")
        positions, tri = _positions_and_triangles(geometry, ids, source)
        homogeneous = np.c_[positions, np.ones(len(positions))]
        parts_xyz.append((homogeneous @ transform.T)[:, :3] * metres)
        parts_tri.append(tri + offset)
        offset += len(positions)
    if not parts_xyz:
        raise InputError(f"{source}: no geometry is placed in a visual scene")
    xyz = np.concatenate(parts_xyz)
    return _grid(xyz, np.concatenate(parts_tri), source=source, spacing_m=spacing_m)


def _grid(
    xyz: NDArray[np.float64],
    triangles: NDArray[np.int64],
    *,
    source: str,
    spacing_m: float | None,
) -> MeshGrid:
    """Vertices (n, 3) and triangles (m, 3) as a `MeshGrid`; `InputError` if not a grid."""
    x, y, z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    if spacing_m is None:
        ends = xyz[triangles[:, [0, 1, 2]], :2] - xyz[triangles[:, [1, 2, 0]], :2]
        spacing_m = round(float(np.median(np.abs(ends).max(axis=2))), 6)
    step = float(spacing_m)
    if not (math.isfinite(step) and step > 0):
        raise InputError(f"{source}: grid spacing must be positive, got {spacing_m!r}")
    x0 = round(float(x.min()) / step) * step
    y0 = round(float(y.min()) / step) * step
    cols = np.rint((x - x0) / step).astype(np.int64)
    rows = np.rint((y - y0) / step).astype(np.int64)
    nx, ny = int(cols.max()) + 1, int(rows.max()) + 1
    if cols.min() < 0 or rows.min() < 0 or nx < 2 or ny < 2:
        raise InputError(f"{source}: the vertices do not span a grid of step {step:g} m")
    off = np.hypot(x - (x0 + cols * step), y - (y0 + rows * step))
    worst = int(np.argmax(off))
    if off[worst] >= MAX_JITTER_STEPS * step:
        raise InputError(
            f"{source}: vertex {worst} at ({x[worst]:g}, {y[worst]:g}) m is "
            f"{off[worst]:g} m from the nearest grid node (step {step:g} m); not a height grid"
        )
    node = rows * nx + cols
    counts = np.bincount(node, minlength=nx * ny)
    if counts.max() > 1:
        i, j = divmod(int(np.argmax(counts)), nx)
        raise InputError(f"{source}: two vertices on grid node ({i}, {j}); not a height grid")
    if counts.min() == 0:
        i, j = divmod(int(np.argmin(counts)), nx)
        raise InputError(
            f"{source}: no vertex at grid node ({i}, {j}) of {ny} × {nx}; not a height grid"
        )
    heights = np.empty(nx * ny)
    heights[node] = z
    main = _check_triangles(rows, cols, triangles, nx, ny, source)
    heights_grid = heights.reshape(ny, nx) + 0.0
    heights_grid.setflags(write=False)
    return MeshGrid(
        heights_m=heights_grid,
        spacing_m=step,
        origin_x_m=x0 + 0.0,
        origin_y_m=y0 + 0.0,
        jitter_max_m=float(off.max()),
        jittered=int(np.count_nonzero(off > 1e-6)),
        cells_main_diagonal=main,
        vertices_m=xyz,
        triangles=triangles,
    )


def _check_triangles(
    rows: NDArray[np.int64],
    cols: NDArray[np.int64],
    triangles: NDArray[np.int64],
    nx: int,
    ny: int,
    source: str,
) -> int:
    """Check that the triangles tile the grid's cells two by two; return how many cells are
    split along the (i, j)–(i+1, j+1) diagonal."""
    r, c = rows[triangles], cols[triangles]
    r0, c0 = r.min(axis=1), c.min(axis=1)
    if np.any(r.max(axis=1) - r0 != 1) or np.any(c.max(axis=1) - c0 != 1):
        raise InputError(f"{source}: a triangle does not lie in one grid cell")
    cell = r0 * (nx - 1) + c0
    per_cell = np.bincount(cell, minlength=(nx - 1) * (ny - 1))
    if per_cell.size != (nx - 1) * (ny - 1) or np.any(per_cell != 2):
        raise InputError(f"{source}: the triangles do not cover every grid cell exactly twice")
    # A triangle holding both ends of the main diagonal, (r0, c0) and (r0+1, c0+1), splits its
    # cell along that diagonal (then so does the cell's other triangle).
    corner = (r == r0[:, None]) & (c == c0[:, None])
    opposite = (r == r0[:, None] + 1) & (c == c0[:, None] + 1)
    on_main = corner.any(axis=1) & opposite.any(axis=1)
    return int(np.count_nonzero(on_main)) // 2
