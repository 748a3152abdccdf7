"""Choosing a headless OpenGL backend for MuJoCo's renderer (EGL, OSMesa, or GLFW).

MuJoCo picks its GL backend once, when ``mujoco`` is imported, from ``MUJOCO_GL``; and a
backend whose libraries are missing can fail half-way through an import (PyOpenGL fixes its
platform on first import). So each candidate is probed in a fresh subprocess, and the
renderer then creates the chosen backend's context directly (`gl_context`), whatever
``mujoco`` picked at import time. ``MUJOCO_GL`` is honoured when set; otherwise EGL is tried,
then OSMesa.
"""

from __future__ import annotations

import functools
import importlib
import os
import subprocess
import sys
from typing import Any

from evomorph.errors import InputError

#: Backends tried, in order, when ``MUJOCO_GL`` is not set.
CANDIDATES: tuple[str, ...] = ("egl", "osmesa")
#: Backends this module knows how to create a context for.
KNOWN: tuple[str, ...] = ("egl", "osmesa", "glfw")
#: What to install when no backend works (Debian/Ubuntu package names).
INSTALL_HINT = (
    "install a headless GL backend: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri "
    "(EGL) or libosmesa6 (OSMesa), or set MUJOCO_GL"
)
PROBE_TIMEOUT_S = 60.0

_PROBE = """
import importlib, sys
import mujoco
ctx = importlib.import_module("mujoco." + sys.argv[1]).GLContext(16, 16)
ctx.make_current()
m = mujoco.MjModel.from_xml_string(
    '<mujoco><worldbody><light pos="0 0 1"/><geom type="sphere" size="0.1" pos="0 0 -1"'
    ' rgba="1 0 0 1"/></worldbody></mujoco>'
)
d = mujoco.MjData(m)
mujoco.mj_forward(m, d)
con = mujoco.MjrContext(m, mujoco.mjtFontScale.mjFONTSCALE_100)
mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, con)
scn = mujoco.MjvScene(m, maxgeom=10)
cam = mujoco.MjvCamera()
cam.lookat[:] = (0, 0, -1)
cam.distance = 1.0
mujoco.mjv_updateScene(m, d, mujoco.MjvOption(), None, cam, mujoco.mjtCatBit.mjCAT_ALL, scn)
vp = mujoco.MjrRect(0, 0, 16, 16)
mujoco.mjr_render(vp, scn, con)
import numpy as np
rgb = np.zeros((16, 16, 3), np.uint8)
mujoco.mjr_readPixels(rgb, None, vp, con)
assert rgb.any(), "blank image"
con.free()
ctx.free()
print("ok", flush=True)
import os
os._exit(0)  # skip interpreter teardown, where some PyOpenGL builds fail to free contexts
"""


def _env_for(name: str) -> dict[str, str]:
    env = dict(os.environ)
    env["MUJOCO_GL"] = name
    if name in ("egl", "osmesa"):
        env["PYOPENGL_PLATFORM"] = name
    return env


def probe(name: str) -> str | None:
    """Render one tiny image with backend ``name`` in a subprocess: None if it works, else
    the last line of the error."""
    try:
        done = subprocess.run(
            [sys.executable, "-c", _PROBE, name],
            env=_env_for(name),
            capture_output=True,
            text=True,
            timeout=PROBE_TIMEOUT_S,
        )
    except subprocess.TimeoutExpired:
        return f"timed out after {PROBE_TIMEOUT_S:.0f} s"
    if done.returncode == 0 and done.stdout.strip().endswith("ok"):
        return None
    lines = [line for line in (done.stderr or done.stdout).strip().splitlines() if line.strip()]
    return lines[-1].strip() if lines else f"exit status {done.returncode}"


@functools.cache
def _choose() -> tuple[str | None, str]:
    requested = os.environ.get("MUJOCO_GL", "").strip().lower()
    if requested:
        if requested not in KNOWN:
            return None, f"MUJOCO_GL={requested!r} is not one of {', '.join(KNOWN)}"
        problem = probe(requested)
        if problem is None:
            return requested, ""
        return None, f"MUJOCO_GL={requested} does not work ({problem}); {INSTALL_HINT}"
    problems = []
    for name in CANDIDATES:
        problem = probe(name)
        if problem is None:
            return name, ""
        problems.append(f"{name}: {problem}")
    return None, f"no OpenGL backend for rendering ({'; '.join(problems)}); {INSTALL_HINT}"


def backend() -> str | None:
    """The GL backend rendering will use ('egl', 'osmesa', 'glfw'), or None (cached)."""
    return _choose()[0]


def gl_available() -> bool:
    """Whether MuJoCo can render headless here (probes once per process)."""
    return backend() is not None


def unavailable_reason() -> str:
    """One line: why rendering is unavailable ('' when it is available)."""
    return _choose()[1]


def require_backend() -> str:
    """The working backend's name; `InputError` saying what to install when there is none."""
    name, reason = _choose()
    if name is None:
        raise InputError(reason)
    return name


def gl_context(width: int, height: int) -> Any:
    """A current OpenGL context of the chosen backend, at least ``width`` × ``height``."""
    name = require_backend()
    if name in ("egl", "osmesa"):
        current = os.environ.get("PYOPENGL_PLATFORM", "")
        if current.lower() != name:
            if "OpenGL" in sys.modules:
                raise InputError(
                    f"PyOpenGL was already loaded for {current or 'its default platform'!r}; "
                    f"cannot render with {name} in this process (set MUJOCO_GL={name})"
                )
            os.environ["PYOPENGL_PLATFORM"] = name
    module = importlib.import_module(f"mujoco.{name}")
    context = module.GLContext(width, height)
    context.make_current()
    return context
