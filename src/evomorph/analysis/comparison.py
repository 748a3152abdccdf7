"""An experiment's statistics side by side with what the paper reports for it: per measure the
paper's p, evomorph's p of both tests, the verdict of each at the study's alpha, whether they
agree, and the effect size with its sign.

Agree: the verdicts are the same (p < alpha: significant, for the paper's p as for evomorph's)
and, where the paper states a direction, evomorph's effect has the same sign (A − B > 0: A is
larger). A measure the paper does not report, or a test that is undefined (NaN), is "not
compared". (The CSV's words avoid pandas' NA spellings such as "n/a", so that it reads back.)

Beside it, what the paper's p says on its own: the U and |delta| range consistent with it under
R's exact rule for the paper's 20 against 20 runs (`implied_effect`), whether it is attainable
there, and the largest run counts with fewer runs at which it is (what the authors' outlier
filter produces). And, from the runs table, the authors' six tests (plots.R): the run-level
mean, median and max of the last generation, each "full" and "filtered" (1.5 IQR per
condition, `iqr_filtered`); a statistic that the runs table lacks gives NaN.

The paired signed-rank test is not in this table: with independent random streams, runs of
one seed in two conditions are unrelated (docs/method.md §13).
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from evomorph.analysis.aggregate import RUN_STATISTICS, statistic_column
from evomorph.analysis.io import write_csv_atomic
from evomorph.analysis.paper import MEASURE_LABELS, PAPER_RUNS_PER_CONDITION, PaperExperiment
from evomorph.analysis.stats import (
    STATS_COLUMNS,
    attainable_sizes,
    implied_effect,
    iqr_filtered,
    is_significant,
    rank_sum_test,
)
from evomorph.analysis.tables import TEST_NAMES, format_p_markdown
from evomorph.errors import InputError
from evomorph.files import write_text_atomic

#: The comparison's test: rank-sum (what the authors' code ran).
COMPARED_TESTS: tuple[str, ...] = ("rank_sum",)
#: The authors' six tests: each run-level statistic, on all runs and after the IQR filter.
VARIANTS: tuple[tuple[str, str], ...] = tuple(
    (statistic, kind) for statistic in RUN_STATISTICS for kind in ("full", "filtered")
)
#: How many runs the largest attainable sizes list (``paper_fewer_runs``).
FEWER_RUNS_SHOWN = 3
COMPARISON_COLUMNS: tuple[str, ...] = (
    "measure",
    "label",
    "paper_p",
    "paper_verdict",
    "paper_direction",
    "paper_u_low",
    "paper_u_high",
    "paper_delta_low",
    "paper_delta_high",
    "paper_attainable",
    "paper_fewer_runs",
    *(
        f"{test}_{field}"
        for test in COMPARED_TESTS
        for field in (
            "p",
            "verdict",
            "effect",
            "effect_ci_low",
            "effect_ci_high",
            "direction",
            "agreement",
        )
    ),
    *(f"{statistic}_{kind}_{field}" for statistic, kind in VARIANTS for field in ("p", "n")),
    "variants_ties",
)
SIGNIFICANT, NOT_SIGNIFICANT, NOT_REPORTED, UNDEFINED = (
    "significant",
    "not significant",
    "not reported",
    "undefined",
)
AGREE, DISAGREE, NOT_COMPARED = "agree", "disagree", "not compared"
NOT_STATED = "not stated"


def verdict(p: float, alpha: float) -> str:
    """The verdict at ``alpha``: significant (p < alpha), not significant, or undefined (NaN)."""
    if math.isnan(p):
        return UNDEFINED
    return SIGNIFICANT if is_significant(p, alpha) else NOT_SIGNIFICANT


def direction(effect: float) -> str:
    """The sign of an A − B effect size: "a_greater", "b_greater", "none" (0) or "undefined"."""
    if math.isnan(effect):
        return UNDEFINED
    return "a_greater" if effect > 0 else "b_greater" if effect < 0 else "none"


def agreement(paper_verdict: str, paper_direction: str, ours: str, our_direction: str) -> str:
    """Agree when the verdicts match and, if the paper states a direction, the directions
    match; not compared when either verdict is missing."""
    if paper_verdict == NOT_REPORTED or ours == UNDEFINED:
        return NOT_COMPARED
    same = paper_verdict == ours and paper_direction in (NOT_STATED, our_direction)
    return AGREE if same else DISAGREE


def _variant(
    runs: pd.DataFrame | None, conditions: tuple[str, str], column: str, kind: str
) -> tuple[float, str, bool]:
    """(p, "n_a v n_b", whether values tie) of one of the authors' tests; NaN, "", False where
    the runs table lacks the column or a sample is too small."""
    if runs is None or column not in runs.columns:
        return math.nan, "", False
    samples = [runs.loc[runs["condition"] == c, column].to_numpy(dtype=float) for c in conditions]
    samples = [iqr_filtered(v) if kind == "filtered" else v[~np.isnan(v)] for v in samples]
    x, y = samples
    sizes = f"{x.size} v {y.size}"
    pooled = np.r_[x, y]
    if x.size < 1 or y.size < 1 or pooled.size < 3 or np.all(pooled == pooled[0]):
        return math.nan, sizes, False
    return rank_sum_test(x, y).p, sizes, bool(np.unique(pooled).size < pooled.size)


def _paper_p_facts(p: float) -> dict[str, object]:
    """The U/|delta| range the paper's printed p implies at its 20 v 20 runs (R's exact rule),
    and the largest smaller run counts at which that p is attainable."""
    n = PAPER_RUNS_PER_CONDITION
    effect = implied_effect(p, n, n)
    fewer = [s for s in attainable_sizes(p, n) if s != (n, n)][:FEWER_RUNS_SHOWN]
    return {
        "paper_u_low": effect.u_low,
        "paper_u_high": effect.u_high,
        "paper_delta_low": effect.delta_low,
        "paper_delta_high": effect.delta_high,
        "paper_attainable": "yes" if effect.attainable else "no",
        "paper_fewer_runs": "; ".join(f"{a} v {b}" for a, b in fewer) or "none",
    }


def compare_with_paper(
    table: pd.DataFrame,
    paper: PaperExperiment | None,
    *,
    alpha: float,
    runs: pd.DataFrame | None = None,
    conditions: tuple[str, str] = ("", ""),
) -> pd.DataFrame:
    """The comparison table (columns `COMPARISON_COLUMNS`, one row per row of the statistics
    ``table``); no rows when the paper did not run the experiment (``paper`` None). ``runs``
    (the runs table) and ``conditions`` (A, B) give the six variants; without them they are
    NaN."""
    missing = [c for c in STATS_COLUMNS if c not in table.columns]
    if missing:
        raise InputError(f"the statistics table lacks column(s) {', '.join(missing)}")
    if paper is None:
        return pd.DataFrame({c: pd.Series(dtype=object) for c in COMPARISON_COLUMNS})
    unknown = set(paper.p) - set(table["measure"])
    if unknown:
        raise InputError(
            f"the statistics table has no row for {', '.join(sorted(unknown))}, which the "
            f"paper's {paper.key} reports"
        )
    rows = []
    for r in table.to_dict("records"):
        measure = str(r["measure"])
        paper_p = paper.p.get(measure, math.nan)
        paper_verdict = NOT_REPORTED if measure not in paper.p else verdict(paper_p, alpha)
        stated = paper.directions.get(measure, NOT_STATED)
        row: dict[str, object] = {
            "measure": measure,
            "label": MEASURE_LABELS.get(measure, measure),
            "paper_p": paper_p,
            "paper_verdict": paper_verdict,
            "paper_direction": stated,
        }
        if measure in paper.p:
            row |= _paper_p_facts(paper_p)
        else:
            row |= {c: math.nan for c in COMPARISON_COLUMNS if c.startswith("paper_u")}
            row |= {"paper_delta_low": math.nan, "paper_delta_high": math.nan}
            row |= {"paper_attainable": NOT_REPORTED, "paper_fewer_runs": NOT_REPORTED}
        for test in COMPARED_TESTS:
            p, effect = float(r[f"{test}_p"]), float(r[f"{test}_effect"])
            ours, sign = verdict(p, alpha), direction(effect)
            row |= {
                f"{test}_p": p,
                f"{test}_verdict": ours,
                f"{test}_effect": effect,
                f"{test}_effect_ci_low": float(r[f"{test}_effect_ci_low"]),
                f"{test}_effect_ci_high": float(r[f"{test}_effect_ci_high"]),
                f"{test}_direction": sign,
                f"{test}_agreement": agreement(paper_verdict, stated, ours, sign),
            }
        tied = []
        for statistic, kind in VARIANTS:
            column = statistic_column(measure, statistic)
            p_variant, sizes, ties = _variant(runs, conditions, column, kind)
            row |= {f"{statistic}_{kind}_p": p_variant, f"{statistic}_{kind}_n": sizes}
            if ties:
                tied.append(f"{statistic} {kind}")
        row["variants_ties"] = ", ".join(tied) or "none"
        rows.append(row)
    return pd.DataFrame(rows)[list(COMPARISON_COLUMNS)]


@dataclass(frozen=True, kw_only=True)
class ComparisonSpec:
    """How to title one experiment's comparison."""

    title: str
    condition_a: str
    condition_b: str
    alpha: float
    paper: PaperExperiment | None


def _direction_text(code: str, spec: ComparisonSpec) -> str:
    if code == "a_greater":
        return f"{spec.condition_a} > {spec.condition_b}"
    return f"{spec.condition_a} < {spec.condition_b}"


def _p_text(p: float, reported: bool = True) -> str:
    return format_p_markdown(p) if reported else "—"


def effect_ci_text(effect: float, low: float, high: float) -> str:
    """A Cliff's delta with its CI, "+0.42 [+0.10, +0.70]" ("n/a" for NaN)."""
    if math.isnan(effect):
        return "n/a"
    if math.isnan(low):
        return f"{effect:+.2f}"
    return f"{effect:+.2f} [{low:+.2f}, {high:+.2f}]"


def paper_delta_text(row: Mapping[Hashable, Any]) -> str:
    """The |delta| range that the paper's p implies (``paper_delta_low`` … ``paper_delta_high``
    of a comparison row), "0.780–0.830", or one value where a single U gives it."""
    if row["paper_u_low"] == row["paper_u_high"]:
        return f"{row['paper_delta_high']:.3f}"
    return f"{row['paper_delta_low']:.3f}–{row['paper_delta_high']:.3f}"


def consistent_variants(row: Mapping[Hashable, Any]) -> str:
    """Which of the authors' six tests can give the paper's printed p: all six where it is
    attainable at 20 v 20 without ties; else the filtered ones (at the run counts listed) and a
    full one only with tied values (normal approximation, whose p is not on the exact lattice)."""
    if row["paper_attainable"] == NOT_REPORTED:
        return "—"
    if row["paper_attainable"] == "yes":
        return "all six"
    fewer = str(row["paper_fewer_runs"])
    filtered = f"filtered (at {fewer})" if fewer != "none" else "none filtered without ties"
    return f"{filtered}; full only with ties"


def _variant_text(p: float, sizes: object) -> str:
    if math.isnan(p):
        return "not in data" if not isinstance(sizes, str) or not sizes else "n/a"
    return format_p_markdown(p) + (f" ({sizes})" if sizes != "20 v 20" else "")


def comparison_markdown(comparison: pd.DataFrame, spec: ComparisonSpec) -> str:
    """The comparison as a Markdown table with its caption and a count of agreements; for an
    experiment the paper did not run, a sentence saying so."""
    head = f"**{spec.title}** — {spec.condition_a} vs. {spec.condition_b}, compared with the paper"
    if spec.paper is None:
        return f"{head}.\n\nThe paper did not run this experiment: there is nothing to compare.\n"
    n = PAPER_RUNS_PER_CONDITION
    lines = [
        f"{head} ({spec.paper.title}). Paper p: as the paper prints it (two significant "
        f"digits). U, |δ| implied: the U (below its mean) and |Cliff's delta| = 1 − 2U/{n * n} "
        f"at which R's exact rank-sum test of the paper's {n} against {n} runs without ties "
        f"gives a p that prints as the paper's; where none does (attainable: no), the two "
        f"adjacent U whose p-values bracket it. Fewer runs: the largest run counts below "
        f"{n} v {n} at which that p is attainable (what the authors' outlier filter produces). "
        f"Rank-sum: {TEST_NAMES['rank_sum']}, of the runs' means; δ: Cliff's delta A − B with "
        f"its 95 % bootstrap CI. Verdict: significant if p < {spec.alpha:g}. Agree: the same "
        f"verdict as the paper and, where the paper states which condition is larger, the "
        f"same sign of δ. Direction stated by the paper: "
        + (
            ", ".join(
                f"{MEASURE_LABELS[m]} {_direction_text(d, spec)}"
                for m, d in spec.paper.directions.items()
            )
            or "none"
        )
        + ". The authors' six tests (plots.R): the run-level mean, median and max over each "
        "run's valid individuals of the last generation, each on all runs (full) and after "
        "dropping the values beyond 1.5 IQR per condition (filtered; run counts in brackets "
        "where not 20 v 20); not in data: the runs table lacks that statistic. Consistent: "
        "which of the six can give the paper's p. The paired signed-rank test is left out: "
        "with independent random streams per condition, runs of one seed are unrelated.",
        "",
        "| Descriptor | paper p | paper | U | \\|δ\\| implied | attainable | fewer runs "
        "| rank-sum p | rank-sum | δ [95 % CI] | agree "
        "| mean full | mean filtered | median full | median filtered | max full | max filtered "
        "| consistent |",
        "|:---|---:|:---|---:|---:|:---|:---|---:|:---|---:|:---|---:|---:|---:|---:|---:|---:|:---|",
    ]
    for r in comparison.to_dict("records"):
        reported = r["paper_verdict"] != NOT_REPORTED
        if reported:
            u = (
                f"{r['paper_u_low']:.0f}"
                if r["paper_u_low"] == r["paper_u_high"]
                else f"{r['paper_u_low']:.0f}–{r['paper_u_high']:.0f}"
            )
            d = paper_delta_text(r)
            facts = [u, d, str(r["paper_attainable"]), str(r["paper_fewer_runs"])]
        else:
            facts = ["—"] * 4
        cells = [str(r["label"]), _p_text(r["paper_p"], reported), str(r["paper_verdict"])]
        cells += facts
        cells += [
            _p_text(r["rank_sum_p"]),
            str(r["rank_sum_verdict"]),
            effect_ci_text(
                r["rank_sum_effect"], r["rank_sum_effect_ci_low"], r["rank_sum_effect_ci_high"]
            ),
            str(r["rank_sum_agreement"]),
        ]
        cells += [
            _variant_text(r[f"{statistic}_{kind}_p"], r[f"{statistic}_{kind}_n"])
            for statistic, kind in VARIANTS
        ]
        cells.append(consistent_variants(r))
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    column = comparison["rank_sum_agreement"]
    judged = int(np.sum(column != NOT_COMPARED))
    agreed = int(np.sum(column == AGREE))
    lines.append(f"- Rank-sum: agrees with the paper on {agreed} of {judged} rows.")
    ties = [f"{r['label']}: {r['variants_ties']}" for r in comparison.to_dict("records")]
    lines.append(
        "- Tied values between runs (R then uses the normal approximation, whose p can fall "
        "between the exact values): " + "; ".join(ties) + "."
    )
    return "\n".join(lines) + "\n"


def write_comparison(
    comparison: pd.DataFrame, spec: ComparisonSpec, *, csv: Path, markdown: Path
) -> None:
    """The comparison as CSV (header only when the paper did not run the experiment) and as
    Markdown."""
    write_csv_atomic(comparison, csv)
    write_text_atomic(markdown, comparison_markdown(comparison, spec))
