"""The evidence behind docs/results.md that the workflow's tables do not already hold, computed
from this folder's runs.csv and progression.csv (the replication study's aggregate tables) and
evolve_benchmarks.csv (its evolve jobs' benchmark files):

1. The rank-sum p of each measure at generations 10, 20, ..., 50 (do the conditions still
   diverge when the runs stop?).
2. The smallest difference that 20 against 20 runs detect with 80 % power at alpha 0.05, for
   each measure, from the runs' observed spread.
3. For the paper's experiments, the range of U and of |delta| that each p-value the paper
   reports implies for 20 against 20 runs under R's exact rule without ties
   (`evomorph.analysis.stats.implied_effect`), next to evomorph's.
4. The cost of a run of each condition, from evolve_benchmarks.csv (Snakemake's benchmark
   files of the evolve jobs, one row per run), and what config/paper.yaml would cost at it.

    python docs/results/evidence.py    # writes docs/results/evidence.md
    # after a run of the replication study, in its directory: copy its evolve benchmarks
    python docs/results/evidence.py --benchmarks benchmarks/evolve_population
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from evomorph.analysis.paper import MEASURE_LABELS, paper_results
from evomorph.analysis.stats import cliffs_delta, implied_effect, rank_sum_test
from evomorph.config import StudyConfig, load_study_config
from evomorph.files import write_text_atomic

HERE = Path(__file__).parent
ROOT = HERE.parent.parent
MEASURES = tuple(MEASURE_LABELS)  # the 8 descriptors, then mean_fitness
GENERATIONS = (10, 20, 30, 40, 50)
ALPHA, POWER, SIMULATIONS = 0.05, 0.8, 2000
#: Shifts tried, in pooled standard deviations of the two samples.
SHIFTS_SD = tuple(np.round(np.arange(0.5, 1.51, 0.05), 2))


def _p(values_a: np.ndarray, values_b: np.ndarray) -> float:
    return rank_sum_test(values_a, values_b).p


def divergence(progression: pd.DataFrame, a: str, b: str) -> pd.DataFrame:
    """Rank-sum p of each measure's run means, A against B, at each of `GENERATIONS`."""
    rows = []
    for measure in MEASURES:
        row = {"measure": MEASURE_LABELS[measure]}
        for g in GENERATIONS:
            at = progression[progression["generation"] == g]
            row[f"p at {g}"] = _p(
                at.loc[at["condition"] == a, measure].to_numpy(),
                at.loc[at["condition"] == b, measure].to_numpy(),
            )
        rows.append(row)
    return pd.DataFrame(rows)


def detectable_shift(n: int, rng: np.random.Generator) -> tuple[float, float]:
    """The smallest normal shift (in SDs) that R's rank-sum test of n against n values detects
    with `POWER` at `ALPHA` (Monte Carlo, `SIMULATIONS` pairs of samples per shift), and its
    Cliff's delta, 2·Φ(shift/√2) − 1."""
    from scipy.stats import norm

    for shift in SHIFTS_SD:
        hits = sum(
            _p(rng.normal(shift, 1.0, n), rng.normal(0.0, 1.0, n)) < ALPHA
            for _ in range(SIMULATIONS)
        )
        if hits / SIMULATIONS >= POWER:
            return float(shift), float(2 * norm.cdf(shift / np.sqrt(2)) - 1)
    raise RuntimeError("no shift in SHIFTS_SD reaches the power")


def detectable(runs: pd.DataFrame, a: str, b: str, shift_sd: float) -> pd.DataFrame:
    """Per measure: the pooled SD of the run means, the difference 20 vs 20 runs detect, the
    observed difference of the means (A − B) and the observed Cliff's delta."""
    rows = []
    for measure in MEASURES:
        x = runs.loc[runs["condition"] == a, measure].to_numpy(dtype=float)
        y = runs.loc[runs["condition"] == b, measure].to_numpy(dtype=float)
        sd = float(np.sqrt((x.var(ddof=1) + y.var(ddof=1)) / 2))
        rows.append(
            {
                "measure": MEASURE_LABELS[measure],
                "pooled SD": sd,
                "detectable |A − B|": shift_sd * sd,
                "observed A − B": float(x.mean() - y.mean()),
                "observed δ": cliffs_delta(x, y),
            }
        )
    return pd.DataFrame(rows)


def against_paper(runs: pd.DataFrame, a: str, b: str, key: str, n: int) -> pd.DataFrame:
    """Per measure the paper reports: its p, the U and |delta| range that p implies (R's exact
    rule, n against n runs without ties; "no": no U gives that p, the range brackets it),
    evomorph's p and delta."""
    reported = paper_results().experiment(key).p
    rows = []
    for measure in MEASURES:
        if measure not in reported:
            continue
        x = runs.loc[runs["condition"] == a, measure].to_numpy(dtype=float)
        y = runs.loc[runs["condition"] == b, measure].to_numpy(dtype=float)
        effect = implied_effect(reported[measure], n, n)
        rows.append(
            {
                "measure": MEASURE_LABELS[measure],
                "paper p": reported[measure],
                "U it implies": f"{effect.u_low}–{effect.u_high}",
                "abs δ from": effect.delta_low,
                "abs δ to": effect.delta_high,
                "attainable": "yes" if effect.attainable else "no",
                "evomorph p": _p(x, y),
                "evomorph δ": cliffs_delta(x, y),
            }
        )
    return pd.DataFrame(rows)


def collect_benchmarks(folder: Path) -> pd.DataFrame:
    """One row per evolve job from Snakemake's benchmark files FOLDER/{condition}/seed_{seed}.tsv:
    wall time (s, Snakemake's `s`), sampled CPU time (s), peak memory (MB)."""
    rows = []
    for path in sorted(folder.glob("*/seed_*.tsv")):
        (record,) = pd.read_csv(path, sep="\t").to_dict("records")
        rows.append(
            {
                "condition": path.parent.name,
                "seed": int(path.stem.removeprefix("seed_")),
                "wall_s": record["s"],
                "cpu_time_s": record["cpu_time"],
                "max_rss_mb": record["max_rss"],
            }
        )
    if not rows:
        raise SystemExit(f"{folder}: no benchmark files {folder}/CONDITION/seed_N.tsv")
    return pd.DataFrame(rows).sort_values(["condition", "seed"], ignore_index=True)


def evaluations_per_run(study: StudyConfig) -> int:
    """μ + generations · λ of a study's runs."""
    ea = study.evolution
    return ea.population_size + ea.generations * ea.offspring_size


def costs(benchmarks: pd.DataFrame) -> pd.DataFrame:
    """Per condition: runs, and the wall time of a run (mean, min, max, s)."""
    wall = benchmarks.groupby("condition", sort=True)["wall_s"]
    return pd.DataFrame(
        {"runs": wall.size(), "mean s": wall.mean(), "min s": wall.min(), "max s": wall.max()}
    ).reset_index()


def paper_scale(cost: pd.DataFrame, paper: StudyConfig, scale: float) -> pd.DataFrame:
    """The paper study's conditions at the replication's cost per evaluation (`costs`): the
    mean and the longest run, each scaled by ``scale`` (the ratio of evaluations per run), and
    all runs of a condition, in hours."""
    per_run = cost.set_index("condition").loc[list(paper.conditions)] * scale / 3600
    runs = len(paper.seeds)
    return pd.DataFrame(
        {
            "condition": list(paper.conditions),
            "runs": runs,
            "mean run (h)": per_run["mean s"].to_numpy(),
            "longest run (h)": per_run["max s"].to_numpy(),
            "all runs (h)": per_run["mean s"].to_numpy() * runs,
        }
    )


def _table(frame: pd.DataFrame) -> str:
    return frame.to_markdown(index=False, floatfmt=".3g") + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--benchmarks",
        type=Path,
        help="a run's benchmarks/evolve_population folder: (re)write evolve_benchmarks.csv",
    )
    args = parser.parse_args()
    if args.benchmarks is not None:
        frame = collect_benchmarks(args.benchmarks)
        write_text_atomic(HERE / "evolve_benchmarks.csv", frame.to_csv(index=False))
    study = load_study_config(ROOT / "config/replication.yaml")
    runs = pd.read_csv(HERE / "runs.csv")
    progression = pd.read_csv(HERE / "progression.csv")
    n = len(study.seeds)
    shift_sd, delta = detectable_shift(n, np.random.default_rng(20221))
    parts = [
        "# Evidence computed from runs.csv, progression.csv and evolve_benchmarks.csv\n\n",
        "Written by `python docs/results/evidence.py`; every number comes from this folder's ",
        "aggregate tables and evolve-job benchmarks of the replication study.\n\n",
        f"R's rank-sum test of {n} against {n} runs detects a normal shift of {shift_sd:g} ",
        f"pooled standard deviations (Cliff's δ = {delta:.2f}) with {POWER:.0%} power at ",
        f"α = {ALPHA} (Monte Carlo, {SIMULATIONS} pairs of samples per shift, seed 20221).\n",
    ]
    for e in study.experiments.values():
        a, b = e.conditions
        parts += [
            f"\n## {e.title}: {a} (A) vs. {b} (B)\n\n",
            "Rank-sum p of the run means at each generation:\n\n",
            _table(divergence(progression, a, b)),
            "\nAt the last generation: the difference that 20 vs 20 runs detect, and the one "
            "observed:\n\n",
            _table(detectable(runs, a, b, shift_sd)),
        ]
        if e.paper is not None:
            parts += [
                "\nThe paper's p-values and the effect sizes they imply for 20 vs 20 runs (R's ",
                "exact rule without ties; attainable no: no U gives that p, the U and |δ| ",
                "bracket it):\n\n",
                _table(against_paper(runs, a, b, e.paper, n)),
            ]
    cost = costs(pd.read_csv(HERE / "evolve_benchmarks.csv"))
    paper = load_study_config(ROOT / "config/paper.yaml")
    ours, theirs = evaluations_per_run(study), evaluations_per_run(paper)
    scale_up = paper_scale(cost, paper, theirs / ours)
    total = scale_up["all runs (h)"].sum()
    parts += [
        "\n## The cost of a run, and of the paper-scale study\n\n",
        "Wall time of each evolve job (one worker; two jobs at a time on the two cores), from ",
        "`evolve_benchmarks.csv`, Snakemake's benchmark files of the evolve jobs. A run makes ",
        f"{ours} evaluations of 30 s:\n\n",
        _table(cost),
        f"\n`config/paper.yaml` makes {theirs} evaluations per run, {theirs / ours:.2f} times as ",
        "many. At the cost per evaluation above:\n\n",
        _table(scale_up),
        f"\nIn all {total:.1f} hours of one core: about {total / 2:.1f} h with `-c2` on two ",
        "cores. On a cluster with a core per run, the study takes as long as its longest run, ",
        f"about {scale_up['longest run (h)'].max():.1f} h on one worker per run (less with the ",
        "SLURM profile's 4 workers per run).\n",
    ]
    write_text_atomic(HERE / "evidence.md", "".join(parts))


if __name__ == "__main__":
    main()
