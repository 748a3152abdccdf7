"""Aggregate evolution records: one row per run from its last generation, and the per-generation
progression of every run.

Input is each run's ``history.parquet`` (one row per individual of each generation's population
after selection; columns in docs/architecture.md). Every mean (fitness, descriptors, module
counts) is over the valid individuals only, those with a finite fitness (invalid ones have fitness
−inf): the reference's ``experiments/EC_students/plots.R:203`` drops the individuals without a
fitness before it averages per run and generation (line 230). The ``invalid`` column counts the
individuals left out; a generation without a valid individual has NaN means.

The runs table also holds, for the last generation, the median and the max of fitness and of
each descriptor over the valid individuals (``median_fitness``, ``max_fitness``,
``median_<descriptor>``, ``max_<descriptor>``): the authors' plots.R tests the run-level mean,
median and max (``experiments/EC_students/plots.R:62,230-233``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, SupportsInt, cast

import numpy as np
import pandas as pd

from evomorph.analysis.io import read_table
from evomorph.body.descriptors import COUNT_NAMES, DESCRIPTOR_NAMES
from evomorph.errors import InputError

#: Columns a history table must have.
HISTORY_COLUMNS: tuple[str, ...] = ("generation", "id", "fitness", *DESCRIPTOR_NAMES, *COUNT_NAMES)
#: The run-level statistics of the last generation that the authors' plots.R tests.
RUN_STATISTICS: tuple[str, ...] = ("mean", "median", "max")
#: Key columns of both aggregate tables.
RUN_KEYS: tuple[str, ...] = ("condition", "seed", "seed_index")


@dataclass(frozen=True, kw_only=True)
class RunSource:
    """Where one run's records are: its condition, seed, position in the seed list, history."""

    condition: str
    seed: int
    seed_index: int
    history: Path


def _summaries(history: pd.DataFrame) -> pd.DataFrame:
    """Per generation: population size, invalid count, and the mean/max fitness and the means
    of the descriptors and counts over the valid individuals."""
    rows = []
    for generation, group in history.groupby("generation", sort=True):
        fitness = group["fitness"].to_numpy(dtype=float)
        valid = group[np.isfinite(fitness)]
        row: dict[str, float | int] = {
            "generation": int(cast(SupportsInt, generation)),  # a groupby key: any scalar
            "population": len(group),
            "invalid": len(group) - len(valid),
            "mean_fitness": float(valid["fitness"].mean()) if len(valid) else math.nan,
            "max_fitness": float(valid["fitness"].max()) if len(valid) else math.nan,
        }
        for name in (*DESCRIPTOR_NAMES, *COUNT_NAMES):
            row[name] = float(valid[name].astype(float).mean()) if len(valid) else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def statistic_column(measure: str, statistic: str) -> str:
    """The runs table's column of a run-level ``statistic`` (`RUN_STATISTICS`) of ``measure``
    (a descriptor or ``mean_fitness``): the mean is the measure's own column."""
    if statistic not in RUN_STATISTICS:
        raise InputError(f"unknown run statistic {statistic!r}; use one of {RUN_STATISTICS}")
    if statistic == "mean":
        return measure
    return f"{statistic}_{measure.removeprefix('mean_')}"


def _last_generation_spread(history: pd.DataFrame) -> dict[str, float]:
    """The median and max of fitness and of each descriptor over the valid individuals of the
    last generation (NaN if none is valid)."""
    last = history[history["generation"] == history["generation"].max()]
    valid = last[np.isfinite(last["fitness"].to_numpy(dtype=float))]
    row: dict[str, float] = {}
    for statistic in ("median", "max"):
        for name in ("mean_fitness", *DESCRIPTOR_NAMES):
            column = valid["fitness" if name == "mean_fitness" else name].astype(float)
            value = getattr(column, statistic)() if len(valid) else math.nan
            row[statistic_column(name, statistic)] = float(value)
    return row


def _check_numeric(frame: pd.DataFrame, columns: Sequence[str], path: str | Path) -> None:
    for name in columns:
        column = frame[name]
        if not pd.api.types.is_numeric_dtype(column) or pd.api.types.is_bool_dtype(column):
            raise InputError(f"{path}: column {name} must hold numbers, not {column.dtype} values")


def _check_integers(frame: pd.DataFrame, columns: Sequence[str], path: str | Path) -> None:
    for name in columns:
        column = frame[name]
        if not pd.api.types.is_integer_dtype(column) or pd.api.types.is_bool_dtype(column):
            raise InputError(f"{path}: column {name} must hold integers, not {column.dtype} values")
        if (column < 0).any():
            raise InputError(f"{path}: column {name} must be >= 0, got {int(column.min())}")


def load_history(path: str | Path) -> pd.DataFrame:
    """A run's history table, checked for the contract's columns, integer generations and ids
    (>= 0), numeric measures, and at least one row."""
    history = read_table(path, HISTORY_COLUMNS)
    if history.empty:
        raise InputError(f"{path}: the history has no rows")
    _check_integers(history, ("generation", "id"), path)
    _check_numeric(history, ("fitness", *DESCRIPTOR_NAMES, *COUNT_NAMES), path)
    return history


#: What each aggregate table is and where it comes from, for messages.
TABLE_KINDS = {
    "runs": "a runs table (one row per run: evomorph aggregate --out-runs)",
    "progression": "a progression table (a row per run and generation: evomorph aggregate "
    "--out-progression)",
}


def read_aggregate_table(path: str | Path, kind: str) -> pd.DataFrame:
    """An aggregate table of ``kind`` ("runs" or "progression"), checked: its columns, integer
    keys, numeric measures, and one row per run (runs) or each run's generations 0 … last
    (progression); `InputError` naming the file and the kind expected."""
    expected = TABLE_KINDS[kind]
    columns = (*RUN_KEYS, "generation", "population", "invalid", "mean_fitness")
    try:
        frame = read_table(path, (*columns, *DESCRIPTOR_NAMES, *COUNT_NAMES))
    except InputError as exc:
        raise InputError(f"{exc}; expected {expected}") from None
    if frame.empty:
        raise InputError(f"{path}: no rows; expected {expected}")
    _check_integers(frame, ("seed", "seed_index", "generation", "population", "invalid"), path)
    _check_numeric(frame, ("mean_fitness", *DESCRIPTOR_NAMES, *COUNT_NAMES), path)
    per_run = frame.groupby(["condition", "seed_index"], sort=False)["generation"]
    if kind == "runs" and (per_run.size() > 1).any():
        raise InputError(
            f"{path}: several rows for one run (a progression table?); expected {expected}"
        )
    if kind == "progression":
        for (condition, index), generations in per_run:
            if sorted(generations) != list(range(len(generations))):
                raise InputError(
                    f"{path}: run {condition} seed index {index} does not have the "
                    f"generations 0 … {len(generations) - 1} once each (a runs table?); "
                    f"expected {expected}"
                )
    return frame


def aggregate_runs(sources: Sequence[RunSource]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(runs, progression): one row per run from its last generation, and one row per run and
    generation. Rows are sorted by condition (in the given order), then seed index."""
    if not sources:
        raise InputError("no runs to aggregate")
    seen: set[tuple[str, int]] = set()
    indices: set[tuple[str, int]] = set()
    files: dict[Path, RunSource] = {}
    runs: list[dict[str, Any]] = []
    progressions: list[pd.DataFrame] = []
    for source in sources:
        name = f"run {source.condition} seed {source.seed}"
        for what, value in (("seed", source.seed), ("seed index", source.seed_index)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise InputError(f"{name}: the {what} must be an integer >= 0, got {value!r}")
        key = (source.condition, source.seed)
        if key in seen:
            raise InputError(f"{name} is listed twice")
        seen.add(key)
        if (source.condition, source.seed_index) in indices:
            raise InputError(
                f"{name}: condition {source.condition} has two runs with seed index "
                f"{source.seed_index}"
            )
        indices.add((source.condition, source.seed_index))
        resolved = Path(source.history).resolve()
        if resolved in files:
            other = files[resolved]
            raise InputError(
                f"{source.history}: listed for two runs ({other.condition} seed {other.seed} "
                f"and {source.condition} seed {source.seed}); each run has its own history"
            )
        files[resolved] = source
        history = load_history(source.history)
        per_generation = _summaries(history)
        keys: dict[str, str | int] = {
            "condition": source.condition,
            "seed": source.seed,
            "seed_index": source.seed_index,
        }
        progressions.append(per_generation.assign(**keys))
        last = {str(k): v for k, v in per_generation.iloc[-1].to_dict().items()}
        runs.append({**keys, **last, **_last_generation_spread(history)})
    order = list(dict.fromkeys(s.condition for s in sources))
    columns_p = [*RUN_KEYS, *progressions[0].columns.drop(list(RUN_KEYS))]
    progression = pd.concat(progressions, ignore_index=True)[columns_p]
    spread = [c for c in runs[0] if c not in columns_p]
    run_table = pd.DataFrame(runs)[[*columns_p, *spread]]
    return _ordered(run_table, order), _ordered(progression, order)


def _ordered(frame: pd.DataFrame, order: list[str]) -> pd.DataFrame:
    """Rows by condition (in ``order``), seed index, generation; integer columns as int."""
    frame = frame.copy()
    frame["condition"] = pd.Categorical(frame["condition"], categories=order)
    frame = frame.sort_values(["condition", "seed_index", "generation"], kind="stable")
    frame["condition"] = frame["condition"].astype(str)
    for name in ("generation", "population", "invalid", "seed", "seed_index"):
        frame[name] = frame[name].astype(int)
    return frame.reset_index(drop=True)
