"""Body trees and the body JSON format.

A body is a tree of modules. Its JSON form (read and written by other tools too)::

    {"type": "core", "children": {"front": {"type": "hinge", "orientation": 90,
                                            "children": {"front": {"type": "brick"}}}}}

``orientation`` is 0 (default) or 90 and is not allowed on the core; ``children`` is
optional. Errors name the path of the offending module, e.g. ``children.front.children.left``.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from evomorph.body.modules import MAX_MODULES, ORIENTATIONS, SLOTS, ModuleType
from evomorph.errors import InputError
from evomorph.files import parse_json


class BodyError(InputError):
    """An invalid body description; the message names where the problem is."""


@dataclass(frozen=True, kw_only=True)
class BodyNode:
    """One module of a body tree: its type, its roll (degrees) and its children by slot."""

    type: ModuleType
    orientation: int = 0
    children: Mapping[str, BodyNode] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "type", ModuleType(self.type))
        ordered = {s: self.children[s] for s in SLOTS[self.type] if s in self.children}
        object.__setattr__(self, "children", ordered)

    def walk(self) -> Iterator[BodyNode]:
        """This node and all its descendants, depth first."""
        yield self
        for child in self.children.values():
            yield from child.walk()

    def count(self) -> int:
        """Number of modules in this subtree."""
        return sum(1 for _ in self.walk())

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: ``orientation`` only when 90, ``children`` only when non-empty."""
        out: dict[str, Any] = {"type": str(self.type)}
        if self.orientation:
            out["orientation"] = self.orientation
        if self.children:
            out["children"] = {slot: child.to_dict() for slot, child in self.children.items()}
        return out

    def to_json(self, *, indent: int | None = None) -> str:
        return json.dumps(self.to_dict(), indent=indent)


def child_path(path: str, slot: str) -> str:
    """The path of the module in ``slot`` of the module at ``path`` (error messages)."""
    return f"{path}.children.{slot}" if path else f"children.{slot}"


def _parse_node(data: Any, path: str, *, is_root: bool) -> BodyNode:
    where = path or "the root"
    if not isinstance(data, Mapping):
        raise BodyError(f"{where}: a module must be a JSON object, got {type(data).__name__}")
    unknown = set(data) - {"type", "orientation", "children"}
    if unknown:
        raise BodyError(
            f"{where}: unknown key(s) {sorted(unknown)}; allowed: type, orientation, children"
        )
    if "type" not in data:
        raise BodyError(f"{where}: missing 'type'")
    allowed_types = [t.value for t in ModuleType]
    try:
        module_type = ModuleType(data["type"])
    except ValueError:
        raise BodyError(
            f"{where}: unknown module type {data['type']!r}; allowed: {', '.join(allowed_types)}"
        ) from None
    if is_root and module_type is not ModuleType.CORE:
        raise BodyError(f"the root must be a core, got {module_type.value!r}")
    if not is_root and module_type is ModuleType.CORE:
        raise BodyError(f"{where}: a core may only be the root")
    orientation = data.get("orientation", 0)
    if module_type is ModuleType.CORE and "orientation" in data:
        raise BodyError(f"{where}: the core has no orientation")
    if type(orientation) is not int or orientation not in ORIENTATIONS:
        raise BodyError(f"{where}: orientation must be 0 or 90, got {orientation!r}")
    children = data.get("children", {})
    if not isinstance(children, Mapping):
        raise BodyError(f"{where}: 'children' must be an object of slot -> module")
    slots = SLOTS[module_type]
    parsed: dict[str, BodyNode] = {}
    for slot, child in children.items():
        if slot not in slots:
            raise BodyError(
                f"{child_path(path, slot)}: a {module_type.value} has no slot {slot!r}; "
                f"allowed: {', '.join(slots)}"
            )
        parsed[slot] = _parse_node(child, child_path(path, slot), is_root=False)
    return BodyNode(type=module_type, orientation=orientation, children=parsed)


def parse_body(data: Any) -> BodyNode:
    """A body tree from its JSON-decoded form; checks types, slots, orientations and size.

    Grid collisions are checked when the body is placed (`evomorph.body.grid.place`).
    """
    root = _parse_node(data, "", is_root=True)
    n = root.count()
    if n > MAX_MODULES:
        raise BodyError(f"the body has {n} modules; at most {MAX_MODULES} are allowed")
    return root


def loads_body(text: str) -> BodyNode:
    """A body tree from JSON text."""
    return parse_body(parse_json(text, error=BodyError))
