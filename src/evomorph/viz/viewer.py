"""MuJoCo's interactive viewer on a robot, where a display exists: the evaluator's episode
(`evomorph.sim.evaluator.run_episode`) in real time."""

from __future__ import annotations

import os
import sys
import time
from typing import TYPE_CHECKING

import mujoco

from evomorph.errors import InputError
from evomorph.robot import Robot
from evomorph.sim.evaluator import (
    EvaluationResult,
    SimulationSettings,
    make_schedule,
    run_episode,
)
from evomorph.viz.frames import prepare_robot

if TYPE_CHECKING:
    from evomorph.sim.terrain import Terrain


class _ViewerClosed(Exception):
    pass


def display_problem() -> str | None:
    """Why no interactive viewer can open here (no display), or None."""
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        return "no display (DISPLAY and WAYLAND_DISPLAY are unset); use `evomorph render` instead"
    return None


def view_robot(
    robot: Robot, terrain: Terrain, *, settings: SimulationSettings | None = None
) -> EvaluationResult | None:
    """Open MuJoCo's viewer on the robot and run its episode in real time (as the evaluator
    does), then keep the window open until it is closed. `InputError` without a display."""
    settings = settings or SimulationSettings()
    problem = display_problem()
    if problem is not None:
        raise InputError(problem)
    import mujoco.viewer

    prepared = prepare_robot(robot, terrain, settings)
    data = mujoco.MjData(prepared.model)
    try:
        handle = mujoco.viewer.launch_passive(prepared.model, data)
    except Exception as exc:  # no usable display / GLFW, or macOS without mjpython
        raise InputError(f"cannot open the viewer: {exc}") from None
    schedule = make_schedule(settings, frame_hz=60.0)
    started = time.perf_counter()
    result = None
    with handle as viewer:

        def on_frame(model: mujoco.MjModel, d: mujoco.MjData, t: float) -> None:
            if not viewer.is_running():
                raise _ViewerClosed
            viewer.sync()
            lag = t - (time.perf_counter() - started)
            if lag > 0:
                time.sleep(lag)

        try:
            result = run_episode(
                prepared, settings, schedule=schedule, on_frame=on_frame, data=data
            )
        except _ViewerClosed:
            return None
        while viewer.is_running():
            viewer.sync()
            time.sleep(1 / 30)
    return result
