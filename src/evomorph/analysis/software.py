"""The software each run was computed with (``software`` in its ``final_population.json``,
`evomorph.evolution.provenance`) as one table, and the differences that make runs of one
experiment not comparable: another MuJoCo, numpy, commit, platform, ... or a run resumed under
other software than it started with."""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from evomorph.errors import InputError
from evomorph.evolution.provenance import FIELDS
from evomorph.files import read_json

#: Columns of the software table: the run, `evomorph.evolution.provenance.FIELDS`, and how many
#: other software records worked on the run (resumed under another version: > 0).
SOFTWARE_COLUMNS: tuple[str, ...] = ("condition", "seed", *FIELDS, "other_software")
#: Where a final population written before provenance was recorded has nothing.
UNKNOWN = "unknown"


@dataclass(frozen=True, kw_only=True)
class RunSoftware:
    """One run's software: what wrote its outputs, and every record in its history."""

    condition: str
    seed: int
    software: Mapping[str, Any]
    history: tuple[Mapping[str, Any], ...]


def read_run_software(condition: str, seed: int, path: str | Path) -> RunSoftware:
    """The software of the run whose ``final_population.json`` is ``path``; all fields
    `UNKNOWN` for a file without it."""
    data = read_json(path)
    if not isinstance(data, dict):
        raise InputError(f"{path}: not a final population (a JSON object)")
    software = data.get("software", {})
    history = data.get("software_history", [software])
    if not isinstance(software, dict) or not isinstance(history, list):
        raise InputError(f"{path}: 'software' must be an object, 'software_history' a list")
    return RunSoftware(condition=condition, seed=seed, software=software, history=tuple(history))


def _text(value: Any) -> str:
    if value is None:
        return UNKNOWN
    if isinstance(value, bool):
        return str(value).lower()
    return str(value)


def software_table(runs: Sequence[RunSoftware]) -> pd.DataFrame:
    """One row per run, in the given order: condition, seed, each field (as text; `UNKNOWN`
    where not recorded) and ``other_software``."""
    rows = []
    for run in runs:
        row: dict[str, Any] = {"condition": run.condition, "seed": run.seed}
        for name in FIELDS:
            row[name] = _text(run.software.get(name))
        row["other_software"] = sum(1 for s in run.history if s != run.software)
        rows.append(row)
    return pd.DataFrame(rows, columns=list(SOFTWARE_COLUMNS))


def _runs_label(frame: pd.DataFrame) -> str:
    parts = []
    for condition, group in frame.groupby("condition", sort=False):
        seeds = ", ".join(str(s) for s in group["seed"])
        parts.append(f"{condition} seed {seeds}")
    return "; ".join(parts)


def software_warnings(
    table: pd.DataFrame, experiments: Mapping[str, tuple[str, str]] | None = None
) -> list[str]:
    """One line per experiment (all runs as one group when ``experiments`` is None) and field
    whose runs differ, with each value and its runs; one line per run resumed under other
    software. Empty when the runs are comparable."""
    groups = (
        {"all runs": table}
        if experiments is None
        else {
            f"experiment {name}": table[table["condition"].isin(conditions)]
            for name, conditions in experiments.items()
        }
    )
    lines = []
    for label, frame in groups.items():
        for name in FIELDS:
            counts = Counter(frame[name])
            if len(counts) < 2:
                continue
            values = "; ".join(
                f"{value} ({_runs_label(frame[frame[name] == value])})"
                for value, _ in counts.most_common()
            )
            lines.append(f"{label}: the runs differ in {name}: {values}")
    for row in table[table["other_software"] > 0].itertuples():
        lines.append(
            f"run {row.condition} seed {row.seed} was resumed under other software than it "
            f"started with (software_history in its final_population.json)"
        )
    return lines
