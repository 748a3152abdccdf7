"""``evomorph render`` and ``evomorph view``: videos, stills and contact sheets of robots with
MuJoCo's renderer, headless (docs/rendering.md), and MuJoCo's interactive viewer."""

from __future__ import annotations

import argparse
import math
import sys
from typing import TYPE_CHECKING

from evomorph import limits
from evomorph.cli.options import add_catalogue_args, add_study_args, simulation_inputs
from evomorph.cli.parser import COUNT, number
from evomorph.errors import InputError
from evomorph.files import dumps_json

if TYPE_CHECKING:
    from evomorph.cli.parser import Subparsers
    from evomorph.viz.ranking import RankedRobot


def add_parsers(sub: Subparsers) -> None:
    """Register ``render`` and ``view``."""
    _add_render(sub)
    _add_view(sub)


def _add_simulation_args(q: argparse.ArgumentParser) -> None:
    q.add_argument(
        "--terrain",
        default=None,
        metavar="plain|reference|PATH.npz",
        help="terrain (default plain, or the condition's terrain with --config)",
    )
    add_study_args(q, required=False)
    q.add_argument("--condition", metavar="NAME", help="simulate as the study's runs of it were")
    q.add_argument("--seconds", type=number("simulation.seconds"), help="simulated seconds (30)")
    add_catalogue_args(q)


def _add_render(sub: Subparsers) -> None:
    p = sub.add_parser(
        "render",
        help="video (.mp4, or animated .webp) of a robot walking, its starting pose (.png), or a "
        "contact sheet",
        description="Render robots headless with MuJoCo (EGL or OSMesa; MUJOCO_GL is honoured). "
        "ROBOT.json: a robot JSON or a run's final_population.json (its best).",
        intermixed=True,  # ROBOT --size WxH OUT
    )
    p.add_argument("paths", nargs="*", metavar="ROBOT.json ... OUT.mp4|OUT.webp|OUT.png")
    _add_simulation_args(p)
    p.add_argument(
        "--fps",
        type=number(limits.Bound(key="fps", low=0, open_low=True, high=240, unit="Hz")),
        default=30.0,
        help="frames per second (30; at most 240)",
    )
    p.add_argument("--size", default="640x480", metavar="WxH", help="frame size (640x480)")
    p.add_argument("--rank", type=COUNT, default=1, help="render the K-th fittest robot given (1)")
    p.add_argument(
        "--sheet", type=COUNT, default=None, metavar="N", help="contact sheet: N stills per robot"
    )
    p.add_argument("--top", type=COUNT, default=None, help="contact sheet of the N fittest (all)")
    p.add_argument(
        "--check-gl", action="store_true", help="print the GL backend that works, or fail"
    )
    p.set_defaults(func=_render)


def robot_label(ranked: RankedRobot) -> str:
    """A robot's label in a frame: its run's folder (or its file's name) and recorded fitness."""
    from pathlib import Path

    from evomorph.run_files import RunFiles

    p = Path(ranked.source)
    run = RunFiles(root=p.parent)
    name = p.parent.name if p in (run.final_population, run.best) else p.stem
    if not math.isfinite(ranked.fitness):  # no fitness recorded (or an invalid robot)
        return name
    return f"{name}  f = {ranked.fitness:.3g}"


def _render(args: argparse.Namespace) -> None:
    from pathlib import Path

    from evomorph.viz import gl

    if args.check_gl:
        print(gl.require_backend())
        return
    if len(args.paths) < 2:
        raise InputError(
            "give ROBOT.json [ROBOT.json ...] and the output OUT.mp4, OUT.webp or OUT.png"
        )
    *sources, out = args.paths
    suffix = Path(out).suffix.lower()
    if suffix not in (".mp4", ".webp", ".png"):
        raise InputError(
            f"{out}: the output must be .mp4 or .webp (video) or .png (still, contact sheet)"
        )
    gl.require_backend()  # fail at once, before any simulation, if nothing can render
    from evomorph.viz.frames import View, parse_size
    from evomorph.viz.ranking import load_ranked_robots, rank
    from evomorph.viz.stills import render_still
    from evomorph.viz.video import render_contact_sheet, render_video

    width, height = parse_size(args.size)
    terrain, settings = simulation_inputs(args)
    ranked = rank(load_ranked_robots(sources))
    if args.sheet is not None:
        if suffix != ".png":
            raise InputError("--sheet writes a PNG: give OUT.png")
        top = len(ranked) if args.top is None else args.top
        if not 1 <= top <= len(ranked):
            raise InputError(f"--top must be 1 … {len(ranked)} (the robots given), got {top}")
        chosen = ranked[:top]
        view = View(width=width, height=height, fps=args.fps)
        path, results = render_contact_sheet(
            [(r.robot, robot_label(r)) for r in chosen],
            terrain,
            out,
            settings=settings,
            view=view,
            columns=args.sheet,
        )
        summary = {
            "out": str(path),
            "robots": [r.source for r in chosen],
            "fitness": [res.to_dict()["fitness"] for res in results],
        }
        print(dumps_json(summary))
        return
    if not 1 <= args.rank <= len(ranked):
        raise InputError(f"--rank must be 1 … {len(ranked)} (the robots given), got {args.rank}")
    one = ranked[args.rank - 1]
    view = View(width=width, height=height, fps=args.fps)
    if suffix in (".mp4", ".webp"):
        result = render_video(one.robot, terrain, out, settings=settings, view=view)
        print(dumps_json({"robot": one.source, **result.to_dict()}))
        if not result.evaluation.valid:
            print(f"evomorph render: warning: {result.evaluation.reason}", file=sys.stderr)
    else:
        still = render_still(
            one.robot, terrain, out, settings=settings, view=view, label=robot_label(one)
        )
        print(dumps_json({"robot": one.source, "out": str(still)}))


def _add_view(sub: Subparsers) -> None:
    p = sub.add_parser("view", help="MuJoCo's interactive viewer on a robot (needs a display)")
    p.add_argument("robot", metavar="ROBOT.json")
    _add_simulation_args(p)
    p.set_defaults(func=_view)


def _view(args: argparse.Namespace) -> None:
    from evomorph.viz.ranking import load_ranked_robots
    from evomorph.viz.viewer import display_problem, view_robot

    problem = display_problem()
    if problem is not None:
        raise InputError(problem)
    terrain, settings = simulation_inputs(args)
    ranked = load_ranked_robots([args.robot])
    result = view_robot(ranked[0].robot, terrain, settings=settings)
    if result is not None:
        print(dumps_json({"robot": args.robot, **result.to_dict()}))
