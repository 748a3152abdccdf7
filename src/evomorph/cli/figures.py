"""``evomorph figures KIND``: the paper's figures, PNG and/or PDF by suffix (docs/method.md
§13.3), each kind registered next to the function that draws it."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import TYPE_CHECKING

from evomorph.cli.options import add_catalogue_args, catalogue_from_args
from evomorph.cli.parser import COUNT, SEED, integer, number
from evomorph.errors import InputError

if TYPE_CHECKING:
    from evomorph.cli.parser import Subparsers

_RENDERER_HELP = "MuJoCo's renderer where a GL backend works (auto), always, or never"


def add_parsers(sub: Subparsers) -> None:
    """Register ``figures`` and its kinds."""
    p = sub.add_parser("figures", help="the paper's figures (PNG/PDF by suffix)")
    kinds = p.add_subparsers(dest="kind", required=True, metavar="KIND")
    for add in (
        _add_progression,
        _add_descriptor_progression,
        _add_descriptors,
        _add_best,
        _add_environments,
        _add_modules,
        _add_parameters,
    ):
        add(kinds)


def _figure(
    kinds: Subparsers, name: str, help_text: str, func: Callable[[argparse.Namespace], None]
) -> argparse.ArgumentParser:
    q = kinds.add_parser(name, help=help_text)
    q.add_argument("--out", nargs="+", required=True, metavar="FILE", help=".png and/or .pdf")
    q.set_defaults(func=func)
    return q


def _add_conditions(q: argparse.ArgumentParser) -> None:
    q.add_argument("--conditions", nargs="+", required=True, metavar="CONDITION")
    q.add_argument("--title", default="")
    q.add_argument(
        "--palette",
        nargs="+",
        metavar="CONDITION",
        help="all conditions of the study, in order, so colours agree across figures",
    )


def _add_renderer(q: argparse.ArgumentParser) -> None:
    q.add_argument(
        "--renderer", choices=("auto", "mujoco", "matplotlib"), default="auto", help=_RENDERER_HELP
    )


def _add_progression(kinds: Subparsers) -> None:
    q = _figure(kinds, "progression", "median fitness / no. of LAs over generations", _progression)
    q.add_argument("--progression", required=True, metavar="PROGRESSION.csv")
    q.add_argument("--measure", choices=["fitness", "linear_actuators"], default="fitness")
    _add_conditions(q)


def _progression(args: argparse.Namespace) -> None:
    from evomorph.analysis.aggregate import read_aggregate_table
    from evomorph.analysis.figures import condition_palette, plot_progression

    measures = {
        "fitness": ("mean_fitness", "mean fitness"),
        "linear_actuators": ("linear_actuators", "mean no. linear actuators"),
    }
    column, label = measures[args.measure]
    plot_progression(
        read_aggregate_table(args.progression, "progression"),
        args.conditions,
        column,
        args.out,
        ylabel=label,
        title=args.title,
        palette=condition_palette(args.palette or args.conditions),
    )


def _add_descriptor_progression(kinds: Subparsers) -> None:
    q = _figure(
        kinds,
        "descriptor-progression",
        "every descriptor and the fitness over generations, a panel each",
        _descriptor_progression,
    )
    q.add_argument("--progression", required=True, metavar="PROGRESSION.csv")
    _add_conditions(q)


def _descriptor_progression(args: argparse.Namespace) -> None:
    from evomorph.analysis.aggregate import read_aggregate_table
    from evomorph.analysis.figures import condition_palette, plot_descriptor_progression

    plot_descriptor_progression(
        read_aggregate_table(args.progression, "progression"),
        args.conditions,
        args.out,
        title=args.title,
        palette=condition_palette(args.palette or args.conditions),
    )


def _add_descriptors(kinds: Subparsers) -> None:
    q = _figure(kinds, "descriptors", "box plots of the 8 descriptors", _descriptors)
    q.add_argument("--runs", required=True, metavar="RUNS.csv")
    _add_conditions(q)


def _descriptors(args: argparse.Namespace) -> None:
    from evomorph.analysis.aggregate import read_aggregate_table
    from evomorph.analysis.figures import condition_palette, plot_descriptor_boxes

    plot_descriptor_boxes(
        read_aggregate_table(args.runs, "runs"),
        args.conditions,
        args.out,
        title=args.title,
        palette=condition_palette(args.palette or args.conditions),
    )


def _add_best(kinds: Subparsers) -> None:
    q = _figure(kinds, "best", "the best morphologies of a condition's runs", _best)
    q.add_argument(
        "--best",
        nargs=2,
        action="append",
        required=True,
        metavar=("SEED", "FINAL_POPULATION.json"),
        help="a run's final population (its fittest is drawn) or a robot JSON with 'fitness'",
    )
    q.add_argument(
        "--count",
        type=integer("analysis.best_per_condition"),
        default=10,
        help="how many of the best runs",
    )
    q.add_argument("--ncols", type=COUNT, default=5)
    add_catalogue_args(q)


def _best(args: argparse.Namespace) -> None:
    from evomorph.viz.figures import load_best, plot_best_bodies

    best = []
    for seed, path in args.best:
        try:
            seed_number = SEED(seed)
        except argparse.ArgumentTypeError as exc:
            raise InputError(f"--best {seed} {path}: SEED: {exc}") from None
        best.append(load_best(path, seed_number))
    plot_best_bodies(
        best, args.out, count=args.count, catalogue=catalogue_from_args(args), ncols=args.ncols
    )


def _add_environments(kinds: Subparsers) -> None:
    q = _figure(kinds, "environments", "the terrains, hill-shaded", _environments)
    q.add_argument(
        "--terrain", nargs=2, action="append", required=True, metavar=("NAME", "TERRAIN.npz")
    )
    _add_renderer(q)


def _environments(args: argparse.Namespace) -> None:
    from evomorph.viz.figures import plot_environments

    plot_environments(
        [(name, path) for name, path in args.terrain], args.out, renderer=args.renderer
    )


def _add_modules(kinds: Subparsers) -> None:
    q = _figure(kinds, "modules", "the module set", _modules)
    add_catalogue_args(q)
    _add_renderer(q)


def _modules(args: argparse.Namespace) -> None:
    from evomorph.viz.figures import plot_modules

    plot_modules(args.out, catalogue=catalogue_from_args(args), renderer=args.renderer)


def _add_parameters(kinds: Subparsers) -> None:
    q = _figure(
        kinds, "parameters", "the EA-parameter table (figure, Markdown, LaTeX)", _parameters
    )
    q.add_argument("--out-md", required=True, metavar="TABLE.md")
    q.add_argument("--out-tex", required=True, metavar="TABLE.tex")
    q.add_argument("--population-size", type=integer("evolution.population_size"), required=True)
    q.add_argument("--offspring-size", type=integer("evolution.offspring_size"), required=True)
    q.add_argument("--generations", type=integer("evolution.generations"), required=True)
    q.add_argument("--seconds", type=number("simulation.seconds"), required=True)
    q.add_argument("--runs", type=COUNT, required=True, help="runs per condition")
    q.add_argument("--target-angle-deg", type=number("simulation.target_angle_deg"), required=True)
    q.add_argument("--crossover", action=argparse.BooleanOptionalAction, default=True)


def _parameters(args: argparse.Namespace) -> None:
    from evomorph.analysis.figures import plot_parameter_table
    from evomorph.analysis.tables import ea_parameter_rows, parameters_latex, parameters_markdown
    from evomorph.files import write_text_atomic

    rows = ea_parameter_rows(
        population_size=args.population_size,
        offspring_size=args.offspring_size,
        generations=args.generations,
        seconds=args.seconds,
        runs=args.runs,
        target_angle_deg=args.target_angle_deg,
        crossover=args.crossover,
    )
    write_text_atomic(args.out_md, parameters_markdown(rows))
    write_text_atomic(args.out_tex, parameters_latex(rows))
    plot_parameter_table(rows, args.out)
