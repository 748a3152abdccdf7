"""Settings of one evolution run (the CLI maps the study config onto them)."""

from __future__ import annotations

from dataclasses import dataclass, field

from evomorph.body.modules import ModuleType
from evomorph.errors import InputError
from evomorph.genome.neat_config import CppnOperators


@dataclass(frozen=True, kw_only=True)
class EvolutionSettings:
    """A steady-state (mu + lambda) run of one condition and one seed (SPEC.md §8).

    ``modules``: the module types the body CPPN may place (a linear actuator only if listed).
    ``crossover``: NEAT crossover (True) or the reference's copy of parent 1 (False).
    """

    population_size: int
    offspring_size: int
    generations: int
    seed: int
    crossover: bool = True
    initial_mutations: int = 10
    modules: tuple[ModuleType, ...] = (ModuleType.BRICK, ModuleType.HINGE)
    operators: CppnOperators = field(default_factory=CppnOperators)

    def __post_init__(self) -> None:
        ints = {
            "population_size": 2,
            "offspring_size": 1,
            "generations": 0,
            "seed": 0,
            "initial_mutations": 0,
        }
        for name, low in ints.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise InputError(f"evolution {name} must be an integer >= {low}, got {value!r}")
        object.__setattr__(self, "modules", tuple(ModuleType(m) for m in self.modules))
        if not self.modules or ModuleType.CORE in self.modules:
            raise InputError("evolution modules must list brick/hinge/linear_actuator types")

    def identity(self) -> dict[str, object]:
        """Everything that determines the run's results, as JSON-ready data."""
        ops = self.operators
        return {
            "population_size": self.population_size,
            "offspring_size": self.offspring_size,
            "generations": self.generations,
            "seed": self.seed,
            "crossover": self.crossover,
            "initial_mutations": self.initial_mutations,
            "modules": [str(m) for m in self.modules],
            "operators": {k: getattr(ops, k) for k in ops.__dataclass_fields__},
        }
