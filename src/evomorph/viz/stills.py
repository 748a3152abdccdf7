"""Stills from MuJoCo's renderer: a robot's starting pose, and the images of the environment
and module figures (`evomorph.viz.figures`). Units: metres, degrees, pixels."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from evomorph.body.grid import place
from evomorph.body.modules import DEFAULT_CATALOGUE, ModuleCatalogue
from evomorph.body.tree import BodyNode, parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.robot import Robot
from evomorph.sim.evaluator import SimulationSettings
from evomorph.sim.mjcf import build_model
from evomorph.viz.frames import (
    FrameRenderer,
    View,
    check_out,
    prepare_robot,
    robot_renderer,
    write_png,
)

if TYPE_CHECKING:
    from evomorph.sim.terrain import Terrain


def still_image(
    robot: Robot,
    terrain: Terrain,
    *,
    settings: SimulationSettings | None = None,
    view: View | None = None,
    label: str = "",
) -> np.ndarray:
    """The robot's starting pose (t = 0, before any step) as an image array."""
    settings = settings or SimulationSettings()
    view = view or View()
    prepared = prepare_robot(robot, terrain, settings)
    data = mujoco.MjData(prepared.model)
    mujoco.mj_forward(prepared.model, data)
    with robot_renderer(prepared, terrain, settings, view) as renderer:
        return renderer.frame(data, None, label=label)


def render_still(
    robot: Robot,
    terrain: Terrain,
    out: str | Path,
    *,
    settings: SimulationSettings | None = None,
    view: View | None = None,
    label: str = "",
) -> Path:
    """Write the robot's starting pose as a PNG."""
    path = check_out(out, (".png",))
    write_png(path, still_image(robot, terrain, settings=settings, view=view, label=label))
    return path


def render_terrain_still(
    terrain: Terrain,
    out: str | Path | None = None,
    *,
    width: int = 800,
    height: int = 600,
    elevation_deg: float = -35.0,
    azimuth_deg: float = 15.0,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
) -> np.ndarray:
    """An oblique overview of ``terrain`` with a bare core at the start and the target line
    (the environment figure); written as PNG when ``out`` is given. Returns the image."""
    settings = SimulationSettings(catalogue=catalogue)
    tree = parse_body({"type": "core"})
    robot = Robot(tree, CpgWeights.random(place(tree), np.random.default_rng(0)))
    size = float(terrain.size_m) if terrain.kind != "plain" else 4.0
    view = View(
        width=width,
        height=height,
        distance_m=max(1.5, 1.1 * size),
        azimuth_deg=azimuth_deg,
        elevation_deg=elevation_deg,
        time_label=False,
    )
    image = still_image(robot, terrain, settings=settings, view=view)
    if out is not None:
        write_png(check_out(out, (".png",)), image)
    return image


def render_module_set(
    bodies: Sequence[BodyNode],
    *,
    catalogue: ModuleCatalogue = DEFAULT_CATALOGUE,
    width: int = 320,
    height: int = 240,
    distance_m: float = 0.35,
) -> list[np.ndarray]:
    """Close-ups of each body's starting pose on plain ground, one image per body, all with
    the same camera distance (one scale), without decorations (the module figure)."""
    from evomorph.sim.terrain import plain_terrain

    terrain = plain_terrain()
    view = View(
        width=width,
        height=height,
        distance_m=distance_m,
        azimuth_deg=-60.0,  # from in front of the core, where the modules are attached
        elevation_deg=-30.0,
        decorations=False,
        time_label=False,
        shadows=False,  # at close range the shadow map repeats the robot's shadow at its edge
    )
    images = []
    for tree in bodies:
        body = place(tree)
        model, info = build_model(body, terrain, catalogue)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        renderer = FrameRenderer(model, core_body_id=info.core_body_id, terrain=terrain, view=view)
        with renderer:
            # centre the camera on the body, not on the core
            x0, x1, y0, y1 = info.layout.footprint_m()
            renderer.camera.lookat[:] = ((x0 + x1) / 2, (y0 + y1) / 2, info.spawn_z_m)
            images.append(renderer.frame(data, None))
    return images
