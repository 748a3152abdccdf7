"""The paper's qualitative claims about the bodies, measured (docs/method.md §13.4): per condition
the share of chain-like bodies, the diversity (mean pairwise distance of the descriptor vectors,
number of distinct bodies) and the complexity (modules, joints, limbs), on the final
populations and on the best robots, each with a bootstrap CI over runs; per experiment the
difference between its two conditions (rank-sum p, Cliff's delta with its CI).

A body's counts come from its descriptors (§11), so that they mean what the descriptors mean:
limbs l = limbs · l_max(m), joints j = joints · (m − 2) (hinges with a child); chain-like:
branching = 0 and l <= 2. Distinct bodies: distinct canonical body JSON (`canonical_body`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from evomorph.analysis.io import write_csv_atomic
from evomorph.analysis.stats import CI_LEVEL, CI_RESAMPLES, CI_SEED, compare_measure, mean_ci
from evomorph.analysis.tables import format_p_markdown
from evomorph.body.descriptors import DESCRIPTOR_NAMES, Description, describe, max_limbs
from evomorph.body.grid import place
from evomorph.body.modules import MAX_MODULES
from evomorph.body.tree import BodyNode, parse_body
from evomorph.errors import InputError
from evomorph.files import read_json, write_text_atomic

#: Per-run measures of a final population, in table order.
FINAL_MEASURES: tuple[str, ...] = (
    "chain_share",
    "mean_distance",
    "distinct_bodies",
    "modules",
    "joints",
    "limbs",
)
#: Measures of a run's best robot (chain_share: 1 if it is chain-like, else 0).
BEST_MEASURES: tuple[str, ...] = ("chain_share", "modules", "joints", "limbs")
#: Measures of a condition's set of best robots (one per run): no per-run value, no CI.
BEST_SET_MEASURES: tuple[str, ...] = ("mean_distance", "distinct_bodies")
LABELS: dict[str, str] = {
    "chain_share": "share of chain-like bodies",
    "mean_distance": "mean pairwise descriptor distance",
    "distinct_bodies": "distinct bodies",
    "modules": "modules",
    "joints": "joints",
    "limbs": "limbs",
}
SCOPES: dict[str, str] = {"final": "final populations", "best": "best robots"}
COLUMNS: tuple[str, ...] = (
    "kind",
    "scope",
    "measure",
    "condition",
    "n",
    "value",
    "ci_low",
    "ci_high",
    "ci_method",
    "experiment",
    "condition_b",
    "n_b",
    "value_b",
    "rank_sum_p",
    "rank_sum_method",
    "delta",
    "delta_ci_low",
    "delta_ci_high",
    "delta_ci_method",
)


def canonical_body(body: BodyNode) -> str:
    """The body's canonical serialisation: its JSON (`BodyNode.to_dict`: children in slot
    order, ``orientation`` only when 90) without spaces, as the evaluations record's ``body``
    column holds it."""
    return json.dumps(body.to_dict(), separators=(",", ":"))


@dataclass(frozen=True, kw_only=True)
class BodyFacts:
    """What the measures read of one body: its canonical JSON, the 8 descriptors as a vector
    (size divided by `MAX_MODULES`, so every coordinate is in [0, 1]), and its counts."""

    key: str
    vector: tuple[float, ...]
    modules: int
    joints: int
    limbs: int
    chain: bool


def body_facts(body: BodyNode) -> BodyFacts:
    """`BodyFacts` of a body tree (placed on the grid for its descriptors)."""
    d: Description = describe(place(body))
    m = d.size
    limbs = round(d.limbs * max_limbs(m)) if m >= 2 else 0
    joints = round(d.joints * (m - 2)) if m >= 3 else 0
    vector = tuple(
        float(getattr(d, n)) / (MAX_MODULES if n == "size" else 1) for n in DESCRIPTOR_NAMES
    )
    return BodyFacts(
        key=canonical_body(body),
        vector=vector,
        modules=m,
        joints=joints,
        limbs=limbs,
        chain=d.branching == 0 and limbs <= 2,
    )


def mean_pairwise_distance(facts: Sequence[BodyFacts]) -> float:
    """The mean Euclidean distance between the descriptor vectors over all pairs (NaN with
    fewer than two bodies)."""
    if len(facts) < 2:
        return math.nan
    distances = [
        float(np.linalg.norm(np.subtract(a.vector, b.vector))) for a, b in combinations(facts, 2)
    ]
    return float(np.mean(distances))


def population_measures(facts: Sequence[BodyFacts]) -> dict[str, float]:
    """`FINAL_MEASURES` of one run's final population (all its individuals)."""
    if not facts:
        raise InputError("a final population without individuals")
    return {
        "chain_share": float(np.mean([f.chain for f in facts])),
        "mean_distance": mean_pairwise_distance(facts),
        "distinct_bodies": float(len({f.key for f in facts})),
        "modules": float(np.mean([f.modules for f in facts])),
        "joints": float(np.mean([f.joints for f in facts])),
        "limbs": float(np.mean([f.limbs for f in facts])),
    }


def _body_of(entry: Any, where: str) -> BodyNode:
    if not isinstance(entry, Mapping) or "body" not in entry:
        raise InputError(f"{where}: no 'body'")
    try:
        return parse_body(entry["body"])
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def read_population_bodies(path: str | Path) -> list[BodyNode]:
    """The bodies of every individual of a ``final_population.json``."""
    data = read_json(path)
    individuals = data.get("individuals") if isinstance(data, Mapping) else None
    if not isinstance(individuals, list) or not individuals:
        raise InputError(f"{path}: 'individuals' must be a non-empty list")
    return [_body_of(ind, f"{path}: individuals[{i}]") for i, ind in enumerate(individuals)]


def read_best_body(path: str | Path) -> BodyNode:
    """The body of a run's ``best.json``."""
    return _body_of(read_json(path), str(path))


@dataclass(frozen=True, kw_only=True)
class QualitativeRun:
    """One run's files: its condition, seed, final population and best robot."""

    condition: str
    seed: int
    final_population: Path
    best: Path


def run_measures(runs: Sequence[QualitativeRun]) -> tuple[pd.DataFrame, dict[str, list[BodyFacts]]]:
    """(per-run table: condition, seed, ``final_<measure>``, ``best_<measure>``; the best
    robots' facts per condition, in run order)."""
    rows = []
    best: dict[str, list[BodyFacts]] = {}
    seen: set[tuple[str, int]] = set()
    for run in runs:
        if (run.condition, run.seed) in seen:
            raise InputError(f"run {run.condition} seed {run.seed} is listed twice")
        seen.add((run.condition, run.seed))
        final = population_measures(
            [body_facts(b) for b in read_population_bodies(run.final_population)]
        )
        top = body_facts(read_best_body(run.best))
        best.setdefault(run.condition, []).append(top)
        row: dict[str, Any] = {"condition": run.condition, "seed": run.seed}
        row |= {f"final_{k}": v for k, v in final.items()}
        row |= {
            "best_chain_share": float(top.chain),
            "best_modules": float(top.modules),
            "best_joints": float(top.joints),
            "best_limbs": float(top.limbs),
        }
        rows.append(row)
    return pd.DataFrame(rows), best


def _empty_row() -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(COLUMNS, math.nan)
    row |= {"experiment": "", "condition_b": "", "ci_method": "", "rank_sum_method": ""}
    row["delta_ci_method"] = ""
    return row


def qualitative_table(
    runs: Sequence[QualitativeRun], experiments: Mapping[str, tuple[str, str]]
) -> pd.DataFrame:
    """The table (`COLUMNS`): per condition (in the order of ``runs``) and measure the mean over
    runs of the per-run statistic with its bootstrap CI (``kind`` "condition"; the best robots'
    diversity: the value over the condition's set of best robots, no CI); per experiment and
    per-run measure, A and B with the rank-sum p and Cliff's delta A − B (``kind``
    "difference")."""
    if not runs:
        raise InputError("no runs to tabulate")
    per_run, best = run_measures(runs)
    conditions = list(dict.fromkeys(r.condition for r in runs))
    for name, pair in experiments.items():
        unknown = [c for c in pair if c not in conditions]
        if unknown:
            raise InputError(
                f"experiment {name}: no runs of condition {unknown[0]!r} "
                f"(given: {', '.join(conditions)})"
            )
    measures = [("final", m) for m in FINAL_MEASURES] + [("best", m) for m in BEST_MEASURES]
    rows = []
    for condition in conditions:
        group = per_run[per_run["condition"] == condition]
        for scope, measure in measures:
            values = group[f"{scope}_{measure}"].dropna().to_numpy(dtype=float)
            ci = mean_ci(values)
            row = _empty_row() | {"kind": "condition", "scope": scope, "measure": measure}
            row |= {
                "condition": condition,
                "n": int(values.size),
                "value": float(values.mean()) if values.size else math.nan,
                "ci_low": ci.low,
                "ci_high": ci.high,
                "ci_method": ci.method,
            }
            rows.append(row)
        tops = best[condition]
        for measure, value in (
            ("mean_distance", mean_pairwise_distance(tops)),
            ("distinct_bodies", float(len({f.key for f in tops}))),
        ):
            row = _empty_row() | {"kind": "condition", "scope": "best", "measure": measure}
            row |= {"condition": condition, "n": len(tops), "value": value}
            rows.append(row)
    for name, (a, b) in experiments.items():
        for scope, measure in measures:
            column = f"{scope}_{measure}"
            xa = per_run.loc[per_run["condition"] == a, column].reset_index(drop=True)
            xb = per_run.loc[per_run["condition"] == b, column].reset_index(drop=True)
            result = compare_measure(xa, xb)
            row = _empty_row() | {"kind": "difference", "scope": scope, "measure": measure}
            row |= {
                "experiment": name,
                "condition": a,
                "condition_b": b,
                "n": result["n_a"],
                "n_b": result["n_b"],
                "value": result["mean_a"],
                "value_b": result["mean_b"],
                "rank_sum_p": result["rank_sum_p"],
                "rank_sum_method": result["rank_sum_method"],
                "delta": result["rank_sum_effect"],
                "delta_ci_low": result["rank_sum_effect_ci_low"],
                "delta_ci_high": result["rank_sum_effect_ci_high"],
                "delta_ci_method": result["rank_sum_effect_ci_method"],
            }
            rows.append(row)
    return pd.DataFrame(rows)[list(COLUMNS)]


def _number(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:.3g}"


def _ci(low: float, high: float) -> str:
    return "n/a" if math.isnan(low) else f"[{low:.3g}, {high:.3g}]"


def qualitative_markdown(table: pd.DataFrame) -> str:
    """The table as Markdown: per scope a row per measure and a column per condition (mean
    [95 % CI]); then the experiments' differences."""
    cond = table[table["kind"] == "condition"]
    conditions = list(dict.fromkeys(cond["condition"]))
    lines = [
        "**The bodies, measured** (docs/method.md §13.4). Per condition: the mean over runs of "
        "each run's statistic, with the "
        f"{CI_LEVEL:.0%} bootstrap CI of that mean (scipy.stats.bootstrap over the runs, BCa, "
        f"{CI_RESAMPLES} resamples, seed {CI_SEED}; the percentile interval where BCa is "
        "undefined, e.g. when every run has the same value); the best robots' "
        "diversity is over the condition's best robots (one per run), without a CI. "
        "Chain-like: no branching and at most two limbs. Distance: Euclidean, between the "
        f"8-descriptor vectors (size / {MAX_MODULES}).",
        "",
    ]
    for scope, title in SCOPES.items():
        rows = cond[cond["scope"] == scope]
        lines += [f"*{title.capitalize()}*", ""]
        lines.append("| measure | " + " | ".join(conditions) + " |")
        lines.append("|:---|" + "---:|" * len(conditions))
        for measure in dict.fromkeys(rows["measure"]):
            cells = [LABELS[measure]]
            for condition in conditions:
                r = rows[(rows["measure"] == measure) & (rows["condition"] == condition)]
                r0 = r.iloc[0]
                text = _number(r0["value"])
                if r0["ci_method"]:
                    text += f" {_ci(r0['ci_low'], r0['ci_high'])}"
                cells.append(text)
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    diff = table[table["kind"] == "difference"]
    if not diff.empty:
        lines += [
            "*Differences per experiment* (A − B over runs: Wilcoxon rank-sum p as R computes it, "
            "Cliff's δ with its 95 % bootstrap CI)",
            "",
            "| experiment | scope | measure | A | mean A | B | mean B | p | δ [95 % CI] |",
            "|:---|:---|:---|:---|---:|:---|---:|---:|---:|",
        ]
        for r in diff.to_dict("records"):
            delta = _number(r["delta"])
            if not math.isnan(r["delta_ci_low"]):
                delta += f" {_ci(r['delta_ci_low'], r['delta_ci_high'])}"
            lines.append(
                f"| {r['experiment']} | {SCOPES[r['scope']]} | {LABELS[r['measure']]} | "
                f"{r['condition']} | {_number(r['value'])} | {r['condition_b']} | "
                f"{_number(r['value_b'])} | {format_p_markdown(r['rank_sum_p'])} | {delta} |"
            )
    return "\n".join(lines) + "\n"


def write_qualitative(table: pd.DataFrame, *, csv: Path, markdown: Path) -> None:
    """The table as CSV and Markdown, each written atomically."""
    write_csv_atomic(table, csv)
    write_text_atomic(markdown, qualitative_markdown(table))
