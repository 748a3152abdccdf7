"""An experiment's statistics side by side with what the paper reports for it: per measure the
paper's p, evomorph's p of both tests, the verdict of each at the study's alpha, whether they
agree, and the effect size with its sign.

Agree: the verdicts are the same (p < alpha: significant, for the paper's p as for evomorph's)
and, where the paper states a direction, evomorph's effect has the same sign (A − B > 0: A is
larger). A measure the paper does not report, or a test that is undefined (NaN), is "not
compared". (The CSV's words avoid pandas' NA spellings such as "n/a", so that it reads back.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from evomorph.analysis.io import write_csv_atomic
from evomorph.analysis.paper import MEASURE_LABELS, PaperExperiment
from evomorph.analysis.stats import STATS_COLUMNS, is_significant
from evomorph.analysis.tables import EFFECT_NAMES, TEST_NAMES, format_p_markdown
from evomorph.errors import InputError
from evomorph.files import write_text_atomic

#: The comparison's tests: rank-sum (what the authors' code ran) first.
COMPARED_TESTS: tuple[str, ...] = ("rank_sum", "signed_rank")
COMPARISON_COLUMNS: tuple[str, ...] = (
    "measure",
    "label",
    "paper_p",
    "paper_verdict",
    "paper_direction",
    *(
        f"{test}_{field}"
        for test in COMPARED_TESTS
        for field in ("p", "verdict", "effect", "direction", "agreement")
    ),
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


def compare_with_paper(
    table: pd.DataFrame, paper: PaperExperiment | None, *, alpha: float
) -> pd.DataFrame:
    """The comparison table (columns `COMPARISON_COLUMNS`, one row per row of the statistics
    ``table``); no rows when the paper did not run the experiment (``paper`` None)."""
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
        for test in COMPARED_TESTS:
            p, effect = float(r[f"{test}_p"]), float(r[f"{test}_effect"])
            ours, sign = verdict(p, alpha), direction(effect)
            row |= {
                f"{test}_p": p,
                f"{test}_verdict": ours,
                f"{test}_effect": effect,
                f"{test}_direction": sign,
                f"{test}_agreement": agreement(paper_verdict, stated, ours, sign),
            }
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


def comparison_markdown(comparison: pd.DataFrame, spec: ComparisonSpec) -> str:
    """The comparison as a Markdown table with its caption and a count of agreements; for an
    experiment the paper did not run, a sentence saying so."""
    head = f"**{spec.title}** — {spec.condition_a} vs. {spec.condition_b}, compared with the paper"
    if spec.paper is None:
        return f"{head}.\n\nThe paper did not run this experiment: there is nothing to compare.\n"
    rs, sr = TEST_NAMES["rank_sum"], TEST_NAMES["signed_rank"]
    lines = [
        f"{head} ({spec.paper.title}). Paper p: as the paper reports it. Rank-sum: {rs}; "
        f"signed-rank: {sr}. Verdict: significant if p < {spec.alpha:g}. Agree: the same "
        f"verdict as the paper and, where the paper states which condition is larger, the "
        f"same sign of the effect (A − B; {EFFECT_NAMES['rank_sum'][0]} = Cliff's delta, "
        f"{EFFECT_NAMES['signed_rank'][0]} = matched-pairs rank-biserial). "
        f"Direction stated by the paper: "
        + (
            ", ".join(
                f"{MEASURE_LABELS[m]} {_direction_text(d, spec)}"
                for m, d in spec.paper.directions.items()
            )
            or "none"
        )
        + ".",
        "",
        "| Descriptor | paper p | paper | rank-sum p | rank-sum | δ | agree "
        "| signed-rank p | signed-rank | r | agree |",
        "|:---|---:|:---|---:|:---|---:|:---|---:|:---|---:|:---|",
    ]
    for r in comparison.to_dict("records"):
        reported = r["paper_verdict"] != NOT_REPORTED
        cells = [str(r["label"]), _p_text(r["paper_p"], reported), str(r["paper_verdict"])]
        for test in COMPARED_TESTS:
            effect = r[f"{test}_effect"]
            cells += [
                _p_text(r[f"{test}_p"]),
                str(r[f"{test}_verdict"]),
                "n/a" if math.isnan(effect) else f"{effect:+.2f}",
                str(r[f"{test}_agreement"]),
            ]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    for test, name in (("rank_sum", "Rank-sum"), ("signed_rank", "Signed-rank")):
        column = comparison[f"{test}_agreement"]
        judged = int(np.sum(column != NOT_COMPARED))
        agreed = int(np.sum(column == AGREE))
        lines.append(f"- {name}: agrees with the paper on {agreed} of {judged} rows.")
    return "\n".join(lines) + "\n"


def write_comparison(
    comparison: pd.DataFrame, spec: ComparisonSpec, *, csv: Path, markdown: Path
) -> None:
    """The comparison as CSV (header only when the paper did not run the experiment) and as
    Markdown."""
    write_csv_atomic(comparison, csv)
    write_text_atomic(markdown, comparison_markdown(comparison, spec))
