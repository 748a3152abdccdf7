"""Selection of the steady-state (mu + lambda) EA, as Revolve's ``pyrevolve/evolution``.

Binary tournaments draw two contestants with replacement; the fitter wins, the first drawn
on a tie (``tournament_selection``). Picking several distinct individuals repeats whole
tournaments over the whole pool until the winner is one not picked yet
(``multiple_selection``): for two parents and for the mu survivors alike. NaN fitness counts
as −∞. All functions take indices into a fitness sequence and an explicit `random.Random`.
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


def select_distinct(fitness: Sequence[float], count: int, rng: random.Random) -> list[int]:
    """``count`` distinct winners of binary tournaments over all of ``fitness``, in the order
    won: a tournament whose winner was picked already is run again."""
    if not 0 <= count <= len(fitness):
        raise InputError(f"cannot select {count} distinct individuals from {len(fitness)}")
    chosen: list[int] = []
    taken = set()
    while len(chosen) < count:
        winner = binary_tournament(fitness, rng)
        if winner not in taken:
            taken.add(winner)
            chosen.append(winner)
    return chosen


def select_parents(fitness: Sequence[float], rng: random.Random) -> tuple[int, int]:
    """Two distinct parents, each the winner of a binary tournament over the population
    (the second tournament is repeated until its winner differs from the first)."""
    if len(fitness) < 2:
        raise InputError("selecting two distinct parents needs a population of at least 2")
    first, second = select_distinct(fitness, 2, rng)
    return first, second


def select_survivors(fitness: Sequence[float], count: int, rng: random.Random) -> list[int]:
    """``count`` distinct survivors of the mu + lambda pool (`select_distinct`): every
    tournament draws from the whole pool, and a survivor drawn again is drawn anew.
    Indices in the order chosen."""
    if not 0 <= count <= len(fitness):
        raise InputError(f"cannot select {count} survivors from a pool of {len(fitness)}")
    return select_distinct(fitness, count, rng)
