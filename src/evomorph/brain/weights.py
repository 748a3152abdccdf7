"""CPG weights of one robot, the reference's actuator order and which oscillators are coupled.

Oscillators are the body's actuators (hinges and linear actuators) in module order
(`evomorph.body.grid.Body.actuators`); oscillator i drives actuator i.

The reference (Revolve) numbers the actuators differently: in the order its robot SDF lists the
servomotors, depth first from the core with a module's children by slot back, front, right,
left (`sdf_order`). That order decides the direction of each coupling: for a coupled pair
whose actuator i comes before actuator j in it, dx_j/dt ∋ +w_ij·x_i and dx_i/dt ∋ −w_ij·x_j.
Two actuators are coupled when their grid cells are at Manhattan distance ≤ 2.

The brain CPPN sees each actuator at the reference's substrate coordinates (`substrate`).

JSON form (in ``best.json`` and ``final_population.json`` as the ``brain`` key)::

    {"own": [w_0, w_1, ...], "coupling": [[i, j, w_ij], ...]}

one coupling entry per coupled pair, i before j in `sdf_order`, in the order of `coupled_pairs`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from evomorph.body.grid import Body, Vec
from evomorph.errors import InputError

#: Actuators whose grid cells are at most this Manhattan distance apart are coupled.
COUPLING_DISTANCE = 2

#: A module's child slots in the order of the reference's slot indices (pyrevolve
#: ``Orientation``: BACK 0, FORWARD 1, RIGHT 2, LEFT 3), in which its SDF builder visits them.
SDF_SLOT_ORDER: tuple[str, ...] = ("back", "front", "right", "left")


def substrate(cell: Vec) -> Vec:
    """The reference's substrate coordinates of the grid cell (x, y, z): (y, x, −z).

    Revolve's ``update_substrate`` steps +x through a module's front slot and +y through its
    right slot, and a 90° roll sends the right slot to +z, where the same roll here sends it
    down: its frame is (forward, right, down), and the core faces +y here.
    """
    return (cell[1], cell[0], -cell[2])


def sdf_order(body: Body) -> tuple[int, ...]:
    """Indices into ``body.actuators`` in the order the reference's SDF lists its servomotors:
    depth first (pre-order) from the core, each module's children by `SDF_SLOT_ORDER`."""
    position = {m.index: k for k, m in enumerate(body.actuators)}
    out: list[int] = []
    stack = [0]
    while stack:
        module = body.modules[stack.pop()]
        if module.index in position:
            out.append(position[module.index])
        children = sorted(
            module.children, key=lambda c: SDF_SLOT_ORDER.index(str(body.modules[c].slot))
        )
        stack.extend(reversed(children))
    return tuple(out)


def coupled_pairs(body: Body) -> tuple[tuple[int, int], ...]:
    """Coupled oscillator pairs (i, j), indices into ``body.actuators``, i before j in
    `sdf_order`; listed as the reference lists its coupling weights (by the position of i in
    `sdf_order`, then of j)."""
    order = sdf_order(body)
    cells = [body.actuators[k].cell for k in order]
    return tuple(
        (order[p], order[q])
        for p in range(len(order))
        for q in range(p + 1, len(order))
        if sum(abs(a - b) for a, b in zip(cells[p], cells[q], strict=True)) <= COUPLING_DISTANCE
    )


def _list(value: Any, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise InputError(f"{where}: must be a list, got {type(value).__name__} {value!r}")
    return value


def _weight(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{where}: a weight must be a finite number, got {value!r}")
    return float(value)


def _index(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(f"{where}: an oscillator index must be an integer, got {value!r}")
    return value


@dataclass(frozen=True, kw_only=True)
class CpgWeights:
    """Own weights w_i (one per oscillator) and couplings (i, j, w_ij), i before j in the
    reference's actuator order (1/s)."""

    own: tuple[float, ...]
    coupling: tuple[tuple[int, int, float], ...] = ()

    def __post_init__(self) -> None:
        n = len(self.own)
        for i, j, _ in self.coupling:
            if not (0 <= i < n and 0 <= j < n and i != j):
                raise InputError(
                    f"brain coupling ({i}, {j}) must join two different oscillators "
                    f"0 ... {n - 1} (number of actuators {n})"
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
                f"{list(expected)} (first of each pair in the reference's actuator order)"
            )

    def to_dict(self) -> dict[str, Any]:
        return {"own": list(self.own), "coupling": [[i, j, w] for i, j, w in self.coupling]}

    @classmethod
    def from_dict(cls, data: Any) -> CpgWeights:
        """Weights from their JSON form, types exact: ``own`` a list of finite numbers,
        ``coupling`` a list of ``[i, j, w]`` with integer indices i, j and a finite number w,
        no other key; `InputError` naming the path (e.g. ``brain.coupling[2][0]``)."""
        if not isinstance(data, Mapping):
            raise InputError(
                "brain: must be an object {'own': [...], 'coupling': [[i, j, w], ...]}, got "
                f"{type(data).__name__}"
            )
        unknown = sorted(set(data) - {"own", "coupling"})
        if unknown:
            raise InputError(f"brain: unknown key(s) {unknown}; allowed: own, coupling")
        if "own" not in data:
            raise InputError("brain: missing 'own' (a list of weights)")
        own = _list(data["own"], "brain.own")
        coupling = _list(data.get("coupling", []), "brain.coupling")
        pairs = []
        for k, entry in enumerate(coupling):
            where = f"brain.coupling[{k}]"
            if not isinstance(entry, list) or len(entry) != 3:
                raise InputError(f"{where}: must be [i, j, w], got {entry!r}")
            i, j = (_index(v, f"{where}[{n}]") for n, v in enumerate(entry[:2]))
            pairs.append((i, j, _weight(entry[2], f"{where}[2]")))
        weights = tuple(_weight(w, f"brain.own[{k}]") for k, w in enumerate(own))
        return cls(own=weights, coupling=tuple(pairs))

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
