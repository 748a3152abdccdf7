"""``evomorph terrain``: write a terrain file and its hill-shaded map, print its statistics."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from evomorph.cli.parser import integer, number
from evomorph.errors import InputError
from evomorph.files import dumps_json

if TYPE_CHECKING:
    from evomorph.cli.parser import Subparsers


def add_parsers(sub: Subparsers) -> None:
    """Register ``terrain``."""
    p = sub.add_parser(
        "terrain", help="write a terrain (.npz + hill-shade .png); print its statistics as JSON"
    )
    p.add_argument(
        "--kind",
        choices=("plain", "reference", "rough"),
        required=True,
        help="plain; reference: the study's hills mesh; rough: the procedural field",
    )
    p.add_argument(
        "--size",
        type=number("terrains.*.size_m"),
        help="rough: side of the square field (m; default 8)",
    )
    p.add_argument(
        "--roughness", type=number("terrains.*.roughness"), help="rough: height scale (1.0)"
    )
    p.add_argument("--seed", type=integer("terrains.*.seed"), help="rough: generator seed")
    p.add_argument(
        "--spacing",
        type=number("terrains.*.spacing_m"),
        help="rough: grid step (m), 0.01 ... 0.125 (default)",
    )
    p.add_argument(
        "--disc-radius",
        type=number("terrains.*.disc_radius_m"),
        help="rough: radius of the rough disc (m; default 3.3)",
    )
    p.add_argument("out", metavar="OUT.npz")
    p.set_defaults(func=_terrain)


def _terrain(args: argparse.Namespace) -> None:
    from evomorph.sim.terrain import plain_terrain, reference_terrain, rough_terrain, save_terrain
    from evomorph.viz.hillshade import png_path, save_terrain_map

    given = [
        option
        for option, value in (
            ("--size", args.size),
            ("--roughness", args.roughness),
            ("--seed", args.seed),
            ("--spacing", args.spacing),
            ("--disc-radius", args.disc_radius),
        )
        if value is not None
    ]
    if args.kind != "rough" and given:
        what = {"plain": "a flat plane", "reference": "the study's hills mesh"}[args.kind]
        raise InputError(
            f"--kind {args.kind} ({what}) takes no {', '.join(given)}; only --kind rough has "
            "parameters"
        )
    if args.kind == "plain":
        terrain = plain_terrain()
    elif args.kind == "reference":
        terrain = reference_terrain()
    else:
        if args.seed is None:
            raise InputError("--seed is required for --kind rough")
        optional = {
            "size_m": args.size,
            "roughness": args.roughness,
            "spacing_m": args.spacing,
            "disc_radius_m": args.disc_radius,
        }
        terrain = rough_terrain(
            seed=args.seed, **{k: v for k, v in optional.items() if v is not None}
        )
    stats = save_terrain(terrain, args.out)
    save_terrain_map(terrain, png_path(args.out))
    print(dumps_json(stats))
