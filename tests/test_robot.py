"""Robots and run files (`evomorph.robot`): robot JSON, the one rule for a run's best robot
(the fittest of the final generation, the lowest id on a tie), and that the run's files, the
best-morphologies figure and the videos all take that one robot."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import Outcome
from synthetic_runs import SNAKE, SPIDER

from evomorph.body.grid import place
from evomorph.body.tree import parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.errors import InputError
from evomorph.evolution import EvolutionSettings, evolve
from evomorph.robot import (
    BEST_RULE,
    Robot,
    fittest,
    load_robot,
    read_recorded_robot,
    robot_from_dict,
)
from evomorph.viz.figures import load_best
from evomorph.viz.ranking import load_ranked_robots


def _brain(body: dict, seed: int = 0) -> dict:
    return CpgWeights.random(place(parse_body(body)), np.random.default_rng(seed)).to_dict()


def test_fittest_is_the_highest_fitness_then_the_lowest_id() -> None:
    # (fitness, id) by hand: 0.9 twice (ids 7 and 3): id 3, at index 2
    assert fittest([(0.5, 4), (0.9, 7), (0.9, 3), (-math.inf, 0)]) == 2
    # invalid individuals only (−inf): the lowest id, wherever it is in the list
    assert fittest([(-math.inf, 5), (-math.inf, 1), (-math.inf, 2)]) == 1
    with pytest.raises(ValueError):
        fittest([])


def test_robot_json_round_trip(tmp_path: Path) -> None:
    robot = robot_from_dict({"body": SPIDER, "brain": _brain(SPIDER)})
    path = tmp_path / "robot.json"
    path.write_text(json.dumps(robot.to_dict()))
    assert load_robot(path) == robot
    assert robot.to_dict() == {"body": parse_body(SPIDER).to_dict(), "brain": _brain(SPIDER)}
    with pytest.raises(InputError, match=r"robot\.json: unknown robot key\(s\) \['fitness'\]"):
        path.write_text(json.dumps({**robot.to_dict(), "fitness": 1.0}))
        load_robot(path)


def test_the_readers_take_the_fittest_of_the_final_generation(tmp_path: Path) -> None:
    """A final population whose ``best`` is the fittest ever evaluated (as evomorph wrote it
    before ``best_rule``): the figure's and the videos' readers both take the fittest of
    ``individuals`` instead (ids 2 and 9 tie at 0.9: id 2)."""
    brain = _brain(SPIDER)
    final = {
        "individuals": [
            {"id": 9, "fitness": 0.9, "body": SPIDER, "brain": brain},
            {"id": 4, "fitness": 0.5, "body": SNAKE, "brain": _brain(SNAKE)},
            {"id": 2, "fitness": 0.9, "body": SPIDER, "brain": _brain(SPIDER, 1)},
            {"id": 1, "fitness": None, "body": {"type": "core"}, "brain": _brain({"type": "core"})},
        ],
        "best": {"id": 0, "fitness": 3.0, "body": SNAKE, "brain": _brain(SNAKE)},
    }
    path = tmp_path / "final_population.json"
    path.write_text(json.dumps(final))
    recorded = read_recorded_robot(path)
    assert recorded.where == f"{path}: individuals[2]" and recorded.fitness == 0.9
    assert recorded.robot == robot_from_dict({"body": SPIDER, "brain": _brain(SPIDER, 1)})
    figure = load_best(path, seed=3)
    (video,) = load_ranked_robots([path])
    assert figure.body == video.robot.body == parse_body(SPIDER) and figure.seed == 3
    assert figure.fitness == video.fitness == 0.9
    # the same file as evomorph writes it now: best_rule named, best = that individual
    path.write_text(json.dumps({**final, "best_rule": BEST_RULE, "best": final["individuals"][2]}))
    assert read_recorded_robot(path) == recorded
    path.write_text(json.dumps({**final, "best_rule": "fittest ever"}))
    with pytest.raises(InputError, match="best_rule 'fittest ever' is not evomorph's; allowed"):
        read_recorded_robot(path)


def test_invalid_individuals_and_bad_entries(tmp_path: Path) -> None:
    path = tmp_path / "final_population.json"
    # invalid individuals only: the lowest id, fitness −inf; no brain: the figure still reads it
    final = {"individuals": [{"id": 1, "fitness": None, "body": SNAKE}, {"id": 0, "body": SPIDER}]}
    path.write_text(json.dumps(final))
    best = load_best(path, seed=3)
    assert best.fitness == -math.inf and best.body == parse_body(SPIDER)
    with pytest.raises(InputError, match=r"individuals\[1\]: a robot needs 'body' and 'brain'"):
        load_ranked_robots([path])
    for entry, message in (
        ({"id": 1, "fitness": "1.0", "body": SNAKE}, r"individuals\[0\]: 'fitness' must be a"),
        ({"id": "1", "fitness": 1.0, "body": SNAKE}, r"individuals\[0\]: 'id' must be an integer"),
        ({"id": 1, "fitness": 1.0}, r"individuals\[0\]: a robot needs 'body'"),
        (
            {"id": 1, "body": SNAKE, "brain": _brain(SPIDER)},
            r"individuals\[0\]: brain has 4 own weights",
        ),
    ):
        path.write_text(json.dumps({"individuals": [entry]}))
        with pytest.raises(InputError, match=message):
            read_recorded_robot(path)
    path.write_text(json.dumps({"individuals": []}))
    with pytest.raises(InputError, match="'individuals' must be a non-empty list"):
        read_recorded_robot(path)
    path.write_text(json.dumps([1, 2]))
    with pytest.raises(InputError, match="neither a final population"):
        read_recorded_robot(path)


def _scripted():
    """A batch evaluator: fitness by order of evaluation (= id), 9 for id 0, then id % 3."""
    ids = itertools.count()

    def evaluate(batch):
        return [Outcome(9.0 if k == 0 else float(k % 3)) for k in itertools.islice(ids, len(batch))]

    return evaluate


def test_a_run_writes_the_fittest_of_its_final_generation_as_its_best(tmp_path: Path) -> None:
    """Individual 0 is the fittest ever evaluated (fitness 9); in a run whose survivor
    tournaments drop it, best.json and final_population.json's best are the fittest of the
    final generation (the lowest id of a tie), and the figure and the videos read that one."""
    for seed in range(40):
        run = tmp_path / f"seed_{seed}"
        settings = EvolutionSettings(population_size=4, offspring_size=4, generations=2, seed=seed)
        result = evolve(settings, _scripted(), run)
        final = json.loads((run / "final_population.json").read_text())
        if 0 not in [ind["id"] for ind in final["individuals"]]:
            break
    else:
        pytest.fail("no seed of 40 dropped the fittest individual")
    people = final["individuals"]
    top = max(ind["fitness"] for ind in people)
    expected = min(ind["id"] for ind in people if ind["fitness"] == top)
    assert final["best_rule"] == BEST_RULE == "fittest of the final generation"
    assert final["best"]["id"] == result.best.id == expected
    assert final["best"] == next(ind for ind in people if ind["id"] == expected)
    assert final["best_ever"]["id"] == result.best_ever.id == 0
    assert final["best_ever"]["fitness"] == 9.0
    best = Robot(parse_body(final["best"]["body"]), CpgWeights.from_dict(final["best"]["brain"]))
    assert load_robot(run / "best.json") == best
    assert json.loads((run / "best.json").read_text()) == best.to_dict()
    assert load_best(run / "final_population.json", seed=seed).body == best.body
    assert load_ranked_robots([run / "final_population.json"])[0].robot == best
