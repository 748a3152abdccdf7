"""Selection semantics of the (mu + lambda) EA (docs/method.md §10) and the crossover switch."""

from __future__ import annotations

import math
import random

import pytest

from evomorph.body.modules import ModuleType
from evomorph.errors import InputError
from evomorph.evolution.loop import _Run
from evomorph.evolution.selection import binary_tournament, select_parents, select_survivors
from evomorph.evolution.settings import EvolutionSettings
from evomorph.genome import body_space, neat_random
from evomorph.genome.neat_config import CppnSpace, random_state_for


def test_tournament_winner_is_the_fitter_of_two_draws_with_replacement():
    fitness = [3.0, -1.0, 7.0, 7.0, -math.inf, math.nan, 0.5]
    for seed in range(200):
        rng = random.Random(seed)
        twin = random.Random(seed)
        a, b = twin.randrange(len(fitness)), twin.randrange(len(fitness))
        winner = binary_tournament(fitness, rng)
        key = [(-math.inf if math.isnan(f) else f) for f in fitness]
        assert winner == (a if key[a] >= key[b] else b)  # ties: the first drawn
    # drawing with replacement: a one-candidate pool always returns it
    assert binary_tournament([1.0, 2.0], random.Random(0), candidates=[0]) == 0


def test_nan_and_minus_inf_lose_to_any_finite_fitness():
    for seed in range(200):
        twin = random.Random(seed)
        a, b = twin.randrange(3), twin.randrange(3)
        w = binary_tournament([math.nan, -math.inf, -1e9], random.Random(seed))
        assert w == (2 if 2 in (a, b) else a)  # NaN and -inf tie (both -inf): first drawn
    rng = random.Random(1)
    wins = [binary_tournament([math.nan, 0.0], rng) for _ in range(400)]
    assert 40 < wins.count(0) < 160  # NaN wins only when drawn twice (1/4)


def test_parents_are_distinct_tournament_winners():
    fitness = [float(i % 5) for i in range(10)]
    for seed in range(300):
        rng = random.Random(seed)
        twin = random.Random(seed)
        first, second = select_parents(fitness, rng)
        assert first != second
        assert first == binary_tournament(fitness, twin)
        while (w := binary_tournament(fitness, twin)) == first:
            pass
        assert second == w
    # even when every fitness is equal (or invalid), two different parents come back
    assert len(set(select_parents([-math.inf] * 2, random.Random(3)))) == 2
    with pytest.raises(InputError):
        select_parents([1.0], random.Random(0))


def test_survivors_are_distinct_tournament_winners_over_the_whole_pool():
    n, mu = 15, 10
    fitness = [float(i) for i in range(n)]
    truncation = set(range(n - mu, n))
    differs = 0
    for seed in range(100):
        chosen = select_survivors(fitness, mu, random.Random(seed))
        assert len(chosen) == mu == len(set(chosen))
        differs += set(chosen) != truncation
        # replay (Revolve's multiple_selection): every tournament draws two of all n, with
        # replacement; a winner already chosen is discarded and the tournament run again
        twin = random.Random(seed)
        replay: list[int] = []
        while len(replay) < mu:
            a, b = twin.randrange(n), twin.randrange(n)
            w = a if fitness[a] >= fitness[b] else b
            if w not in replay:
                replay.append(w)
        assert chosen == replay
    assert differs > 50  # weaker individuals survive sometimes: not truncation
    # the best is kept far more often than the worst
    best = sum(n - 1 in select_survivors(fitness, mu, random.Random(s)) for s in range(200))
    worst = sum(0 in select_survivors(fitness, mu, random.Random(s)) for s in range(200))
    assert best > worst
    assert sorted(select_survivors(fitness, n, random.Random(0))) == list(range(n))
    with pytest.raises(InputError):
        select_survivors(fitness, n + 1, random.Random(0))


def test_survivor_draws_by_hand():
    """Two survivors of a pool with fitness [0, 1, 2], the contestants scripted: (2, 2) → 2;
    (2, 0) → 2 again, already chosen, discarded; (0, 1) → 1. Every draw is from all three
    (a pool that winners leave would draw the second tournament from {0, 1} only)."""

    class Scripted(random.Random):
        def __init__(self, draws):
            super().__init__(0)
            self.draws = list(draws)

        def randrange(self, n):  # type: ignore[override]
            assert n == 3  # always the whole pool
            return self.draws.pop(0)

    rng = Scripted([2, 2, 2, 0, 0, 1])
    assert select_survivors([0.0, 1.0, 2.0], 2, rng) == [2, 1]
    assert rng.draws == []


def _genome_shape(genome) -> tuple:
    return tuple((k, cg.innovation) for k, cg in genome.connections.items())


def test_crossover_takes_structure_from_the_fitter_parent_and_copy_is_exact():
    space = body_space((ModuleType.BRICK, ModuleType.HINGE))
    with neat_random(random_state_for(2, "xover")):
        g1, g2 = space.new_genome(1, 40), space.new_genome(2, 40)
        assert _genome_shape(g1) != _genome_shape(g2)
        child = space.crossover(g1, 5.0, g2, 1.0, key=3)
        other = space.crossover(g1, 1.0, g2, 5.0, key=4)
    # disjoint and excess genes come from the fitter parent only
    assert set(child.connections) <= set(g1.connections)
    assert set(other.connections) <= set(g2.connections)
    assert set(child.nodes) == set(g1.nodes) and set(other.nodes) == set(g2.nodes)
    copy = space.copy(g2, key=9)
    assert CppnSpace.to_dict(copy) == CppnSpace.to_dict(g2) and copy.key == 9
    copy.connections[next(iter(copy.connections))].weight += 1.0
    assert CppnSpace.to_dict(copy) != CppnSpace.to_dict(g2)  # a deep copy


class _Outcome:
    def __init__(self, fitness: float) -> None:
        self.fitness, self.valid, self.reason = fitness, True, ""


def _fitness_of_size(batch):
    """Test-only deterministic fitness: more modules and larger own weights score higher."""
    return [_Outcome(body.count() + 0.1 * sum(brain.own)) for body, brain in batch]


@pytest.mark.parametrize("crossover", [False, True])
def test_crossover_switch_in_the_loop(tmp_path, crossover):
    """Reference bug copy_parent_1: every child is parent 1's genomes plus one mutation (at
    most one new node, which replaces the link it splits by two, or one new link); without
    it: NEAT crossover of both."""
    settings = EvolutionSettings(
        population_size=8, offspring_size=30, generations=1, seed=4,
        reference_bugs=() if crossover else ("copy_parent_1",), initial_mutations=25,
    )  # fmt: skip
    assert settings.crossover is crossover
    run = _Run(settings, _fitness_of_size, tmp_path, {})
    run.population = run._initial()
    run._evaluate(run.population)
    by_id = {ind.id: ind for ind in run.population}
    children = run._offspring(1)
    from_second = 0
    for child in children:
        p1, p2 = by_id[child.parent1], by_id[child.parent2]
        assert p1.id != p2.id
        for attr in ("body_genome", "brain_genome"):
            c, a, b = getattr(child, attr), getattr(p1, attr), getattr(p2, attr)
            extra_c = set(c.connections) - set(a.connections)
            missing_c = set(a.connections) - set(c.connections)
            extra_n = set(c.nodes) - set(a.nodes)
            if not crossover:
                assert set(a.nodes) <= set(c.nodes) and len(extra_n) <= 1
                assert len(extra_c) <= 1 + len(extra_n) and len(missing_c) <= len(extra_n)
            else:
                from_second += bool(set(c.connections) & (set(b.connections) - set(a.connections)))
    if crossover:
        assert from_second > 0  # genes of parent 2 show up
