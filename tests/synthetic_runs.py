"""Synthetic evolution records with the contract's columns (docs/architecture.md), for analysis
tests that must not depend on a real evolution run."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from evomorph.body.descriptors import COUNT_NAMES, DESCRIPTOR_NAMES
from evomorph.body.grid import place
from evomorph.body.tree import parse_body
from evomorph.brain.weights import CpgWeights

SNAKE = {
    "type": "core",
    "children": {"front": {"type": "hinge", "children": {"front": {"type": "brick"}}}},
}
SPIDER = {
    "type": "core",
    "children": {
        s: {"type": "hinge", "children": {"front": {"type": "brick"}}}
        for s in ("front", "right", "back", "left")
    },
}


def history(
    seed: int, *, generations: int = 3, mu: int = 4, shift: float = 0.0, la: bool = False
) -> pd.DataFrame:
    """A history table: generations 0..G, mu individuals each, seeded random values."""
    rng = np.random.default_rng(seed)
    rows = []
    next_id = 0
    for g in range(generations + 1):
        for _ in range(mu):
            row = {
                "generation": g,
                "id": next_id,
                "parent1": next_id - 1 if g else -1,
                "parent2": next_id - 2 if g else -1,
                "fitness": float(rng.uniform(0, 1) + 0.1 * g + shift),
            }
            for name in DESCRIPTOR_NAMES:
                row[name] = float(np.clip(rng.uniform(0, 1) + shift, 0, 1))
            row["size"] = int(rng.integers(2, 11))
            row["bricks"] = int(rng.integers(0, 4))
            row["hinges_horizontal"] = int(rng.integers(0, 3))
            row["hinges_vertical"] = int(rng.integers(0, 3))
            row["linear_actuators"] = int(rng.integers(0, 3)) if la else 0
            rows.append(row)
            next_id += 1
    frame = pd.DataFrame(rows)
    return frame[
        ["generation", "id", "parent1", "parent2", "fitness", *DESCRIPTOR_NAMES, *COUNT_NAMES]
    ]


def write_run(
    run_dir: Path, seed: int, *, body: dict | None = None, software: dict | None = None, **kwargs
) -> Path:
    """A run folder with history.parquet, final_population.json (with ``software``, if given)
    and best.json; returns the history path."""
    run_dir.mkdir(parents=True, exist_ok=True)
    frame = history(seed, **kwargs)
    path = run_dir / "history.parquet"
    frame.to_parquet(path, index=False)
    last = frame[frame["generation"] == frame["generation"].max()]
    body = body or SNAKE
    best = {
        "body": body,
        "brain": CpgWeights.random(place(parse_body(body)), np.random.default_rng(seed)).to_dict(),
        "fitness": float(last["fitness"].max()),
        "id": int(last["id"].iloc[0]),
    }
    (run_dir / "best.json").write_text(json.dumps(best))
    individuals = [
        {
            "body": body,
            "brain": best["brain"],
            "id": int(r.id),
            "fitness": float(r.fitness),
        }
        for r in last.itertuples()
    ]
    final = {"generation": int(frame["generation"].max()), "individuals": individuals}
    if software is not None:
        final["software"] = software
    (run_dir / "final_population.json").write_text(json.dumps(final))
    return path


def write_runs_table(path: Path, values: dict[str, list[float]]) -> Path:
    """A runs table (`evomorph aggregate --out-runs`) with one row per value of each condition
    (seeds 1, 2, … in order), every descriptor and the mean fitness of a run set to that
    value; the other columns fixed."""
    rows = []
    for condition, column in values.items():
        for index, value in enumerate(column):
            row = {"condition": condition, "seed": index + 1, "seed_index": index}
            row |= {"generation": 1, "population": 4, "invalid": 0}
            row |= {"mean_fitness": value, "max_fitness": value}
            row |= {name: value for name in DESCRIPTOR_NAMES}
            row |= {name: 0 for name in COUNT_NAMES}
            rows.append(row)
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(path, index=False)
    return path
