"""MuJoCo's profiling timers are off while evomorph simulates, and come back afterwards; the
warning handler of `evomorph.sim.mjlog` and the timers' switch leave each other alone."""

from __future__ import annotations

import threading

import mujoco
import pytest

from evomorph.sim.mjlog import route_warnings
from evomorph.sim.timers import timers_off

STEP = mujoco.mjtTimer.mjTIMER_STEP
BALL = '<mujoco><worldbody><body><freejoint/><geom size="0.1"/></body></worldbody></mujoco>'


def _step_time_s(steps: int = 20, model: mujoco.MjModel | None = None) -> float:
    """Seconds MuJoCo's step timer records for ``steps`` steps of a falling ball."""
    model = mujoco.MjModel.from_xml_string(BALL) if model is None else model
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, steps)
    return float(data.timer[STEP].duration)


def test_steps_inside_the_block_are_not_timed_and_the_default_timer_comes_back() -> None:
    assert _step_time_s() > 0.0
    with timers_off() as off:
        assert off
        assert _step_time_s() == 0.0
    assert _step_time_s() > 0.0
    assert mujoco.get_mjcb_time() is None  # the bindings' default, not a Python timer


def test_nested_and_concurrent_blocks_keep_the_timers_off_until_the_last_one_leaves() -> None:
    with timers_off():
        with timers_off():
            assert _step_time_s() == 0.0
        assert _step_time_s() == 0.0  # the inner block's exit must not switch them back on
        inside = threading.Event()
        leave = threading.Event()

        def other() -> None:
            with timers_off():
                inside.set()
                leave.wait(5)

        thread = threading.Thread(target=other)
        thread.start()
        assert inside.wait(5)
    assert _step_time_s() == 0.0  # the other thread still holds them off
    leave.set()
    thread.join(5)
    assert _step_time_s() > 0.0


def test_callbacks_set_from_python_are_left_alone() -> None:
    calls: list[int] = []

    def control(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        calls.append(1)

    model = mujoco.MjModel.from_xml_string(BALL)  # (compiling calls the callback too)
    mujoco.set_mjcb_control(control)
    try:
        with timers_off() as off:
            assert not off
            assert _step_time_s(3, model) > 0.0
        assert mujoco.get_mjcb_control() is control
        assert len(calls) >= 3
    finally:
        mujoco.set_mjcb_control(None)


def test_an_exception_inside_the_block_still_restores_the_timer() -> None:
    with pytest.raises(RuntimeError), timers_off():
        raise RuntimeError("boom")
    assert _step_time_s() > 0.0


def test_the_warning_handler_and_timers_off_coexist(tmp_path, monkeypatch, caplog) -> None:
    """The handler is not an ``mjcb_*`` callback: timers_off still acts, its
    mj_resetCallbacks keeps the handler, and a warning inside the block is logged, with no
    MUJOCO_LOG.TXT in the current directory."""
    monkeypatch.chdir(tmp_path)
    assert route_warnings()
    handler = mujoco.get_mju_user_warning()
    model = mujoco.MjModel.from_xml_string(BALL)
    with timers_off() as off:
        assert off
        assert mujoco.get_mju_user_warning() is handler
        data = mujoco.MjData(model)
        data.qvel[0] = 1e300  # "Nan, Inf or huge value in QVEL"
        mujoco.mj_step(model, data)
        assert _step_time_s() == 0.0
    assert data.warning[mujoco.mjtWarning.mjWARN_BADQVEL].number == 1
    assert mujoco.get_mju_user_warning() is handler
    assert _step_time_s() > 0.0
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert any("huge value in QVEL" in r.getMessage() for r in caplog.records)


def test_a_warning_handler_set_by_someone_else_is_kept() -> None:
    route_warnings()
    ours = mujoco.get_mju_user_warning()
    seen: list[str] = []
    mujoco.set_mju_user_warning(seen.append)
    try:
        assert not route_warnings()
        assert mujoco.get_mju_user_warning() == seen.append
        with timers_off() as off:
            assert off  # a warning handler does not keep the timers on
    finally:
        mujoco.set_mju_user_warning(ours)
