"""Aggregate evolution records: one row per run from its last generation, and the per-generation
progression of every run.

Input is each run's ``history.parquet`` (one row per individual of each generation's population
after selection; columns in docs/architecture.md). Every mean (fitness, descriptors, module
counts) is over the valid individuals only, those with a finite fitness (invalid ones have fitness
−inf): the reference's ``experiments/EC_students/plots.R:203`` drops the individuals without a
fitness before it averages per run and generation (line 230). The ``invalid`` column counts the
individuals left out; a generation without a valid individual has NaN means.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from evomorph.analysis.io import read_table
from evomorph.body.descriptors import COUNT_NAMES, DESCRIPTOR_NAMES
from evomorph.errors import InputError

#: Columns a history table must have.
HISTORY_COLUMNS: tuple[str, ...] = ("generation", "id", "fitness", *DESCRIPTOR_NAMES, *COUNT_NAMES)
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
            "generation": int(generation),
            "population": len(group),
            "invalid": len(group) - len(valid),
            "mean_fitness": float(valid["fitness"].mean()) if len(valid) else math.nan,
            "max_fitness": float(valid["fitness"].max()) if len(valid) else math.nan,
        }
        for name in (*DESCRIPTOR_NAMES, *COUNT_NAMES):
            row[name] = float(valid[name].astype(float).mean()) if len(valid) else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def load_history(path: str | Path) -> pd.DataFrame:
    """A run's history table, checked for the contract's columns and at least one row."""
    history = read_table(path, HISTORY_COLUMNS)
    if history.empty:
        raise InputError(f"{path}: the history has no rows")
    return history


def aggregate_runs(sources: Sequence[RunSource]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(runs, progression): one row per run from its last generation, and one row per run and
    generation. Rows are sorted by condition (in the given order), then seed index."""
    if not sources:
        raise InputError("no runs to aggregate")
    seen: set[tuple[str, int]] = set()
    runs, progressions = [], []
    for source in sources:
        key = (source.condition, source.seed)
        if key in seen:
            raise InputError(f"run {source.condition} seed {source.seed} is listed twice")
        seen.add(key)
        per_generation = _summaries(load_history(source.history))
        keys = {"condition": source.condition, "seed": source.seed, "seed_index": source.seed_index}
        progressions.append(per_generation.assign(**keys))
        last = per_generation.iloc[-1].to_dict()
        runs.append({**keys, **last})
    order = list(dict.fromkeys(s.condition for s in sources))
    columns_p = [*RUN_KEYS, *progressions[0].columns.drop(list(RUN_KEYS))]
    progression = pd.concat(progressions, ignore_index=True)[columns_p]
    run_table = pd.DataFrame(runs)[columns_p]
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
