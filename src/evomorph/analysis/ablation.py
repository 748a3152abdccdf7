"""The model study's ablation: one experiment's tests in each arm (one study of the same design
per model, its runs table committed under docs/results/arms/ARM/), side by side with the
paper's p and the |Cliff's delta| range that p implies.

Per measure (the 8 descriptors and the final mean fitness) and arm: the two-sided Wilcoxon
rank-sum p (R's ``wilcox.test``, `evomorph.analysis.stats.rank_sum_test`) and Cliff's delta
A − B with its 95 % bootstrap CI (`evomorph.analysis.stats.cliffs_delta_ci`), as
`compare_conditions` computes them for the experiment's own table; the paper's columns are
those of `compare_with_paper` (R's exact rule at the paper's 20 against 20 runs).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from evomorph.analysis.aggregate import read_aggregate_table
from evomorph.analysis.comparison import (
    NOT_REPORTED,
    compare_with_paper,
    effect_ci_text,
    paper_delta_text,
)
from evomorph.analysis.io import write_csv_atomic
from evomorph.analysis.paper import PaperExperiment
from evomorph.analysis.stats import (
    CI_LEVEL,
    CI_RESAMPLES,
    CI_SEED,
    compare_conditions,
    is_significant,
)
from evomorph.analysis.tables import TEST_NAMES, format_p_markdown
from evomorph.errors import InputError
from evomorph.files import write_text_atomic

#: The paper's columns of the ablation table (from `compare_with_paper`).
PAPER_FIELDS: tuple[str, ...] = (
    "paper_p",
    "paper_u_low",
    "paper_u_high",
    "paper_delta_low",
    "paper_delta_high",
    "paper_attainable",
)
#: Each arm's columns, ``{arm}_{field}``: runs of A and B with a value, rank-sum p, Cliff's
#: delta A − B and its CI (bounds and method).
ARM_FIELDS: tuple[str, ...] = (
    "n_a",
    "n_b",
    "p",
    "delta",
    "delta_ci_low",
    "delta_ci_high",
    "delta_ci_method",
)
#: An arm's field -> the statistics table's column it is.
_STATS_OF_FIELD = {
    "n_a": "n_a",
    "n_b": "n_b",
    "p": "rank_sum_p",
    "delta": "rank_sum_effect",
    "delta_ci_low": "rank_sum_effect_ci_low",
    "delta_ci_high": "rank_sum_effect_ci_high",
    "delta_ci_method": "rank_sum_effect_ci_method",
}


@dataclass(frozen=True, kw_only=True)
class AblationSpec:
    """What the ablation compares: the experiment's title and conditions (A, B), the alpha of
    its bold p-values, the paper's experiment (None: the paper did not run it) and each arm's
    runs table (arm name -> path, in the table's order)."""

    title: str
    condition_a: str
    condition_b: str
    alpha: float
    paper: PaperExperiment | None
    arms: Mapping[str, Path]


def read_arms(spec: AblationSpec) -> dict[str, pd.DataFrame]:
    """Each arm's runs table, checked (`read_aggregate_table`); `InputError` naming the arm
    and the file."""
    if not spec.arms:
        raise InputError("the ablation needs at least one arm")
    runs = {}
    for arm, path in spec.arms.items():
        try:
            runs[arm] = read_aggregate_table(path, "runs")
        except InputError as exc:
            raise InputError(f"arm {arm}: {exc}") from None
    return runs


def ablation_table(runs: Mapping[str, pd.DataFrame], spec: AblationSpec) -> pd.DataFrame:
    """One row per measure: measure, label, `PAPER_FIELDS`, then `ARM_FIELDS` of each arm
    (``{arm}_{field}``) in the order of ``spec.arms``."""
    tables = {}
    for arm in spec.arms:
        try:
            tables[arm] = compare_conditions(runs[arm], spec.condition_a, spec.condition_b)
        except InputError as exc:
            raise InputError(f"arm {arm} ({spec.arms[arm]}): {exc}") from None
    first = next(iter(tables.values()))
    out = first[["measure", "label"]].reset_index(drop=True)
    paper = compare_with_paper(first, spec.paper, alpha=spec.alpha)
    if spec.paper is None:
        for field in PAPER_FIELDS:
            out[field] = NOT_REPORTED if field == "paper_attainable" else math.nan
    else:
        for field in PAPER_FIELDS:
            out[field] = paper[field].to_numpy()
    for arm, table in tables.items():
        for field in ARM_FIELDS:
            out[f"{arm}_{field}"] = table[_STATS_OF_FIELD[field]].to_numpy()
    return out


def _p_cell(p: float, alpha: float) -> str:
    text = format_p_markdown(p)
    return f"**{text}**" if is_significant(p, alpha) else text


def ablation_markdown(table: pd.DataFrame, spec: AblationSpec) -> str:
    """The table as Markdown: its caption (what each column is, each arm's file), then a row
    per measure."""
    arms = list(spec.arms)
    paper = f"the paper's {spec.paper.title}" if spec.paper else "the paper did not run it"
    runs = "; ".join(
        f"{arm}: {spec.arms[arm]} ({int(table[f'{arm}_n_a'].max())} v "
        f"{int(table[f'{arm}_n_b'].max())} runs)"
        for arm in arms
    )
    lines = [
        f"**{spec.title}** — {spec.condition_a} vs. {spec.condition_b} in each arm ({paper}). "
        f"p: {TEST_NAMES['rank_sum']}, two-sided, of the runs' means in the last generation "
        f"(bold: p < {spec.alpha:g}). δ: Cliff's delta A − B with its {CI_LEVEL * 100:g} % "
        f"bootstrap CI (BCa, {CI_RESAMPLES} resamples, seed {CI_SEED}). Paper p: as the "
        "paper prints it; |δ| implied: the |Cliff's delta| at which R's exact rank-sum test "
        "of the paper's 20 against 20 runs gives a p that prints as the paper's (the paper "
        f"states no direction: either sign). Arms: {runs}.",
        "",
        "| Measure | paper p | \\|δ\\| implied | "
        + " | ".join(f"{arm} p | {arm} δ [95 % CI]" for arm in arms)
        + " |",
        "|:---|---:|---:|" + "---:|:---|" * len(arms),
    ]
    for r in table.to_dict("records"):
        reported = r["paper_attainable"] != NOT_REPORTED
        cells = [
            str(r["label"]),
            format_p_markdown(r["paper_p"]) if reported else "—",
            paper_delta_text(r) if reported else "—",
        ]
        for arm in arms:
            cells.append(_p_cell(r[f"{arm}_p"], spec.alpha))
            cells.append(
                effect_ci_text(
                    r[f"{arm}_delta"], r[f"{arm}_delta_ci_low"], r[f"{arm}_delta_ci_high"]
                )
            )
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_ablation(table: pd.DataFrame, spec: AblationSpec, *, csv: Path, markdown: Path) -> None:
    """The ablation table as CSV and Markdown, each written atomically."""
    write_csv_atomic(table, csv)
    write_text_atomic(markdown, ablation_markdown(table, spec))
