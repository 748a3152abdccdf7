"""Body CPPN decoder (pyrevolve/genotype/cppnneat/body/develop.py): breadth-first growth,
slot order, the reference's query coordinates, occupancy, the 10-module cap, argmin choices,
rotation, and which module types a condition allows."""

from __future__ import annotations

import math

import pytest

from evomorph.body.grid import place
from evomorph.body.modules import MAX_MODULES, ModuleType
from evomorph.body.tree import BodyNode, parse_body
from evomorph.errors import InputError
from evomorph.genome import body_output_names, body_space, develop_body, neat_random
from evomorph.genome.body_cppn import develop_cppn
from evomorph.genome.operators import CppnOperators, random_state_for

B, H, LA = ModuleType.BRICK, ModuleType.HINGE, ModuleType.LINEAR_ACTUATOR
DEFAULT = (B, H)
WITH_LA = (B, H, LA)


class FakeCppn:
    """Returns fixed outputs (or a function of the inputs) and records every query."""

    def __init__(self, outputs):
        self.outputs = outputs
        self.queries: list[tuple[float, ...]] = []

    def __call__(self, inputs):
        self.queries.append(tuple(inputs))
        return list(self.outputs(inputs) if callable(self.outputs) else self.outputs)


def brick(*, rot90: bool = False, **children: BodyNode) -> BodyNode:
    return BodyNode(type=B, orientation=90 if rot90 else 0, children=children)


def test_output_layout_follows_the_condition():
    assert body_output_names(DEFAULT) == ("empty", "brick", "hinge", "rot0", "rot90")
    assert body_output_names(WITH_LA) == (
        "empty", "brick", "hinge", "rot0", "rot90", "linear_actuator"
    )  # fmt: skip
    assert body_output_names((B, LA)) == ("empty", "brick", "rot0", "rot90", "linear_actuator")
    assert body_space(DEFAULT).config.num_outputs == 5
    assert body_space(WITH_LA).config.num_outputs == 6
    assert body_space(DEFAULT).config.num_inputs == 5
    with pytest.raises(InputError):
        body_output_names(())


def _reference_cells(n_core=4, n_brick=3):
    """The cells develop.py visits when every slot gets a brick: its own frame (core forward
    (0, −1, 0), up (0, 0, 1)) and its `_rotate(a, b, k)` (a turned k quarter turns about b),
    slot → quarter turns 0 → 2, 1 → 0, 2 → 3, 3 → 1; breadth first, 10 modules at most."""

    def rotate(a, b, k):
        cos, sin = ((1, 0), (0, 1), (-1, 0), (0, -1))[k]
        cross = (b[1] * a[2] - b[2] * a[1], b[2] * a[0] - b[0] * a[2], b[0] * a[1] - b[1] * a[0])
        dot = sum(x * y for x, y in zip(a, b, strict=True))
        return tuple(a[i] * cos + cross[i] * sin + b[i] * dot * (1 - cos) for i in range(3))

    turns = {0: 2, 1: 0, 2: 3, 3: 1}
    queue, cells, parts = [((0, 0, 0), (0, -1, 0), (0, 0, 1), range(4))], [], 1
    while queue:
        position, forward, up, slots = queue.pop(0)
        for slot in slots:
            if parts >= MAX_MODULES:
                break
            direction = rotate(forward, up, turns[slot])
            cell = tuple(p + d for p, d in zip(position, direction, strict=True))
            cells.append(cell)
            queue.append((cell, direction, up, range(1, 4)))
            parts += 1
    return cells


def test_all_bricks_grow_breadth_first_in_the_references_slot_order_up_to_the_cap():
    # brick has the smallest output, rot0 < rot90: core back, front, right, left; then the
    # back brick's front, right, left; then the front brick's front and right -> 10 modules.
    cppn = FakeCppn([1.0, 0.0, 1.0, 0.0, 1.0])
    body = develop_cppn(cppn, DEFAULT)
    expected = BodyNode(
        type=ModuleType.CORE,
        children={
            "back": brick(front=brick(), right=brick(), left=brick()),
            "front": brick(front=brick(), right=brick()),
            "right": brick(),
            "left": brick(),
        },
    )
    assert body == expected
    assert body.count() == MAX_MODULES
    # evomorph's cells: core slots, then the back brick's, then the front brick's ...
    grown = [m.cell for m in place(body).modules[1:]]
    assert grown[:4] == [(0, -1, 0), (0, 1, 0), (1, 0, 0), (-1, 0, 0)]
    assert grown[4:7] == [(0, -2, 0), (-1, -1, 0), (1, -1, 0)]
    assert grown[7:] == [(0, 2, 0), (1, 1, 0)]
    # ... and the CPPN sees them in the reference's frame, in the reference's order
    cells = [q[1:4] for q in cppn.queries]
    assert cells == [(-x, -y, z) for x, y, z in grown] == _reference_cells()
    assert [q[0] for q in cppn.queries] == [1.0] * 9  # the bias input
    assert [q[4] for q in cppn.queries] == [1, 1, 1, 1, 2, 2, 2, 2, 2]  # depth


def test_a_cell_said_empty_stays_occupied_and_is_never_queried_again():
    # empty wins where the queried y < −0.5 (evomorph's y > 0.5), else brick; so the cells
    # (0,1,0) and (1,1,0) of evomorph's grid are empty.
    def outputs(inputs):
        y = inputs[2]
        return [math.tanh(y), math.tanh(-0.5), 1.0, 0.0, 1.0]

    cppn = FakeCppn(outputs)
    body = develop_cppn(cppn, DEFAULT)
    cells = [(-q[1], -q[2], q[3]) for q in cppn.queries]
    assert len(cells) == len(set(cells))
    placed = {m.cell for m in place(body).modules}
    assert (0, 1, 0) not in placed and (0, 1, 0) in cells
    # (1, -1, 0) is the left slot of the back brick and the right slot of the right brick:
    # the second visit must skip it without a query.
    assert cells.count((1, -1, 0)) == 1
    assert "front" not in body.children


def test_hinge_slot_and_rotation():
    # hinge everywhere, rot90: a chain of hinges out of each core face (front slot only)
    cppn = FakeCppn([1.0, 1.0, 0.0, 1.0, 0.0])
    body = develop_cppn(cppn, DEFAULT)
    placed = place(body)
    assert placed.count(H) == MAX_MODULES - 1
    assert all(m.orientation == 90 for m in placed.modules[1:])
    assert all(len(m.children) <= 1 for m in placed.modules[1:])
    # a rotated brick turns its left/right slots up/down: the body becomes 3D
    body3d = develop_cppn(FakeCppn([1.0, 0.0, 1.0, 1.0, 0.0]), DEFAULT)
    assert any(m.cell[2] != 0 for m in place(body3d).modules)


def test_the_smallest_output_wins_ties_go_first_and_nan_wins_only_first():
    # the reference takes list.index(min(list)) for the type and for the rotation
    body = develop_cppn(FakeCppn([0.5, 0.2, 0.9, 1.0, -1.0]), DEFAULT)
    assert {(n.type, n.orientation) for n in body.walk()} == {(ModuleType.CORE, 0), (B, 90)}
    assert develop_cppn(FakeCppn([0.5, 0.5, 0.5, 0.0, 0.0]), DEFAULT).count() == 1
    assert develop_cppn(FakeCppn([math.nan, 0.1, 0.0, 0.0, 0.0]), DEFAULT).count() == 1
    body = develop_cppn(FakeCppn([0.1, math.nan, 0.0, 0.0, math.nan]), DEFAULT)
    assert {(n.type, n.orientation) for n in body.walk()} == {(ModuleType.CORE, 0), (H, 0)}


def test_no_linear_actuator_unless_the_condition_allows_it():
    # the LA's output is the reference's outputs[5], after the rotations
    assert all(n.type is not LA for n in develop_cppn(FakeCppn([1, 1, 1, 0, 1]), DEFAULT).walk())
    la = develop_cppn(FakeCppn([1, 1, 1, 0, 1, 0]), WITH_LA)
    assert place(la).count(LA) == MAX_MODULES - 1
    # random genomes of each space
    for modules, allowed in ((DEFAULT, False), ((B,), False), (WITH_LA, True)):
        space = body_space(modules)
        counts = []
        with neat_random(random_state_for(7, f"test-{len(modules)}")):
            for key in range(150):
                body = develop_body(space, space.new_genome(key, 30), modules)
                counts.append(place(body).count(LA))
                assert all(n.type in (ModuleType.CORE, *modules) for n in body.walk())
        assert (sum(counts) > 0) is allowed


def test_random_genomes_decode_to_valid_trees_that_place_where_the_decoder_grew_them():
    space = body_space(WITH_LA)
    with neat_random(random_state_for(3, "test-random")):
        genomes = [space.new_genome(k, 20) for k in range(100)]
    for genome in genomes:
        body = develop_body(space, genome, WITH_LA)
        assert 1 <= body.count() <= MAX_MODULES
        assert parse_body(body.to_dict()) == body
        placed = place(body)  # raises on two modules in one cell
        assert len(placed.cells) == body.count()
        # decoding is a pure function of the genome
        assert develop_body(space, genome, WITH_LA) == body


def test_neat_random_isolates_the_global_stream():
    import random

    random.seed(123)
    expected = random.random()
    random.seed(123)
    space = body_space(DEFAULT, CppnOperators())
    with neat_random(random_state_for(1, "x")) as after:
        space.new_genome(0, 10)
    assert random.random() == expected
    assert after[0] != random_state_for(1, "x")
