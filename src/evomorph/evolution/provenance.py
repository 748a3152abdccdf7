"""What a result was computed with: evomorph's version and the git commit of its source checkout
(if it runs from one), Python, the packages that determine the results (MuJoCo, neat-python,
numpy, scipy) and the platform. Every run records it (``software`` in
``final_population.json``); it is not part of a run's identity, so a run resumes under other
software, and says so."""

from __future__ import annotations

import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path

#: The distributions whose versions a run records, besides evomorph and Python.
PACKAGES: tuple[str, ...] = ("mujoco", "neat-python", "numpy", "scipy")
#: The fields of `software()`, in order.
FIELDS: tuple[str, ...] = ("evomorph", "git_commit", "git_dirty", "python", *PACKAGES, "platform")

#: The package directory (src/evomorph in a checkout).
_SOURCE = Path(__file__).resolve().parents[1]
_GIT_TIMEOUT_S = 10.0

Software = dict[str, str | bool | None]


def _git(source: Path, *args: str) -> str | None:
    """The output of ``git -C source ARGS``, or None where git is missing or fails."""
    # No optional locks: parallel jobs must not race for the index lock of one checkout.
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}
    try:
        done = subprocess.run(
            ["git", "-C", str(source), *args],
            capture_output=True,
            text=True,
            timeout=_GIT_TIMEOUT_S,
            env=env,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def checkout_state(source: Path = _SOURCE) -> tuple[str | None, bool | None]:
    """(commit, dirty) of the git checkout that the package directory ``source`` is the
    ``src/evomorph`` of; (None, None) when it is not in one (an installed copy, a copy inside
    another repository). Dirty: a tracked file differs from the commit (untracked files do not
    count)."""
    top = _git(source, "rev-parse", "--show-toplevel")
    if not top or (Path(top) / "src" / "evomorph").resolve() != source.resolve():
        return None, None
    commit = _git(source, "rev-parse", "HEAD")
    status = _git(source, "status", "--porcelain", "--untracked-files=no")
    if commit is None or status is None:
        return None, None
    return commit, bool(status)


def _version(distribution: str) -> str | None:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


def software() -> Software:
    """This process's software, as JSON-ready data with the keys `FIELDS` (None: unknown)."""
    from evomorph import __version__

    commit, dirty = checkout_state()
    out: Software = {
        "evomorph": __version__,
        "git_commit": commit,
        "git_dirty": dirty,
        "python": platform.python_version(),
    }
    for name in PACKAGES:
        out[name] = _version(name)
    out["platform"] = platform.platform()
    return out
