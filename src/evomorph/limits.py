"""The bounds of every number a user gives evomorph (config key, command-line flag, file), and
the memory a simulation or a terrain will need, checked before any work starts.

One table, `BOUNDS`, keyed by the config key: the config schema states the same numbers
(tests/test_strict_input.py checks that they agree), the command-line flags are checked
against these entries (`check`), and the objects built from them (simulation settings,
the linear actuator, evolution settings) check them again, so a value is held to the same
bounds wherever it enters. A terrain's parameters carry their bounds (built from the limits
here) in `evomorph.sim.terrain.TerrainSpec`. Why each bound is where it is: config/README.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from evomorph.errors import InputError

GIB = 1024**3

#: The shortest physics step (s). A 30 s episode is then 300 000 MuJoCo steps, 2–5 s of one
#: core for a 10-module robot (7–16 µs a step, measured); at 1e-5 s a run of the paper's size
#: (15 100 evaluations) would take days.
MIN_TIMESTEP_S = 1e-4
#: The longest physics step (s): contacts of 4 cm modules are not resolved beyond it.
MAX_TIMESTEP_S = 0.05
#: The longest episode (s): 20 times the paper's 30 s.
MAX_SECONDS = 600.0
#: The fastest control or sampling rate (Hz): one event per step of the shortest time step
#: (the rates are further held to 1 / timestep_s of the run).
MAX_RATE_HZ = 1.0 / MIN_TIMESTEP_S
#: Largest population and offspring count: the run state holds 10–25 kB per individual, so
#: a state file stays below about 250 MB (the paper: 100 and 50).
MAX_POPULATION = 5000
#: Most generations: the journals hold about 10 kB per evaluation, so a run of 10 000
#: generations of 50 offspring writes about 5 GB (the paper: 300).
MAX_GENERATIONS = 10_000
#: Most mutations of an initial genome (the paper: 10; 1000 make genomes 2.5 times larger).
MAX_INITIAL_MUTATIONS = 1000
#: Largest side of a procedural terrain (m): 8 times the reference mesh's 7.75 m.
MAX_TERRAIN_SIZE_M = 64.0
#: Finest terrain grid step (m), a quarter of a module's width: the hills are defined on
#: the 0.125 m lattice, and finer grids only interpolate it.
MIN_SPACING_M = 0.01
#: Coarsest procedural grid step (m): the hills' lattice.
MAX_SPACING_M = 0.125
#: Largest roughness: 10 times the reference's hills (heights up to about ±1.6 m).
MAX_ROUGHNESS = 10.0
#: Largest |height| (m) of a terrain file's grid, far inside the world (100 m) in which a
#: robot counts as not exploded.
MAX_TERRAIN_HEIGHT_M = 10.0
#: A terrain file's grid origin lies within this distance (m) of the world origin along x and y:
#: the robots start at the world origin, and a grid farther than its largest size cannot reach them.
MAX_TERRAIN_ORIGIN_M = MAX_TERRAIN_SIZE_M
#: Most vertices of a terrain grid (1025 × 1025).
MAX_GRID_VERTICES = 1025 * 1025
#: What a simulation episode, or a terrain, may need in memory (bytes) before it starts.
MEMORY_LIMIT_BYTES = 1 * GIB


@dataclass(frozen=True, kw_only=True)
class Bound:
    """The allowed values of one number: integer or any number, between ``low`` and ``high``
    (``None``: unbounded on that side), ``open_low``/``open_high``: the end itself excluded."""

    key: str = ""
    integer: bool = False
    low: float | None = None
    high: float | None = None
    open_low: bool = False
    open_high: bool = False
    unit: str = ""

    def describe(self) -> str:
        """The allowed values in words, e.g. ``a number > 0 and <= 600 (s)``."""
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.open_low else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"{'<' if self.open_high else '<='} {self.high:g}")
        what = "an integer" if self.integer else "a finite number"
        text = f"{what} {' and '.join(parts)}" if parts else what
        return f"{text} ({self.unit})" if self.unit else text

    def allows(self, value: Any) -> bool:
        if isinstance(value, bool) or not isinstance(value, int | float):
            return False
        if self.integer and not isinstance(value, int):
            return False
        if not math.isfinite(value):
            return False
        if self.low is not None and (value <= self.low if self.open_low else value < self.low):
            return False
        return self.high is None or (value < self.high if self.open_high else value <= self.high)

    def check(self, value: Any, where: str) -> Any:
        """``value`` if allowed, else `InputError` "WHERE: VALUE is not allowed; allowed: ..."."""
        if not self.allows(value):
            raise InputError(f"{where}: {value!r} is not allowed; allowed: {self.describe()}")
        return value


def _bounds(*bounds: Bound) -> dict[str, Bound]:
    return {b.key: b for b in bounds}


#: Every bounded value, by its config key (``*``: any name).
BOUNDS: dict[str, Bound] = _bounds(
    Bound(key="simulation.seconds", low=0, open_low=True, high=MAX_SECONDS, unit="s"),
    Bound(key="simulation.timestep_s", low=MIN_TIMESTEP_S, high=MAX_TIMESTEP_S, unit="s"),
    Bound(key="simulation.control_hz", low=0, open_low=True, high=MAX_RATE_HZ, unit="Hz"),
    Bound(key="simulation.sample_hz", low=0, open_low=True, high=MAX_RATE_HZ, unit="Hz"),
    Bound(key="simulation.target_angle_deg", low=-360, high=360, unit="degrees"),
    Bound(key="simulation.fitness_cap", low=0, open_low=True),
    Bound(key="simulation.validity.max_penetration_m", low=0, open_low=True, high=1.0, unit="m"),
    Bound(key="evolution.population_size", integer=True, low=2, high=MAX_POPULATION),
    Bound(key="evolution.offspring_size", integer=True, low=1, high=MAX_POPULATION),
    Bound(key="evolution.generations", integer=True, low=0, high=MAX_GENERATIONS),
    Bound(key="evolution.initial_mutations", integer=True, low=0, high=MAX_INITIAL_MUTATIONS),
    Bound(key="seeds[*]", integer=True, low=0),
    Bound(key="threads", integer=True, low=1),
    Bound(key="conditions.*.linear_actuator.length_m", low=0.01, high=1.0, unit="m"),
    Bound(key="conditions.*.linear_actuator.stroke_m", low=0, open_low=True, high=1.0, unit="m"),
    Bound(key="conditions.*.linear_actuator.mass_kg", low=0.001, high=10.0, unit="kg"),
    Bound(key="conditions.*.linear_actuator.force_n", low=0, open_low=True, high=1000.0, unit="N"),
    Bound(key="analysis.alpha", low=0, open_low=True, high=1, open_high=True),
    Bound(key="analysis.best_per_condition", integer=True, low=1),
)


def check(key: str, value: Any, where: str | None = None) -> Any:
    """``value`` if `BOUNDS` ``[key]`` allows it; `InputError` naming ``where`` (default: the
    config key) otherwise."""
    return BOUNDS[key].check(value, where or f"config key {key}")


def gib(n_bytes: float) -> str:
    """A byte count in GiB, for messages."""
    return f"{n_bytes / GIB:.2g} GiB"


def check_memory(n_bytes: float, what: str, fix: str) -> None:
    """`InputError` when ``what`` would need more than `MEMORY_LIMIT_BYTES`."""
    if n_bytes > MEMORY_LIMIT_BYTES:
        raise InputError(
            f"{what} would need about {gib(n_bytes)} of memory, more than the limit of "
            f"{gib(MEMORY_LIMIT_BYTES)}; {fix}"
        )


def episode_memory_bytes(*, ticks: int, samples: int, actuators: int, frames: int = 0) -> int:
    """Memory (bytes) one simulation episode needs: its event schedule, the CPG's controls per
    tick and the core's trajectory. Measured with tracemalloc: about 480 + 24·actuators bytes
    per control tick and 190 per sample; rounded up here."""
    return (512 + 32 * actuators) * ticks + 256 * (samples + frames) + 2**20


def terrain_memory_bytes(*, vertices: int, padded_vertices: int) -> int:
    """Memory (bytes) a terrain grid needs while it is generated, described and drawn (about
    700 bytes a vertex, measured; rounded up), plus its simulator height field (the grid
    padded with flat ground: float64 copies and MuJoCo's float32)."""
    return 1024 * vertices + 64 * padded_vertices
