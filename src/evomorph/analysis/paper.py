"""What the paper reports, as data: the p-values of its Tables 2 and 3, Experiment 1's fitness
p-value and the stated directions, read from ``evomorph/data/paper_results.yaml`` and checked on
load. Also the paper's row names of the measures, the one mapping between its names and
evomorph's (`MEASURE_LABELS`).

Imports nothing heavy, so that reading a config (which checks its ``paper:`` keys) stays fast.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from evomorph.errors import InputError
from evomorph.files import parse_yaml, read_text

#: The paper's row names of the measures (its Tables 2 and 3; "Fitness": the final generation's
#: mean fitness, whose p-value the paper gives in the text).
MEASURE_LABELS: dict[str, str] = {
    "branching": "Branching",
    "coverage": "Coverage",
    "joints": "Relative number of joints",
    "limbs": "Relative number of limbs",
    "length_of_limbs": "Relative length of limbs",
    "proportion": "Proportion",
    "size": "Absolute size",
    "symmetry": "Symmetry",
    "mean_fitness": "Fitness",
}
#: The paper's runs per condition ("the final generations of 20 runs", its Figures 4 and 5).
PAPER_RUNS_PER_CONDITION = 20
#: The paper's row name -> evomorph's measure name.
PAPER_ROWS: dict[str, str] = {label: measure for measure, label in MEASURE_LABELS.items()}
#: A stated direction: which of the paper's two conditions has the larger value.
DIRECTIONS: tuple[str, ...] = ("a_greater", "b_greater")
TERRAIN_KINDS: tuple[str, ...] = ("plain", "rough")


@dataclass(frozen=True, kw_only=True)
class PaperCondition:
    """One of a paper experiment's conditions: the terrain kind and whether LAs are allowed."""

    terrain: str
    linear_actuator: bool

    def describe(self) -> str:
        return f"{'LA' if self.linear_actuator else 'no LA'} on {self.terrain} terrain"


@dataclass(frozen=True, kw_only=True)
class PaperResults:
    """The paper's significance threshold and its experiments by key (``exp1``, ``exp2``)."""

    alpha: float
    experiments: Mapping[str, PaperExperiment]

    def experiment(self, key: str) -> PaperExperiment:
        """One experiment; `InputError` for an unknown key."""
        if key not in self.experiments:
            raise InputError(
                f"the paper has no experiment {key!r}; it has: {', '.join(self.experiments)}"
            )
        return self.experiments[key]


@dataclass(frozen=True, kw_only=True)
class PaperExperiment:
    """One experiment of the paper: its conditions (A, B), the reported p-value per measure
    (evomorph names; a measure it does not report is absent) and the stated directions."""

    key: str
    title: str
    conditions: tuple[PaperCondition, PaperCondition]
    p: Mapping[str, float]
    directions: Mapping[str, str]


def _mapping(value: Any, where: str, keys: set[str] | None = None) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise InputError(f"{where}: must be a mapping, got {value!r}")
    if keys is not None and set(value) != keys:
        missing, unknown = keys - set(value), set(value) - keys
        detail = "; ".join(
            part
            for part in (
                f"missing {', '.join(sorted(missing))}" if missing else "",
                f"unknown {', '.join(sorted(map(str, unknown)))}" if unknown else "",
            )
            if part
        )
        raise InputError(f"{where}: {detail} (keys: {', '.join(sorted(keys))})")
    return value


def _measure(row: Any, where: str) -> str:
    if row not in PAPER_ROWS:
        raise InputError(f"{where}: unknown row {row!r}; the paper's rows: {', '.join(PAPER_ROWS)}")
    return PAPER_ROWS[row]


def _p_value(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}: a p-value must be a number, got {value!r}")
    if not (0 < value <= 1) or math.isnan(value):
        raise InputError(f"{where}: a p-value must be in (0, 1], got {value!r}")
    return float(value)


def _condition(value: Any, where: str) -> PaperCondition:
    c = _mapping(value, where, {"terrain", "linear_actuator"})
    if c["terrain"] not in TERRAIN_KINDS:
        raise InputError(f"{where}.terrain: {c['terrain']!r} is not one of {TERRAIN_KINDS}")
    if not isinstance(c["linear_actuator"], bool):
        raise InputError(f"{where}.linear_actuator: must be true or false")
    return PaperCondition(terrain=c["terrain"], linear_actuator=c["linear_actuator"])


def _experiment(key: str, value: Any, where: str) -> PaperExperiment:
    e = _mapping(value, where, {"title", "conditions", "p", "directions"})
    if not isinstance(e["title"], str) or not e["title"]:
        raise InputError(f"{where}.title: must be a non-empty string")
    conditions = e["conditions"]
    if not isinstance(conditions, list) or len(conditions) != 2:
        raise InputError(f"{where}.conditions: must list the two conditions [A, B]")
    p = {
        _measure(row, f"{where}.p"): _p_value(v, f"{where}.p.{row}")
        for row, v in _mapping(e["p"], f"{where}.p").items()
    }
    if not p:
        raise InputError(f"{where}.p: the paper reports at least one p-value")
    directions = {}
    for row, v in _mapping(e["directions"], f"{where}.directions").items():
        measure = _measure(row, f"{where}.directions")
        if v not in DIRECTIONS:
            raise InputError(f"{where}.directions.{row}: {v!r} is not one of {DIRECTIONS}")
        directions[measure] = v
    return PaperExperiment(
        key=key,
        title=e["title"],
        conditions=(
            _condition(conditions[0], f"{where}.conditions[0]"),
            _condition(conditions[1], f"{where}.conditions[1]"),
        ),
        p=p,
        directions=directions,
    )


def load_paper_results(path: str | Path | None = None) -> PaperResults:
    """The paper's results from ``path`` (default: the file shipped with evomorph);
    `InputError` naming the file and the key for anything malformed."""
    if path is None:
        text = resources.files("evomorph").joinpath("data/paper_results.yaml").read_text()
        where = "evomorph/data/paper_results.yaml"
    else:
        where = str(path)
        text = read_text(path)
    data = parse_yaml(text, source=where)
    data = _mapping(data, where, {"alpha", "experiments"})
    alpha = data["alpha"]
    if isinstance(alpha, bool) or not isinstance(alpha, int | float) or not 0 < alpha < 1:
        raise InputError(f"{where}: alpha must be a number in (0, 1), got {alpha!r}")
    experiments = _mapping(data["experiments"], f"{where}: experiments")
    if not experiments:
        raise InputError(f"{where}: experiments is empty")
    return PaperResults(
        alpha=float(alpha),
        experiments={
            str(key): _experiment(str(key), value, f"{where}: experiments.{key}")
            for key, value in experiments.items()
        },
    )


@cache
def paper_results() -> PaperResults:
    """The shipped paper results (read once)."""
    return load_paper_results()
