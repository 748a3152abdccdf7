"""Morphological descriptors (docs/method.md §11) on named bodies, computed by hand.

Notation in the comments: m = modules, (w, h, d) = grid extents along (x, y, z),
b = bricks with 3 children (+1 if the core has 4), j = hinges with a child,
l = non-core leaves, l_max = max_limbs(m), e = non-core modules with exactly one child.
Grid convention: core at (0,0,0), F=+y, U=+z, R=F×U=+x.
"""

from __future__ import annotations

import pytest
from named_bodies import PLUS, SPIDER, WITH_LINEAR_ACTUATORS

from evomorph.body.descriptors import COUNT_NAMES, DESCRIPTOR_NAMES, describe, max_limbs
from evomorph.body.grid import place
from evomorph.body.tree import parse_body


def _describe(data: dict) -> dict:
    return describe(place(parse_body(data))).to_dict()


def _leaf(kind: str, orientation: int = 0) -> dict:
    out: dict = {"type": kind}
    if orientation:
        out["orientation"] = orientation
    return out


def _chain(*kinds: tuple[str, int]) -> dict:
    """A chain of modules, each in the front slot of the one before."""
    node: dict | None = None
    for kind, orientation in reversed(kinds):
        new = _leaf(kind, orientation)
        if node is not None:
            new["children"] = {"front": node}
        node = new
    assert node is not None
    return node


CORE_ALONE = {"type": "core"}

# Core + hinge, brick, hinge(90), brick, hinge, brick, hinge(90), brick along the front: 9 cells
# (0,0..8,0). Frames: hinge 1 U=+z, R=+x → A1. Hinge 2 (90): U=F×U=(0,1,0)×(0,0,1)=+x,
# R=F×U=(0,1,0)×(1,0,0)=−z → A2; the brick after it inherits U=+x. Hinge 3 (0): U=+x, R=−z →
# A2. Hinge 4 (90): U=(0,1,0)×(1,0,0)=−z, R=(0,1,0)×(0,0,−1)=−x → A1. So A1=2, A2=2.
SNAKE = {
    "type": "core",
    "children": {
        "front": _chain(
            ("hinge", 0),
            ("brick", 0),
            ("hinge", 90),
            ("brick", 0),
            ("hinge", 0),
            ("brick", 0),
            ("hinge", 90),
            ("brick", 0),
        )
    },
}

# A brick at 90 in the core's front: cell (0,1,0), F=+y, U=F×U=+x, R=F×U=(0,1,0)×(1,0,0)=−z.
# Its right slot (R) points down, its left slot (−R) up. Cells: core (0,0,0), B1 (0,1,0),
# front brick (0,2,0), right brick (0,1,−1), left hinge (0,1,1) with F=+z, U=+x,
# R=(0,0,1)×(1,0,0)=+y (horizontal → A1), and its front brick (0,1,2).
ROTATED_BRICK = {
    "type": "core",
    "children": {
        "front": {
            "type": "brick",
            "orientation": 90,
            "children": {
                "front": {"type": "brick"},
                "right": {"type": "brick"},
                "left": {"type": "hinge", "children": {"front": {"type": "brick"}}},
            },
        }
    },
}


def test_core_alone():
    d = _describe(CORE_ALONE)
    assert d == {
        "branching": 0.0,  # b = 0 (and m = 1 < 5)
        "coverage": 1.0,  # 1 / (1·1·1)
        "joints": 0.0,  # m = 1 < 3
        "limbs": 0.0,  # l = 0
        "length_of_limbs": 0.0,  # m < 3
        "proportion": 1.0,  # min(1, 1) / max(1, 1)
        "size": 1,
        "symmetry": 0.0,  # no cell off either mirror plane
        "bricks": 0,
        "hinges_horizontal": 0,
        "hinges_vertical": 0,
        "linear_actuators": 0,
        "extent_x": 1,
        "extent_y": 1,
        "extent_z": 1,
    }


def test_snake_of_nine():
    d = _describe(SNAKE)
    assert d["size"] == 9
    assert d["branching"] == 0.0  # b = 0: no brick has 3 children, the core has 1
    assert d["coverage"] == 1.0  # 9 / (1·9·1)
    assert d["joints"] == pytest.approx(4 / 7)  # all 4 hinges have a child; m − 2 = 7
    # l = 1 (the last brick); l_max(9) = 2·⌊3/3⌋ + 3 mod 3 + 4 = 6
    assert d["limbs"] == pytest.approx(1 / 6)
    assert d["length_of_limbs"] == 1.0  # e = 7 (modules 1..7 each have one child) / 7
    assert d["proportion"] == pytest.approx(1 / 9)  # min(1, 9) / max(1, 9)
    # nothing mirrored: no cell has x ≠ 0; the 8 cells with y > 0 have no (0, −y, 0)
    assert d["symmetry"] == 0.0
    assert (d["bricks"], d["hinges_horizontal"], d["hinges_vertical"]) == (4, 2, 2)
    assert d["linear_actuators"] == 0
    assert (d["extent_x"], d["extent_y"], d["extent_z"]) == (1, 9, 1)


def test_plus():
    d = _describe(PLUS)
    assert d["size"] == 5
    assert d["branching"] == 1.0  # b = 1 (core has 4 children); ⌊(5 − 2)/3⌋ = 1
    assert d["coverage"] == pytest.approx(5 / 9)  # 5 / (3·3·1)
    assert d["joints"] == 0.0  # j = 0
    assert d["limbs"] == 1.0  # l = 4; m < 6 → l_max = m − 1 = 4
    assert d["length_of_limbs"] == 0.0  # e = 0
    assert d["proportion"] == 1.0  # 3 / 3
    assert d["symmetry"] == 1.0  # (±1,0,0) mirror each other; so do (0,±1,0)
    assert d["bricks"] == 4
    assert (d["hinges_horizontal"], d["hinges_vertical"], d["linear_actuators"]) == (0, 0, 0)
    assert (d["extent_x"], d["extent_y"], d["extent_z"]) == (3, 3, 1)


def test_spider():
    d = _describe(SPIDER)
    assert d["size"] == 9
    assert d["branching"] == 0.5  # b = 1 (core); ⌊(9 − 2)/3⌋ = 2 → 1/2
    assert d["coverage"] == pytest.approx(9 / 25)  # 9 / (5·5·1)
    assert d["joints"] == pytest.approx(4 / 7)  # 4 hinges with a child / 7
    assert d["limbs"] == pytest.approx(4 / 6)  # l = 4 bricks; l_max(9) = 6
    assert d["length_of_limbs"] == pytest.approx(4 / 7)  # e = 4 hinges / 7
    assert d["proportion"] == 1.0  # 5 / 5
    assert d["symmetry"] == 1.0
    # every hinge at 0° has R horizontal: front R=+x, right R=(1,0,0)×(0,0,1)=−y, etc. → A1
    assert (d["bricks"], d["hinges_horizontal"], d["hinges_vertical"]) == (4, 4, 0)
    assert (d["extent_x"], d["extent_y"], d["extent_z"]) == (5, 5, 1)


def test_rotated_brick_grows_vertically():
    d = _describe(ROTATED_BRICK)
    assert d["size"] == 6
    assert d["branching"] == 1.0  # b = 1 (B1 has 3 children); ⌊(6 − 2)/3⌋ = 1
    # extents: x 0..0 → 1, y 0..2 → 3, z −1..2 → 4; 6 / (1·3·4) = 1/2
    assert (d["extent_x"], d["extent_y"], d["extent_z"]) == (1, 3, 4)
    assert d["coverage"] == 0.5
    assert d["joints"] == 0.25  # j = 1 (the hinge has a brick) / (6 − 2)
    assert d["limbs"] == 0.75  # l = 3 bricks; l_max(6) = 2·0 + 0 + 4 = 4
    assert d["length_of_limbs"] == 0.25  # e = 1 (the hinge; B1 has 3) / 4
    assert d["proportion"] == pytest.approx(1 / 3)  # XY footprint: min(1, 3) / max(1, 3)
    assert d["symmetry"] == 0.0  # 5 cells with y > 0, none at −y; no cell with x ≠ 0
    assert (d["bricks"], d["hinges_horizontal"], d["hinges_vertical"]) == (4, 1, 0)


def test_body_with_linear_actuators():
    d = _describe(WITH_LINEAR_ACTUATORS)
    assert d["size"] == 8  # LAs count as modules
    assert d["branching"] == 0.5  # b = 1 (core); ⌊(8 − 2)/3⌋ = 2
    # extents: x −3..1 → 5, y −1..2 → 4, z → 1; 8 / 20
    assert (d["extent_x"], d["extent_y"], d["extent_z"]) == (5, 4, 1)
    assert d["coverage"] == pytest.approx(0.4)
    # j = 1: only the hinge (it has a child); the front LA also has a child but LAs don't count
    assert d["joints"] == pytest.approx(1 / 6)
    # l = front brick, back LA, left-chain brick, right brick = 4; l_max(8) = 2·0 + 2 + 4 = 6
    assert d["limbs"] == pytest.approx(4 / 6)
    assert d["length_of_limbs"] == 0.5  # e = front LA, hinge, left LA = 3; 3 / 6
    assert d["proportion"] == pytest.approx(4 / 5)  # min(5, 4) / max(5, 4)
    # S_x: x ≠ 0 cells −1, −2, −3, +1; mirrored: −1 and +1 → 2/4.
    # S_y: y ≠ 0 cells +1, +2, −1; mirrored: +1 and −1 → 2/3. max = 2/3.
    assert d["symmetry"] == pytest.approx(2 / 3)
    assert d["bricks"] == 3
    assert (d["hinges_horizontal"], d["hinges_vertical"], d["linear_actuators"]) == (0, 1, 3)


def test_output_names():
    d = _describe(SPIDER)
    assert list(d) == [*DESCRIPTOR_NAMES, *COUNT_NAMES, "extent_x", "extent_y", "extent_z"]


# --- edge cases ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("m", "expected"),
    [
        # m < 6: l_max = m − 1
        (1, 0),
        (2, 1),
        (3, 2),
        (4, 3),
        (5, 4),
        # m ≥ 6: 2⌊(m − 6)/3⌋ + (m − 6) mod 3 + 4
        (6, 4),  # 0 + 0 + 4
        (7, 5),  # 0 + 1 + 4
        (8, 6),  # 0 + 2 + 4
        (9, 6),  # 2 + 0 + 4
        (10, 7),  # 2 + 1 + 4
    ],
)
def test_max_limbs(m, expected):
    assert max_limbs(m) == expected


def test_two_modules_m_below_3():
    # core + hinge (leaf): joints and length_of_limbs are 0 because m = 2 < 3 (m − 2 = 0)
    d = _describe({"type": "core", "children": {"front": {"type": "hinge"}}})
    assert d["joints"] == 0.0
    assert d["length_of_limbs"] == 0.0
    assert d["limbs"] == 1.0  # l = 1; l_max = m − 1 = 1
    assert d["branching"] == 0.0
    assert d["coverage"] == 1.0  # 2 / (1·2·1)
    assert d["proportion"] == 0.5  # min(1, 2) / max(1, 2)
    assert d["symmetry"] == 0.0  # (0,1,0) not mirrored


def test_three_modules_m_equal_3():
    # core → hinge → brick: m = 3, the guard m < 3 no longer applies: j = 1, e = 1 → 1/1
    d = _describe({"type": "core", "children": {"front": _chain(("hinge", 0), ("brick", 0))}})
    assert d["joints"] == 1.0
    assert d["length_of_limbs"] == 1.0
    assert d["limbs"] == 0.5  # l = 1; l_max = 2


def test_joints_zero_when_no_hinge_has_a_child():
    # core + 3 leaf hinges: m = 4 ≥ 3 but j = 0
    d = _describe(
        {"type": "core", "children": {s: {"type": "hinge"} for s in ("front", "right", "left")}}
    )
    assert d["joints"] == 0.0
    assert d["limbs"] == 1.0  # l = 3; l_max = 3


def test_branching_m_below_5():
    # core + 3 bricks: m = 4 < 5 (and b = 0: the core has 3 children) → 0
    d = _describe(
        {"type": "core", "children": {s: {"type": "brick"} for s in ("front", "right", "back")}}
    )
    assert d["branching"] == 0.0


def test_branching_brick_with_three_children():
    # core → brick with front, right, left bricks: m = 5, b = 1, ⌊3/3⌋ = 1 → 1
    d = _describe(
        {
            "type": "core",
            "children": {
                "front": {
                    "type": "brick",
                    "children": {s: {"type": "brick"} for s in ("front", "right", "left")},
                }
            },
        }
    )
    assert d["branching"] == 1.0
    # cells (0,1,0), (0,2,0), (±1,1,0): S_x = 2/2 = 1
    assert d["symmetry"] == 1.0


def test_branching_zero_at_m_8_without_branches():
    # the snake's first 7 modules + one brick on the core's right: no brick with 3 children,
    # core with 2 children → b = 0 → 0 although m ≥ 5
    d = _describe(
        {
            "type": "core",
            "children": {
                "front": _chain(
                    ("hinge", 0),
                    ("brick", 0),
                    ("hinge", 0),
                    ("brick", 0),
                    ("brick", 0),
                    ("brick", 0),
                ),
                "right": {"type": "brick"},
            },
        }
    )
    assert d["size"] == 8
    assert d["branching"] == 0.0


def test_limbs_boundary_at_m_6():
    # core + 4 bricks + one more brick in front of the front brick: m = 6, l = 4, l_max = 4
    # (not m − 1 = 5)
    body = {
        "type": "core",
        "children": {
            "front": {"type": "brick", "children": {"front": {"type": "brick"}}},
            "right": {"type": "brick"},
            "back": {"type": "brick"},
            "left": {"type": "brick"},
        },
    }
    d = _describe(body)
    assert d["limbs"] == 1.0
    assert d["length_of_limbs"] == 0.25  # e = 1 (the front brick) / 4
    # S_x: (±1,0,0) → 1; S_y: (0,1,0),(0,2,0),(0,−1,0) → 2/3; max = 1
    assert d["symmetry"] == 1.0


def test_symmetry_nothing_mirrored_with_cells_off_both_planes():
    # core → right brick → its left slot: the brick at (1,0,0) has F=+x, R=−y, left = +y → (1,1,0)
    # cells off x = 0: (1,0,0), (1,1,0), none mirrored; off y = 0: (1,1,0), not mirrored → 0
    d = _describe(
        {
            "type": "core",
            "children": {"right": {"type": "brick", "children": {"left": {"type": "brick"}}}},
        }
    )
    assert d["symmetry"] == 0.0
    assert (d["extent_x"], d["extent_y"]) == (2, 2)


def test_symmetry_uses_the_better_axis():
    # core + front and back bricks + right brick: S_y = 2/2 = 1, S_x = 0/1 → 1
    d = _describe(
        {"type": "core", "children": {s: {"type": "brick"} for s in ("front", "back", "right")}}
    )
    assert d["symmetry"] == 1.0
    # core + front and right bricks: S_x: (1,0,0) unmirrored → 0; S_y: (0,1,0) unmirrored → 0
    d = _describe({"type": "core", "children": {s: {"type": "brick"} for s in ("front", "right")}})
    assert d["symmetry"] == 0.0


def test_proportion_uses_xy_footprint_not_z():
    # a tower: the rotated brick's left (up) chain: z extent 3, x and y extent 1 and 2
    # cells (0,0,0), (0,1,0), (0,1,1), (0,1,2): w = 1, h = 2 → 1/2, although d = 3
    d = _describe(
        {
            "type": "core",
            "children": {
                "front": {
                    "type": "brick",
                    "orientation": 90,
                    "children": {
                        "left": {"type": "brick", "children": {"front": {"type": "brick"}}}
                    },
                }
            },
        }
    )
    assert (d["extent_x"], d["extent_y"], d["extent_z"]) == (1, 2, 3)
    assert d["proportion"] == 0.5
    assert d["coverage"] == pytest.approx(4 / 6)  # 4 / (1·2·3)
