"""Grid placement convention (docs/method.md §2): cells, frames, hinge classes, order, mirror.

Core at (0,0,0), F=+y, U=+z, R=F×U=+x. A child in the slot with direction D sits at
parent cell + D with F'=D, U'=parent's U; orientation 90: U''=F'×U'. Frames below are
worked out by hand with (a×b) = (a_y b_z − a_z b_y, a_z b_x − a_x b_z, a_x b_y − a_y b_x).
"""

from __future__ import annotations

import pytest
from body_mirror import mirror_left_right
from named_bodies import GRID_COLLISION

from evomorph.body.grid import place
from evomorph.body.modules import ModuleType
from evomorph.body.tree import BodyError, parse_body

X, Y, Z = (1, 0, 0), (0, 1, 0), (0, 0, 1)
NX, NY, NZ = (-1, 0, 0), (0, -1, 0), (0, 0, -1)


def _place(data):
    return place(parse_body(data))


def _by_path(body):
    return {m.path: m for m in body.modules}


def test_core_frame():
    core = _place({"type": "core"}).modules[0]
    assert (core.cell, core.forward, core.up, core.right) == ((0, 0, 0), Y, Z, X)
    assert core.parent is None and core.slot is None and core.path == ""


def test_core_slots():
    body = _place(
        {
            "type": "core",
            "children": {s: {"type": "brick"} for s in ("left", "back", "right", "front")},
        }
    )
    m = _by_path(body)
    # front = F = +y, right = R = +x, back = −F, left = −R; U stays +z
    assert (m["children.front"].cell, m["children.front"].forward) == ((0, 1, 0), Y)
    assert (m["children.right"].cell, m["children.right"].forward) == ((1, 0, 0), X)
    assert (m["children.back"].cell, m["children.back"].forward) == ((0, -1, 0), NY)
    assert (m["children.left"].cell, m["children.left"].forward) == ((-1, 0, 0), NX)
    assert all(x.up == Z for x in body.modules)
    # right of the right brick: F×U = (1,0,0)×(0,0,1) = (0,−1,0)
    assert m["children.right"].right == NY
    # right of the left brick: (−1,0,0)×(0,0,1) = (0,1,0)
    assert m["children.left"].right == Y


def test_breadth_first_order_in_growth_order():
    # children listed out of order in the JSON; modules are numbered breadth first, slots in the
    # order back, front, right, left (core) / front, right, left (brick)
    body = _place(
        {
            "type": "core",
            "children": {
                "left": {"type": "hinge"},
                "front": {
                    "type": "brick",
                    "children": {"left": {"type": "linear_actuator"}, "front": {"type": "hinge"}},
                },
                "back": {"type": "linear_actuator"},
            },
        }
    )
    assert [m.path for m in body.modules] == [
        "",
        "children.back",
        "children.front",
        "children.left",
        "children.front.children.front",
        "children.front.children.left",
    ]
    assert [m.index for m in body.modules] == [0, 1, 2, 3, 4, 5]
    assert body.modules[0].children == (1, 2, 3)
    assert body.modules[2].children == (4, 5)
    assert body.modules[4].parent == 2 and body.modules[4].slot == "front"
    # actuators in module order: back LA (1), left hinge (3), front-front hinge (4), LA (5)
    assert [m.index for m in body.actuators] == [1, 3, 4, 5]


def test_brick_slots_on_the_right_brick():
    # brick at (1,0,0), F=+x, R=−y: its front (2,0,0), right (1,−1,0), left (1,1,0)
    body = _place(
        {
            "type": "core",
            "children": {
                "right": {
                    "type": "brick",
                    "children": {s: {"type": "brick"} for s in ("front", "right", "left")},
                }
            },
        }
    )
    m = _by_path(body)
    p = "children.right.children."
    assert m[p + "front"].cell == (2, 0, 0) and m[p + "front"].forward == X
    assert m[p + "right"].cell == (1, -1, 0) and m[p + "right"].forward == NY
    assert m[p + "left"].cell == (1, 1, 0) and m[p + "left"].forward == Y


def test_rotated_brick_turns_left_right_into_up_down():
    # front brick at 90: F=+y, U=F×U=(0,1,0)×(0,0,1)=(1,0,0), R=F×U=(0,1,0)×(1,0,0)=(0,0,−1)
    # → right slot down (0,1,−1), left slot up (0,1,1); children inherit U=+x
    body = _place(
        {
            "type": "core",
            "children": {
                "front": {
                    "type": "brick",
                    "orientation": 90,
                    "children": {s: {"type": "brick"} for s in ("front", "right", "left")},
                }
            },
        }
    )
    m = _by_path(body)
    b1 = m["children.front"]
    assert (b1.cell, b1.forward, b1.up, b1.right) == ((0, 1, 0), Y, X, NZ)
    p = "children.front.children."
    assert (m[p + "front"].cell, m[p + "front"].forward, m[p + "front"].up) == ((0, 2, 0), Y, X)
    assert (m[p + "right"].cell, m[p + "right"].forward, m[p + "right"].up) == ((0, 1, -1), NZ, X)
    assert (m[p + "left"].cell, m[p + "left"].forward, m[p + "left"].up) == ((0, 1, 1), Z, X)


def test_orientations_compose_along_a_chain():
    # two 90° rolls on the front chain: U = +z → (0,1,0)×(0,0,1) = +x → (0,1,0)×(1,0,0) = −z
    body = _place(
        {
            "type": "core",
            "children": {
                "front": {
                    "type": "brick",
                    "orientation": 90,
                    "children": {"front": {"type": "brick", "orientation": 90}},
                }
            },
        }
    )
    assert [m.up for m in body.modules] == [Z, X, NZ]
    # R of the last: (0,1,0)×(0,0,−1) = (−1,0,0)
    assert body.modules[2].right == NX


def _hinge_class(data, path):
    m = _by_path(_place(data))[path]
    assert m.type is ModuleType.HINGE
    return "A1" if m.is_horizontal_hinge else "A2"


@pytest.mark.parametrize(
    ("slot", "orientation", "expected"),
    [
        # front hinge: R = +x (0°) → A1; at 90° U = +x, R = (0,1,0)×(1,0,0) = −z → A2
        ("front", 0, "A1"),
        ("front", 90, "A2"),
        # right hinge: F = +x, R = (1,0,0)×(0,0,1) = −y → A1; at 90° U = (1,0,0)×(0,0,1) = −y,
        # R = (1,0,0)×(0,−1,0) = (0,0,−1) → A2
        ("right", 0, "A1"),
        ("right", 90, "A2"),
        ("back", 0, "A1"),
        ("back", 90, "A2"),
        ("left", 0, "A1"),
        ("left", 90, "A2"),
    ],
)
def test_hinge_on_core(slot, orientation, expected):
    data = {"type": "core", "children": {slot: {"type": "hinge", "orientation": orientation}}}
    assert _hinge_class(data, f"children.{slot}") == expected


@pytest.mark.parametrize(
    ("slot", "orientation", "expected"),
    [
        # under the rotated brick (U = +x): front hinge at 0°: F=+y, U=+x, R=−z → A2 (vertical);
        # at 90°: U = (0,1,0)×(1,0,0) = −z, R = (0,1,0)×(0,0,−1) = −x → A1
        ("front", 0, "A2"),
        ("front", 90, "A1"),
        # left (up) hinge: F=+z, U=+x, R=(0,0,1)×(1,0,0)=+y → A1; at 90°: U=(0,0,1)×(1,0,0)=+y,
        # R=(0,0,1)×(0,1,0)=−x → A1 too (a vertical limb's axis is always horizontal)
        ("left", 0, "A1"),
        ("left", 90, "A1"),
        ("right", 0, "A1"),
        ("right", 90, "A1"),
    ],
)
def test_hinge_under_rotated_brick(slot, orientation, expected):
    data = {
        "type": "core",
        "children": {
            "front": {
                "type": "brick",
                "orientation": 90,
                "children": {slot: {"type": "hinge", "orientation": orientation}},
            }
        },
    }
    assert _hinge_class(data, f"children.front.children.{slot}") == expected


def test_grid_collision_names_the_path():
    # front brick (0,1,0) → its right brick (1,1,0) (F=+x, R=−y) → its right brick (1,0,0),
    # the cell of the core's right brick (placed first, breadth first)
    data = GRID_COLLISION
    with pytest.raises(BodyError) as err:
        _place(data)
    message = str(err.value)
    assert "children.front.children.right.children.right" in message
    assert "(1, 0, 0)" in message
    assert "children.right" in message


def test_collision_with_the_core():
    # a ring of 4 bricks returning to the core's cell: front (0,1,0) → right (1,1,0) →
    # right (1,0,0) → right: F=−y, R=(0,−1,0)×(0,0,1)=(−1,0,0) → (0,0,0)
    ring = {"type": "brick"}
    for _ in range(3):
        ring = {"type": "brick", "children": {"right": ring}}
    with pytest.raises(BodyError, match="the core"):
        _place({"type": "core", "children": {"front": ring}})


# --- mirror --------------------------------------------------------------------------------


def test_mirror_swaps_right_and_left():
    tree = parse_body(
        {
            "type": "core",
            "children": {"right": {"type": "brick", "children": {"left": {"type": "hinge"}}}},
        }
    )
    # right brick (1,0,0) with its left child at (1,1,0) → left brick (−1,0,0) (F=−x, R=+y)
    # whose right child sits at (−1,1,0)
    expected = parse_body(
        {
            "type": "core",
            "children": {"left": {"type": "brick", "children": {"right": {"type": "hinge"}}}},
        }
    )
    assert mirror_left_right(tree) == expected
    assert place(mirror_left_right(tree)).cells == {(0, 0, 0), (-1, 0, 0), (-1, 1, 0)}


def test_mirror_below_a_90_degree_roll_keeps_slots():
    # core.right brick at 90: F=+x, U=(1,0,0)×(0,0,1)=−y, R=(1,0,0)×(0,−1,0)=−z; its left slot
    # (+z) holds a brick at (1,0,1). Mirrored: core.left brick at 90: F=−x, U=(−1,0,0)×(0,0,1)
    # =+y, R=(−1,0,0)×(0,1,0)=−z, left = +z → (−1,0,1) = mirror of (1,0,1): the slot stays "left"
    tree = parse_body(
        {
            "type": "core",
            "children": {
                "right": {
                    "type": "brick",
                    "orientation": 90,
                    "children": {"left": {"type": "brick"}},
                }
            },
        }
    )
    expected = parse_body(
        {
            "type": "core",
            "children": {
                "left": {
                    "type": "brick",
                    "orientation": 90,
                    "children": {"left": {"type": "brick"}},
                }
            },
        }
    )
    assert mirror_left_right(tree) == expected
    assert place(tree).cells == {(0, 0, 0), (1, 0, 0), (1, 0, 1)}
    assert place(expected).cells == {(0, 0, 0), (-1, 0, 0), (-1, 0, 1)}


def test_mirror_after_two_rolls_swaps_again():
    # front brick 90 → front brick 90 (U = −z, R = −x, see above) → its right child at
    # (0,2,0) + (−1,0,0) = (−1,2,0). The mirror must put a module at (1,2,0): after two rolls
    # the frame is a plain mirror image again, so right ↔ left swap.
    tree = parse_body(
        {
            "type": "core",
            "children": {
                "front": {
                    "type": "brick",
                    "orientation": 90,
                    "children": {
                        "front": {
                            "type": "brick",
                            "orientation": 90,
                            "children": {"right": {"type": "brick"}},
                        }
                    },
                }
            },
        }
    )
    assert (-1, 2, 0) in place(tree).cells
    mirrored = mirror_left_right(tree)
    assert "left" in mirrored.children["front"].children["front"].children
    assert place(mirrored).cells == {(0, 0, 0), (0, 1, 0), (0, 2, 0), (1, 2, 0)}


def test_mirror_twice_is_identity_and_symmetric_body_is_fixed():
    tree = parse_body(
        {
            "type": "core",
            "children": {
                "right": {
                    "type": "hinge",
                    "orientation": 90,
                    "children": {
                        "front": {"type": "brick", "children": {"left": {"type": "brick"}}}
                    },
                },
                "front": {"type": "brick", "children": {"right": {"type": "linear_actuator"}}},
            },
        }
    )
    assert mirror_left_right(mirror_left_right(tree)) == tree
    plus = parse_body(
        {
            "type": "core",
            "children": {s: {"type": "brick"} for s in ("front", "right", "back", "left")},
        }
    )
    assert mirror_left_right(plus) == plus
