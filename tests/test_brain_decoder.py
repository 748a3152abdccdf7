"""Brain CPPN decoder (SPEC.md §4–5): one own weight per actuator in `place(tree).actuators`
order, one coupling per `coupled_pairs` pair, w = 2·c − 1."""

from __future__ import annotations

import math

import neat
import pytest

from evomorph.body.grid import place
from evomorph.body.modules import ModuleType
from evomorph.body.tree import parse_body
from evomorph.brain.weights import coupled_pairs
from evomorph.genome import brain_space, develop_brain, neat_random
from evomorph.genome.brain_cppn import develop_brain_cppn
from evomorph.genome.neat_config import random_state_for

SNAKE = {
    "type": "core",
    "children": {
        "front": {
            "type": "hinge",
            "children": {
                "front": {
                    "type": "hinge",
                    "orientation": 90,
                    "children": {"front": {"type": "linear_actuator"}},
                }
            },
        },
        "left": {"type": "hinge"},
        "right": {"type": "brick", "children": {"front": {"type": "hinge"}}},
    },
}


def test_queries_use_actuator_cells_and_map_c_to_2c_minus_1():
    body = place(parse_body(SNAKE))
    queries = []

    def cppn(inputs):
        queries.append(tuple(inputs))
        # c depends on both cells, so the mapping can be checked per query
        return [math.tanh(0.1 * inputs[1] + 0.2 * inputs[2] + 0.3 * inputs[4] - 0.4 * inputs[5])]

    weights = develop_brain_cppn(cppn, body)
    cells = [m.cell for m in body.actuators]
    pairs = coupled_pairs(body)
    assert len(weights.own) == len(cells) == 5
    assert [(i, j) for i, j, _ in weights.coupling] == list(pairs)
    weights.check_matches(body)
    own_queries = [q for q in queries if q[1:4] == q[4:7]]
    assert [q[1:4] for q in own_queries] == cells
    for w, c in zip(weights.own, cells, strict=True):
        expected = 2 * math.tanh(0.1 * c[0] + 0.2 * c[1] + 0.3 * c[0] - 0.4 * c[1]) - 1
        assert w == pytest.approx(expected, abs=1e-15)
    for i, j, w in weights.coupling:
        a, b = cells[i], cells[j]
        expected = 2 * math.tanh(0.1 * a[0] + 0.2 * a[1] + 0.3 * b[0] - 0.4 * b[1]) - 1
        assert w == pytest.approx(expected, abs=1e-15)
    assert all(q[0] == 1.0 for q in queries)


def test_random_brain_genomes_fit_their_bodies_and_stay_in_range():
    space = brain_space()
    assert space.config.num_inputs == 7 and space.config.num_outputs == 1
    body = place(parse_body(SNAKE))
    with neat_random(random_state_for(5, "brain-test")):
        genomes = [space.new_genome(k, 30) for k in range(50)]
    for genome in genomes:
        weights = develop_brain(space, genome, body)
        weights.check_matches(body)
        assert all(-3.0 < w <= 1.0 for w in weights.own)
        assert all(-3.0 < w <= 1.0 for _, _, w in weights.coupling)


def test_compiled_cppn_matches_neat_pythons_network():
    space = brain_space()

    class _Config:
        genome_config = space.config

    with neat_random(random_state_for(9, "ff-test")):
        genomes = [space.new_genome(k, 60) for k in range(40)]
    assert any(len(g.nodes) > 1 for g in genomes)  # hidden nodes were added
    for genome in genomes:
        net = neat.nn.FeedForwardNetwork.create(genome, _Config)
        cppn = space.compile(genome)
        for x in ((1.0, 0, 0, 0, 0, 0, 0), (1.0, 1, -2, 0, 3, 1, -1), (1.0, -1, 2, 1, 0, 0, 1)):
            assert cppn(x) == net.activate(x)


def test_body_without_actuators_gets_an_empty_brain():
    space = brain_space()
    with neat_random(random_state_for(1, "empty")):
        genome = space.new_genome(0, 10)
    body = place(parse_body({"type": "core", "children": {"front": {"type": "brick"}}}))
    weights = develop_brain(space, genome, body)
    assert weights.own == () and weights.coupling == ()
    assert body.count(ModuleType.HINGE) == 0
