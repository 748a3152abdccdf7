"""``evomorph evolve``: run (or resume) one seed of one condition of a study."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from evomorph.cli.options import add_study_args, study_of
from evomorph.cli.parser import SEED, integer

if TYPE_CHECKING:
    from evomorph.cli.parser import Subparsers


def add_parsers(sub: Subparsers) -> None:
    """Register ``evolve``."""
    p = sub.add_parser(
        "evolve", help="run (or resume) one seed of one condition: CPPN-NEAT (mu + lambda)"
    )
    add_study_args(p, required=True)
    p.add_argument("--condition", required=True, metavar="NAME")
    p.add_argument("--seed", type=SEED, required=True, metavar="N")
    p.add_argument(
        "--out", required=True, metavar="DIR", help="run directory (resumes if it has a state)"
    )
    p.add_argument(
        "--threads",
        type=integer("threads"),
        default=None,
        help="worker processes (default: the config's threads)",
    )
    p.add_argument(
        "--terrain",
        default=None,
        metavar="PATH.npz",
        help="terrain file to use instead of generating the condition's terrain",
    )
    p.set_defaults(func=_evolve)


def _evolve(args: argparse.Namespace) -> None:
    import logging

    from evomorph.evolution.simulated import evolve_simulated
    from evomorph.sim.terrain import load_terrain

    study = study_of(args, seed=args.seed)
    condition = study.condition(args.condition)
    threads = study.threads if args.threads is None else args.threads
    settings = study.evolution_settings(condition.name, args.seed)
    terrain = (
        load_terrain(args.terrain) if args.terrain is not None else study.terrain_of(condition.name)
    )
    logging.basicConfig(
        level=logging.INFO, stream=sys.stderr, format="%(asctime)s %(name)s: %(message)s"
    )
    evolve_simulated(
        settings,
        condition=condition.name,
        terrain=terrain,
        simulation=study.simulation_settings(condition.name),
        out_dir=args.out,
        threads=threads,
    )
