"""Selection of the steady-state (mu + lambda) EA (SPEC.md §8).

Binary tournaments draw two contestants with replacement; the fitter wins, the first drawn
on a tie. NaN fitness counts as −∞. All functions take indices into a fitness sequence and
an explicit `random.Random`.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence

from evomorph.errors import InputError


def _key(value: float) -> float:
    return -math.inf if math.isnan(value) else value


def binary_tournament(
    fitness: Sequence[float], rng: random.Random, candidates: Sequence[int] | None = None
) -> int:
    """The winner (an index into ``fitness``) of one binary tournament among ``candidates``
    (default: all)."""
    pool = range(len(fitness)) if candidates is None else candidates
    if not pool:
        raise InputError("a tournament needs at least one candidate")
    a = pool[rng.randrange(len(pool))]
    b = pool[rng.randrange(len(pool))]
    return a if _key(fitness[a]) >= _key(fitness[b]) else b


def select_parents(fitness: Sequence[float], rng: random.Random) -> tuple[int, int]:
    """Two distinct parents, each the winner of a binary tournament over the population
    (the second tournament is repeated until its winner differs from the first)."""
    if len(fitness) < 2:
        raise InputError("selecting two distinct parents needs a population of at least 2")
    first = binary_tournament(fitness, rng)
    while True:
        second = binary_tournament(fitness, rng)
        if second != first:
            return first, second


def select_survivors(fitness: Sequence[float], count: int, rng: random.Random) -> list[int]:
    """``count`` distinct survivors by repeated binary tournaments over the pool; each winner
    leaves the pool. Indices in the order chosen."""
    if not 0 <= count <= len(fitness):
        raise InputError(f"cannot select {count} survivors from a pool of {len(fitness)}")
    remaining = list(range(len(fitness)))
    chosen: list[int] = []
    while len(chosen) < count:
        winner = binary_tournament(fitness, rng, remaining)
        remaining.remove(winner)
        chosen.append(winner)
    return chosen
