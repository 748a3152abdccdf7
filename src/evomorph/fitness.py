"""Directed-locomotion fitness (docs/method.md §6; the reference's ``follow_line``, Lan et al.
2018).

The robot should move along the target direction t = (cos β0, sin β0), β0 measured
anticlockwise from +x (east); the default β0 = π/3 is 30° east of the robot's initial
heading (north, +y). With d = p_end − p_start (XY of the core, metres):

* e1 = d·t, the distance travelled along the target direction (m);
* e2 = |e1·t − d|, the distance from the target line at the end (m);
* δ = arccos(t·d/|d|) ∈ [0, π], the angle between d and t (rad);
* L = the XY path length, summed over consecutive samples (m);

F = (e1 / (L + ε)) · (e1 / (δ + 1) − 0.01·e2), with ε = 2.22e-16; F = 0 when e1 < 0.01 m;
F above ``cap`` (a physics glitch) becomes 0.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: The reference's target direction, anticlockwise from +x (rad).
TARGET_ANGLE_RAD = math.pi / 3
#: Below this progress along the target (m) the fitness is 0.
MIN_PROGRESS_M = 0.01
#: The reference's epsilon in the denominator L + ε.
EPSILON = 2.22e-16
#: Weight of the final distance from the target line, e2 (dimensionless).
LINE_PENALTY = 0.01
#: Fitness above this is taken as a physics glitch and set to 0.
DEFAULT_CAP = 50.0


def _as_xy(xy: ArrayLike) -> NDArray[np.float64]:
    arr = np.asarray(xy, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f"xy must be an (n, 2) array of XY positions with n >= 1, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("xy contains NaN or infinite positions; mark the individual invalid")
    return arr


def target_vector(target_angle_rad: float = TARGET_ANGLE_RAD) -> NDArray[np.float64]:
    """The unit target direction t = (cos β0, sin β0)."""
    return np.array([math.cos(target_angle_rad), math.sin(target_angle_rad)])


def path_length_m(xy: ArrayLike) -> float:
    """Sum of the XY distances between consecutive samples (m); 0 for a single sample.

    ``xy``: (n, 2) positions in metres.
    """
    arr = _as_xy(xy)
    return float(np.sum(np.hypot(*np.diff(arr, axis=0).T))) if len(arr) > 1 else 0.0


def directed_locomotion(
    xy: ArrayLike,
    *,
    target_angle_rad: float = TARGET_ANGLE_RAD,
    cap: float | None = DEFAULT_CAP,
) -> float:
    """The directed-locomotion fitness of a core trajectory (dimensionless, ≈ metres).

    ``xy``: (n, 2) XY positions of the core in metres, sampled at 5 Hz from t = 0
    (the first row is the start). ``target_angle_rad``: β0, anticlockwise from +x.
    ``cap``: fitness above this becomes 0 (``None`` disables the cap).
    Raises `ValueError` for a wrongly shaped or non-finite trajectory.
    """
    arr = _as_xy(xy)
    t = target_vector(target_angle_rad)
    d = arr[-1] - arr[0]
    e1 = float(d @ t)
    if e1 < MIN_PROGRESS_M:  # also covers |d| = 0: no division by zero below
        return 0.0
    e2 = float(np.hypot(*(e1 * t - d)))
    norm_d = float(np.hypot(*d))
    delta = math.acos(min(1.0, max(-1.0, e1 / norm_d)))
    length = path_length_m(arr)
    fitness = (e1 / (length + EPSILON)) * (e1 / (delta + 1.0) - LINE_PENALTY * e2)
    if cap is not None and fitness > cap:
        return 0.0
    return fitness
