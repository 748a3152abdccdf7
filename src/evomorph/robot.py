"""Robots and the files that hold them: a `Robot` (body tree and CPG weights), robot JSON
(``{"body": ..., "brain": ...}``, what ``best.json`` holds and ``evomorph simulate`` reads), and
the one reader of a run's ``final_population.json`` with the one rule for its best robot.

A run's **best** robot is the fittest individual of its final generation, the lowest id on a tie
(`BEST_RULE`; docs/method.md §10): the one the best-morphologies figure draws and the videos
show. ``final_population.json`` names the rule (``"best_rule"``) beside that individual
(``"best"``); a file without ``best_rule`` (written before the rule was recorded, when ``best``
was the fittest ever evaluated) has its best chosen from ``individuals`` by the same rule.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from evomorph.body.grid import Body, place
from evomorph.body.tree import BodyError, BodyNode, parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.errors import InputError
from evomorph.files import read_json

#: How a run's best robot is chosen; ``final_population.json`` records it as ``best_rule``.
BEST_RULE = "fittest of the final generation"


@dataclass(frozen=True)
class Robot:
    """A robot to evaluate: its body tree and the CPG weights of its brain."""

    body: BodyNode
    brain: CpgWeights

    def to_dict(self) -> dict[str, Any]:
        """Robot JSON: ``{"body": ..., "brain": ...}`` (what `robot_from_dict` reads)."""
        return {"body": self.body.to_dict(), "brain": self.brain.to_dict()}


def _placed_body(tree: BodyNode) -> Body:
    """``tree`` placed on the grid; `InputError` where two modules share a cell."""
    try:
        return place(tree)
    except BodyError as exc:
        raise InputError(f"body: {exc}") from None


def robot_from_dict(data: Any, *, rng: np.random.Generator | None = None) -> Robot:
    """A `Robot` from ``{"body": <body JSON>, "brain": <CpgWeights JSON>}``, or from a bare body
    JSON when ``rng`` is given (its CPG weights are then drawn with `CpgWeights.random`; a
    robot file without a brain also takes random weights from ``rng``)."""
    if not isinstance(data, dict):
        raise InputError(f"a robot must be a JSON object, got {type(data).__name__}")
    if "body" in data:
        unknown = set(data) - {"body", "brain"}
        if unknown:
            raise InputError(f"unknown robot key(s) {sorted(unknown)}; allowed: body, brain")
        tree = parse_body(data["body"])
        brain_data = data.get("brain")
    else:
        tree = parse_body(data)
        brain_data = None
    if brain_data is None:
        if rng is None:
            raise InputError(
                "no 'brain' given: use {'body': ..., 'brain': ...} or draw random CPG weights "
                "(--random-brain SEED)"
            )
        return Robot(tree, CpgWeights.random(_placed_body(tree), rng))
    brain = CpgWeights.from_dict(brain_data)
    brain.check_matches(_placed_body(tree))
    return Robot(tree, brain)


def load_robot(path: str | Path, *, rng: np.random.Generator | None = None) -> Robot:
    """A `Robot` from a JSON file (see `robot_from_dict`); errors name the file."""
    data = read_json(path)
    try:
        return robot_from_dict(data, rng=rng)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None


def load_robot_body(path: str | Path) -> BodyNode:
    """The body of a robot JSON file, or of a bare body JSON file (a brain is not read
    beyond its key); errors name the file."""
    data = read_json(path)
    try:
        if not isinstance(data, dict):
            raise InputError(f"a robot must be a JSON object, got {type(data).__name__}")
        tree = parse_body(data.get("body", data))
        _placed_body(tree)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    return tree


def fittest(candidates: Sequence[tuple[float, int]]) -> int:
    """The index of the best of (fitness, id) pairs by `BEST_RULE`: the highest fitness
    (−inf for an invalid individual), the lowest id on a tie."""
    if not candidates:
        raise ValueError("no candidates")
    return min(range(len(candidates)), key=lambda i: (-candidates[i][0], candidates[i][1]))


def recorded_fitness(value: object, where: str) -> float:
    """A fitness as a run file writes it: a number, or null for an invalid individual (−inf)."""
    if value is None:
        return -math.inf
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}: 'fitness' must be a number or null, got {value!r}")
    return float(value)


@dataclass(frozen=True, kw_only=True)
class RecordedRobot:
    """A robot as a file records it: its body, its brain (None where the file has none), its
    recorded fitness (−inf: invalid, or none recorded), the file (``source``) and the entry in
    it (``where``, for messages: ``FILE: individuals[3]``)."""

    body: BodyNode
    brain: CpgWeights | None
    fitness: float
    source: str
    where: str

    @property
    def robot(self) -> Robot:
        """The robot (body and brain); `InputError` naming the entry when it has no brain."""
        if self.brain is None:
            raise InputError(f"{self.where}: a robot needs 'body' and 'brain' keys")
        return Robot(self.body, self.brain)


def _recorded(entry: Any, source: str, where: str) -> RecordedRobot:
    if not isinstance(entry, dict) or "body" not in entry:
        raise InputError(f"{where}: a robot needs 'body' and 'brain' keys")
    fitness = recorded_fitness(entry.get("fitness"), where)
    try:
        body = parse_body(entry["body"])
        brain = None
        if entry.get("brain") is not None:
            brain = CpgWeights.from_dict(entry["brain"])
            brain.check_matches(_placed_body(body))
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    return RecordedRobot(body=body, brain=brain, fitness=fitness, source=source, where=where)


def best_of_population(data: Mapping[str, Any], source: str) -> RecordedRobot:
    """The best robot (`BEST_RULE`) of a run's final population (``final_population.json``
    read as ``data``; ``source`` names the file in messages)."""
    rule = data.get("best_rule", BEST_RULE)
    if rule != BEST_RULE:
        raise InputError(f"{source}: best_rule {rule!r} is not evomorph's; allowed: {BEST_RULE!r}")
    individuals = data["individuals"]
    if not isinstance(individuals, list) or not individuals:
        raise InputError(f"{source}: 'individuals' must be a non-empty list")
    candidates = []
    for i, ind in enumerate(individuals):
        where = f"{source}: individuals[{i}]"
        if not isinstance(ind, dict):
            raise InputError(f"{where}: an individual must be a JSON object")
        key = ind.get("id", i)
        if isinstance(key, bool) or not isinstance(key, int):
            raise InputError(f"{where}: 'id' must be an integer, got {key!r}")
        candidates.append((recorded_fitness(ind.get("fitness"), where), key))
    index = fittest(candidates)
    return _recorded(individuals[index], source, f"{source}: individuals[{index}]")


def read_recorded_robot(path: str | Path) -> RecordedRobot:
    """The robot a file holds: a run's ``final_population.json`` (its best, `BEST_RULE`), or a
    robot JSON (``{"body", "brain"}``, an optional ``fitness``; its brain may be missing)."""
    source = str(path)
    data = read_json(path)
    if isinstance(data, dict) and "individuals" in data:
        return best_of_population(data, source)
    if isinstance(data, dict) and "body" in data:
        return _recorded(data, source, source)
    raise InputError(
        f"{source}: neither a final population ('individuals') nor a robot ('body', 'brain')"
    )
