"""``evomorph describe`` and ``evomorph draw``: a body JSON's descriptors and its drawing."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from evomorph.files import dumps_json

if TYPE_CHECKING:
    from evomorph.cli.parser import Subparsers


def add_parsers(sub: Subparsers) -> None:
    """Register ``describe`` and ``draw``."""
    p = sub.add_parser("describe", help="print the morphological descriptors of a body JSON")
    p.add_argument("body", metavar="BODY.json")
    p.set_defaults(func=_describe)

    p = sub.add_parser("draw", help="draw a body JSON at true module sizes (PNG/PDF)")
    p.add_argument("body", metavar="BODY.json")
    p.add_argument("out", metavar="OUT.png")
    p.set_defaults(func=_draw)


def _describe(args: argparse.Namespace) -> None:
    from evomorph.body.descriptors import describe
    from evomorph.body.grid import place
    from evomorph.body.load import load_body

    print(dumps_json(describe(place(load_body(args.body))).to_dict()))


def _draw(args: argparse.Namespace) -> None:
    from evomorph.viz.drawing import draw_body_file

    draw_body_file(args.body, args.out)
