"""Robots to render, read from robot JSON files or runs' ``final_population.json`` (its best,
`evomorph.robot.BEST_RULE`: the robot the best-morphologies figure draws), with their recorded
fitness, and ranked fittest first."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from evomorph.robot import Robot, read_recorded_robot


@dataclass(frozen=True, kw_only=True)
class RankedRobot:
    """A robot read from a file, with its recorded fitness (−inf when unknown/invalid)."""

    robot: Robot
    fitness: float
    source: str


def load_ranked_robots(paths: Sequence[str | Path]) -> list[RankedRobot]:
    """Robots from robot JSON files (``{"body", "brain"}``, optional ``fitness``) or from runs'
    ``final_population.json`` (its best), in input order (`evomorph.robot.read_recorded_robot`)."""
    out = []
    for path in paths:
        recorded = read_recorded_robot(path)
        out.append(
            RankedRobot(robot=recorded.robot, fitness=recorded.fitness, source=recorded.source)
        )
    return out


def rank(robots: Sequence[RankedRobot]) -> list[RankedRobot]:
    """Fittest first; ties keep input order."""
    order = sorted(range(len(robots)), key=lambda i: (-robots[i].fitness, i))
    return [robots[i] for i in order]
