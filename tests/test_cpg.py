"""The differential CPG: equations (as Revolve's DifferentialCPG.cpp), RK4, outputs, steering."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from evomorph.brain.cpg import (
    OUTPUT_SLOPE,
    X0,
    Y0,
    CpgNetwork,
    control_ticks,
    cpg_outputs,
    heading_error,
    steering_factor,
)
from evomorph.brain.weights import CpgWeights

WEIGHTS = CpgWeights(own=(0.7, -1.3, 0.4), coupling=((0, 1, 0.25), (1, 2, -0.6)))


def _derivative_by_hand(w: CpgWeights, x: np.ndarray, y: np.ndarray):
    n = w.size
    c = np.zeros((n, n))
    for i, j, wij in w.coupling:  # i before j in the reference's order: i pushes j with +w_ij
        c[j, i], c[i, j] = wij, -wij
    dx = [-w.own[i] * y[i] + sum(c[i, j] * x[j] for j in range(n)) for i in range(n)]
    dy = [w.own[i] * x[i] for i in range(n)]
    return np.array(dx), np.array(dy)


def test_derivative_matches_the_equations() -> None:
    net = CpgNetwork.from_weights(WEIGHTS)
    rng = np.random.default_rng(3)
    x, y = rng.normal(size=3), rng.normal(size=3)
    dx, dy = _derivative_by_hand(WEIGHTS, x, y)
    np.testing.assert_allclose(net.derivative(np.concatenate([x, y])), np.concatenate([dx, dy]))
    coupling = net.matrix[:3, :3]
    np.testing.assert_array_equal(coupling, -coupling.T)  # skew-symmetric


def test_coupling_direction_matches_the_reference_by_hand() -> None:
    """Two oscillators, own weights 0, coupling (0, 1, w = 0.5): Revolve sets
    matrix[x_0][x_1] = w, matrix[x_1][x_0] = −w and dx_i = Σ_j x_j·matrix[j][i], so
    dx_1/dt = +w·x_0 and dx_0/dt = −w·x_1. At z = (x_0, x_1, y_0, y_1) = (1, 2, 0, 0):
    dz/dt = (−0.5·2, +0.5·1, 0, 0) = (−1, 0.5, 0, 0)."""
    net = CpgNetwork.from_weights(CpgWeights(own=(0.0, 0.0), coupling=((0, 1, 0.5),)))
    np.testing.assert_array_equal(net.derivative(np.array([1.0, 2.0, 0.0, 0.0])), [-1, 0.5, 0, 0])
    # listed the other way round (actuator 1 first in the reference's order), the push flips
    net = CpgNetwork.from_weights(CpgWeights(own=(0.0, 0.0), coupling=((1, 0, 0.5),)))
    np.testing.assert_array_equal(net.derivative(np.array([1.0, 2.0, 0.0, 0.0])), [1, -0.5, 0, 0])


def test_propagator_is_one_classical_rk4_step() -> None:
    net = CpgNetwork.from_weights(WEIGHTS)
    z = np.random.default_rng(4).normal(size=6)
    h = 0.125
    f = net.derivative
    k1 = f(z)
    k2 = f(z + h / 2 * k1)
    k3 = f(z + h / 2 * k2)
    k4 = f(z + h * k3)
    rk4 = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(net.rk4_propagator(h) @ z, rk4, rtol=1e-13, atol=1e-14)


def test_trajectory_starts_at_the_reference_state_and_follows_the_exact_solution() -> None:
    net = CpgNetwork.from_weights(WEIGHTS)
    z = net.states(240, 0.125)
    np.testing.assert_array_equal(z[0], [X0] * 3 + [Y0] * 3)
    exact = expm(net.matrix * 30.0) @ z[0]
    assert np.max(np.abs(z[-1] - exact)) < 1e-3  # RK4 at 8 Hz over 30 s


def test_outputs_are_the_references_saturation_of_y_after_each_step() -> None:
    o = cpg_outputs(WEIGHTS, seconds=30.0, control_hz=8.0)
    assert o.shape == (240, 3)
    z = CpgNetwork.from_weights(WEIGHTS).states(240, 0.125)
    y = z[1:, 3:]
    # DifferentialCPG::output_function with abs_output_bound = output_signal_factor = 1
    np.testing.assert_allclose(o, 2.0 / (1.0 + 2.718 ** (-2.0 * y)) - 1.0, rtol=1e-12, atol=1e-15)
    assert np.all(np.abs(o) < 1)
    # by hand at y = −√2/2 (no weights: the state stays): 2/(1 + 2.718^√2) − 1 = −0.608813,
    # where tanh(y) = −0.608859
    first = cpg_outputs(CpgWeights(own=(0.0,)), seconds=0.125)[0, 0]
    assert first == pytest.approx(2.0 / (1.0 + 2.718 ** math.sqrt(2.0)) - 1.0, abs=1e-15)
    assert abs(first - math.tanh(Y0)) > 1e-5


def test_uncoupled_oscillator_keeps_its_amplitude_and_frequency() -> None:
    w = 2 * math.pi * 0.25  # 0.25 Hz
    o = cpg_outputs(CpgWeights(own=(w,)), seconds=30.0)
    y = np.arctanh(o[:, 0]) / OUTPUT_SLOPE
    assert np.max(np.abs(y)) == pytest.approx(1.0, abs=1e-3)  # |z0| = 1
    crossings = np.sum(np.diff(np.sign(y)) != 0)
    assert crossings == pytest.approx(2 * 0.25 * 30, abs=1)


def test_zero_weights_hold_the_initial_output() -> None:
    o = cpg_outputs(CpgWeights(own=(0.0, 0.0)), seconds=2.0)
    np.testing.assert_allclose(o, math.tanh(OUTPUT_SLOPE * Y0))


def test_control_ticks() -> None:
    assert control_ticks(30.0, 8.0) == 240
    assert control_ticks(0.1, 8.0) == 1


def test_steering_factor() -> None:
    assert steering_factor(0.0) == 1.0
    assert steering_factor(math.pi) == 0.0
    assert steering_factor(-math.pi / 2) == pytest.approx(0.5**7)
    assert steering_factor(math.pi / 6) == pytest.approx((5 / 6) ** 7)


def test_heading_error_sign() -> None:
    # facing +y, target at +x: to the right (clockwise), negative
    assert heading_error(0.0, 1.0, 1.0, 0.0) == pytest.approx(-math.pi / 2)
    assert heading_error(0.0, 1.0, -1.0, 1.0) == pytest.approx(math.pi / 4)
    # the reference target (5, 8.66) seen from the start, facing north: 30° to the right
    assert heading_error(0.0, 1.0, 5.0, 8.66) == pytest.approx(-math.pi / 6, abs=1e-3)
