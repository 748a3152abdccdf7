"""How often the validity rule flags (docs/method.md §4.6, §13.5): per condition the evaluations,
the final individuals and the best robots whose record's ``flagged`` reason is non-empty, with
the reasons counted by kind.

An individual's evaluation is the row of its run's ``evaluations.parquet`` with its id (one row
per individual ever born; an offspring whose outcome the evaluation cache knew has its own row,
with the flag copied). A run's best robot is the fittest of its final population
(`evomorph.robot.BEST_RULE`). Nothing is simulated again.
"""

from __future__ import annotations

import json
import math
import re
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from evomorph.analysis.io import read_table, write_csv_atomic
from evomorph.errors import InputError
from evomorph.files import read_json, write_text_atomic
from evomorph.robot import fittest, recorded_fitness

#: The scopes counted, in table order.
SCOPES: tuple[str, ...] = ("evaluations", "final", "best")
SCOPE_NAMES: dict[str, str] = {
    "evaluations": "evaluations",
    "final": "final individuals",
    "best": "best robots",
}
#: `evomorph aggregate --out-flagged`: per condition the counts and the reasons (JSON).
FLAGGED_COLUMNS: tuple[str, ...] = (
    "condition",
    "runs",
    *(f"{field}_{scope}" for scope in SCOPES for field in ("n", "flagged", "reasons")),
)
#: How many of the most common reasons the table lists per scope.
TOP_REASONS = 3
_NUMBER = re.compile(r" [-+]?\d[\d.]*(?:e[-+]?\d+)? m\b")


def reason_kinds(flagged: str) -> list[str]:
    """The kinds of a ``flagged`` reason (`evomorph.sim.diagnostics.ValidityRule.flag`), without
    numbers: one per MuJoCo warning ("MuJoCo warning BADQACC") and per depth ("starts inside
    the terrain", "robot–terrain penetration", "robot–robot penetration"); [] for ""."""
    kinds: list[str] = []
    for part in filter(None, (p.strip() for p in flagged.split(";"))):
        if part.startswith("bound "):
            continue
        if part.startswith("MuJoCo warning "):
            names = part.removeprefix("MuJoCo warning ").split(",")
            kinds += [f"MuJoCo warning {n.strip().split(' ')[0]}" for n in names]
        else:
            kinds.append(_NUMBER.sub("", part))
    return kinds


@dataclass(frozen=True, kw_only=True)
class ValidityRun:
    """One run's records: its condition, seed, evaluations and final population."""

    condition: str
    seed: int
    evaluations: Path
    final_population: Path


def _final_ids(path: Path) -> tuple[list[int], int]:
    """(the ids of the final individuals, the best one's id by `BEST_RULE`)."""
    data = read_json(path)
    individuals = data.get("individuals") if isinstance(data, Mapping) else None
    if not isinstance(individuals, list) or not individuals:
        raise InputError(f"{path}: 'individuals' must be a non-empty list")
    ids, candidates = [], []
    for i, ind in enumerate(individuals):
        where = f"{path}: individuals[{i}]"
        key = ind.get("id") if isinstance(ind, Mapping) else None
        if isinstance(key, bool) or not isinstance(key, int):
            raise InputError(f"{where}: 'id' must be an integer, got {key!r}")
        ids.append(key)
        candidates.append((recorded_fitness(ind.get("fitness"), where), key))
    return ids, ids[fittest(candidates)]


def _flags(path: Path) -> pd.Series:
    """A run's ``flagged`` reasons by id ("" where not flagged)."""
    frame = read_table(path, ("id", "flagged"))
    if frame["id"].duplicated().any():
        raise InputError(
            f"{path}: id {int(frame['id'][frame['id'].duplicated()].iloc[0])} "
            "has two evaluations; each individual has one"
        )
    return frame.set_index("id")["flagged"].fillna("").astype(str)


def _lookup(flags: pd.Series, ids: Iterable[int], path: Path, final: Path) -> list[str]:
    missing = [i for i in ids if i not in flags.index]
    if missing:
        raise InputError(
            f"{path}: no evaluation of id {missing[0]}, an individual of {final} "
            "(the records are of different runs?)"
        )
    return [flags[i] for i in ids]


def count_flagged(runs: Sequence[ValidityRun]) -> pd.DataFrame:
    """Per condition (in the order of ``runs``; columns `FLAGGED_COLUMNS`): the runs, and for
    each scope the records counted (``n_*``), those flagged (``flagged_*``) and how often each
    kind of reason occurs (``reasons_*``, a JSON object, most common first)."""
    if not runs:
        raise InputError("no runs to count")
    per_condition: dict[str, dict[str, Any]] = {}
    for run in runs:
        flags = _flags(run.evaluations)
        ids, best = _final_ids(run.final_population)
        reasons = {
            "evaluations": list(flags),
            "final": _lookup(flags, ids, run.evaluations, run.final_population),
            "best": _lookup(flags, [best], run.evaluations, run.final_population),
        }
        entry = per_condition.setdefault(
            run.condition,
            {"runs": 0, **{s: Counter() for s in SCOPES}, **{f"n_{s}": 0 for s in SCOPES}},
        )
        entry["runs"] += 1
        for scope, texts in reasons.items():
            entry[f"n_{scope}"] += len(texts)
            entry[f"flagged_{scope}"] = entry.get(f"flagged_{scope}", 0) + sum(map(bool, texts))
            for text in texts:
                entry[scope].update(reason_kinds(text))
    rows = []
    for condition, entry in per_condition.items():
        row: dict[str, Any] = {"condition": condition, "runs": entry["runs"]}
        for scope in SCOPES:
            row[f"n_{scope}"] = entry[f"n_{scope}"]
            row[f"flagged_{scope}"] = entry[f"flagged_{scope}"]
            row[f"reasons_{scope}"] = json.dumps(
                dict(sorted(entry[scope].items(), key=lambda kv: (-kv[1], kv[0]))),
                ensure_ascii=False,
            )
        rows.append(row)
    return pd.DataFrame(rows)[list(FLAGGED_COLUMNS)]


#: The validity table's columns.
VALIDITY_COLUMNS: tuple[str, ...] = (
    "condition",
    "runs",
    *(f"{field}_{scope}" for scope in SCOPES for field in ("n", "flagged", "share", "reasons")),
)


def validity_table(flagged: pd.DataFrame, source: str = "the flagged counts") -> pd.DataFrame:
    """`count_flagged`'s table with the share flagged of each scope (NaN where nothing was
    counted) and the `TOP_REASONS` most common kinds of reason ("kind ×count; …")."""
    missing = [c for c in FLAGGED_COLUMNS if c not in flagged.columns]
    if missing:
        raise InputError(
            f"{source}: missing column(s) {', '.join(missing)}; expected evomorph aggregate "
            "--out-flagged"
        )
    table = flagged[["condition", "runs"]].copy()
    for scope in SCOPES:
        n, k = flagged[f"n_{scope}"].astype(int), flagged[f"flagged_{scope}"].astype(int)
        table[f"n_{scope}"], table[f"flagged_{scope}"] = n, k
        table[f"share_{scope}"] = [kk / nn if nn else math.nan for kk, nn in zip(k, n, strict=True)]
        tops = []
        for text in flagged[f"reasons_{scope}"]:
            try:
                counts = json.loads(text) if isinstance(text, str) and text else {}
            except json.JSONDecodeError:
                raise InputError(f"{source}: reasons_{scope} {text!r} is not JSON") from None
            top = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))[:TOP_REASONS]
            tops.append("; ".join(f"{kind} ×{c}" for kind, c in top))
        table[f"reasons_{scope}"] = tops
    return table[list(VALIDITY_COLUMNS)]


def validity_markdown(table: pd.DataFrame) -> str:
    """The validity table as Markdown: per condition and scope "flagged / counted (share)"."""
    lines = [
        "**Flagged by the validity rule** (docs/method.md §4.6, §13.5): per condition the "
        "evaluations, final individuals and best robots (one per run) whose record has a "
        f"non-empty `flagged` reason; reasons: the {TOP_REASONS} most common kinds (an "
        "evaluation can have several).",
        "",
        "| condition | runs | "
        + " | ".join(f"{SCOPE_NAMES[s]} flagged | reasons ({SCOPE_NAMES[s]})" for s in SCOPES)
        + " |",
        "|:---|---:|" + "---:|:---|" * len(SCOPES),
    ]
    for r in table.to_dict("records"):
        cells = [str(r["condition"]), str(r["runs"])]
        for scope in SCOPES:
            share = r[f"share_{scope}"]
            text = f"{r[f'flagged_{scope}']} / {r[f'n_{scope}']}"
            text += "" if math.isnan(share) else f" ({share:.1%})"
            reasons = r[f"reasons_{scope}"]
            cells += [text, reasons if isinstance(reasons, str) and reasons else "—"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_validity(table: pd.DataFrame, *, csv: Path, markdown: Path) -> None:
    """The validity table as CSV and Markdown, each written atomically."""
    write_csv_atomic(table, csv)
    write_text_atomic(markdown, validity_markdown(table))
