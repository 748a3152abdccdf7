"""The evaluator: held outputs, a walking snake, determinism over threads, servo tracking,
linear actuators (stroke, force override), invalid robots (docs/method.md §3, §4, §5). The
reference's servo law on its own: tests/test_reference_physics.py."""

from __future__ import annotations

import math
import re

import mujoco
import numpy as np
import pytest
from named_bodies import OVERLAP_ACROSS_LINKS

from evomorph.body.grid import place
from evomorph.body.modules import DEFAULT_CATALOGUE, catalogue_for
from evomorph.body.tree import parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.errors import InputError
from evomorph.reference import NONE, ReferenceSwitches
from evomorph.robot import Robot
from evomorph.sim.evaluator import (
    Evaluator,
    SimulationSettings,
    evaluate_robot,
    make_schedule,
    prepare,
    run_episode,
)
from evomorph.sim.mjcf import build_model
from evomorph.sim.random_bodies import random_robot_parts
from evomorph.sim.terrain import plain_terrain, rough_terrain

PLAIN = plain_terrain()
#: evomorph's earlier model (every reference switch off): the position servo
EARLIER = {"catalogue": catalogue_for(()), "reference": NONE}


def _chain(n: int, kind: str = "hinge", orientation: int = 0) -> dict:
    node: dict | None = None
    for _ in range(n):
        new: dict = {"type": kind, "orientation": orientation}
        if node is not None:
            new["children"] = {"front": node}
        node = new
    return {"type": "core", "children": {"front": node}}


SNAKE = parse_body(_chain(8))
LEG = {"type": "brick", "orientation": 90, "children": {"right": {"type": "linear_actuator"}}}
#: four bricks rolled by 90° around the core, each with a linear actuator pointing down
LA_LEGGED = parse_body(
    {"type": "core", "children": {s: LEG for s in ("front", "right", "back", "left")}}
)


def _robot(tree, seed: int = 0) -> Robot:
    return Robot(tree, CpgWeights.random(place(tree), np.random.default_rng(seed)))


def _ticks_time(settings: SimulationSettings) -> np.ndarray:
    return (np.arange(round(settings.seconds * settings.control_hz)) + 1) / settings.control_hz


def test_settings_validation() -> None:
    for bad in (
        {"seconds": -1.0},
        {"timestep_s": 0.0},
        {"seconds": math.nan},
        {"cone": "round"},
        {"timestep_s": 0.5},
        {"sample_hz": 1000.0},
    ):
        with pytest.raises(InputError):
            SimulationSettings(**bad)
    s = SimulationSettings()
    assert s.samples == 151 and s.total_steps == 6000
    sched = make_schedule(s)
    assert sum(sched.nstep) == 6000
    assert sum(t >= 0 for t in sched.tick) == 240 and sum(k >= 0 for k in sched.sample) == 151


def test_outputs_held_at_zero_stay_put_with_zero_fitness() -> None:
    settings = SimulationSettings()
    tree = parse_body(
        _chain(3)
        | {
            "children": {
                "front": _chain(3)["children"]["front"],
                "right": LEG,
                "left": {"type": "hinge"},
            }
        }
    )
    prepared = prepare(_robot(tree), PLAIN, settings)
    n = prepared.base.shape[1]
    zero = np.tile(prepared.info.ctrl_offset, (240, 1))  # o = 0: hinges at 0, LA mid-stroke
    assert n == 5
    result = run_episode(prepared, settings, controls=zero)
    settled = result.trajectory_xy[10]  # t = 2 s
    drift = np.hypot(*(result.trajectory_xy[-1] - settled))
    assert result.valid and drift < 0.01
    assert result.fitness == 0.0


def test_travelling_wave_snake_moves() -> None:
    settings = SimulationSettings()
    prepared = prepare(_robot(SNAKE), PLAIN, settings)
    t = _ticks_time(settings)[:, None]
    wave = 0.7 * np.sin(2 * np.pi * 1.0 * t - 0.8 * np.arange(8)[None, :])
    result = run_episode(prepared, settings, controls=wave)
    assert result.valid
    assert np.hypot(*np.subtract(result.end_xy, result.start_xy)) > 0.3  # measured ≈ 1.5 m


def test_results_identical_on_one_and_two_threads() -> None:
    rng = np.random.default_rng(11)
    robots = [Robot(*random_robot_parts(rng, modules=8)) for _ in range(4)]
    robots.insert(2, _robot(SNAKE))
    settings = SimulationSettings(seconds=5.0)
    with Evaluator(PLAIN, settings, threads=1) as one, Evaluator(PLAIN, settings, threads=2) as two:
        a, b = one.evaluate(robots), two.evaluate(robots)
    for x, y in zip(a, b, strict=True):
        assert x.valid and y.valid
        np.testing.assert_array_equal(x.trajectory_xy, y.trajectory_xy)
        assert x.fitness == y.fitness
    assert a[0].trajectory_xy.shape == (26, 2)


def test_hinge_in_the_air_tracks_a_1hz_target() -> None:
    """evomorph's earlier position servo with a brick, core fixed 0.5 m up, 8 Hz-held 0.5 rad
    sine at 1 Hz: RMS error vs the held target ≈ 0.118 rad (bound 0.14), vs the continuous
    sine ≈ 0.218 (bound 0.25)."""
    tree = parse_body(
        {
            "type": "core",
            "children": {"front": {"type": "hinge", "children": {"front": {"type": "brick"}}}},
        }
    )
    _, info = build_model(place(tree), PLAIN, EARLIER["catalogue"], reference=NONE)
    xml = info.xml.replace('<freejoint name="root"/>', "")
    xml = re.sub(r'<body name="core" pos="[^"]*"', '<body name="core" pos="0 0 0.5"', xml)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    held, cont, peak = [], [], 0.0
    for k in range(80):  # 10 s
        data.ctrl[0] = 0.5 * math.sin(2 * math.pi * k / 8)
        for _ in range(25):
            mujoco.mj_step(model, data)
            if data.time > 2.0:
                held.append(data.qpos[0] - data.ctrl[0])
                cont.append(data.qpos[0] - 0.5 * math.sin(2 * math.pi * data.time))
                peak = max(peak, abs(data.qpos[0]))
    assert math.sqrt(np.mean(np.square(held))) < 0.14
    assert math.sqrt(np.mean(np.square(cont))) < 0.25
    assert 0.45 < peak < 0.55


def _la_gait(prepared, settings) -> np.ndarray:
    """Front, right and back legs in phase, the left leg opposite, 2 Hz, amplitude tanh(1)."""
    t = _ticks_time(settings)[:, None]
    phases = np.array([0.0, 0.0, 0.0, 1.0]) * np.pi
    o = math.tanh(1.0) * np.sin(2 * np.pi * 2.0 * t - phases[None, :])
    return prepared.info.ctrl_offset + prepared.info.ctrl_gain * o


@pytest.mark.parametrize("force", [DEFAULT_CATALOGUE.linear_actuator.max_force_n, 2.0])
def test_linear_actuator_stroke_and_force_override(force: float) -> None:
    """Slides stay within the stroke up to MuJoCo's soft end stops (measured with the velocity
    servo: 6.4 mm below the stop with 2 N landing impacts; bound 1 cm). The 2 N override moves
    the robot (measured 0.13 m; 0.46 m with evomorph's earlier position servo, which follows a
    2 Hz target more closely than a velocity loop closed at 8 Hz), the reference force cannot."""
    catalogue = DEFAULT_CATALOGUE.with_linear_actuator(max_force_n=force)
    settings = SimulationSettings(catalogue=catalogue, steering=False)
    prepared = prepare(_robot(LA_LEGGED), PLAIN, settings)
    model = prepared.model
    np.testing.assert_allclose(model.tendon_frictionloss, [force] * 4)  # the effort limit
    slides: list[np.ndarray] = []
    result = run_episode(
        prepared,
        settings,
        controls=_la_gait(prepared, settings),
        schedule=make_schedule(settings, frame_hz=50.0),
        on_frame=lambda m, d, t: slides.append(d.qpos[prepared.info.servo_qpos_adr].copy()),
    )
    q = np.array(slides)
    stroke = catalogue.linear_actuator.stroke_m
    assert result.valid
    assert q.min() > -0.01 and q.max() < stroke + 0.01
    moved = np.hypot(*np.subtract(result.end_xy, result.start_xy))
    if force == 2.0:
        assert q.max() - q.min() > 0.7 * stroke and moved > 0.06
    else:
        assert moved < 0.01  # the reference 0.177 N cannot lift the robot


def test_la_target_in_metres_reproduces_the_reference_bug() -> None:
    """One LA leg and one hinge; outputs o by hand. Corrected: LA target (o + 1)/2 · 0.035 m;
    the reference's position motor: o m (then the stroke's stops), hinge o rad either way."""
    tree = parse_body(
        {
            "type": "core",
            "children": {"back": {"type": "hinge"}, "front": {"type": "linear_actuator"}},
        }
    )
    o = np.array([[0.5, 0.5], [-0.2, 0.02]])  # (hinge, LA) per tick
    for metres, la_target in ((False, [0.02625, 0.01785]), (True, [0.5, 0.02])):
        bugs = frozenset({"la_target_metres"} if metres else ())
        settings = SimulationSettings(
            seconds=0.25, steering=False, reference=ReferenceSwitches(bugs=bugs)
        )
        prepared = prepare(_robot(tree), PLAIN, settings)
        assert prepared.info.actuator_kinds == ("hinge", "linear_actuator")
        ctrl = prepared.info.ctrl_offset + prepared.info.ctrl_gain * o
        np.testing.assert_allclose(ctrl[:, 0], [0.5, -0.2], rtol=0, atol=1e-15)
        np.testing.assert_allclose(ctrl[:, 1], la_target, rtol=0, atol=1e-15)
        # the earlier position servo: MuJoCo clamps the LA's control to its stroke
        earlier = SimulationSettings(seconds=0.25, **EARLIER)
        model = prepare(_robot(tree), PLAIN, earlier).model
        np.testing.assert_allclose(model.actuator_ctrlrange[1], [0.0, 0.035])


def test_invalid_robots_do_not_stop_the_batch() -> None:
    overlapping = parse_body(OVERLAP_ACROSS_LINKS)  # two links that no joint joins overlap
    huge = Robot(
        SNAKE,
        CpgWeights(
            own=(1e6,) * 8,
            coupling=CpgWeights.random(place(SNAKE), np.random.default_rng(0)).coupling,
        ),
    )
    robots = [_robot(SNAKE), _robot(overlapping), huge, _robot(SNAKE, 1)]
    settings = SimulationSettings(seconds=3.0)
    with Evaluator(PLAIN, settings, threads=2) as ev:
        results = ev.evaluate(robots)
    assert [r.valid for r in results] == [True, False, False, True]
    assert "overlap" in results[1].reason and results[1].fitness == -math.inf
    assert "NaN" in results[2].reason and results[2].fitness == -math.inf


def test_physics_blow_up_is_invalid(tmp_path, monkeypatch, caplog) -> None:
    """MuJoCo resets silently after BADQACC: the warning, not only NaN, marks it invalid, and
    MuJoCo's message goes to the reason and the log, not to ./MUJOCO_LOG.TXT."""
    monkeypatch.chdir(tmp_path)
    settings = SimulationSettings(seconds=3.0, **EARLIER)
    prepared = prepare(_robot(SNAKE), PLAIN, settings)
    prepared.model.actuator_gainprm[:, 0] = 1e12  # absurd servo gain, unlimited force
    prepared.model.actuator_biasprm[:, 1] = -1e12
    prepared.model.actuator_forcelimited[:] = 0
    prepared.model.dof_damping[:] = 0
    prepared.model.dof_armature[:] = 0
    t = _ticks_time(settings)[:, None]
    result = run_episode(
        prepared, settings, controls=0.7 * np.sign(np.sin(2 * np.pi * t)) * np.ones(8)
    )
    assert not result.valid and result.fitness == -math.inf
    assert "blew up (MuJoCo warning BADQ" in result.reason
    assert "Nan, Inf or huge value in QACC" in result.reason
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    logged = [r for r in caplog.records if r.name == "evomorph.mujoco"]
    assert logged and "Nan, Inf or huge value in QACC" in logged[0].getMessage()


def test_rough_terrain_evaluation_runs() -> None:
    terrain = rough_terrain(size_m=4.0, seed=3)
    result = evaluate_robot(_robot(SNAKE), terrain, SimulationSettings(seconds=3.0))
    assert result.valid and result.trajectory_xy.shape == (16, 2)
    assert result.start_xy == pytest.approx((0.0, 0.0), abs=1e-12)


def test_brain_that_does_not_fit_is_an_input_error() -> None:
    with pytest.raises(InputError):
        evaluate_robot(Robot(SNAKE, CpgWeights(own=(1.0,))), PLAIN, SimulationSettings(seconds=1.0))


def test_in_process_batches_hold_blas_to_one_thread(monkeypatch) -> None:
    """Idle BLAS threads spin on the cores other workers need: every in-process batch runs with
    one BLAS thread, and the caller's setting comes back afterwards."""
    from threadpoolctl import threadpool_info

    import evomorph.sim.evaluator as evaluator_module

    def blas_threads() -> list[int]:
        return [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]

    seen: list[list[int]] = []
    real = evaluator_module.evaluate_robot

    def spy(robot, terrain, settings):
        seen.append(blas_threads())
        return real(robot, terrain, settings)

    monkeypatch.setattr(evaluator_module, "evaluate_robot", spy)
    before = blas_threads()
    settings = SimulationSettings(seconds=0.5)
    with Evaluator(PLAIN, settings, threads=1) as one:
        for _ in range(2):  # the second batch reuses the inspected libraries
            assert all(r.valid for r in one.evaluate([_robot(SNAKE), _robot(SNAKE, seed=1)]))
    assert len(seen) == 4 and all(threads and set(threads) == {1} for threads in seen)
    assert blas_threads() == before


def test_in_process_evaluation_runs_without_mujoco_timers(monkeypatch) -> None:
    """The profiling timers cost ~11 % of a step and nothing reads them: off while a batch is
    evaluated in this process, on again afterwards; results are the same either way."""
    import evomorph.sim.evaluator as evaluator_module

    timed: list[float] = []
    real = evaluator_module.run_episode

    def spy(prepared, settings, **kw):
        data = mujoco.MjData(prepared.model)
        result = real(prepared, settings, data=data, **kw)
        timed.append(float(data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration))
        return result

    settings = SimulationSettings(seconds=0.5)
    robot = _robot(SNAKE)
    untimed = evaluate_robot(robot, PLAIN, settings)  # outside an evaluator: timers on
    monkeypatch.setattr(evaluator_module, "run_episode", spy)
    with Evaluator(PLAIN, settings, threads=1) as one:
        (result,) = one.evaluate([robot])
    assert timed == [0.0]
    assert result.trajectory_xy.tobytes() == untimed.trajectory_xy.tobytes()
    evaluate_robot(robot, PLAIN, settings)
    assert timed[-1] > 0.0
