"""CPG weights of one robot and which oscillators are coupled (SPEC.md §4).

Oscillators are the body's actuators (hinges and linear actuators) in module order
(`evomorph.body.grid.Body.actuators`); oscillator i drives actuator i. Two oscillators
are coupled when their actuators' grid cells are at Manhattan distance ≤ 2.

JSON form (in ``best.json`` and ``final_population.json`` as the ``brain`` key)::

    {"own": [w_0, w_1, ...], "coupling": [[i, j, w_ij], ...]}   # i < j, one entry per coupled pair
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from evomorph.body.grid import Body
from evomorph.errors import InputError

#: Actuators whose grid cells are at most this Manhattan distance apart are coupled.
COUPLING_DISTANCE = 2


def coupled_pairs(body: Body) -> tuple[tuple[int, int], ...]:
    """Oscillator index pairs (i < j) that are coupled, in lexicographic order."""
    cells = [m.cell for m in body.actuators]
    return tuple(
        (i, j)
        for i in range(len(cells))
        for j in range(i + 1, len(cells))
        if sum(abs(a - b) for a, b in zip(cells[i], cells[j], strict=True)) <= COUPLING_DISTANCE
    )


@dataclass(frozen=True, kw_only=True)
class CpgWeights:
    """Own weights w_i (one per oscillator) and couplings (i, j, w_ij) with i < j (1/s)."""

    own: tuple[float, ...]
    coupling: tuple[tuple[int, int, float], ...] = ()

    def __post_init__(self) -> None:
        n = len(self.own)
        for i, j, _ in self.coupling:
            if not (0 <= i < j < n):
                raise InputError(
                    f"brain coupling ({i}, {j}) must satisfy 0 <= i < j < {n} (number of actuators)"
                )

    @property
    def size(self) -> int:
        return len(self.own)

    def check_matches(self, body: Body) -> None:
        """Raise `InputError` unless these weights fit ``body``'s actuators and coupled pairs."""
        n = len(body.actuators)
        if len(self.own) != n:
            raise InputError(
                f"brain has {len(self.own)} own weights but the body has {n} actuators"
            )
        expected = coupled_pairs(body)
        given = tuple((i, j) for i, j, _ in self.coupling)
        if given != expected:
            raise InputError(
                f"brain couples {list(given)} but the body's coupled actuator pairs are "
                f"{list(expected)}"
            )

    def to_dict(self) -> dict[str, Any]:
        return {"own": list(self.own), "coupling": [[i, j, w] for i, j, w in self.coupling]}

    @classmethod
    def from_dict(cls, data: Any) -> CpgWeights:
        if not isinstance(data, Mapping) or "own" not in data:
            raise InputError("brain must be an object {'own': [...], 'coupling': [[i, j, w], ...]}")
        try:
            own = tuple(float(w) for w in data["own"])
            coupling = tuple((int(i), int(j), float(w)) for i, j, w in data.get("coupling", []))
        except (TypeError, ValueError) as exc:
            raise InputError(f"brain: malformed weights: {exc}") from None
        return cls(own=own, coupling=coupling)

    @classmethod
    def random(cls, body: Body, rng: np.random.Generator) -> CpgWeights:
        """Weights drawn as the brain CPPN's mapping does: w = 2·c − 1 with c uniform in (−1, 1)."""
        n = len(body.actuators)
        pairs = coupled_pairs(body)
        c = rng.uniform(-1.0, 1.0, size=n + len(pairs))
        w = 2.0 * c - 1.0
        return cls(
            own=tuple(float(v) for v in w[:n]),
            coupling=tuple((i, j, float(v)) for (i, j), v in zip(pairs, w[n:], strict=True)),
        )
