"""Brain CPPN decoder (SPEC.md §4–5): one own weight per actuator in `place(tree).actuators`
order, one coupling per `coupled_pairs` pair, w = 2·c − 1."""

from __future__ import annotations

import math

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
        # an output may mutate to identity (as in the reference), so only finiteness holds
        assert all(math.isfinite(w) for w in weights.own)
        assert all(math.isfinite(w) for _, _, w in weights.coupling)


def test_one_activation_step_queries_own_weights_then_pairs_with_lagging_hidden_values():
    # c = tanh(h), h = x1: one step per query, so each query sees the previous query's x1
    space = brain_space(reference_bugs=["one_activation_step"])
    node = {"aggregation": "sum", "bias": 0.0, "time_constant": 1.0}
    data = {
        "nodes": [
            {"key": 0, "activation": "tanh", "response": 1.0, "split_y": 1.0, **node},
            {"key": 1, "activation": "identity", "response": 1.0, "split_y": 0.5, **node},
        ],
        "connections": [
            {"in": -2, "out": 1, "innovation": 1, "weight": 1.0, "enabled": True},
            {"in": 1, "out": 0, "innovation": 2, "weight": 1.0, "enabled": True},
        ],
    }
    body = place(parse_body(SNAKE))
    queries = []

    def lagging(inputs):
        previous = queries[-1][1] if queries else 0.0
        queries.append(tuple(inputs))
        return [math.tanh(previous)]

    expected = develop_brain_cppn(lagging, body)
    assert develop_brain(space, space.from_dict(data, key=0), body) == expected
    cells = [m.cell for m in body.actuators]
    pairs = [(cells[i], cells[j]) for i, j in coupled_pairs(body)]
    assert [(q[1:4], q[4:7]) for q in queries] == [(c, c) for c in cells] + pairs
    # the default evaluation uses this query's x1
    plain = brain_space()
    current = develop_brain_cppn(lambda q: [math.tanh(q[1])], body)
    assert develop_brain(plain, plain.from_dict(data, key=0), body) == current != expected


def test_body_without_actuators_gets_an_empty_brain():
    space = brain_space()
    with neat_random(random_state_for(1, "empty")):
        genome = space.new_genome(0, 10)
    body = place(parse_body({"type": "core", "children": {"front": {"type": "brick"}}}))
    weights = develop_brain(space, genome, body)
    assert weights.own == () and weights.coupling == ()
    assert body.count(ModuleType.HINGE) == 0
