"""Shared fixtures. pytest puts this folder on sys.path (the folder of the rootdir's
conftest.py, in its default import mode), so the helper modules beside it import by name in
any test: ``named_bodies`` (bodies whose descriptors are known by hand) and
``synthetic_runs`` (evolution records for the analysis and workflow tests)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import pytest


@dataclass(frozen=True)
class Outcome:
    """What an evaluation returns, for runs of the EA without the simulator."""

    fitness: float
    valid: bool = True
    reason: str = ""


def _size_fitness(batch: Sequence) -> list[Outcome]:
    """More modules and larger own CPG weights score higher: deterministic and instant."""
    return [Outcome(body.count() + 0.1 * sum(brain.own)) for body, brain in batch]


@pytest.fixture
def size_fitness() -> Callable[[Sequence], list[Outcome]]:
    """A batch evaluator for `evomorph.evolution.evolve` without MuJoCo: fitness = number of
    modules + 0.1 · the sum of the own CPG weights."""
    return _size_fitness
