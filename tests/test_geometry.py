"""Physical layout at rest (docs/method.md §3 sizes): positions, masses, groups, overlap
detection, with evomorph's earlier module placement (every reference switch off);
tests/test_reference_physics.py has the reference's.

Sizes (length along F × width along R × height along U, m): core 0.089 × 0.089 × 0.045;
brick 0.041 × 0.041 × 0.0355; hinge frame 0.022 × 0.03575 × 0.010, servo 0.0245 × 0.02575 ×
0.015, 0.038 parent face → child face, axis 0.0175 from the parent face; LA frame 0.045 ×
0.01575 × 0.015, rod 0.035 × 0.005 × 0.005, end plate 0.002 thick, 0.058 face to face.
"""

from __future__ import annotations

import pytest
from named_bodies import OVERLAPPING, PLUS, SPIDER, WITH_LINEAR_ACTUATORS

from evomorph.body.geometry import layout, overlapping_modules
from evomorph.body.grid import place
from evomorph.body.modules import catalogue_for
from evomorph.body.tree import parse_body

EARLIER = catalogue_for(())


def _layout(data, catalogue=EARLIER):
    return layout(place(parse_body(data)), catalogue)


def _boxes(lay, module):
    return {b.part: b for b in lay.boxes if b.module == module}


@pytest.mark.parametrize(
    ("data", "total"),
    [
        (PLUS, 0.090 + 4 * 0.0102),  # 0.1308
        (SPIDER, 0.090 + 4 * 0.0102 + 4 * (0.0017 + 0.009)),  # 0.1736
        # 3 bricks, 1 hinge, 3 LAs: 0.090 + 0.0306 + 0.0107 + 3·0.0107 = 0.1634
        (WITH_LINEAR_ACTUATORS, 0.090 + 3 * 0.0102 + 0.0107 + 3 * 0.0107),
    ],
)
def test_masses_sum_to_the_catalogue(data, total):
    lay = _layout(data)
    assert sum(b.mass_kg for b in lay.boxes) == pytest.approx(total, abs=1e-12)
    body = place(parse_body(data))
    assert sum(EARLIER.mass_kg(m.type) for m in body.modules) == pytest.approx(total)


def test_masses_with_a_resized_linear_actuator():
    # the paper's future-work LA: 0.0717 kg each → 0.090 + 0.0306 + 0.0107 + 3·0.0717 = 0.3464
    catalogue = EARLIER.with_linear_actuator(length_m=0.123, stroke_m=0.10, mass_kg=0.0717)
    lay = _layout(WITH_LINEAR_ACTUATORS, catalogue)
    assert sum(b.mass_kg for b in lay.boxes) == pytest.approx(0.3464, abs=1e-12)


def test_core_and_brick_positions():
    lay = _layout(PLUS)
    core = _boxes(lay, 0)["core"]
    assert core.center_m == (0.0, 0.0, 0.0)
    assert core.half_size_m == pytest.approx((0.0445, 0.0445, 0.0225))
    # front brick (module 2): starts at the core's front face y = 0.0445, centre 0.0445 + 0.0205
    front = _boxes(lay, 2)["brick"]
    assert front.center_m == pytest.approx((0.0, 0.065, 0.0))
    assert front.half_size_m == pytest.approx((0.0205, 0.0205, 0.01775))
    right = _boxes(lay, 3)["brick"]  # breadth first: back, front, right, left
    assert right.center_m == pytest.approx((0.065, 0.0, 0.0))
    back = _boxes(lay, 1)["brick"]
    assert back.center_m == pytest.approx((0.0, -0.065, 0.0))
    left = _boxes(lay, 4)["brick"]
    assert left.center_m == pytest.approx((-0.065, 0.0, 0.0))
    assert lay.lowest_z_m == pytest.approx(-0.0225)
    # footprint: ±(0.0445 + 0.041) = ±0.0855 both ways
    assert lay.footprint_m() == pytest.approx((-0.0855, 0.0855, -0.0855, 0.0855))
    assert lay.joints == () and lay.group_parent == (-1,)
    assert {b.group for b in lay.boxes} == {0}


def test_rotated_brick_swaps_width_and_height():
    # brick at 90 in front: U = +x, R = −z → half sizes x: 0.0355/2, y: 0.041/2, z: 0.041/2
    lay = _layout({"type": "core", "children": {"front": {"type": "brick", "orientation": 90}}})
    assert _boxes(lay, 1)["brick"].half_size_m == pytest.approx((0.01775, 0.0205, 0.0205))


def test_hinge_layout():
    lay = _layout(
        {
            "type": "core",
            "children": {"front": {"type": "hinge", "children": {"front": {"type": "brick"}}}},
        }
    )
    parts = _boxes(lay, 1)
    # frame from y = 0.0445 to 0.0665 → centre 0.0555; width 0.03575 along R = x
    assert parts["frame"].center_m == pytest.approx((0.0, 0.0555, 0.0))
    assert parts["frame"].half_size_m == pytest.approx((0.017875, 0.011, 0.005))
    # servo ends at the child face 0.0445 + 0.038 = 0.0825, starts 0.0245 before → centre 0.07025
    assert parts["servo"].center_m == pytest.approx((0.0, 0.07025, 0.0))
    assert parts["servo"].half_size_m == pytest.approx((0.012875, 0.01225, 0.0075))
    assert (parts["frame"].group, parts["servo"].group) == (0, 1)
    # the brick starts at 0.0825 → centre 0.103, and moves with the servo
    brick = _boxes(lay, 2)["brick"]
    assert brick.center_m == pytest.approx((0.0, 0.103, 0.0))
    assert brick.group == 1
    (joint,) = lay.joints
    assert joint.kind == "hinge" and joint.axis == (1, 0, 0)
    assert joint.anchor_m == pytest.approx((0.0, 0.062, 0.0))  # 0.0445 + 0.0175
    assert (joint.parent_group, joint.child_group) == (0, 1)
    assert lay.group_parent == (-1, 0)


def test_linear_actuator_layout():
    lay = _layout(
        {
            "type": "core",
            "children": {
                "front": {"type": "linear_actuator", "children": {"front": {"type": "brick"}}}
            },
        }
    )
    parts = _boxes(lay, 1)
    assert parts["frame"].center_m == pytest.approx((0.0, 0.0445 + 0.0225, 0.0))  # 0.067
    # rod starts 0.058 − 0.002 − 0.035 = 0.021 after the face: y 0.0655..0.1005 → centre 0.083
    assert parts["rod"].center_m == pytest.approx((0.0, 0.083, 0.0))
    assert parts["plate"].center_m == pytest.approx((0.0, 0.1015, 0.0))  # 0.1005..0.1025
    # rod 80 % and plate 20 % of the 0.009 kg rod mass
    assert parts["rod"].mass_kg + parts["plate"].mass_kg == pytest.approx(0.009)
    assert parts["frame"].mass_kg == pytest.approx(0.0017)
    brick = _boxes(lay, 2)["brick"]
    assert brick.center_m == pytest.approx((0.0, 0.1025 + 0.0205, 0.0))  # 0.123
    assert brick.group == parts["rod"].group == 1 and parts["frame"].group == 0
    (joint,) = lay.joints
    assert joint.kind == "slide" and joint.axis == (0, 1, 0)
    assert joint.anchor_m == pytest.approx((0.0, 0.0655, 0.0))


def test_known_overlap_is_detected():
    # modules breadth first: core 0, front brick 1, its right brick 2, that one's right brick 3
    assert overlapping_modules(_layout(OVERLAPPING)) == [(0, 3)]


@pytest.mark.parametrize("data", [PLUS, SPIDER, WITH_LINEAR_ACTUATORS])
def test_plus_spider_and_actuator_body_do_not_overlap(data):
    # parent and child touch face to face; that is not an overlap
    assert overlapping_modules(_layout(data)) == []


def test_rotated_brick_column_does_not_overlap():
    # the brick at 90 in front with a brick above (left slot) and below (right slot)
    data = {
        "type": "core",
        "children": {
            "front": {
                "type": "brick",
                "orientation": 90,
                "children": {
                    "left": {"type": "brick"},
                    "right": {"type": "brick"},
                    "front": {"type": "brick"},
                },
            }
        },
    }
    lay = _layout(data)
    assert overlapping_modules(lay) == []
    # the brick above: B1 spans z ±0.0205 (its width along R = −z), the next starts at z = 0.0205
    body = place(parse_body(data))
    index = {m.path: m.index for m in body.modules}["children.front.children.left"]
    above = _boxes(lay, index)["brick"]
    assert above.center_m == pytest.approx((0.0, 0.065, 0.0205 + 0.0205))
