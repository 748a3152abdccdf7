"""Colours of module parts, shared by the drawings and the rendered MuJoCo models:
core yellow, brick red, hinge green (servo darker), linear actuator cyan (rod darker)."""

from __future__ import annotations

#: Colour of each box part (`evomorph.body.geometry.PlacedBox.part`), as hex RGB.
PART_COLORS: dict[str, str] = {
    "core": "#f2c500",
    "brick": "#d62728",
    "frame": "#2ca02c",  # hinge frame
    "servo": "#176117",  # hinge servo
    "servo2": "#176117",  # hinge plate at the servo's child face
    "la_frame": "#17c3d6",  # linear actuator frame
    "rod": "#0e7f8c",  # linear actuator rod
    "plate": "#0e7f8c",  # linear actuator end plate
}


def part_color(part: str, *, is_linear_actuator: bool) -> str:
    """Hex colour of a box part; a linear actuator's frame is cyan, a hinge's green."""
    if part == "frame" and is_linear_actuator:
        return PART_COLORS["la_frame"]
    return PART_COLORS[part]


def rgba(hex_color: str, alpha: float = 1.0) -> tuple[float, float, float, float]:
    """``#rrggbb`` as an (r, g, b, a) tuple in [0, 1]."""
    h = hex_color.lstrip("#")
    return (int(h[0:2], 16) / 255, int(h[2:4], 16) / 255, int(h[4:6], 16) / 255, alpha)
