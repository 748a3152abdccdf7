"""The ``evomorph`` command: parses arguments and calls the package; nothing else.

Every subcommand exits with status 2 and one line on stderr for bad input (a bad flag too:
every number a flag takes is held to the bounds of `evomorph.limits`, as the config key it
stands for) and for a file that cannot be written (docs/failure_modes.md).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from evomorph import limits
from evomorph.errors import InputError
from evomorph.files import check_output_file, dumps_json

if TYPE_CHECKING:
    from evomorph.body.modules import LinearActuatorOverride, ModuleCatalogue


def _number(bound: str | limits.Bound, *, integer: bool | None = None) -> Callable[[str], float]:
    """An argparse type: a number within ``bound`` (an `evomorph.limits.BOUNDS` key, so a flag
    obeys the bounds of the config key it stands for, or a `evomorph.limits.Bound`)."""
    b = limits.BOUNDS[bound] if isinstance(bound, str) else bound
    as_int = b.integer if integer is None else integer

    def parse(text: str):
        try:
            value = int(text) if as_int else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {'an integer' if as_int else 'a number'}"
            ) from None
        if not b.allows(value):
            raise argparse.ArgumentTypeError(f"{text} is not allowed; allowed: {b.describe()}")
        return value

    parse.__name__ = "integer" if as_int else "number"
    return parse


#: Flags that take a count or an index: integers >= 1.
_COUNT = _number(limits.Bound(key="count", integer=True, low=1))
#: Random seeds: integers >= 0.
_SEED = _number("seeds[*]")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (``evomorph CMD: error: ...``), exit 2."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {_one_line(message)} (see {self.prog} --help)\n")


def _describe(args: argparse.Namespace) -> None:
    from evomorph.body.descriptors import describe
    from evomorph.body.grid import place
    from evomorph.body.load import load_body

    print(dumps_json(describe(place(load_body(args.body))).to_dict()))


def _draw(args: argparse.Namespace) -> None:
    from evomorph.viz.drawing import draw_body_file

    draw_body_file(args.body, args.out)


# --- analysis: aggregate, stats, figures (docs/method.md §13) ---------------------------------


def _catalogue_from_args(args: argparse.Namespace) -> ModuleCatalogue:
    """The module catalogue of the ``--la-*`` flags (`evomorph.body.modules.LA_OVERRIDES`)."""
    from evomorph.body.modules import LA_OVERRIDES, catalogue_with_linear_actuator

    given = {o.key: getattr(args, _la_dest(o)) for o in LA_OVERRIDES}
    overrides = {key: value for key, value in given.items() if value is not None}
    try:
        return catalogue_with_linear_actuator(overrides)
    except ValueError as exc:
        raise InputError(f"--la-*: {exc}") from None


def _la_dest(override: LinearActuatorOverride) -> str:
    return f"la_{override.key}"


def _la_given(args: argparse.Namespace) -> list[str]:
    from evomorph.body.modules import LA_OVERRIDES

    return [o.flag for o in LA_OVERRIDES if getattr(args, _la_dest(o)) is not None]


def _add_catalogue_args(p: argparse.ArgumentParser) -> None:
    from evomorph.body.modules import LA_OVERRIDES

    g = p.add_argument_group("linear actuator overrides (default: the reference module)")
    for o in LA_OVERRIDES:
        unit = limits.BOUNDS[o.bound_key].unit
        g.add_argument(
            o.flag,
            dest=_la_dest(o),
            type=_number(o.bound_key),
            metavar=unit.upper(),
            help=f"{o.description}, {unit}",
        )


def _parse_run_arg(values: Sequence[str]):
    from pathlib import Path

    from evomorph.analysis.aggregate import RunSource

    condition, seed, index, path = values
    try:
        return RunSource(
            condition=condition, seed=int(seed), seed_index=int(index), history=Path(path)
        )
    except ValueError:
        raise InputError(f"--run {' '.join(values)}: SEED and INDEX must be integers") from None


def _aggregate(args: argparse.Namespace) -> None:
    from evomorph.analysis.aggregate import aggregate_runs
    from evomorph.analysis.io import write_csv_atomic

    if args.out_runs == args.out_progression:
        raise InputError(f"--out-runs and --out-progression are both {args.out_runs}")
    sources = [_parse_run_arg(v) for v in args.run]
    software = _run_software(args, sources) if args.out_software else None
    runs, progression = aggregate_runs(sources)
    write_csv_atomic(runs, args.out_runs)
    write_csv_atomic(progression, args.out_progression)
    if software is not None:
        write_csv_atomic(software, args.out_software)


def _run_software(args: argparse.Namespace, sources):
    """The software table of ``aggregate --out-software``; a warning on stderr per difference
    between the runs of an experiment (``--experiment``; else of all runs)."""
    from evomorph.analysis.software import read_run_software, software_table, software_warnings

    given = {}
    for condition, seed, path in args.population or []:
        try:
            given[condition, int(seed)] = path
        except ValueError:
            raise InputError(
                f"--population {condition} {seed} {path}: SEED must be an integer"
            ) from None
    wanted = [(s.condition, s.seed) for s in sources]
    missing = [f"{c} seed {s}" for c, s in wanted if (c, s) not in given]
    extra = [f"{c} seed {s}" for c, s in given if (c, s) not in set(wanted)]
    if missing or extra:
        problem = f"no --population for {', '.join(missing)}" if missing else ""
        problem += ("; " if missing and extra else "") + (
            f"--population of a run not given with --run: {', '.join(extra)}" if extra else ""
        )
        raise InputError(f"--out-software needs one --population per --run: {problem}")
    table = software_table([read_run_software(c, s, given[c, s]) for c, s in wanted])
    experiments = {name: (a, b) for name, a, b in args.experiment} if args.experiment else None
    for line in software_warnings(table, experiments):
        print(f"evomorph aggregate: warning: {line}", file=sys.stderr)
    return table


def _stats(args: argparse.Namespace) -> None:
    from pathlib import Path

    from evomorph.analysis.aggregate import read_aggregate_table
    from evomorph.analysis.stats import compare_conditions
    from evomorph.analysis.tables import TableSpec, write_stats_tables

    a, b = args.conditions
    if a == b:
        raise InputError(f"--conditions {a} {b}: compares a condition with itself; give two")
    spec = TableSpec(
        title=args.title or f"{a} vs. {b}",
        condition_a=a,
        condition_b=b,
        headline=args.headline,
        alpha=args.alpha,
    )
    table = compare_conditions(read_aggregate_table(args.runs, "runs"), a, b)
    write_stats_tables(
        table, spec, csv=Path(args.out_csv), markdown=Path(args.out_md), latex=Path(args.out_tex)
    )


def _figures_progression(args: argparse.Namespace) -> None:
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


def _compare_paper(args: argparse.Namespace) -> None:
    from pathlib import Path

    from evomorph.analysis.comparison import ComparisonSpec, compare_with_paper, write_comparison
    from evomorph.analysis.io import read_table
    from evomorph.analysis.paper import paper_results
    from evomorph.analysis.stats import STATS_COLUMNS

    a, b = args.conditions
    if a == b:
        raise InputError(f"--conditions {a} {b}: compares a condition with itself; give two")
    paper = paper_results().experiment(args.paper) if args.paper else None
    spec = ComparisonSpec(
        title=args.title or f"{a} vs. {b}",
        condition_a=a,
        condition_b=b,
        alpha=args.alpha,
        paper=paper,
    )
    try:
        stats = read_table(args.stats, STATS_COLUMNS)
    except InputError as exc:
        raise InputError(f"{exc}; expected a statistics table (evomorph stats --out-csv)") from None
    comparison = compare_with_paper(stats, paper, alpha=args.alpha)
    write_comparison(comparison, spec, csv=Path(args.out_csv), markdown=Path(args.out_md))


def _figures_descriptor_progression(args: argparse.Namespace) -> None:
    from evomorph.analysis.aggregate import read_aggregate_table
    from evomorph.analysis.figures import condition_palette, plot_descriptor_progression

    plot_descriptor_progression(
        read_aggregate_table(args.progression, "progression"),
        args.conditions,
        args.out,
        title=args.title,
        palette=condition_palette(args.palette or args.conditions),
    )


def _figures_descriptors(args: argparse.Namespace) -> None:
    from evomorph.analysis.aggregate import read_aggregate_table
    from evomorph.analysis.figures import condition_palette, plot_descriptor_boxes

    plot_descriptor_boxes(
        read_aggregate_table(args.runs, "runs"),
        args.conditions,
        args.out,
        title=args.title,
        palette=condition_palette(args.palette or args.conditions),
    )


def _figures_best(args: argparse.Namespace) -> None:
    from evomorph.viz.figures import load_best, plot_best_bodies

    best = []
    for seed, path in args.best:
        try:
            seed_number = _SEED(seed)
        except argparse.ArgumentTypeError as exc:
            raise InputError(f"--best {seed} {path}: SEED: {exc}") from None
        best.append(load_best(path, seed_number))
    plot_best_bodies(
        best, args.out, count=args.count, catalogue=_catalogue_from_args(args), ncols=args.ncols
    )


def _figures_environments(args: argparse.Namespace) -> None:
    from evomorph.viz.figures import plot_environments

    plot_environments(
        [(name, path) for name, path in args.terrain], args.out, renderer=args.renderer
    )


def _figures_modules(args: argparse.Namespace) -> None:
    from evomorph.viz.figures import plot_modules

    plot_modules(args.out, catalogue=_catalogue_from_args(args), renderer=args.renderer)


def _figures_parameters(args: argparse.Namespace) -> None:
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


def _add_analysis_parsers(sub) -> None:
    """Register ``aggregate``, ``stats``, ``compare-paper`` and ``figures KIND``."""
    p = sub.add_parser(
        "aggregate",
        help="last generation per run -> one row per run; per-generation progression",
    )
    p.add_argument(
        "--run",
        nargs=4,
        action="append",
        required=True,
        metavar=("CONDITION", "SEED", "INDEX", "HISTORY"),
        help="one run: its condition, seed, index in the seed list, history.parquet (repeat)",
    )
    p.add_argument("--out-runs", required=True, metavar="RUNS.csv")
    p.add_argument("--out-progression", required=True, metavar="PROGRESSION.csv")
    p.add_argument(
        "--population",
        nargs=3,
        action="append",
        metavar=("CONDITION", "SEED", "FINAL_POPULATION.json"),
        help="a run's final population, whose software --out-software lists (repeat)",
    )
    p.add_argument(
        "--experiment",
        nargs=3,
        action="append",
        metavar=("NAME", "A", "B"),
        help="warn when the runs of these two conditions differ in their software (repeat)",
    )
    p.add_argument(
        "--out-software",
        metavar="SOFTWARE.csv",
        help="the software of every run (needs --population for each --run); warns on stderr "
        "when the runs of an experiment (or, without --experiment, all runs) differ",
    )
    p.set_defaults(func=_aggregate)

    p = sub.add_parser("stats", help="Wilcoxon tables of one experiment (CSV, Markdown, LaTeX)")
    p.add_argument("--runs", required=True, metavar="RUNS.csv", help="from `evomorph aggregate`")
    p.add_argument("--conditions", nargs=2, required=True, metavar=("A", "B"))
    p.add_argument("--title", default="")
    p.add_argument("--headline", choices=["signed_rank", "rank_sum"], default="rank_sum")
    p.add_argument("--alpha", type=_number("analysis.alpha"), default=0.05)
    p.add_argument("--out-csv", required=True, metavar="TABLE.csv")
    p.add_argument("--out-md", required=True, metavar="TABLE.md")
    p.add_argument("--out-tex", required=True, metavar="TABLE.tex")
    p.set_defaults(func=_stats)

    p = sub.add_parser(
        "compare-paper", help="one experiment's statistics side by side with the paper's"
    )
    p.add_argument("--stats", required=True, metavar="TABLE.csv", help="from `evomorph stats`")
    p.add_argument(
        "--paper",
        metavar="KEY",
        help="the paper's experiment (exp1, exp2); leave out for one the paper did not run",
    )
    p.add_argument("--conditions", nargs=2, required=True, metavar=("A", "B"))
    p.add_argument("--title", default="")
    p.add_argument("--alpha", type=_number("analysis.alpha"), default=0.05)
    p.add_argument("--out-csv", required=True, metavar="COMPARISON.csv")
    p.add_argument("--out-md", required=True, metavar="COMPARISON.md")
    p.set_defaults(func=_compare_paper)

    p = sub.add_parser("figures", help="the paper's figures (PNG/PDF by suffix)")
    kinds = p.add_subparsers(dest="kind", required=True, metavar="KIND")

    def figure(name: str, help_text: str, func) -> argparse.ArgumentParser:
        q = kinds.add_parser(name, help=help_text)
        q.add_argument("--out", nargs="+", required=True, metavar="FILE", help=".png and/or .pdf")
        q.set_defaults(func=func)
        return q

    def conditions(q: argparse.ArgumentParser) -> None:
        q.add_argument("--conditions", nargs="+", required=True, metavar="CONDITION")
        q.add_argument("--title", default="")
        q.add_argument(
            "--palette",
            nargs="+",
            metavar="CONDITION",
            help="all conditions of the study, in order, so colours agree across figures",
        )

    q = figure("progression", "median fitness / no. of LAs over generations", _figures_progression)
    q.add_argument("--progression", required=True, metavar="PROGRESSION.csv")
    q.add_argument("--measure", choices=["fitness", "linear_actuators"], default="fitness")
    conditions(q)
    q = figure(
        "descriptor-progression",
        "every descriptor and the fitness over generations, a panel each",
        _figures_descriptor_progression,
    )
    q.add_argument("--progression", required=True, metavar="PROGRESSION.csv")
    conditions(q)
    q = figure("descriptors", "box plots of the 8 descriptors", _figures_descriptors)
    q.add_argument("--runs", required=True, metavar="RUNS.csv")
    conditions(q)
    q = figure("best", "the best morphologies of a condition's runs", _figures_best)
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
        type=_number("analysis.best_per_condition"),
        default=10,
        help="how many of the best runs",
    )
    q.add_argument("--ncols", type=_COUNT, default=5)
    _add_catalogue_args(q)
    q = figure("environments", "the terrains, hill-shaded", _figures_environments)
    q.add_argument(
        "--terrain", nargs=2, action="append", required=True, metavar=("NAME", "TERRAIN.npz")
    )
    renderer_help = "MuJoCo's renderer where a GL backend works (auto), always, or never"
    q.add_argument(
        "--renderer", choices=("auto", "mujoco", "matplotlib"), default="auto", help=renderer_help
    )
    q = figure("modules", "the module set", _figures_modules)
    _add_catalogue_args(q)
    q.add_argument(
        "--renderer", choices=("auto", "mujoco", "matplotlib"), default="auto", help=renderer_help
    )
    q = figure(
        "parameters", "the EA-parameter table (figure, Markdown, LaTeX)", _figures_parameters
    )
    q.add_argument("--out-md", required=True, metavar="TABLE.md")
    q.add_argument("--out-tex", required=True, metavar="TABLE.tex")
    q.add_argument("--population-size", type=_number("evolution.population_size"), required=True)
    q.add_argument("--offspring-size", type=_number("evolution.offspring_size"), required=True)
    q.add_argument("--generations", type=_number("evolution.generations"), required=True)
    q.add_argument("--seconds", type=_number("simulation.seconds"), required=True)
    q.add_argument("--runs", type=_COUNT, required=True, help="runs per condition")
    q.add_argument("--target-angle-deg", type=_number("simulation.target_angle_deg"), required=True)
    q.add_argument("--crossover", action=argparse.BooleanOptionalAction, default=True)


def _simulate(args: argparse.Namespace) -> None:
    import time

    import numpy as np

    from evomorph.robot import load_robot
    from evomorph.sim.evaluator import Evaluator

    terrain, settings = _simulation_inputs(args)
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


def _evolve(args: argparse.Namespace) -> None:
    import logging

    from evomorph.evolution.simulated import evolve_simulated
    from evomorph.sim.terrain import load_terrain

    study = _study_of(args, seed=args.seed)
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


def _check_config(args: argparse.Namespace) -> None:
    from evomorph.config import load_study_config

    study = load_study_config(args.config)
    summary = {
        "config": args.config,
        "conditions": list(study.conditions),
        "seeds": list(study.seeds),
        "runs": len(study.conditions) * len(study.seeds),
        "experiments": list(study.experiments),
    }
    print(dumps_json(summary))


def _terrain(args: argparse.Namespace) -> None:
    from evomorph.sim.terrain import (
        plain_terrain,
        reference_terrain,
        rough_terrain,
        save_terrain,
    )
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


def _study_of(args: argparse.Namespace, *, seed: int = 0):
    """The study that ``--config FILE`` or ``--settings JSON`` (one run's settings, as the
    workflow passes them) gives, for ``--condition``."""
    from evomorph.config import load_study_config, study_of_run

    if args.settings is not None:
        try:
            return study_of_run(args.settings, args.condition, seed)
        except InputError as exc:
            raise InputError(f"--settings: {exc}") from None
    return load_study_config(args.config)


def _add_study_args(p: argparse.ArgumentParser, *, required: bool) -> None:
    """``--config`` or ``--settings`` (exclusive; one of them if ``required``)."""
    g = p.add_mutually_exclusive_group(required=required)
    g.add_argument("--config", metavar="CONFIG.yaml", help="a study config file")
    g.add_argument(
        "--settings",
        metavar="JSON",
        help="instead of --config: one run's settings, {evolution, simulation, condition, "
        "terrain} as in a study config (what the workflow passes)",
    )


# --- render and view (MuJoCo's renderer, headless; docs/rendering.md) -------------------------


def _simulation_inputs(args: argparse.Namespace):
    """(terrain, simulation settings) of ``simulate``, ``render`` and ``view``: from
    --config/--condition (exactly as that condition's runs were simulated) or the defaults with
    --la-* overrides; then --terrain, --seconds and --timestep where given. The settings are
    checked (rates against the time step, memory) before the terrain is built."""
    import dataclasses

    from evomorph.sim.evaluator import SimulationSettings
    from evomorph.sim.terrain import terrain_from_argument

    if (args.config is None and args.settings is None) != (args.condition is None):
        raise InputError("--config and --condition go together (so do --settings and --condition)")
    study = condition = None
    if args.condition is not None:
        if _la_given(args):
            raise InputError(
                f"{', '.join(_la_given(args))}: not with --config or --settings, whose "
                "condition sets the linear actuator (conditions.NAME.linear_actuator)"
            )
        study = _study_of(args)
        condition = study.condition(args.condition).name
        settings = study.simulation_settings(condition)
    else:
        settings = SimulationSettings(catalogue=_catalogue_from_args(args))
    flags = {"seconds": args.seconds, "timestep_s": getattr(args, "timestep", None)}
    given = {k: v for k, v in flags.items() if v is not None}
    if given:
        try:
            settings = dataclasses.replace(settings, **given)
        except InputError as exc:
            names = {"seconds": "--seconds", "timestep_s": "--timestep"}
            shown = " ".join(f"{names[k]} {v:g}" for k, v in given.items())
            raise InputError(f"{shown}: {exc}") from None
    if getattr(args, "fps", None) is not None:  # render: the frames' schedule too
        settings.check_memory(frame_hz=args.fps)
    if args.terrain is not None:
        terrain = terrain_from_argument(args.terrain)
    elif study is not None:
        terrain = study.terrain_of(condition)
    else:
        terrain = terrain_from_argument("plain")
    return terrain, settings


def _robot_label(ranked) -> str:
    from pathlib import Path

    p = Path(ranked.source)
    name = p.parent.name if p.name in ("final_population.json", "best.json") else p.stem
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
        raise InputError("give ROBOT.json [ROBOT.json ...] and the output OUT.mp4 or OUT.png")
    *sources, out = args.paths
    suffix = Path(out).suffix.lower()
    if suffix not in (".mp4", ".png"):
        raise InputError(f"{out}: the output must be .mp4 (video) or .png (still, contact sheet)")
    gl.require_backend()  # fail at once, before any simulation, if nothing can render
    from evomorph.viz.frames import View, parse_size
    from evomorph.viz.ranking import load_ranked_robots, rank
    from evomorph.viz.stills import render_still
    from evomorph.viz.video import render_contact_sheet, render_video

    width, height = parse_size(args.size)
    terrain, settings = _simulation_inputs(args)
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
            [(r.robot, _robot_label(r)) for r in chosen],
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
    chosen = ranked[args.rank - 1]
    view = View(width=width, height=height, fps=args.fps)
    if suffix == ".mp4":
        result = render_video(chosen.robot, terrain, out, settings=settings, view=view)
        print(dumps_json({"robot": chosen.source, **result.to_dict()}))
        if not result.evaluation.valid:
            print(f"evomorph render: warning: {result.evaluation.reason}", file=sys.stderr)
    else:
        path = render_still(
            chosen.robot, terrain, out, settings=settings, view=view, label=_robot_label(chosen)
        )
        print(dumps_json({"robot": chosen.source, "out": str(path)}))


def _view(args: argparse.Namespace) -> None:
    from evomorph.viz.ranking import load_ranked_robots
    from evomorph.viz.viewer import display_problem, view_robot

    problem = display_problem()
    if problem is not None:
        raise InputError(problem)
    terrain, settings = _simulation_inputs(args)
    ranked = load_ranked_robots([args.robot])
    result = view_robot(ranked[0].robot, terrain, settings=settings)
    if result is not None:
        print(dumps_json({"robot": args.robot, **result.to_dict()}))


class _IntermixedParser(_Parser):
    """A subcommand parser whose positionals may come after options (``ROBOT --size WxH OUT``)."""

    _mixing = False

    def parse_known_args(self, args=None, namespace=None):  # type: ignore[override]
        if self._mixing:
            return super().parse_known_args(args, namespace)
        self._mixing = True
        try:
            return self.parse_known_intermixed_args(args, namespace)
        finally:
            self._mixing = False


def _add_render_parsers(sub) -> None:
    """Register ``render`` and ``view``."""

    def common(q: argparse.ArgumentParser) -> None:
        q.add_argument(
            "--terrain",
            default=None,
            metavar="plain|reference|PATH.npz",
            help="terrain (default plain, or the condition's terrain with --config)",
        )
        _add_study_args(q, required=False)
        q.add_argument(
            "--condition", metavar="NAME", help="simulate as the study's runs of it were"
        )
        q.add_argument(
            "--seconds", type=_number("simulation.seconds"), help="simulated seconds (30)"
        )
        _add_catalogue_args(q)

    p = sub.add_parser(
        "render",
        help="video (.mp4) of a robot walking, its starting pose (.png), or a contact sheet",
        description="Render robots headless with MuJoCo (EGL or OSMesa; MUJOCO_GL is honoured). "
        "ROBOT.json: a robot JSON or a run's final_population.json (its best).",
    )
    p.__class__ = _IntermixedParser
    p.add_argument("paths", nargs="*", metavar="ROBOT.json ... OUT.mp4|OUT.png")
    common(p)
    p.add_argument(
        "--fps",
        type=_number(limits.Bound(key="fps", low=0, open_low=True, high=240, unit="Hz")),
        default=30.0,
        help="frames per second (30; at most 240)",
    )
    p.add_argument("--size", default="640x480", metavar="WxH", help="frame size (640x480)")
    p.add_argument("--rank", type=_COUNT, default=1, help="render the K-th fittest robot given (1)")
    p.add_argument(
        "--sheet", type=_COUNT, default=None, metavar="N", help="contact sheet: N stills per robot"
    )
    p.add_argument("--top", type=_COUNT, default=None, help="contact sheet of the N fittest (all)")
    p.add_argument(
        "--check-gl", action="store_true", help="print the GL backend that works, or fail"
    )
    p.set_defaults(func=_render)

    p = sub.add_parser("view", help="MuJoCo's interactive viewer on a robot (needs a display)")
    p.add_argument("robot", metavar="ROBOT.json")
    common(p)
    p.set_defaults(func=_view)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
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
        type=_number("terrains.*.size_m"),
        help="rough: side of the square field (m; default 8)",
    )
    p.add_argument(
        "--roughness", type=_number("terrains.*.roughness"), help="rough: height scale (1.0)"
    )
    p.add_argument("--seed", type=_number("terrains.*.seed"), help="rough: generator seed")
    p.add_argument(
        "--spacing",
        type=_number("terrains.*.spacing_m"),
        help="rough: grid step (m), 0.01 ... 0.125 (default)",
    )
    p.add_argument(
        "--disc-radius",
        type=_number("terrains.*.disc_radius_m"),
        help="rough: radius of the rough disc (m; default 3.3)",
    )
    p.add_argument("out", metavar="OUT.npz")
    p.set_defaults(func=_terrain)

    p = sub.add_parser(
        "simulate", help="simulate robots (body or {body, brain} JSON) and print their fitness"
    )
    p.add_argument("robots", nargs="+", metavar="ROBOT.json")
    p.add_argument(
        "--terrain",
        default=None,
        help="'plain', 'reference' or a terrain .npz (default: the condition's with --config, "
        "else plain)",
    )
    p.add_argument(
        "--seconds", type=_number("simulation.seconds"), help="simulated seconds (default 30)"
    )
    p.add_argument("--timestep", type=_number("simulation.timestep_s"), help="physics step in s")
    _add_study_args(p, required=False)
    p.add_argument(
        "--condition",
        default=None,
        metavar="NAME",
        help="simulate as the runs of this condition were (with --config or --settings)",
    )
    _add_catalogue_args(p)
    p.add_argument(
        "--threads",
        type=_number("threads"),
        default=1,
        help="worker processes (default 1); results do not depend on it",
    )
    p.add_argument(
        "--random-brain",
        type=_SEED,
        default=None,
        metavar="SEED",
        help="draw CPG weights for robots without a brain from this seed",
    )
    p.set_defaults(func=_simulate)

    p = sub.add_parser(
        "evolve", help="run (or resume) one seed of one condition: CPPN-NEAT (mu + lambda)"
    )
    _add_study_args(p, required=True)
    p.add_argument("--condition", required=True, metavar="NAME")
    p.add_argument("--seed", type=_SEED, required=True, metavar="N")
    p.add_argument(
        "--out", required=True, metavar="DIR", help="run directory (resumes if it has a state)"
    )
    p.add_argument(
        "--threads",
        type=_number("threads"),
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

    p = sub.add_parser(
        "check-config",
        help="check a study config as the workflow does (strict YAML, every check a job would "
        "make) and print a summary",
    )
    p.add_argument("config", metavar="CONFIG.yaml")
    p.set_defaults(func=_check_config)

    _add_analysis_parsers(sub)
    _add_render_parsers(sub)

    return parser


#: The arguments that name output files (``evolve --out`` is a folder).
_OUTPUT_ARGS = ("out", "out_runs", "out_progression", "out_csv", "out_md", "out_tex")


def _check_outputs(args: argparse.Namespace) -> None:
    """Before any work: no output file may be an existing folder."""
    if args.command == "evolve":
        return
    outputs = [getattr(args, name, None) for name in _OUTPUT_ARGS]
    if args.command == "render" and len(args.paths) >= 2:
        outputs.append(args.paths[-1])
    for out in outputs:
        for path in out if isinstance(out, list) else [out]:
            if path is not None:
                check_output_file(path)


def _one_line(text: str) -> str:
    """``text`` on one line: every line break (also \\r, \\u2028, ...) becomes a space."""
    return " ".join(text.splitlines())


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand. Bad input, and a file that cannot be read or written (disk full,
    read-only folder), end with exit status 2 and one line on stderr naming the file; an
    interrupt (Ctrl-C) with status 130."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0), or a bad flag (2, its one line already printed)
        return exc.code if isinstance(exc.code, int) else 2
    func: Callable[[argparse.Namespace], int | None] = args.func
    prefix = f"evomorph {args.command}: error:"
    try:
        _check_outputs(args)
        return int(func(args) or 0)
    except InputError as exc:
        print(f"{prefix} {_one_line(str(exc))}", file=sys.stderr)
        return 2
    except OSError as exc:  # one not mapped where it arose: still one line naming the file
        where = f"{exc.filename}: " if exc.filename is not None else ""
        reason = exc.strerror or str(exc)
        print(f"{prefix} {_one_line(where + reason)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"evomorph {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
