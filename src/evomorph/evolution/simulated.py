"""An evolution run whose robots are simulated: `evolve` with the MuJoCo batch evaluator.

One `Evaluator` per run, reused for every generation's batch. The run's identity (which a
state file must match) holds the condition, the simulation settings and the terrain's
identity (`evomorph.sim.terrain.Terrain.identity`: its spec and a SHA-256 of its heights);
the number of threads is not part of it (results do not depend on it).
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from evomorph.body.tree import BodyNode
from evomorph.brain.weights import CpgWeights
from evomorph.evolution.loop import EvolutionResult, evolve
from evomorph.evolution.settings import EvolutionSettings
from evomorph.robot import Robot
from evomorph.sim.evaluator import EvaluationResult, Evaluator, SimulationSettings
from evomorph.sim.terrain import Terrain


def _identity_value(value: object) -> object:
    """A JSON-ready stand-in for what `json` cannot write: a set as its sorted list (so that
    the identity does not depend on the process's hash seed), anything else as its text."""
    if isinstance(value, set | frozenset):
        return sorted(value)
    return str(value)


def simulation_identity(settings: SimulationSettings) -> dict[str, Any]:
    """The simulation settings (module catalogue and reference switches included) as
    JSON-ready data."""
    identity: dict[str, Any] = json.loads(
        json.dumps(dataclasses.asdict(settings), default=_identity_value)
    )
    return identity


def evolve_simulated(
    settings: EvolutionSettings,
    *,
    condition: str,
    terrain: Terrain,
    simulation: SimulationSettings,
    out_dir: str | Path,
    threads: int = 1,
) -> EvolutionResult:
    """Run (or resume) one condition's run for ``settings.seed`` into ``out_dir``."""
    identity = {
        "condition": condition,
        "simulation": simulation_identity(simulation),
        "terrain": terrain.identity(),
    }
    with Evaluator(terrain, simulation, threads=threads) as evaluator:

        def evaluate(batch: Sequence[tuple[BodyNode, CpgWeights]]) -> list[EvaluationResult]:
            return evaluator.evaluate([Robot(body=b, brain=w) for b, w in batch])

        return evolve(settings, evaluate, out_dir, identity=identity)
