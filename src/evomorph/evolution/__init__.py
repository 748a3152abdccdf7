"""The steady-state (mu + lambda) EA: selection, the resumable loop, records and state."""

from evomorph.evolution.loop import EvolutionResult, Individual, evolve
from evomorph.evolution.selection import binary_tournament, select_parents, select_survivors
from evomorph.evolution.settings import EvolutionSettings

__all__ = [
    "EvolutionResult",
    "EvolutionSettings",
    "Individual",
    "binary_tournament",
    "evolve",
    "select_parents",
    "select_survivors",
]
