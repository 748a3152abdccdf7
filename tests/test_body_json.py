"""The body JSON format: parsing, validation errors naming the offending path, round trip."""

from __future__ import annotations

import json

import pytest
from named_bodies import GRID_COLLISION

from evomorph.body.grid import place
from evomorph.body.load import load_body
from evomorph.body.modules import ModuleType
from evomorph.body.tree import BodyError, BodyNode, loads_body, parse_body
from evomorph.errors import InputError

EXAMPLE = (
    '{"type": "core", "children": {"front": {"type": "hinge", "orientation": 90,'
    ' "children": {"front": {"type": "brick"}}}}}'
)


def test_parse_the_spec_example():
    tree = loads_body(EXAMPLE)
    assert tree.type is ModuleType.CORE
    assert tree.orientation == 0
    hinge = tree.children["front"]
    assert hinge.type is ModuleType.HINGE and hinge.orientation == 90
    brick = hinge.children["front"]
    assert brick.type is ModuleType.BRICK and brick.orientation == 0 and dict(brick.children) == {}
    assert tree.count() == 3


def test_all_types_and_slots_accepted():
    data = {
        "type": "core",
        "children": {
            "front": {
                "type": "brick",
                "children": {
                    "front": {"type": "linear_actuator", "children": {"front": {"type": "brick"}}},
                    "right": {"type": "hinge", "orientation": 0},
                    "left": {"type": "brick", "orientation": 90},
                },
            },
            "right": {"type": "hinge", "children": {}},
            "back": {"type": "linear_actuator"},
            "left": {"type": "brick"},
        },
    }
    tree = parse_body(data)
    assert tree.count() == 9
    assert list(tree.children) == ["back", "front", "right", "left"]  # SLOTS order
    assert list(tree.children["front"].children) == ["front", "right", "left"]


def test_to_dict_omits_defaults():
    # explicit orientation 0 and empty children are dropped; orientation 90 is kept
    tree = parse_body(
        {"type": "core", "children": {"front": {"type": "hinge", "orientation": 0, "children": {}}}}
    )
    assert tree.to_dict() == {"type": "core", "children": {"front": {"type": "hinge"}}}
    assert json.loads(loads_body(EXAMPLE).to_json()) == json.loads(EXAMPLE)


def test_children_are_kept_in_slot_order():
    tree = parse_body(
        {"type": "core", "children": {"left": {"type": "brick"}, "front": {"type": "brick"}}}
    )
    assert list(tree.to_dict()["children"]) == ["front", "left"]


def test_round_trip():
    tree = loads_body(EXAMPLE)
    assert parse_body(json.loads(tree.to_json())) == tree
    assert loads_body(tree.to_json(indent=2)) == tree


def test_body_error_is_an_input_error():
    assert issubclass(BodyError, InputError)


def _error(data) -> str:
    with pytest.raises(BodyError) as err:
        parse_body(data)
    return str(err.value)


def test_unknown_type_names_the_path():
    msg = _error(
        {
            "type": "core",
            "children": {"front": {"type": "hinge", "children": {"front": {"type": "wheel"}}}},
        }
    )
    assert msg.startswith("children.front.children.front:")
    assert "'wheel'" in msg
    assert "linear_actuator" in msg  # lists what is allowed


def test_unknown_slot_names_the_path():
    # a hinge has only a front slot
    msg = _error(
        {
            "type": "core",
            "children": {"front": {"type": "hinge", "children": {"left": {"type": "brick"}}}},
        }
    )
    assert msg.startswith("children.front.children.left:")
    assert "'left'" in msg


def test_brick_has_no_back_slot():
    msg = _error(
        {
            "type": "core",
            "children": {"right": {"type": "brick", "children": {"back": {"type": "brick"}}}},
        }
    )
    assert msg.startswith("children.right.children.back:")


def test_unknown_core_slot():
    msg = _error({"type": "core", "children": {"top": {"type": "brick"}}})
    assert msg.startswith("children.top:")


@pytest.mark.parametrize("orientation", [45, 180, -90, "90", None, True, 1])
def test_bad_orientation_names_the_path(orientation):
    msg = _error(
        {
            "type": "core",
            "children": {
                "back": {
                    "type": "brick",
                    "children": {"left": {"type": "hinge", "orientation": orientation}},
                }
            },
        }
    )
    assert msg.startswith("children.back.children.left:")
    assert "orientation must be 0 or 90" in msg


@pytest.mark.parametrize("orientation", [0, 90])
def test_orientation_on_the_core(orientation):
    msg = _error({"type": "core", "orientation": orientation})
    assert "core" in msg and "orientation" in msg


def test_more_than_ten_modules():
    # core + a straight chain of 10 bricks = 11 modules
    chain = {"type": "brick"}
    for _ in range(9):
        chain = {"type": "brick", "children": {"front": chain}}
    msg = _error({"type": "core", "children": {"front": chain}})
    assert "11 modules" in msg and "at most 10" in msg


def test_ten_modules_are_allowed():
    # core + 3 legs of 3 = 10
    leg = {
        "type": "hinge",
        "children": {"front": {"type": "brick", "children": {"front": {"type": "brick"}}}},
    }
    tree = parse_body({"type": "core", "children": {s: leg for s in ("front", "right", "left")}})
    assert tree.count() == 10


def test_root_must_be_a_core():
    assert "root must be a core" in _error({"type": "brick"})


def test_core_only_at_the_root():
    msg = _error({"type": "core", "children": {"front": {"type": "core"}}})
    assert msg.startswith("children.front:")


def test_module_must_be_an_object():
    assert _error({"type": "core", "children": {"front": "brick"}}).startswith("children.front:")
    assert "the root" in _error([{"type": "core"}])


def test_missing_type():
    msg = _error({"type": "core", "children": {"front": {"orientation": 90}}})
    assert msg.startswith("children.front:") and "type" in msg


def test_unknown_key():
    msg = _error({"type": "core", "children": {"front": {"type": "brick", "colour": "red"}}})
    assert msg.startswith("children.front:") and "colour" in msg


def test_children_must_be_an_object():
    msg = _error({"type": "core", "children": {"front": {"type": "brick", "children": [1]}}})
    assert msg.startswith("children.front:") and "children" in msg


@pytest.mark.parametrize("text", ['{"type": "core"', "", "core", '{"type": "core",}'])
def test_malformed_json(text):
    with pytest.raises(BodyError, match="malformed JSON"):
        loads_body(text)


def test_load_body_names_the_file(tmp_path):
    path = tmp_path / "body.json"
    path.write_text('{"type": "core", "children": {"front": {"type": "wheel"}}}')
    with pytest.raises(BodyError) as err:
        load_body(path)
    assert str(path) in str(err.value) and "children.front" in str(err.value)
    with pytest.raises(BodyError, match="cannot read"):
        load_body(tmp_path / "missing.json")
    path.write_text(EXAMPLE)
    assert load_body(path) == loads_body(EXAMPLE)


def test_grid_collision_is_found_when_placing():
    # parsing accepts it (a valid tree); placing finds two modules in cell (1, 0, 0)
    data = GRID_COLLISION
    tree = parse_body(data)
    with pytest.raises(BodyError, match=r"children\.front\.children\.right\.children\.right"):
        place(tree)


def test_body_node_normalises_type_and_slot_order():
    node = BodyNode(
        type="brick", children={"left": BodyNode(type="hinge"), "front": BodyNode(type="brick")}
    )
    assert node.type is ModuleType.BRICK
    assert list(node.children) == ["front", "left"]


def test_deeply_nested_json_is_a_body_error():
    # so deep that the JSON decoder itself gives up (a RecursionError, not a JSONDecodeError)
    depth = 20_000
    text = (
        '{"type": "core", "children": {"front": '
        + '{"type": "brick", "children": {"front": ' * depth
    )
    text += '{"type": "brick"}' + "}}" * depth + "}}"
    with pytest.raises(BodyError, match="nested too deeply"):
        loads_body(text)
