"""``evomorph simulate``: simulate robots as the evaluator does and print their fitness;
``evomorph mjcf``: write the MuJoCo model that an evaluation compiles."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from evomorph.cli.options import add_catalogue_args, add_study_args, simulation_inputs
from evomorph.cli.parser import SEED, integer, number
from evomorph.files import dumps_json

if TYPE_CHECKING:
    from evomorph.cli.parser import Subparsers


def _add_model_args(p: argparse.ArgumentParser) -> None:
    """--terrain, --config/--settings with --condition, --la-*: what a robot is simulated on."""
    p.add_argument(
        "--terrain",
        default=None,
        help="'plain', 'reference' or a terrain .npz (default: the condition's with --config, "
        "else plain)",
    )
    add_study_args(p, required=False)
    p.add_argument(
        "--condition",
        default=None,
        metavar="NAME",
        help="simulate as the runs of this condition were (with --config or --settings)",
    )
    add_catalogue_args(p)


def add_parsers(sub: Subparsers) -> None:
    """Register ``simulate`` and ``mjcf``."""
    p = sub.add_parser(
        "simulate", help="simulate robots (body or {body, brain} JSON) and print their fitness"
    )
    p.add_argument("robots", nargs="+", metavar="ROBOT.json")
    p.add_argument(
        "--seconds", type=number("simulation.seconds"), help="simulated seconds (default 30)"
    )
    p.add_argument("--timestep", type=number("simulation.timestep_s"), help="physics step in s")
    _add_model_args(p)
    p.add_argument(
        "--threads",
        type=integer("threads"),
        default=1,
        help="worker processes (default 1); results do not depend on it",
    )
    p.add_argument(
        "--random-brain",
        type=SEED,
        default=None,
        metavar="SEED",
        help="draw CPG weights for robots without a brain from this seed",
    )
    p.set_defaults(func=_simulate)

    p = sub.add_parser(
        "mjcf",
        help="write the MuJoCo model (MJCF) that an evaluation of a robot compiles, for "
        "MuJoCo's own viewer",
    )
    p.add_argument("robot", metavar="ROBOT.json", help="a body or {body, brain} JSON file")
    p.add_argument("--timestep", type=number("simulation.timestep_s"), help="physics step in s")
    _add_model_args(p)
    p.add_argument("--out", default=None, metavar="FILE.xml", help="write here, not to stdout")
    p.set_defaults(func=_mjcf, seconds=None)


def _simulate(args: argparse.Namespace) -> None:
    import time

    import numpy as np

    from evomorph.robot import load_robot
    from evomorph.sim.evaluator import Evaluator

    terrain, settings = simulation_inputs(args)
    rng = None if args.random_brain is None else np.random.default_rng(args.random_brain)
    robots = [load_robot(path, rng=rng) for path in args.robots]
    start = time.perf_counter()
    with Evaluator(terrain, settings, threads=args.threads) as evaluator:
        results = evaluator.evaluate(robots)
    wall = time.perf_counter() - start
    for path, result in zip(args.robots, results, strict=True):
        print(dumps_json({"robot": path, **result.to_dict()}))
    print(
        dumps_json(
            {
                "evaluations": len(results),
                "wall_s": round(wall, 4),
                "evaluations_per_s": round(len(results) / wall, 3) if wall > 0 else None,
            }
        )
    )


def _mjcf(args: argparse.Namespace) -> None:
    from evomorph.body.grid import place
    from evomorph.files import write_text_atomic
    from evomorph.robot import load_robot_body
    from evomorph.sim.evaluator import model_xml

    terrain, settings = simulation_inputs(args)
    text = model_xml(place(load_robot_body(args.robot)), terrain, settings)
    if args.out is None:
        print(text)
    else:
        write_text_atomic(args.out, text + "\n")
