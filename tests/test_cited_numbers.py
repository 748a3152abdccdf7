"""Every number that README.md, docs/results.md and docs/performance.md cite from the committed
replication study, rebuilt from the committed files (docs/results/: runs.csv, progression.csv, tables/,
evolve_benchmarks.csv, provenance.md; config/replication.yaml), so that the text cannot drift
from its data. Each claim: the file, a pattern whose groups are the cited numbers, and a function
that recomputes them from the data (compared as the text rounds them)."""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from evomorph.analysis.paper import paper_results
from evomorph.analysis.stats import cliffs_delta, cliffs_delta_ci, implied_effect, rank_sum_test
from evomorph.config import load_study_config

# The claims table below is laid out one claim per entry (fmt: skip), wider than 100 columns.
# ruff: noqa: E501

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "docs/results"
_SUPER = str.maketrans("⁻⁰¹²³⁴⁵⁶⁷⁸⁹", "-0123456789")


def number(text: str) -> float:
    """A cited number as float: 1,234 · 6.2·10⁻⁴ · 1.3·10⁻⁶ · 10⁻⁸ · −0.48 · +0.56."""
    text = text.replace(",", "").replace("−", "-").replace("+", "").strip().rstrip(".")
    if text.startswith("10⁻"):
        text = "1·" + text
    if "·10" in text:
        mantissa, _, exponent = text.partition("·10")
        return float(mantissa) * 10 ** int(exponent.translate(_SUPER))
    return float(text)


def same(cited: str, value: float) -> bool:
    """The value rounds to the cited text: to its significant digits (or decimals)."""
    x = number(cited)
    digits = re.sub(r"[^0-9]", "", cited.rstrip(".").split("·")[0].replace(",", "")).lstrip("0")
    sig = max(1, len(digits))
    return float(f"{value:.{sig}g}") == pytest.approx(x, rel=1e-9) or (
        "." in cited.rstrip(".")
        and "·" not in cited
        and round(value, len(cited.rstrip(".").split(".")[1])) == x
    )


@cache
def runs() -> pd.DataFrame:
    return pd.read_csv(RESULTS / "runs.csv")


@cache
def progression() -> pd.DataFrame:
    return pd.read_csv(RESULTS / "progression.csv")


@cache
def benchmarks() -> pd.DataFrame:
    return pd.read_csv(RESULTS / "evolve_benchmarks.csv")


@cache
def study():
    return load_study_config(ROOT / "config/replication.yaml")


def values(condition: str, measure: str, data: pd.DataFrame | None = None) -> np.ndarray:
    frame = runs() if data is None else data
    return frame.loc[frame["condition"] == condition, measure].to_numpy(dtype=float)


def p(a: str, b: str, measure: str, generation: int | None = None) -> float:
    data = None
    if generation is not None:
        data = progression()[progression()["generation"] == generation]
    return rank_sum_test(values(a, measure, data), values(b, measure, data)).p


def delta(a: str, b: str, measure: str) -> float:
    return cliffs_delta(values(a, measure), values(b, measure))


def delta_ci(e: int, measure: str, data: pd.DataFrame | None = None) -> list[float]:
    """Cliff's delta of experiment ``e`` with its bootstrap CI: [δ, low, high] (``data``: a runs
    table, default the replication's)."""
    a, b = EXP[e]
    x, y = values(a, measure, data), values(b, measure, data)
    ci = cliffs_delta_ci(x, y)
    return [cliffs_delta(x, y), ci.low, ci.high]


def ci_widths(e: int) -> list[float]:
    widths = []
    for m in (*DESCRIPTORS, "mean_fitness"):
        _, low, high = delta_ci(e, m)
        widths.append(high - low)
    return [min(widths), max(widths)]


def largest_ci_bound(e: int) -> float:
    return max(max(abs(x) for x in delta_ci(e, m)[1:]) for m in (*DESCRIPTORS, "mean_fitness"))


def implied(measure: str) -> list[float]:
    """The |δ| range that the paper's Experiment 2 p of ``measure`` implies at 20 v 20."""
    effect = implied_effect(paper_results().experiment("exp2").p[measure], 20, 20)
    return [effect.delta_low, effect.delta_high]


def mean(condition: str, measure: str) -> float:
    return float(values(condition, measure).mean())


DESCRIPTORS = (
    "branching", "coverage", "joints", "limbs", "length_of_limbs", "proportion", "size",
    "symmetry",
)  # fmt: skip
EXP = {
    1: ("plain_la", "plain_nola"),
    2: ("plain_nola", "rough_nola"),
    3: ("plain_la", "rough_la"),
    4: ("plain_la_strong", "plain_nola"),
}


def exp_ps(e: int, measures=(*DESCRIPTORS, "mean_fitness")) -> list[float]:
    return [p(*EXP[e], m) for m in measures]


def significant(e: int) -> list[str]:
    return [m for m in DESCRIPTORS if p(*EXP[e], m) < 0.05]


def cost_per_run(condition: str) -> float:
    b = benchmarks()
    return float(b.loc[b["condition"] == condition, "wall_s"].mean())


def evaluations(s) -> int:
    return s.evolution.population_size + s.evolution.generations * s.evolution.offspring_size


def paper_scale() -> float:
    paper = load_study_config(ROOT / "config/paper.yaml")
    return evaluations(paper) / evaluations(study())


def paper_core_hours() -> float:
    paper = load_study_config(ROOT / "config/paper.yaml")
    total = sum(cost_per_run(c) for c in paper.conditions)
    return total * paper_scale() * len(paper.seeds) / 3600


def la_per_robot(condition: str) -> np.ndarray:
    return values(condition, "linear_actuators")


def paper_exp2_deltas() -> list[float]:
    reported = paper_results().experiment("exp2").p
    effects = [implied_effect(reported[m], 20, 20) for m in DESCRIPTORS if m != "size"]
    return [min(e.delta_low for e in effects), max(e.delta_high for e in effects)]


def size_median_range() -> list[float]:
    pr = progression()
    late = pr[pr["generation"] >= 10]
    medians = late.groupby(["condition", "generation"])["size"].median()
    return [float(medians.min()), float(medians.max())]


def divergence_range(measures, generation) -> list[float]:
    ps = [p(*EXP[2], m, generation) for m in measures]
    return [min(ps), max(ps)]


SEVEN = [m for m in DESCRIPTORS if m != "proportion"]


ARMS = RESULTS / "arms"


@cache
def arm_runs(arm: str) -> pd.DataFrame:
    return pd.read_csv(ARMS / arm / "runs.csv")


def arm_p(arm: str, e: int, measure: str) -> float:
    a, b = EXP[e]
    data = arm_runs(arm)
    return rank_sum_test(values(a, measure, data), values(b, measure, data)).p


def arm_delta_ci(arm: str, e: int, measure: str) -> list[float]:
    return delta_ci(e, measure, arm_runs(arm))


def arm_significant(arm: str, e: int) -> list[str]:
    return [m for m in DESCRIPTORS if arm_p(arm, e, m) < 0.05]


def arm_table(arm: str, name: str) -> pd.DataFrame:
    return pd.read_csv(ARMS / arm / "tables" / f"{name}.csv")


def qualitative(arm: str, measure: str) -> pd.Series:
    """The Experiment 2 final-population difference row of ``measure``."""
    q = arm_table(arm, "qualitative")
    rows = q[(q["experiment"] == "exp2_environment") & (q["scope"] == "final")]
    return rows[rows["measure"] == measure].iloc[0]


@cache
def moves() -> list[dict]:
    return json.loads((ARMS / "default/how_they_move_rough_la.json").read_text())


def chains() -> list[dict]:
    return [r for r in moves() if r["hinges"] == 0]


def chain_median(episode: str, key: str) -> float:
    return float(np.median([r[episode][key] for r in chains()]))


@dataclass(frozen=True)
class Claim:
    file: str
    pattern: str
    compute: Callable[[], list[float]]


CLAIMS: tuple[Claim, ...] = (
    # --- the default arm (docs/results/arms/default)
    Claim("docs/results.md", r"its `provenance.md`\ngives ([\d,]+) CPU-seconds",
          lambda: [number(re.search(r"= ([\d,]+) s \|", (ARMS / "default/provenance.md").read_text()).group(1))]),
    Claim("docs/results.md", r"differ, at rank-sum p between ([\d.]+) and ([\d.]+),",
          lambda: [min(arm_p("default", 2, m) for m in arm_significant("default", 2)),
                   max(arm_p("default", 2, m) for m in arm_significant("default", 2))]),
    Claim("docs/results.md", r"proportion again does not \(p ([\d.]+)\)", lambda: [arm_p("default", 2, "proportion")]),
    Claim("docs/results.md", r"\|δ\| lies between\n  ([\d.]+) and ([\d.]+) \(v1: ([\d.]+) to ([\d.]+)\)",
          lambda: [min(abs(arm_delta_ci("default", 2, m)[0]) for m in arm_significant("default", 2)),
                   max(abs(arm_delta_ci("default", 2, m)[0]) for m in arm_significant("default", 2)),
                   min(abs(delta(*EXP[2], m)) for m in SEVEN), max(abs(delta(*EXP[2], m)) for m in SEVEN)]),
    Claim("docs/results.md", r"Symmetry's, ([+\d.]+) \[([+\d.]+),\s+([+\d.]+)\],\s+still excludes its ([\d.]+)",
          lambda: [*arm_delta_ci("default", 2, "symmetry"), implied("symmetry")[0]]),
    Claim("docs/results.md", r"joints, p ([\d.]+), δ ([−\d.]+) \[([−\d.]+), ([\d.]+)\]; it does not survive Holm's adjustment \(([\d.]+)\)",
          lambda: [arm_p("default", 1, "joints"), *arm_delta_ci("default", 1, "joints"),
                   arm_table("default", "exp1_linear_actuator").set_index("measure").loc["joints", "rank_sum_p_holm"]]),
    Claim("docs/results.md", r"Per condition, of ([\d,]+) evaluations each: plain_nola (\d+), plain_la (\d+),\n  rough_nola (\d+), rough_la (\d+), plain_la_strong (\d+)\.",
          lambda: [*set(pd.read_csv(ARMS / "default/flagged.csv")["n_evaluations"]),
                   *pd.read_csv(ARMS / "default/flagged.csv").set_index("condition").loc[
                       ["plain_nola", "plain_la", "rough_nola", "rough_la", "plain_la_strong"], "flagged_evaluations"]]),
    Claim("docs/results.md", r"flagged (\d+) of the ([\d,]+) evaluations",
          lambda: [pd.read_csv(ARMS / "default/flagged.csv")["flagged_evaluations"].sum(),
                   pd.read_csv(ARMS / "default/flagged.csv")["n_evaluations"].sum()]),
    Claim("docs/results.md", r"([\d.]+) of plain_nola's final individuals are\s+chain-like, fewer than on the hills, ([\d.]+) \(δ ([−\d.]+) \[([−\d.]+), ([−\d.]+)\]\)",
          lambda: [*qualitative("default", "chain_share")[["value", "value_b", "delta", "delta_ci_low", "delta_ci_high"]]]),
    Claim("docs/results.md", r"mean pairwise descriptor distance ([\d.]+) against ([\d.]+), p ([\d.]+)",
          lambda: [*qualitative("default", "mean_distance")[["value_b", "value", "rank_sum_p"]]]),
    Claim("docs/results.md", r"fewer modules \(([\d.]+) against ([\d.]+)\) and fewer limbs \(([\d.]+) against\s+([\d.]+)\), though more joints \(([\d.]+) against ([\d.]+)\)",
          lambda: [*qualitative("default", "modules")[["value_b", "value"]], *qualitative("default", "limbs")[["value_b", "value"]],
                   *qualitative("default", "joints")[["value_b", "value"]]]),
    Claim("docs/results.md", r"(\d+) of\nthe (\d+) are chains of linear actuators without a hinge",
          lambda: [len(chains()), len(moves())]),
    Claim("docs/results.md", r"held still, they travel ([\d.]+) m at the median, against ([\d.]+) m as evaluated \(a median\n([\d.]+) of it\), with fitness ([\d.]+) m against ([\d.]+) m",
          lambda: [chain_median("all_held", "displacement_m"), chain_median("free", "displacement_m"),
                   float(np.median([r["all_held"]["displacement_m"] / r["free"]["displacement_m"] for r in chains()])),
                   chain_median("all_held", "fitness"), chain_median("free", "fitness")]),
    Claim("docs/results.md", r"at most ([\d.]+) turns, summed over the episode\), and\nno episode penetrates the ground by more than ([\d.]+) m",
          lambda: [max(r["free"]["core_turns"] for r in chains()),
                   max(r["free"]["terrain_penetration_m"] for r in moves())]),
    Claim("docs/results.md", r"\(seed 9\) is a (\d+)-hinge robot that rolls: its core turns ([\d.]+) times over and travels ([\d.]+) m",
          lambda: [next(r for r in moves() if "seed_9/" in r["robot"])["hinges"],
                   next(r for r in moves() if "seed_9/" in r["robot"])["free"]["core_turns"],
                   next(r for r in moves() if "seed_9/" in r["robot"])["free"]["displacement_m"]]),
    # --- docs/results.md: the study (design parameters from the config)
    Claim("docs/results.md", r"\| runs per condition \| 20 \| (\d+) \(seeds 1–(\d+)",
          lambda: [len(study().seeds), max(study().seeds)]),
    Claim("docs/results.md", r"\| μ, λ \| 100, 50 \| (\d+), (\d+)",
          lambda: [study().evolution.population_size, study().evolution.offspring_size]),
    Claim("docs/results.md", r"\| generations \| 300 \| (\d+) \|",
          lambda: [study().evolution.generations]),
    Claim("docs/results.md", r"\| evaluations per run \| ([\d,]+) \| (\d+) \|",
          lambda: [evaluations(load_study_config(ROOT / "config/paper.yaml")),
                   evaluations(study())]),
    Claim("docs/results.md", r"each of its (\d+) evolve jobs", lambda: [len(benchmarks())]),
    # --- Experiment 1
    Claim("docs/results.md", r"every rank-sum p lies between ([\d.]+) and ([\d.]+), as the\s+"
          r"paper's lie between ([\d.]+) and ([\d.]+)",
          lambda: [min(exp_ps(1)), max(exp_ps(1)), min(paper_results().experiment("exp1").p.values()),
                   max(paper_results().experiment("exp1").p.values())]),
    Claim("docs/results.md", r"CIs of Cliff's δ are ([\d.]+) to ([\d.]+) wide \(branching ([−\d.]+)\n"
          r"\[([−\d.]+), ([\d.]+)\]",
          lambda: [*ci_widths(1), *delta_ci(1, "branching")]),
    Claim("docs/results.md", r"no CI reaches \|δ\| ([\d.]+)\.", lambda: [round(largest_ci_bound(1) + 0.05, 1)]),
    Claim("docs/results.md", r"length of\nlimbs at generation 10 \(p ([\d.]+), ([\d.]+) and ([\d.]+)\) and fitness at "
          r"generation 30 \(p ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)\)",
          lambda: [p(*EXP[1], "branching", 10), p(*EXP[1], "limbs", 10),
                   p(*EXP[1], "length_of_limbs", 10), p(*EXP[1], "mean_fitness", 30)]),
    # --- Experiment 2
    *(
        Claim("docs/results.md",
              rf"{label}\s+([−+][\d.]+)\s+\[([−+][\d.]+),\s+([−+][\d.]+)\]\s+against\s+([\d.]+)"
              + ("–([\\d.]+)," if two else ","),
              lambda m=m, two=two: [*delta_ci(2, m), *(implied(m) if two else implied(m)[:1])])
        for m, label, two in (
            ("branching", "branching", True), ("coverage", "coverage", False),
            ("joints", "joints", True), ("limbs", "limbs", False),
            ("length_of_limbs", "length of limbs", True),
        )
    ),
    Claim("docs/results.md", r"symmetry ([−+][\d.]+) \[([−+][\d.]+), ([−+][\d.]+)\] against ([\d.]+)\.",
          lambda: [*delta_ci(2, "symmetry"), implied("symmetry")[0]]),
    Claim("docs/results.md", r"δ ([−+][\d.]+) \[([−+][\d.]+),\s+([−+][\d.]+)\] contains the ([\d.]+)–([\d.]+) that its paper p of ([\d.]+)",
          lambda: [*delta_ci(2, "size"), *implied("size"), paper_results().experiment("exp2").p["size"]]),
    Claim("docs/results.md", r"the p of branching rises from ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+) to ([\d.]+) and that of limbs\n"
          r"from ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+) to ([\d.]+)",
          lambda: [p(*EXP[2], "branching", 10), p(*EXP[2], "branching", 50),
                   p(*EXP[2], "limbs", 10), p(*EXP[2], "limbs", 50)]),
    Claim("docs/results.md", r"reproduces in (\d) of its (\d) descriptors",
          lambda: [len(significant(2)), len(DESCRIPTORS)]),
    Claim("docs/results.md", r"finds seven of them different, each at\nrank-sum p between "
          r"([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+) and ([\d.]+)",
          lambda: [min(p(*EXP[2], m) for m in significant(2)),
                   max(p(*EXP[2], m) for m in significant(2))]),
    *(
        Claim("docs/results.md",
              rf"\| {label} \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \| ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+) \|",
              lambda m=m: [mean("plain_nola", m), mean("rough_nola", m), p(*EXP[2], m),
                           paper_results().experiment("exp2").p[m]])
        for m, label in zip(DESCRIPTORS, (
            "branching", "coverage", "relative number of joints", "relative number of limbs",
            "relative length of limbs", "proportion", "absolute size", "symmetry"), strict=True)
    ),
    Claim("docs/results.md", r"run mean is ([\d.]+) m\nagainst ([\d.]+) m, p = ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)",
          lambda: [mean("rough_nola", "mean_fitness"), mean("plain_nola", "mean_fitness"),
                   p(*EXP[2], "mean_fitness")]),
    Claim("docs/results.md", r"p = ([\d.]+), Cliff's δ = \+([\d.]+), means ([\d.]+) and\n  ([\d.]+)",
          lambda: [p(*EXP[2], "proportion"), delta(*EXP[2], "proportion"),
                   mean("plain_nola", "proportion"), mean("rough_nola", "proportion")]),
    Claim("docs/results.md", r"\|δ\| between ([\d.]+) and ([\d.]+) for the seven",
          paper_exp2_deltas),
    Claim("docs/results.md", r"seven differences have \|δ\| between ([\d.]+) and ([\d.]+)",
          lambda: [min(abs(delta(*EXP[2], m)) for m in SEVEN),
                   max(abs(delta(*EXP[2], m)) for m in SEVEN)]),
    # --- progression
    Claim("docs/results.md", r"rank-sum p between ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)\n  and ([\d.]+) there",
          lambda: divergence_range([m for m in SEVEN if m != "symmetry"], 10)),
    Claim("docs/results.md", r"symmetry \(p ([\d.]+) at generation 10, ([\d.]+) at 20\)",
          lambda: [p(*EXP[2], "symmetry", 10), p(*EXP[2], "symmetry", 20)]),
    Claim("docs/results.md", r"smallest p at\s+generation 50 \(([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)\)",
          lambda: [p(*EXP[2], "size", 50)]),
    Claim("docs/results.md", r"symmetry's p moves between ([\d.]+) and ([\d.]+)",
          lambda: [min(p(*EXP[2], "symmetry", g) for g in (10, 20, 30, 40, 50)),
                   max(p(*EXP[2], "symmetry", g) for g in (10, 20, 30, 40, 50))]),
    Claim("docs/results.md", r"p is between ([\d.]+) and ([\d.]+) at generations",
          lambda: [min(p(*EXP[2], "proportion", g) for g in (10, 20, 30, 40, 50)),
                   max(p(*EXP[2], "proportion", g) for g in (10, 20, 30, 40, 50))]),
    Claim("docs/results.md", r"that is a difference of ([\d.]+) in the run means; the observed "
          r"difference is\n([\d.]+)",
          lambda: [0.95 * float(np.sqrt((values("plain_nola", "proportion").var(ddof=1)
                                         + values("rough_nola", "proportion").var(ddof=1)) / 2)),
                   mean("plain_nola", "proportion") - mean("rough_nola", "proportion")]),
    Claim("docs/results.md", r"the paper's p implies \(\|δ\| ≈ ([\d.]+)\)",
          lambda: [implied_effect(paper_results().experiment("exp2").p["proportion"], 20, 20)
                   .delta_high]),
    # --- Experiment 3
    Claim("docs/results.md", r"Their rank-sum p is between ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+) and ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)",
          lambda: [min(p(*EXP[3], m) for m in ("branching", "limbs", "length_of_limbs", "symmetry")),
                   max(p(*EXP[3], m) for m in ("branching", "limbs", "length_of_limbs", "symmetry"))]),
    Claim("docs/results.md", r"hold\n  ([\d.]+) LAs per robot on average \(([\d.]+) to ([\d.]+) "
          r"over the runs\) against ([\d.]+)",
          lambda: [la_per_robot("rough_la").mean(), la_per_robot("rough_la").min(),
                   la_per_robot("rough_la").max(), la_per_robot("plain_la").mean()]),
    Claim("docs/results.md", r"relative length of limbs is ([\d.]+), their branching ([\d.]+) "
          r"and their symmetry ([\d.]+)",
          lambda: [mean("rough_la", "length_of_limbs"), mean("rough_la", "branching"),
                   mean("rough_la", "symmetry")]),
    Claim("docs/results.md", r"fitness ([\d.]+) m\n  against ([\d.]+) m \(p ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)\)",
          lambda: [mean("rough_la", "mean_fitness"), mean("plain_la", "mean_fitness"),
                   p(*EXP[3], "mean_fitness")]),
    Claim("docs/results.md", r"whose fitness is ([\d.]+) m \(",
          lambda: [mean("rough_nola", "mean_fitness")]),
    # --- Experiment 4
    Claim("docs/results.md", r"No difference in fitness was detected \(([\d.]+) m against ([\d.]+) m, p ([\d.]+)\)",
          lambda: [mean("plain_la_strong", "mean_fitness"), mean("plain_nola", "mean_fitness"),
                   p(*EXP[4], "mean_fitness")]),
    Claim("docs/results.md", r"relative number of joints \(p ([\d.]+), δ ([−\d.]+) \[([−\d.]+), ([−\d.]+)\]\) and symmetry "
          r"\(p ([\d.]+), δ ([+\d.]+)\n  \[([+\d.]+), ([+\d.]+)\]\)",
          lambda: [p(*EXP[4], "joints"), *delta_ci(4, "joints"), p(*EXP[4], "symmetry"),
                   *delta_ci(4, "symmetry")]),
    Claim("docs/results.md", r"carry ([\d.]+) LAs on average, against ([\d.]+)",
          lambda: [la_per_robot("plain_la_strong").mean(), la_per_robot("plain_la").mean()]),
    # --- cost
    Claim("docs/results.md", r"on average, ([\d.]+) s \(plain_nola\),\n([\d.]+) s \(plain_la\), "
          r"([\d.]+) s \(rough_nola\) and ([\d.]+) s \(rough_la\) for (\d+) evaluations",
          lambda: [cost_per_run("plain_nola"), cost_per_run("plain_la"),
                   cost_per_run("rough_nola"), cost_per_run("rough_la"), evaluations(study())]),
    Claim("docs/results.md", r"makes ([\d,]+) evaluations, ([\d.]+) times as many",
          lambda: [evaluations(load_study_config(ROOT / "config/paper.yaml")), paper_scale()]),
    Claim("docs/results.md", r"≈ (\d+) core-hours, about (\d+) h with",
          lambda: [paper_core_hours(), paper_core_hours() / 2]),
    Claim("docs/results.md", r"a rough_la run of (\d+) s, scales to ([\d.]+) h",
          lambda: [benchmarks().loc[benchmarks()["condition"] == "rough_la", "wall_s"].max(),
                   benchmarks().loc[benchmarks()["condition"] == "rough_la", "wall_s"].max()
                   * paper_scale() / 3600]),
    Claim("docs/results.md", r"mean size is between ([\d.]+) and ([\d.]+) modules",
          size_median_range),
    # --- README.md
    Claim("README.md", r"(\d) of the paper's (\d) descriptor differences reproduce",
          lambda: [len(significant(2)), len(DESCRIPTORS)]),
    Claim("README.md", r"\(rank-sum p ([\d·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+) to ([\d.]+), weaker than the paper's "
          r"([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+) to ([\d.·⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+), and ([\d.]+) for size\)",
          lambda: [min(p(*EXP[2], m) for m in significant(2)),
                   max(p(*EXP[2], m) for m in significant(2)),
                   min(v for k, v in paper_results().experiment("exp2").p.items() if k != "size"),
                   max(v for k, v in paper_results().experiment("exp2").p.items() if k != "size"),
                   paper_results().experiment("exp2").p["size"]]),
    # --- docs/performance.md
    Claim("docs/performance.md", r"whole runs on the AMD host \(wall time per run / (\d+), "
          r"`docs/results/evidence.md`\): ([\d.]+)–([\d.]+) s plain, ([\d.]+) s rough, "
          r"([\d.]+) s rough with LAs",
          lambda: [evaluations(study()),
                   min(cost_per_run(c) for c in ("plain_nola", "plain_la", "plain_la_strong")) / 780,
                   max(cost_per_run(c) for c in ("plain_nola", "plain_la", "plain_la_strong")) / 780,
                   cost_per_run("rough_nola") / 780, cost_per_run("rough_la") / 780]),
    Claim("README.md", r"(\d+) runs\s+per condition, μ (\d+), λ (\d+), (\d+) generations",
          lambda: [len(study().seeds), study().evolution.population_size,
                   study().evolution.offspring_size, study().evolution.generations]),
    Claim("docs/performance.md", r"\((\d+) core-hours, `docs/results/evidence.md`\)",
          lambda: [paper_core_hours()]),
    Claim("docs/performance.md", r"plain (\d+)–(\d+) s, rough (\d+)–(\d+) s a run",
          lambda: [benchmarks().loc[~benchmarks()["condition"].str.startswith("rough"), "wall_s"].min(),
                   benchmarks().loc[~benchmarks()["condition"].str.startswith("rough"), "wall_s"].max(),
                   benchmarks().loc[benchmarks()["condition"].str.startswith("rough"), "wall_s"].min(),
                   benchmarks().loc[benchmarks()["condition"].str.startswith("rough"), "wall_s"].max()]),
    Claim("docs/results/provenance.md", r"(\d+) wall times sum to ([\d,]+) s",
          lambda: [len(benchmarks()), benchmarks()["wall_s"].sum()]),
)  # fmt: skip


def _cpu_seconds() -> float:
    text = (RESULTS / "provenance.md").read_text()
    user, system, total = re.search(
        r"([\d,]+) s user \+ ([\d,]+) s system = ([\d,]+) s", text
    ).groups()
    assert number(user) + number(system) == number(total)
    return number(total)


@pytest.mark.parametrize("claim", CLAIMS, ids=lambda c: f"{c.file}:{c.pattern[:40]}")
def test_every_cited_number_is_rebuilt_from_the_committed_files(claim: Claim) -> None:
    text = (ROOT / claim.file).read_text()
    match = re.search(claim.pattern, text)
    assert match, f"{claim.file}: the text no longer says {claim.pattern!r}"
    computed = claim.compute()
    assert len(computed) == len(match.groups())
    for cited, value in zip(match.groups(), computed, strict=True):
        assert same(cited, float(value)), f"{claim.file}: cites {cited}, the data give {value}"


def test_the_run_times_cited_are_provenance_md_s() -> None:
    readme = (ROOT / "docs/performance.md").read_text()
    results = (ROOT / "docs/results.md").read_text()
    cpu = _cpu_seconds()
    wall = re.search(r"\*\*(\d) h (\d+) min (\d+) s\*\* \(([\d,]+) s\)",
                     (RESULTS / "provenance.md").read_text())  # fmt: skip
    h, m, s, total = wall.groups()
    assert int(h) * 3600 + int(m) * 60 + int(s) == number(total)
    assert f"{cpu:,.0f} CPU-s" in readme and f"{cpu:,.0f} CPU-seconds" in results
    assert (
        f"**{h} h {m} min {s} s** wall" in readme and f"{h} h {m} min from a fresh clone" in results
    )


def test_no_normal_approximation_effect_range_remains() -> None:
    for path in ("README.md", "docs/results.md", "docs/performance.md", "docs/results/evidence.md"):
        text = (ROOT / path).read_text()
        assert not re.search(r"0\.85\s*(–|-|and)\s*0\.99", text), path


def test_the_default_arm_strengthens_five_of_experiment_2s_effects_within_the_cis() -> None:
    """results.md: five of the seven effects larger than v1's, size and symmetry smaller, every
    change within the two arms' CIs (each arm's δ inside the other's CI)."""
    larger = []
    for m in arm_significant("default", 2):
        d_new, low_new, high_new = arm_delta_ci("default", 2, m)
        d_old, low_old, high_old = arm_delta_ci("v1", 2, m)
        larger += [m] if abs(d_new) > abs(d_old) else []
        assert low_new <= d_old <= high_new and low_old <= d_new <= high_old, m
    assert larger == ["branching", "coverage", "joints", "limbs", "length_of_limbs"]


def test_the_default_arms_experiment_2_cis_hold_the_papers_effect_but_for_symmetry() -> None:
    """results.md: "For all but symmetry the 95 % CI of δ now contains the |δ| that the paper's
    p implies" (either sign: the paper states no direction)."""
    excluded = []
    for m in arm_significant("default", 2):
        _, low, high = arm_delta_ci("default", 2, m)
        lo, hi = implied(m)
        if not (low <= hi and high >= lo) and not (low <= -lo and high >= -hi):
            excluded.append(m)
    assert excluded == ["symmetry"]
    assert (
        "For all but symmetry\n  the 95 % CI of δ now contains"
        in (ROOT / "docs/results.md").read_text()
    )
