"""Selection semantics of the (mu + lambda) EA (docs/method.md §10) and the crossover switch."""

from __future__ import annotations

import json
import math
import random

import pytest

from evomorph.body.modules import ModuleType
from evomorph.errors import InputError
from evomorph.evolution import evolve
from evomorph.evolution.selection import binary_tournament, select_parents, select_survivors
from evomorph.evolution.settings import EvolutionSettings
from evomorph.genome import body_space, neat_random
from evomorph.genome.operators import CppnSpace, random_state_for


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


def _genomes(run_dir) -> dict[int, dict]:
    """id -> the final population's individuals (genomes, parents) of a run directory."""
    final = json.loads((run_dir / "final_population.json").read_text())
    return {ind["id"]: ind for ind in final["individuals"]}


def _links(genome: dict) -> set[tuple[int, int]]:
    return {(c["in"], c["out"]) for c in genome["connections"]}


def _nodes(genome: dict) -> set[int]:
    return {n["key"] for n in genome["nodes"]}


@pytest.mark.parametrize("crossover", [False, True])
def test_crossover_switch_in_the_loop(tmp_path, crossover, size_fitness):
    """Reference bug copy_parent_1: every child is parent 1's genomes plus one mutation (at
    most one new node, which replaces the link it splits by two, or one new link); without
    it: NEAT crossover of both. Parents: generation 0, the final population of the same run
    stopped there; children: the final population's individuals born in generation 1."""

    def settings(generations: int) -> EvolutionSettings:
        return EvolutionSettings(
            population_size=8, offspring_size=30, generations=generations, seed=4,
            reference_bugs=() if crossover else ("copy_parent_1",), initial_mutations=25,
        )  # fmt: skip

    assert settings(1).crossover is crossover
    evolve(settings(0), size_fitness, tmp_path / "initial")
    evolve(settings(1), size_fitness, tmp_path / "run")
    by_id = _genomes(tmp_path / "initial")
    children = [i for i in _genomes(tmp_path / "run").values() if i["generation"] == 1]
    assert len(children) >= 4  # most of the 8 survivors are among the 30 children
    from_second = 0
    for child in children:
        p1, p2 = by_id[child["parent1"]], by_id[child["parent2"]]
        assert p1["id"] != p2["id"]
        for attr in ("body_genome", "brain_genome"):
            c, a, b = child[attr], p1[attr], p2[attr]
            extra_c = _links(c) - _links(a)
            missing_c = _links(a) - _links(c)
            extra_n = _nodes(c) - _nodes(a)
            if not crossover:
                assert _nodes(a) <= _nodes(c) and len(extra_n) <= 1
                assert len(extra_c) <= 1 + len(extra_n) and len(missing_c) <= len(extra_n)
            else:
                from_second += bool(_links(c) & (_links(b) - _links(a)))
    if crossover:
        assert from_second > 0  # genes of parent 2 show up
