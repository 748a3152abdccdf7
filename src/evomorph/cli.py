"""The ``evomorph`` command: parses arguments and calls the package; nothing else.

Every subcommand exits with status 2 and one line on stderr for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

from evomorph.errors import InputError


def _describe(args: argparse.Namespace) -> None:
    from evomorph.body.descriptors import describe
    from evomorph.body.grid import place
    from evomorph.body.tree import load_body

    print(json.dumps(describe(place(load_body(args.body))).to_dict()))


def _draw(args: argparse.Namespace) -> None:
    from evomorph.body.drawing import draw_body_file

    draw_body_file(args.body, args.out)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="evomorph",
        description="Evolve modular robots (CPPN-NEAT), simulate them in MuJoCo, compare bodies.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("describe", help="print the morphological descriptors of a body JSON")
    p.add_argument("body", metavar="BODY.json")
    p.set_defaults(func=_describe)

    p = sub.add_parser("draw", help="draw a body JSON at true module sizes (PNG/PDF)")
    p.add_argument("body", metavar="BODY.json")
    p.add_argument("out", metavar="OUT.png")
    p.set_defaults(func=_draw)

    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int | None] = args.func
    try:
        return int(func(args) or 0)
    except InputError as exc:
        print(f"evomorph {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
