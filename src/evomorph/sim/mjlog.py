"""MuJoCo's warnings, routed to Python's logging instead of ``MUJOCO_LOG.TXT``.

MuJoCo reports the first warning of each kind of an ``MjData`` (e.g. "Nan, Inf or huge value
in QACC", after which it resets the state) through ``mju_warning``. Its default handler
appends the message to ``MUJOCO_LOG.TXT`` in the current directory and prints it, so a
simulation would leave that file in the user's folder. `route_warnings` installs a Python
handler (``mujoco.set_mju_user_warning``) that logs each message on the ``evomorph.mujoco``
logger instead: the log of the run (``evomorph evolve`` logs to stderr, the Snakemake rule's
log file). The evaluator takes the robot's invalid reason from the ``MjData``'s own warning
counters, so the reason does not depend on the handler.

A handler that someone else set from Python is left alone. This handler is not one of the
``mjcb_*`` callbacks, so `evomorph.sim.timers.timers_off` still switches the timers off (and
its ``mj_resetCallbacks`` leaves the handler in place). The handler never raises: MuJoCo calls
it from C, and an exception there would abort the process.
"""

from __future__ import annotations

import contextlib
import logging

import mujoco

log = logging.getLogger("evomorph.mujoco")


def _log_warning(message: str) -> None:
    with contextlib.suppress(BaseException):  # must not propagate into MuJoCo's C code
        log.warning("MuJoCo warning: %s", message)


def route_warnings() -> bool:
    """Send MuJoCo's warnings to the ``evomorph.mujoco`` logger from now on (idempotent;
    well under a microsecond). False if another Python handler is set (it is kept)."""
    current = mujoco.get_mju_user_warning()
    if current is None:
        mujoco.set_mju_user_warning(_log_warning)
        return True
    return current is _log_warning
