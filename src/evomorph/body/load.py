"""Body JSON files: read, parsed (`evomorph.body.tree`) and placed on the grid
(`evomorph.body.grid`), so that a file whose modules share a grid cell is refused when it is
read. Errors name the file."""

from __future__ import annotations

from pathlib import Path

from evomorph.body.grid import place
from evomorph.body.tree import BodyError, BodyNode, loads_body
from evomorph.files import read_text


def load_body(path: str | Path) -> BodyNode:
    """A body tree from a JSON file, checked on the grid too; errors name the file."""
    path = Path(path)
    text = read_text(path, error=BodyError)
    try:
        tree = loads_body(text)
        place(tree)  # two modules in one grid cell
    except BodyError as exc:
        raise BodyError(f"{path}: {exc}") from None
    return tree
