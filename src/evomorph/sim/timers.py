"""MuJoCo's profiling timers, switched off while robots are simulated.

MuJoCo times the phases of every step through its global ``mjcb_time`` callback, and the
Python bindings install a default one (a clock read) when ``mujoco`` is imported. About 30
clock reads a step cost 11 % of a plain-terrain step of the benchmark robots (measured with
``bench/evaluator.py``'s models, raw stepping with and without). Nothing in evomorph reads
``MjData.timer``, and the timers only measure, so simulating without them gives bit-identical
results, faster.

`timers_off` clears the callbacks with MuJoCo's own ``mj_resetCallbacks`` (which leaves every
``mjcb_*`` NULL, MuJoCo's C default) and puts the bindings' default timer back afterwards. If
any ``mjcb_*`` callback has been set from Python, it changes nothing: someone wants them.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

import mujoco

_GETTERS = tuple(getattr(mujoco, n) for n in sorted(dir(mujoco)) if n.startswith("get_mjcb_"))
_lock = threading.Lock()
# The callbacks are global to the process, so is the count of who has them off.
_holders = 0


def python_callbacks_set() -> bool:
    """Whether any MuJoCo callback (``mjcb_*``) has been set from Python."""
    return any(get() is not None for get in _GETTERS)


@contextmanager
def timers_off() -> Iterator[bool]:
    """Simulate without MuJoCo's profiling timers inside the block (nestable, thread-safe).
    Yields whether they are off (False when a Python callback is set; then nothing changes)."""
    global _holders
    with _lock:
        if _holders == 0 and python_callbacks_set():
            off = False
        else:
            if _holders == 0:
                mujoco.mj_resetCallbacks()
            _holders += 1
            off = True
    try:
        yield off
    finally:
        if off:
            with _lock:
                _holders -= 1
                if _holders == 0:
                    mujoco.set_mjcb_time(None)  # the bindings' default timer again
