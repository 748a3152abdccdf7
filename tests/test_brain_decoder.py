"""Brain CPPN decoder: one own weight per actuator in `place(tree).actuators` order, one
coupling per `coupled_pairs` pair, w = 2·c − 1; the CPPN sees Revolve's substrate coordinates
and the pairs follow Revolve's SDF actuator order."""

from __future__ import annotations

import math

import numpy as np
import pytest

from evomorph.body.grid import place
from evomorph.body.modules import ModuleType
from evomorph.body.tree import parse_body
from evomorph.brain.weights import CpgWeights, coupled_pairs, sdf_order, substrate
from evomorph.errors import InputError
from evomorph.genome import brain_space, develop_brain, neat_random
from evomorph.genome.brain_cppn import develop_brain_cppn
from evomorph.genome.operators import random_state_for
from evomorph.sim.random_bodies import random_body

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


def test_queries_use_substrate_coordinates_and_map_c_to_2c_minus_1():
    body = place(parse_body(SNAKE))
    queries = []

    def cppn(inputs):
        queries.append(tuple(inputs))
        # c depends on both cells, so the mapping can be checked per query
        return [math.tanh(0.1 * inputs[1] + 0.2 * inputs[2] + 0.3 * inputs[4] - 0.4 * inputs[5])]

    weights = develop_brain_cppn(cppn, body)
    cells = [substrate(m.cell) for m in body.actuators]
    pairs = coupled_pairs(body)
    assert len(weights.own) == len(cells) == 5
    assert [(i, j) for i, j, _ in weights.coupling] == list(pairs)
    weights.check_matches(body)
    # own weights first, queried (x, y, z, x, y, z) in the reference's actuator order, then
    # each pair (first, second) in the reference's order
    order = sdf_order(body)
    assert [q[1:] for q in queries] == [cells[k] * 2 for k in order] + [
        cells[i] + cells[j] for i, j in pairs
    ]
    for w, c in zip(weights.own, cells, strict=True):
        expected = 2 * math.tanh(0.1 * c[0] + 0.2 * c[1] + 0.3 * c[0] - 0.4 * c[1]) - 1
        assert w == pytest.approx(expected, abs=1e-15)
    for i, j, w in weights.coupling:
        a, b = cells[i], cells[j]
        expected = 2 * math.tanh(0.1 * a[0] + 0.2 * a[1] + 0.3 * b[0] - 0.4 * b[1]) - 1
        assert w == pytest.approx(expected, abs=1e-15)
    assert all(q[0] == 1.0 for q in queries)


#: Core: front brick (0,1,0) → its right hinge P (1,1,0); right hinge Q (1,0,0); back hinge
#: R (0,−1,0); left brick rolled 90° (−1,0,0) → its right hinge T, which the roll sends down:
#: F = −x, U = F × U = +y, R = F × U = −z, so T sits at (−1,0,−1).
ORDERED = {
    "type": "core",
    "children": {
        "front": {"type": "brick", "children": {"right": {"type": "hinge"}}},
        "right": {"type": "hinge"},
        "back": {"type": "hinge"},
        "left": {"type": "brick", "orientation": 90, "children": {"right": {"type": "hinge"}}},
    },
}


def test_reference_actuator_order_substrate_and_pairs_by_hand():
    body = place(parse_body(ORDERED))
    # evomorph numbers breadth first, core slots back, front, right, left: R, Q, P, T
    assert [m.path for m in body.actuators] == [
        "children.back",
        "children.right",
        "children.front.children.right",
        "children.left.children.right",
    ]
    # Revolve's SDF lists servomotors depth first, slots back, front, right, left: R, P, Q, T
    assert sdf_order(body) == (0, 2, 1, 3)
    # substrate = (forward, right, down) = (y, x, −z); by Revolve's update_substrate rules:
    # Q in the core's RIGHT slot → (0,1,0); R in BACK → (−1,0,0); P: FORWARD then RIGHT →
    # (1,1,0); T: LEFT (0,−1,0), then the rolled brick's RIGHT slot: R_z(−90)·R_x(90)·(0,1,0)
    # = (0,0,1) → (0,−1,1)
    substrates = [substrate(m.cell) for m in body.actuators]
    assert substrates == [(-1, 0, 0), (0, 1, 0), (1, 1, 0), (0, -1, 1)]
    # Manhattan ≤ 2: R–Q (2), P–Q (1); not R–P (3), Q–T (3), R–T (3), P–T (4). The first of
    # each pair comes first in the SDF order: (R, Q) = (0, 1), (P, Q) = (2, 1)
    assert coupled_pairs(body) == ((0, 1), (2, 1))
    CpgWeights(own=(0.0,) * 4, coupling=((0, 1, 0.1), (2, 1, 0.3))).check_matches(body)
    with pytest.raises(InputError, match="reference's actuator order"):
        CpgWeights(own=(0.0,) * 4, coupling=((1, 0, 0.1), (1, 2, 0.3))).check_matches(body)
    with pytest.raises(InputError, match="two different oscillators"):
        CpgWeights(own=(0.0,) * 2, coupling=((1, 1, 0.1),))


def _rz(quarter_turns: int) -> np.ndarray:
    c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][quarter_turns % 4]
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _rx(quarter_turns: int) -> np.ndarray:
    c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][quarter_turns % 4]
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


#: Revolve's slot index → rotation about z of its step (BACK 180°, FORWARD 0, RIGHT 90, LEFT −90).
_SLOT_TURN = {"back": 2, "front": 0, "right": 1, "left": -1}


def _revolve_servos(node, coords=(0, 0, 0), rotation=None, path=""):
    """Servomotors as Revolve's SDF lists them, with their substrate coordinates: an
    independent re-statement of its update_substrate and SDF builder rules."""
    rotation = np.eye(3, dtype=int) if rotation is None else rotation
    rotation = rotation @ _rx(node.orientation // 90)
    out = []
    for slot in ("back", "front", "right", "left"):
        if slot not in node.children:
            continue
        child = node.children[slot]
        slot_rotation = rotation @ _rz(_SLOT_TURN[slot])
        cell = tuple(int(v) for v in np.add(coords, slot_rotation @ (1, 0, 0)))
        child_path = f"{path}.children.{slot}" if path else f"children.{slot}"
        if child.type in (ModuleType.HINGE, ModuleType.LINEAR_ACTUATOR):
            out.append((child_path, cell))
        out.extend(_revolve_servos(child, cell, slot_rotation, child_path))
    return out


def test_order_and_substrate_match_revolves_rules_on_random_bodies():
    rng = np.random.default_rng(11)
    for _ in range(60):
        tree = random_body(rng, modules=int(rng.integers(2, 11)))
        body = place(tree)
        servos = _revolve_servos(tree)
        assert [body.actuators[k].path for k in sdf_order(body)] == [p for p, _ in servos]
        by_path = {m.path: m for m in body.actuators}
        assert [substrate(by_path[p].cell) for p, _ in servos] == [c for _, c in servos]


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
    cells = [substrate(m.cell) for m in body.actuators]
    own = [(cells[k], cells[k]) for k in sdf_order(body)]
    pairs = [(cells[i], cells[j]) for i, j in coupled_pairs(body)]
    assert [(q[1:4], q[4:7]) for q in queries] == own + pairs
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
