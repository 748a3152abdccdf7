"""A test helper: a body tree mirrored left–right (for the descriptors' symmetry tests)."""

from __future__ import annotations

from evomorph.body.tree import BodyNode


def mirror_left_right(tree: BodyNode) -> BodyNode:
    """The body mirrored in the plane x = 0: every cell (x, y, z) goes to (−x, y, z).

    Mirroring reverses handedness, so a module's right slot maps onto the mirror image of its
    left slot — except below an odd number of 90° rolls, where the roll U'' = F' × U' (which
    cannot turn the other way) flips the up vector and compensates.
    """

    def visit(node: BodyNode, swap: bool) -> BodyNode:
        if node.orientation == 90:
            swap = not swap
        children = {}
        for slot, child in node.children.items():
            new_slot = {"left": "right", "right": "left"}.get(slot, slot) if swap else slot
            children[new_slot] = visit(child, swap)
        return BodyNode(type=node.type, orientation=node.orientation, children=children)

    return visit(tree, swap=True)
