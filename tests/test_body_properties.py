"""Property tests over random valid bodies (≤ 10 modules, no two in one grid cell)."""

from __future__ import annotations

import json

from body_mirror import mirror_left_right
from hypothesis import given, settings
from hypothesis import strategies as st

from evomorph.body.descriptors import describe
from evomorph.body.grid import place
from evomorph.body.modules import MAX_MODULES, SLOTS, ModuleType
from evomorph.body.tree import BodyError, BodyNode, parse_body

NON_CORE = [ModuleType.BRICK, ModuleType.HINGE, ModuleType.LINEAR_ACTUATOR]


@st.composite
def bodies(draw, max_modules: int = MAX_MODULES) -> BodyNode:
    """Grow a random tree one module at a time into a random free slot; a module whose cell is
    taken is dropped again (its slot closed), so every result places without collision."""
    target = draw(st.integers(1, max_modules))
    root: dict = {"type": "core"}
    open_slots = [(root, slot) for slot in SLOTS[ModuleType.CORE]]
    count = 1
    while count < target and open_slots:
        parent, slot = open_slots.pop(draw(st.integers(0, len(open_slots) - 1)))
        kind = draw(st.sampled_from(NON_CORE))
        child: dict = {"type": kind.value}
        orientation = draw(st.sampled_from([None, 0, 90]))
        if orientation is not None:
            child["orientation"] = orientation
        parent.setdefault("children", {})[slot] = child
        try:
            place(parse_body(root))
        except BodyError:
            del parent["children"][slot]
            continue
        count += 1
        open_slots.extend((child, s) for s in SLOTS[kind])
    return parse_body(root)


SETTINGS = settings(max_examples=300, deadline=None)
UNIT = ("branching", "coverage", "joints", "limbs", "length_of_limbs", "proportion", "symmetry")


@SETTINGS
@given(bodies())
def test_descriptors_in_range(tree):
    body = place(tree)
    d = describe(body).to_dict()
    for name in UNIT:
        assert 0.0 <= d[name] <= 1.0, (name, d[name], tree.to_json())
    assert 1 <= d["size"] <= 10
    assert d["size"] == tree.count() == len(body.modules)
    hinges = d["hinges_horizontal"] + d["hinges_vertical"]
    assert 1 + d["bricks"] + hinges + d["linear_actuators"] == d["size"]
    assert d["extent_x"] * d["extent_y"] * d["extent_z"] >= d["size"]


@SETTINGS
@given(bodies())
def test_mirror_moves_every_cell_to_minus_x(tree):
    mirrored = place(mirror_left_right(tree))
    assert mirrored.cells == {(-x, y, z) for x, y, z in place(tree).cells}
    assert mirror_left_right(mirror_left_right(tree)) == tree


@SETTINGS
@given(bodies())
def test_descriptors_invariant_under_mirror(tree):
    original = describe(place(tree))
    mirrored = describe(place(mirror_left_right(tree)))
    assert mirrored == original


@SETTINGS
@given(bodies())
def test_json_round_trip(tree):
    again = parse_body(json.loads(tree.to_json()))
    assert again == tree
    assert again.to_json() == tree.to_json()
