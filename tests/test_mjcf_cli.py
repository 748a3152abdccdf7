"""``evomorph mjcf``: the model an evaluation compiles, written for MuJoCo's own viewer."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from evomorph.body.grid import place
from evomorph.brain.weights import CpgWeights
from evomorph.cli import main
from evomorph.config import load_study_config
from evomorph.robot import Robot
from evomorph.sim.evaluator import evaluate_robot, prepare, run_episode

SNAKE: dict = {"type": "core"}
_node = SNAKE
for _ in range(9):
    _node["children"] = {"front": {"type": "hinge"}}
    _node = _node["children"]["front"]


def _write_robot(tmp_path: Path) -> tuple[Path, Robot]:
    from evomorph.body.tree import parse_body

    body = parse_body(SNAKE)
    robot = Robot(body, CpgWeights.random(place(body), np.random.default_rng(4)))
    path = tmp_path / "snake.json"
    path.write_text(json.dumps(robot.to_dict()))
    return path, robot


def test_the_snakes_model_shows_its_plates_self_collision_and_servo(tmp_path: Path) -> None:
    path, _ = _write_robot(tmp_path)
    out = tmp_path / "snake.xml"
    assert main(["mjcf", str(path), "--out", str(out)]) == 0
    text = out.read_text()
    model = mujoco.MjModel.from_xml_path(str(out))
    geoms = [model.geom(g).name for g in range(model.ngeom)]
    assert [g for g in geoms if g.endswith("_servo2")] == [f"m{i}_servo2" for i in range(1, 10)]
    robot_pairs = [
        (model.geom(int(a)).name, model.geom(int(b)).name)
        for a, b in zip(model.pair_geom1, model.pair_geom2, strict=True)
        if model.geom(int(a)).name != "ground"
    ]
    assert ("m0_core", "m2_servo") in robot_pairs  # two links apart: they collide
    assert ("m0_core", "m1_servo") not in robot_pairs  # joined by hinge 1: they do not
    assert model.nu == 0 and model.ntendon == 9  # the reference's servo: a motor per hinge
    assert np.allclose(model.tendon_frictionloss, 0.17658)
    assert "velocity_servo" in text and "clamp(clamp(0.9*(target - q)" in text


@pytest.mark.parametrize("terrain", ["plain", "reference"])
def test_the_written_model_simulates_to_the_evaluators_fitness(
    tmp_path: Path, terrain: str
) -> None:
    path, robot = _write_robot(tmp_path)
    out = tmp_path / "snake.xml"
    config = Path(__file__).parents[1] / "config" / "config.yaml"
    condition = "plain_nola" if terrain == "plain" else "rough_nola"
    args = ["mjcf", str(path), "--config", str(config), "--condition", condition]
    assert main([*args, "--timestep", "0.005", "--out", str(out)]) == 0
    study = load_study_config(config)
    settings = dataclasses.replace(study.simulation_settings(condition), seconds=4.0)
    ground = study.terrain_of(condition)
    prepared = prepare(robot, ground, settings)
    assert not isinstance(prepared, str)
    written = mujoco.MjModel.from_xml_path(str(out))
    np.testing.assert_array_equal(written.hfield_data, prepared.model.hfield_data)
    mine = run_episode(dataclasses.replace(prepared, model=written), settings)
    theirs = evaluate_robot(robot, ground, settings)
    assert mine.fitness == theirs.fitness and mine.end_xy == theirs.end_xy
