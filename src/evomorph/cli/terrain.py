"""``evomorph terrain``: write a terrain file and its hill-shaded map, print its statistics."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from evomorph.errors import InputError
from evomorph.files import dumps_json, parse_json

if TYPE_CHECKING:
    from evomorph.cli.parser import Subparsers


def add_parsers(sub: Subparsers) -> None:
    """Register ``terrain``."""
    p = sub.add_parser(
        "terrain", help="write a terrain (.npz + hill-shade .png); print its statistics as JSON"
    )
    p.add_argument(
        "--spec",
        required=True,
        metavar="JSON",
        help='the terrain as a config entry in JSON, e.g. \'{"kind": "plain"}\', '
        '\'{"kind": "reference"}\' (the study\'s hills mesh) or \'{"kind": "rough", '
        '"seed": 3}\' (the procedural field; its keys and defaults: config/README.md)',
    )
    p.add_argument("out", metavar="OUT.npz")
    p.set_defaults(func=_terrain)


def _terrain(args: argparse.Namespace) -> None:
    from evomorph.sim.terrain import TerrainSpec, save_terrain
    from evomorph.viz.hillshade import png_path, save_terrain_map

    try:
        spec = TerrainSpec.from_dict(parse_json(args.spec))
    except InputError as exc:
        raise InputError(f"--spec: {exc}") from None
    terrain = spec.build()
    stats = save_terrain(terrain, args.out)
    save_terrain_map(terrain, png_path(args.out))
    print(dumps_json(stats))
