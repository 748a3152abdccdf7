"""Settings of the EA: a study's (`EASettings`, its config's ``evolution`` section) and one
run's (`EvolutionSettings`: those and the run's seed, condition and module types)."""

from __future__ import annotations

import hashlib
import json
import random
from dataclasses import dataclass, field, fields

from evomorph import limits
from evomorph.body.modules import ModuleType
from evomorph.errors import InputError
from evomorph.genome.operators import (
    CPPN_REFERENCE_BUGS,
    CppnOperators,
    RandomState,
    random_state_for,
)
from evomorph.reference import BUGS

#: How a run's random streams are seeded: from (condition, seed), or from the seed alone, so
#: that runs of different conditions with one seed share their random numbers.
RANDOM_STREAMS: tuple[str, ...] = ("independent", "common")


@dataclass(frozen=True, kw_only=True)
class EASettings:
    """The (mu + lambda) EA of a study, what all its runs share (docs/method.md §10): population
    size mu, offspring lambda, generations, initial mutations of a genome, how the runs' random
    streams are seeded (``random_streams``: independent or common, see
    `EvolutionSettings.random_state`), the reference code's bugs to reproduce
    (``reference_bugs``: the study's names of `evomorph.reference.BUGS`, stored sorted; the
    genome and the EA act on theirs), the CPPN operators, and ``evaluation_cache``: whether an
    individual whose body and brain equal an earlier one's of the run takes that one's outcome
    instead of being simulated again (the records are the same either way, so it is not part
    of a run's `EvolutionSettings.identity`).
    A study config's ``evolution`` section; `for_run` gives the settings of one run."""

    population_size: int
    offspring_size: int
    generations: int
    random_streams: str = "independent"
    reference_bugs: tuple[str, ...] = ()
    initial_mutations: int = 10
    operators: CppnOperators = field(default_factory=CppnOperators)
    evaluation_cache: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.evaluation_cache, bool):
            raise InputError(
                f"evolution evaluation_cache must be true or false, got {self.evaluation_cache!r}"
            )
        for name in ("population_size", "offspring_size", "generations", "initial_mutations"):
            limits.check(f"evolution.{name}", getattr(self, name), f"evolution.{name}")
        if isinstance(self.reference_bugs, str) or not all(
            isinstance(b, str) for b in self.reference_bugs
        ):
            raise InputError(f"reference bugs must be a list of names, got {self.reference_bugs!r}")
        unknown = sorted(set(self.reference_bugs) - BUGS.keys())
        if unknown:
            raise InputError(f"reference bugs: unknown name(s) {unknown}; known: {', '.join(BUGS)}")
        object.__setattr__(self, "reference_bugs", tuple(sorted(set(self.reference_bugs))))
        if self.random_streams not in RANDOM_STREAMS:
            raise InputError(
                f"evolution random_streams must be one of {', '.join(RANDOM_STREAMS)}, "
                f"got {self.random_streams!r}"
            )

    @property
    def crossover(self) -> bool:
        """NEAT crossover of the two parents, unless ``copy_parent_1`` is reproduced."""
        return "copy_parent_1" not in self.reference_bugs

    @property
    def cppn_bugs(self) -> frozenset[str]:
        """The listed bugs that the CPPN spaces reproduce."""
        return frozenset(self.reference_bugs) & CPPN_REFERENCE_BUGS.keys()

    def for_run(
        self, *, seed: int, condition: str, modules: tuple[ModuleType, ...]
    ) -> EvolutionSettings:
        """The settings of the run (``condition``, ``seed``) whose body CPPN places
        ``modules``."""
        shared = {f.name: getattr(self, f.name) for f in fields(EASettings)}
        return EvolutionSettings(**shared, seed=seed, condition=condition, modules=modules)


@dataclass(frozen=True, kw_only=True)
class EvolutionSettings(EASettings):
    """A steady-state (mu + lambda) run of one condition and one seed: the study's
    `EASettings` and the run's own ``seed``, ``condition`` (see `random_state`) and
    ``modules`` (the module types the body CPPN may place; a linear actuator only if
    listed)."""

    seed: int
    condition: str = ""
    modules: tuple[ModuleType, ...] = (ModuleType.BRICK, ModuleType.HINGE)

    def __post_init__(self) -> None:
        super().__post_init__()
        limits.check("seeds[*]", self.seed, "evolution seed")
        object.__setattr__(self, "modules", tuple(ModuleType(m) for m in self.modules))
        if not self.modules or ModuleType.CORE in self.modules:
            raise InputError("evolution modules must list brick/hinge/linear_actuator types")
        if not isinstance(self.condition, str):
            raise InputError(f"evolution condition must be a name, got {self.condition!r}")

    def random_state(self, stream: str) -> RandomState:
        """The initial state of the run's random stream ``stream`` ("neat", "selection").

        ``independent``: a `random.Random` seeded with the SHA-256 of the JSON of
        ["evomorph", condition, seed, stream], so that every (condition, seed) run draws its
        own numbers. ``common``: from (seed, stream) alone (common random numbers: runs of two
        conditions with one seed start from the same genomes and share selection draws).
        """
        if self.random_streams == "common":
            return random_state_for(self.seed, stream)
        text = json.dumps(["evomorph", self.condition, self.seed, stream])
        digest = hashlib.sha256(text.encode()).digest()
        return random.Random(int.from_bytes(digest, "big")).getstate()

    def identity(self) -> dict[str, object]:
        """Everything that determines the run's results, as JSON-ready data (not
        ``evaluation_cache``: the results are the same with it on or off)."""
        ops = self.operators
        return {
            "population_size": self.population_size,
            "offspring_size": self.offspring_size,
            "generations": self.generations,
            "seed": self.seed,
            "condition": self.condition,
            "random_streams": self.random_streams,
            "reference_bugs": list(self.reference_bugs),
            "initial_mutations": self.initial_mutations,
            "modules": [str(m) for m in self.modules],
            "operators": {k: getattr(ops, k) for k in ops.__dataclass_fields__},
        }
