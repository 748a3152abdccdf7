"""``evomorph aggregate``, ``stats``, ``compare-paper`` and ``ablation``: the records of a
study's runs as tables, the Wilcoxon tests of an experiment, those side by side with the
paper's (docs/method.md §13), and one experiment's tests in several arms of a model study."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

from evomorph.cli.parser import number
from evomorph.errors import InputError

if TYPE_CHECKING:
    from pathlib import Path

    import pandas as pd

    from evomorph.analysis.aggregate import RunSource
    from evomorph.cli.parser import Subparsers


def add_parsers(sub: Subparsers) -> None:
    """Register ``aggregate``, ``stats``, ``compare-paper``, ``ablation``, ``qualitative`` and
    ``validity``."""
    _add_aggregate(sub)
    _add_stats(sub)
    _add_compare_paper(sub)
    _add_ablation(sub)
    _add_qualitative(sub)
    _add_validity(sub)


def _add_aggregate(sub: Subparsers) -> None:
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
    p.add_argument(
        "--evaluations",
        nargs=3,
        action="append",
        metavar=("CONDITION", "SEED", "EVALUATIONS.parquet"),
        help="a run's evaluations, whose flags --out-flagged counts (repeat)",
    )
    p.add_argument(
        "--out-flagged",
        metavar="FLAGGED.csv",
        help="per condition the evaluations, final individuals and best robots that the "
        "validity rule flags (needs --population and --evaluations for each --run)",
    )
    p.set_defaults(func=_aggregate)


def _aggregate(args: argparse.Namespace) -> None:
    from evomorph.analysis.aggregate import aggregate_runs
    from evomorph.analysis.io import write_csv_atomic

    if args.out_runs == args.out_progression:
        raise InputError(f"--out-runs and --out-progression are both {args.out_runs}")
    sources = [_parse_run_arg(v) for v in args.run]
    software = _run_software(args, sources) if args.out_software else None
    flagged = None
    if args.out_flagged:  # counted before anything is written
        from evomorph.analysis.validity import ValidityRun, count_flagged

        populations = _per_run(args.population, "--population", sources)
        evaluations = _per_run(args.evaluations, "--evaluations", sources)
        flag_runs = [
            ValidityRun(
                condition=s.condition,
                seed=s.seed,
                evaluations=evaluations[s.condition, s.seed],
                final_population=populations[s.condition, s.seed],
            )
            for s in sources
        ]
        flagged = count_flagged(flag_runs)
    runs, progression = aggregate_runs(sources)
    write_csv_atomic(runs, args.out_runs)
    write_csv_atomic(progression, args.out_progression)
    if software is not None:
        write_csv_atomic(software, args.out_software)
    if flagged is not None:
        write_csv_atomic(flagged, args.out_flagged)


def _per_run(
    given: Sequence[Sequence[str]] | None, flag: str, sources: Sequence[RunSource]
) -> dict[tuple[str, int], Path]:
    """``flag CONDITION SEED PATH`` values by run; `InputError` unless each --run has one."""
    from pathlib import Path

    out: dict[tuple[str, int], Path] = {}
    for condition, seed, path in given or []:
        try:
            out[condition, int(seed)] = Path(path)
        except ValueError:
            raise InputError(f"{flag} {condition} {seed} {path}: SEED must be an integer") from None
    missing = [f"{s.condition} seed {s.seed}" for s in sources if (s.condition, s.seed) not in out]
    if missing:
        raise InputError(f"--out-flagged needs one {flag} per --run: none for {', '.join(missing)}")
    return out


def _parse_run_arg(values: Sequence[str]) -> RunSource:
    from pathlib import Path

    from evomorph.analysis.aggregate import RunSource

    condition, seed, index, path = values
    try:
        return RunSource(
            condition=condition, seed=int(seed), seed_index=int(index), history=Path(path)
        )
    except ValueError:
        raise InputError(f"--run {' '.join(values)}: SEED and INDEX must be integers") from None


def _run_software(args: argparse.Namespace, sources: Sequence[RunSource]) -> pd.DataFrame:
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


def _add_stats(sub: Subparsers) -> None:
    p = sub.add_parser("stats", help="Wilcoxon tables of one experiment (CSV, Markdown, LaTeX)")
    p.add_argument("--runs", required=True, metavar="RUNS.csv", help="from `evomorph aggregate`")
    p.add_argument("--conditions", nargs=2, required=True, metavar=("A", "B"))
    p.add_argument("--title", default="")
    p.add_argument("--headline", choices=["signed_rank", "rank_sum"], default="rank_sum")
    p.add_argument("--alpha", type=number("analysis.alpha"), default=0.05)
    p.add_argument(
        "--random-streams",
        choices=["independent", "common"],
        default="independent",
        help="the study's evolution.random_streams: the tables show the seed-paired signed-rank "
        "test only with common streams (or as the headline)",
    )
    p.add_argument("--out-csv", required=True, metavar="TABLE.csv")
    p.add_argument("--out-md", required=True, metavar="TABLE.md")
    p.add_argument("--out-tex", required=True, metavar="TABLE.tex")
    p.set_defaults(func=_stats)


def _two_conditions(args: argparse.Namespace) -> tuple[str, str]:
    a, b = args.conditions
    if a == b:
        raise InputError(f"--conditions {a} {b}: compares a condition with itself; give two")
    return a, b


def _stats(args: argparse.Namespace) -> None:
    from pathlib import Path

    from evomorph.analysis.aggregate import read_aggregate_table
    from evomorph.analysis.stats import compare_conditions
    from evomorph.analysis.tables import TableSpec, write_stats_tables

    a, b = _two_conditions(args)
    spec = TableSpec(
        title=args.title or f"{a} vs. {b}",
        condition_a=a,
        condition_b=b,
        headline=args.headline,
        alpha=args.alpha,
        paired=args.random_streams == "common",
    )
    table = compare_conditions(read_aggregate_table(args.runs, "runs"), a, b)
    write_stats_tables(
        table, spec, csv=Path(args.out_csv), markdown=Path(args.out_md), latex=Path(args.out_tex)
    )


def _add_compare_paper(sub: Subparsers) -> None:
    p = sub.add_parser(
        "compare-paper", help="one experiment's statistics side by side with the paper's"
    )
    p.add_argument("--stats", required=True, metavar="TABLE.csv", help="from `evomorph stats`")
    p.add_argument(
        "--runs",
        metavar="RUNS.csv",
        help="from `evomorph aggregate`: the authors' six tests (run-level mean, median, max; "
        "full and filtered); without it they are left empty",
    )
    p.add_argument(
        "--paper",
        metavar="KEY",
        help="the paper's experiment (exp1, exp2); leave out for one the paper did not run",
    )
    p.add_argument("--conditions", nargs=2, required=True, metavar=("A", "B"))
    p.add_argument("--title", default="")
    p.add_argument("--alpha", type=number("analysis.alpha"), default=0.05)
    p.add_argument("--out-csv", required=True, metavar="COMPARISON.csv")
    p.add_argument("--out-md", required=True, metavar="COMPARISON.md")
    p.set_defaults(func=_compare_paper)


def _compare_paper(args: argparse.Namespace) -> None:
    from pathlib import Path

    from evomorph.analysis.comparison import ComparisonSpec, compare_with_paper, write_comparison
    from evomorph.analysis.io import read_table
    from evomorph.analysis.paper import paper_results
    from evomorph.analysis.stats import STATS_COLUMNS

    a, b = _two_conditions(args)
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
    from evomorph.analysis.aggregate import read_aggregate_table

    runs = read_aggregate_table(args.runs, "runs") if args.runs else None
    comparison = compare_with_paper(stats, paper, alpha=args.alpha, runs=runs, conditions=(a, b))
    write_comparison(comparison, spec, csv=Path(args.out_csv), markdown=Path(args.out_md))


def _add_ablation(sub: Subparsers) -> None:
    p = sub.add_parser(
        "ablation",
        help="one experiment's rank-sum p and Cliff's delta in each arm, beside the paper's "
        "(table and forest plot)",
    )
    p.add_argument(
        "--arm",
        nargs=2,
        action="append",
        required=True,
        metavar=("NAME", "RUNS.csv"),
        help="an arm: its name (letters, digits, _) and its runs table from `evomorph "
        "aggregate` (repeat; the table's order)",
    )
    p.add_argument("--conditions", nargs=2, required=True, metavar=("A", "B"))
    p.add_argument(
        "--paper",
        metavar="KEY",
        help="the paper's experiment (exp1, exp2); leave out for one the paper did not run",
    )
    p.add_argument("--title", default="")
    p.add_argument("--alpha", type=number("analysis.alpha"), default=0.05)
    p.add_argument("--out-csv", required=True, metavar="ABLATION.csv")
    p.add_argument("--out-md", required=True, metavar="ABLATION.md")
    p.add_argument(
        "--out-figure", nargs="+", required=True, metavar="FILE", help="the forest plot: .png/.pdf"
    )
    p.set_defaults(func=_ablation)


def _ablation(args: argparse.Namespace) -> None:
    import re
    from pathlib import Path

    from evomorph.analysis.ablation import AblationSpec, ablation_table, read_arms, write_ablation
    from evomorph.analysis.figures import plot_ablation
    from evomorph.analysis.paper import paper_results

    a, b = _two_conditions(args)
    arms: dict[str, Path] = {}
    for name, path in args.arm:
        if not re.fullmatch(r"[A-Za-z0-9_]+", name):
            raise InputError(f"--arm {name} {path}: NAME may have letters, digits and _ only")
        if name in arms:
            raise InputError(f"--arm {name} is given twice ({arms[name]} and {path})")
        arms[name] = Path(path)
    spec = AblationSpec(
        title=args.title or f"{a} vs. {b}",
        condition_a=a,
        condition_b=b,
        alpha=args.alpha,
        paper=paper_results().experiment(args.paper) if args.paper else None,
        arms=arms,
    )
    table = ablation_table(read_arms(spec), spec)
    write_ablation(table, spec, csv=Path(args.out_csv), markdown=Path(args.out_md))
    plot_ablation(table, list(arms), args.out_figure, title=spec.title)


def _add_qualitative(sub: Subparsers) -> None:
    p = sub.add_parser(
        "qualitative",
        help="chain-like share, diversity and complexity of the bodies per condition "
        "(docs/method.md §13.4)",
    )
    p.add_argument(
        "--run",
        nargs=4,
        action="append",
        required=True,
        metavar=("CONDITION", "SEED", "FINAL_POPULATION.json", "BEST.json"),
        help="one run: its condition, seed, final population and best robot (repeat)",
    )
    p.add_argument(
        "--experiment",
        nargs=3,
        action="append",
        metavar=("NAME", "A", "B"),
        help="also the difference A − B of each measure (repeat)",
    )
    p.add_argument("--out-csv", required=True, metavar="QUALITATIVE.csv")
    p.add_argument("--out-md", required=True, metavar="QUALITATIVE.md")
    p.set_defaults(func=_qualitative)


def _qualitative(args: argparse.Namespace) -> None:
    from pathlib import Path

    from evomorph.analysis.qualitative import QualitativeRun, qualitative_table, write_qualitative

    runs = []
    for condition, seed, final, best in args.run:
        try:
            number_seed = int(seed)
        except ValueError:
            raise InputError(
                f"--run {condition} {seed} {final} {best}: SEED must be an integer"
            ) from None
        runs.append(
            QualitativeRun(
                condition=condition, seed=number_seed, final_population=Path(final), best=Path(best)
            )
        )
    experiments = {name: (a, b) for name, a, b in args.experiment or []}
    table = qualitative_table(runs, experiments)
    write_qualitative(table, csv=Path(args.out_csv), markdown=Path(args.out_md))


def _add_validity(sub: Subparsers) -> None:
    p = sub.add_parser(
        "validity",
        help="the shares that the validity rule flags per condition, with the commonest reasons",
    )
    p.add_argument(
        "--flagged",
        required=True,
        metavar="FLAGGED.csv",
        help="from `evomorph aggregate --out-flagged`",
    )
    p.add_argument("--out-csv", required=True, metavar="VALIDITY.csv")
    p.add_argument("--out-md", required=True, metavar="VALIDITY.md")
    p.set_defaults(func=_validity)


def _validity(args: argparse.Namespace) -> None:
    from pathlib import Path

    from evomorph.analysis.io import read_table
    from evomorph.analysis.validity import validity_table, write_validity

    table = validity_table(read_table(args.flagged), str(args.flagged))
    write_validity(table, csv=Path(args.out_csv), markdown=Path(args.out_md))
