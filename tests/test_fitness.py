"""Directed-locomotion fitness (docs/method.md §6) on hand-made trajectories."""

from __future__ import annotations

import math

import numpy as np
import pytest

from evomorph.fitness import directed_locomotion, path_length_m, target_vector

T = target_vector()  # (cos 60°, sin 60°) = (0.5, 0.8660)
N = np.array([-T[1], T[0]])  # unit normal to the target line, to the left of it


def line(start, end, n: int = 151) -> np.ndarray:
    """n samples evenly spaced on the segment start → end."""
    return np.linspace(np.asarray(start, float), np.asarray(end, float), n)


def test_target_vector_is_sixty_degrees_from_east():
    assert np.allclose(T, [0.5, math.sqrt(3) / 2])


def test_straight_along_the_target():
    # 1 m along t: e1 = 1, e2 = 0, δ = 0, L = 1 -> F = (1/1)·(1/1 − 0) = 1
    assert directed_locomotion(line((0, 0), T)) == pytest.approx(1.0, abs=1e-12)
    # 2 m along t, from an offset start: e1 = 2, L = 2 -> F = 1·(2/1) = 2
    assert directed_locomotion(line((3, -1), (3, -1) + 2 * T)) == pytest.approx(2.0, abs=1e-12)


def test_perpendicular_and_backwards_give_zero():
    # perpendicular: e1 = 0 < 0.01 m -> 0
    assert directed_locomotion(line((0, 0), 1.5 * N)) == 0.0
    # backwards: e1 = −1 -> 0
    assert directed_locomotion(line((0, 0), -T)) == 0.0


def test_north_is_thirty_degrees_off_target():
    # d = (0, 1): e1 = sin 60° = 0.866025, e1·t − d = (0.433013, −0.25) -> e2 = 0.5,
    # δ = π/6 = 0.523599, L = 1:
    # F = 0.866025·(0.866025/1.523599 − 0.005) = 0.866025·(0.568408 − 0.005) = 0.487925
    assert directed_locomotion(line((0, 0), (0, 1))) == pytest.approx(0.487925, abs=1e-6)


def test_zig_zag_pays_for_its_path_length():
    # (0,0) -> 0.3·t + 0.4·n -> 0.6·t: d = 0.6·t, e1 = 0.6, e2 = 0, δ = 0,
    # L = 2·√(0.3² + 0.4²) = 1.0 -> F = (0.6/1.0)·(0.6/1 − 0) = 0.36
    xy = np.array([[0.0, 0.0], 0.3 * T + 0.4 * N, 0.6 * T])
    assert path_length_m(xy) == pytest.approx(1.0)
    assert directed_locomotion(xy) == pytest.approx(0.36, abs=1e-12)
    # the same end point reached straight: F = (0.6/0.6)·0.6 = 0.6
    assert directed_locomotion(line((0, 0), 0.6 * T)) == pytest.approx(0.6, abs=1e-12)


def test_standing_still_is_zero_without_nan():
    xy = np.zeros((151, 2))
    assert directed_locomotion(xy) == 0.0
    assert path_length_m(xy) == 0.0
    assert directed_locomotion(xy[:1]) == 0.0  # a single sample


def test_below_one_centimetre_is_zero():
    # e1 = 0.009 m < 0.01 m -> 0, whereas 0.011 m straight gives F = 0.011
    assert directed_locomotion(line((0, 0), 0.009 * T)) == 0.0
    assert directed_locomotion(line((0, 0), 0.011 * T)) == pytest.approx(0.011)


def test_cap_sets_glitches_to_zero():
    # 60 m straight along t: F = 60 > 50 -> 0; with the cap disabled F = 60
    xy = line((0, 0), 60 * T)
    assert directed_locomotion(xy) == 0.0
    assert directed_locomotion(xy, cap=None) == pytest.approx(60.0)
    assert directed_locomotion(xy, cap=100.0) == pytest.approx(60.0)


def test_target_angle_is_configurable():
    # target due north (β0 = π/2), 1 m north: F = 1
    assert directed_locomotion(line((0, 0), (0, 1)), target_angle_rad=math.pi / 2) == (
        pytest.approx(1.0)
    )


def test_path_length_sums_segments():
    # a 3-4-5 corner: 3 m east then 4 m north -> L = 7
    assert path_length_m([[0, 0], [3, 0], [3, 4]]) == pytest.approx(7.0)


@pytest.mark.parametrize(
    "bad", [np.zeros((3, 3)), np.zeros(4), np.zeros((0, 2)), [[0, 0], [np.nan, 1]]]
)
def test_bad_trajectories_raise(bad):
    with pytest.raises(ValueError):
        directed_locomotion(bad)
