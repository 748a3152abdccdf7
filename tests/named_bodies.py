"""Named bodies shared by the tests (body JSON as dicts). Grid convention: core at (0,0,0),
F=+y, U=+z, R=F×U=+x; the hand-computed values live with the tests that use them."""

from __future__ import annotations

SIDES = ("front", "right", "back", "left")

#: Core + 4 bricks.
PLUS = {"type": "core", "children": {s: {"type": "brick"} for s in SIDES}}

#: Core + 4 two-module legs (hinge → brick).
SPIDER = {
    "type": "core",
    "children": {s: {"type": "hinge", "children": {"front": {"type": "brick"}}} for s in SIDES},
}

# Core with: front LA → brick (0,1,0),(0,2,0); back LA (0,−1,0); left hinge(90) → LA → brick
# (−1,0,0),(−2,0,0),(−3,0,0); right brick (1,0,0). The left hinge: F=−x, U=F×U=(−1,0,0)×(0,0,1)
# =+y, R=F×U=(−1,0,0)×(0,1,0)=−z → vertical → A2.
WITH_LINEAR_ACTUATORS = {
    "type": "core",
    "children": {
        "front": {"type": "linear_actuator", "children": {"front": {"type": "brick"}}},
        "right": {"type": "brick"},
        "back": {"type": "linear_actuator"},
        "left": {
            "type": "hinge",
            "orientation": 90,
            "children": {
                "front": {"type": "linear_actuator", "children": {"front": {"type": "brick"}}}
            },
        },
    },
}

# Front brick (0,1,0) → its right brick (1,1,0) (F=+x, R=−y) → its right brick (1,0,0), the
# cell of the core's right brick (placed first, breadth first): two modules in one cell.
GRID_COLLISION = {
    "type": "core",
    "children": {
        "front": {
            "type": "brick",
            "children": {"right": {"type": "brick", "children": {"right": {"type": "brick"}}}},
        },
        "right": {"type": "brick"},
    },
}

#: Front brick (0,1,0) → its right brick (1,1,0) → its right brick (1,0,0): a free grid cell (the
#: core's right slot is empty), but physically that brick sits in the core's corner: the brick at
#: (1,1,0) spans x 0.0205..0.0615, y 0.0445..0.0855; its right face is at y = 0.0445, so the next
#: brick spans y 0.0035..0.0445 and x 0.0205..0.0615, inside the core (|x|, |y| ≤ 0.0445).
OVERLAPPING = {
    "type": "core",
    "children": {
        "front": {
            "type": "brick",
            "children": {"right": {"type": "brick", "children": {"right": {"type": "brick"}}}},
        }
    },
}

#: The core's right brick wraps round to the back, where a hinge (link 1) carries a second
#: hinge whose servo (link 2) sits in the core's place (link 0): two links that no joint joins
#: overlap, which the reference's rule rejects too.
OVERLAP_ACROSS_LINKS = {
    "type": "core",
    "children": {
        "right": {
            "type": "brick",
            "children": {
                "right": {
                    "type": "brick",
                    "children": {
                        "right": {
                            "type": "hinge",
                            "orientation": 90,
                            "children": {"front": {"type": "hinge"}},
                        }
                    },
                }
            },
        }
    },
}
