"""Robots to render, read from robot JSON files or runs' ``final_population.json``, with their
recorded fitness, and ranked fittest first."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from evomorph.errors import InputError
from evomorph.files import read_json
from evomorph.sim.evaluator import Robot, robot_from_dict


@dataclass(frozen=True, kw_only=True)
class RankedRobot:
    """A robot read from a file, with its recorded fitness (−inf when unknown/invalid)."""

    robot: Robot
    fitness: float
    source: str
    label: str = ""


def _fitness_of(entry: dict, where: str) -> float:
    value = entry.get("fitness")
    if value is None:
        return -math.inf
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}: 'fitness' must be a number or null, got {value!r}")
    return float(value)


def _robot_of(entry: Any, where: str) -> Robot:
    if not isinstance(entry, dict) or "body" not in entry or "brain" not in entry:
        raise InputError(f"{where}: a robot needs 'body' and 'brain' keys")
    try:
        return robot_from_dict({"body": entry["body"], "brain": entry["brain"]})
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def load_ranked_robots(paths: Sequence[str | Path]) -> list[RankedRobot]:
    """Robots from robot JSON files (``{"body", "brain"}``, optional ``fitness``) or from runs'
    ``final_population.json`` (its ``best``, else its fittest individual), in input order."""
    out = []
    for path in map(Path, paths):
        data = read_json(path)
        if isinstance(data, dict) and "individuals" in data:
            entry = data.get("best")
            where = f"{path}: best"
            if entry is None:
                people = data["individuals"]
                if not isinstance(people, list) or not people:
                    raise InputError(f"{path}: 'individuals' must be a non-empty list")
                scores = [_fitness_of(p, f"{path}: individuals[{i}]") for i, p in enumerate(people)]
                index = int(np.argmax(scores))
                entry, where = people[index], f"{path}: individuals[{index}]"
        else:
            entry, where = data, str(path)
        if not isinstance(entry, dict):
            raise InputError(f"{where}: a robot must be a JSON object")
        out.append(
            RankedRobot(
                robot=_robot_of(entry, where), fitness=_fitness_of(entry, where), source=str(path)
            )
        )
    return out


def rank(robots: Sequence[RankedRobot]) -> list[RankedRobot]:
    """Fittest first; ties keep input order."""
    order = sorted(range(len(robots)), key=lambda i: (-robots[i].fitness, i))
    return [robots[i] for i in order]
