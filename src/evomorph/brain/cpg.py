"""The differential CPG (Lan et al.) as the reference runs it, and its open-loop trajectory.

One oscillator per actuator i with state (x_i, y_i)::

    dx_i/dt = −w_i·y_i + Σ_j c_ij·x_j        dy_i/dt = w_i·x_i

with c skew-symmetric: for a coupled pair (i, j), i before j in the reference's actuator
order (`evomorph.brain.weights.coupled_pairs`), c_ji = +w_ij and c_ij = −w_ij, so that
oscillator i pushes j with +w_ij (Revolve's ``DifferentialCPG.cpp``: ``matrix[l1][l2] = w``,
``matrix[l2][l1] = −w`` for l1 < l2, and ``dx_i += x_j·matrix[j][i]``). Every oscillator
starts at x = +√2/2, y = −√2/2; its output is o_i = 2/(1 + 2.718^(−2·y_i)) − 1 =
tanh(ln(2.718)·y_i), the reference's saturation with its e ≈ 2.718.

The system is linear, dz/dt = M·z with z = (x, y), so one classical RK4 step of length h is
exactly z ← P·z with P = I + hM + (hM)²/2 + (hM)³/6 + (hM)⁴/24; the whole trajectory is a
sequence of matrix-vector products computed before the physics (the CPG reads no sensors).

Timing (as Revolve's controllers do it): at control tick k (time k·h) the CPG is first
advanced by one step and the new output is held until the next tick, so the output applied
during [k·h, (k+1)·h) is o(y((k+1)·h)).

Steering (Lan's frame of reference) only rescales outputs per tick; see `steering_factor`.
Units: seconds, 1/s for weights, radians for angles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from evomorph.brain.weights import CpgWeights

#: Initial oscillator state (x, y).
X0 = math.sqrt(2.0) / 2.0
Y0 = -math.sqrt(2.0) / 2.0

#: The output's slope: the reference computes 2/(1 + 2.718^(−2y)) − 1, i.e. tanh(y·ln 2.718).
OUTPUT_SLOPE = math.log(2.718)

#: Exponent of the steering factor s = ((π − |θ|)/π)^STEERING_EXPONENT.
STEERING_EXPONENT = 7


@dataclass(frozen=True, kw_only=True)
class CpgNetwork:
    """The linear CPG system dz/dt = M·z, z = (x_0..x_{n−1}, y_0..y_{n−1}); M in 1/s."""

    matrix: np.ndarray

    @property
    def size(self) -> int:
        """Number of oscillators."""
        return int(self.matrix.shape[0]) // 2

    @classmethod
    def from_weights(cls, weights: CpgWeights) -> CpgNetwork:
        """The system matrix of ``weights`` (own weights w_i; couplings (i, j, w_ij), i before j
        in the reference's actuator order)."""
        n = weights.size
        own = np.asarray(weights.own, dtype=float)
        m = np.zeros((2 * n, 2 * n))
        idx = np.arange(n)
        m[idx, n + idx] = -own  # dx_i/dt ∋ −w_i·y_i
        m[n + idx, idx] = own  # dy_i/dt = w_i·x_i
        for i, j, w in weights.coupling:
            m[j, i] += w  # dx_j/dt ∋ +w_ij·x_i
            m[i, j] -= w  # dx_i/dt ∋ −w_ij·x_j (skew-symmetric)
        return cls(matrix=m)

    def derivative(self, state: np.ndarray) -> np.ndarray:
        """dz/dt at ``state`` (shape (2n,))."""
        rate: np.ndarray = self.matrix @ state
        return rate

    def rk4_propagator(self, step_s: float) -> np.ndarray:
        """The matrix P with z(t + h) ≈ P·z(t) for one classical RK4 step of ``step_s``."""
        a = self.matrix * step_s
        eye = np.eye(a.shape[0])
        a2 = a @ a
        a3 = a2 @ a
        return eye + a + a2 / 2.0 + a3 / 6.0 + (a3 @ a) / 24.0

    def initial_state(self) -> np.ndarray:
        """z(0): x = +√2/2, y = −√2/2 for every oscillator."""
        n = self.size
        return np.concatenate([np.full(n, X0), np.full(n, Y0)])

    def states(self, ticks: int, step_s: float) -> np.ndarray:
        """States z(k·h) for k = 0 … ``ticks`` (shape (ticks + 1, 2n)), RK4 with step h."""
        if ticks < 0:
            raise ValueError(f"ticks must be >= 0, got {ticks}")
        out = np.empty((ticks + 1, 2 * self.size))
        out[0] = self.initial_state()
        rows = list(out)  # row views, made once
        dot = np.dot  # the same BLAS product as `matmul`, bit for bit, with less dispatch
        with np.errstate(over="ignore", invalid="ignore"):  # callers check for NaN/inf
            p_t = self.rk4_propagator(step_s).T
            for k in range(ticks):
                dot(rows[k], p_t, out=rows[k + 1])
        return out


def control_ticks(seconds: float, control_hz: float) -> int:
    """Number of control ticks in an episode of ``seconds`` at ``control_hz`` (the last tick
    starts before the end)."""
    return max(1, math.ceil(seconds * control_hz - 1e-9))


def cpg_outputs(weights: CpgWeights, *, seconds: float, control_hz: float = 8.0) -> np.ndarray:
    """Outputs o_i = tanh(`OUTPUT_SLOPE`·y_i) applied during each control tick, shape (ticks, n).

    Row k is held during [k/control_hz, (k+1)/control_hz): the state after k + 1 RK4 steps.
    """
    if not seconds > 0:
        raise ValueError(f"seconds must be > 0, got {seconds!r}")
    if not control_hz > 0:
        raise ValueError(f"control_hz must be > 0, got {control_hz!r}")
    network = CpgNetwork.from_weights(weights)
    ticks = control_ticks(seconds, control_hz)
    z = network.states(ticks, 1.0 / control_hz)
    return np.tanh(OUTPUT_SLOPE * z[1:, network.size :])


def steering_factor(theta_rad: float) -> float:
    """s = ((π − |θ|)/π)^7 ∈ [0, 1]: 1 when the target is straight ahead, 0 when behind."""
    a = (math.pi - min(abs(theta_rad), math.pi)) / math.pi
    return a**STEERING_EXPONENT


def heading_error(
    forward_x: float, forward_y: float, to_target_x: float, to_target_y: float
) -> float:
    """Signed angle (rad, in (−π, π]) from the heading (forward_x, forward_y) to the vector
    towards the target; positive = target to the left (counter-clockwise)."""
    cross = forward_x * to_target_y - forward_y * to_target_x
    dot = forward_x * to_target_x + forward_y * to_target_y
    return math.atan2(cross, dot)
