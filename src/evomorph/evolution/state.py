"""The resumable state file of a run: written atomically after every generation.

It holds everything the next generation depends on: the population (genomes, fitness,
records), the innovation trackers and node counters of both CPPN spaces, both random
states, the next individual id, the best individual so far and the journals' lengths.
A format marker and version, and a fingerprint of everything that determines the results
(settings, condition, terrain, seed), make a foreign or stale file an error, never a
silently wrong run.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from evomorph.errors import InputError

STATE_FORMAT = "evomorph-evolve-state"
STATE_VERSION = 2

#: Why a state file of an older version cannot be resumed: what changed in each version.
STATE_CHANGES: dict[int, str] = {
    2: (
        "version 2 matches the reference's CPG (coupling direction, actuator order, substrate "
        "coordinates, output function) and survivor selection, and seeds each run's random "
        "streams from its condition and seed, so a run started before cannot be continued "
        "with the same results"
    ),
}


def fingerprint(identity: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON of a run's identity."""
    text = json.dumps(identity, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def new_state_header(identity: Mapping[str, Any]) -> dict[str, Any]:
    return {
        "format": STATE_FORMAT,
        "version": STATE_VERSION,
        "fingerprint": fingerprint(identity),
        "identity": dict(identity),
    }


def load_state(path: Path, identity: Mapping[str, Any]) -> dict[str, Any]:
    """Read a state file and check that it belongs to this run; `InputError` naming the file
    if it is unreadable, corrupt, of another format or version, or of another run."""
    hint = "delete it (or use another --out) to start the run afresh"
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read the state file: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: the state file is not text (corrupt); {hint}") from None
    try:
        state = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: the state file is corrupt ({exc}); {hint}") from None
    if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
        raise InputError(f"{path}: not an evomorph evolve state file; {hint}")
    version = state.get("version")
    if version != STATE_VERSION:
        changes = []
        if isinstance(version, int) and not isinstance(version, bool):
            changes = [
                STATE_CHANGES[v]
                for v in range(version + 1, STATE_VERSION + 1)
                if v in STATE_CHANGES
            ]
        why = f" ({'; '.join(changes)})" if changes else ""
        raise InputError(
            f"{path}: state file version {version!r}, this evomorph reads version "
            f"{STATE_VERSION}{why}; {hint}"
        )
    expected = fingerprint(identity)
    if state.get("fingerprint") != expected:
        theirs = state.get("identity")
        differs = []
        if isinstance(theirs, Mapping):
            differs = sorted(
                k for k in set(theirs) | set(identity) if theirs.get(k) != identity.get(k)
            )
        detail = f" (differs in: {', '.join(differs)})" if differs else ""
        raise InputError(
            f"{path}: the state file belongs to another run (config, condition, terrain or "
            f"seed){detail}; {hint}"
        )
    required = {"generation", "next_id", "population", "journals", "random", "trackers"}
    missing = sorted(required - set(state))
    if missing:
        raise InputError(f"{path}: the state file is incomplete (missing {missing}); {hint}")
    return state
