"""The resumable state file of a run: written atomically after every generation.

It holds everything the next generation depends on: the population (genomes, fitness,
records), the innovation trackers and node counters of both CPPN spaces, both random
states, the next individual id, the best individual so far, and each journal's length and
the SHA-256 of its content up to that length. A format marker and version, and a
fingerprint of everything that determines the results (settings, condition, terrain, seed),
make a foreign or stale file an error, never a silently wrong run.

The file is sealed: its last key, ``sha256``, is the SHA-256 of the file's bytes without that
key (the JSON object up to the comma before it, closed with ``}``), so any edit of the file
(a digit of a fitness, ``next_id``) is found before a resumed run computes anything. A run
that has started but not finished generation 0 has a state file with ``generation`` −1 and
empty journals: journals are written only while a state file exists.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from evomorph.errors import InputError
from evomorph.files import atomic_output

STATE_FORMAT = "evomorph-evolve-state"
STATE_VERSION = 4

#: Why a state file of an older version cannot be resumed: what changed in each version.
STATE_CHANGES: dict[int, str] = {
    4: (
        "version 4 records each evaluation's physics diagnostics in the evaluations journal "
        "and by default makes an evaluation that the validity rule flags invalid (the "
        "config's simulation.validity), so a run started before cannot be continued with the "
        "same results"
    ),
    3: (
        "version 3 simulates the reference's robots by default (the hinge's plate, "
        "self-collision, the velocity servo, the 3 cm spawn clearance, the overlap rule, the "
        "hinge and linear-actuator geometry: the config's reference section), so a run "
        "started before cannot be continued with the same results"
    ),
    2: (
        "version 2 follows the reference code (MultiNEAT's CPPNs and operators, the core's "
        "growth order, the CPG's coupling direction, actuator order and output, survivor "
        "selection), seeds each run's random streams from its condition and seed, and seals "
        "the state and journals with SHA-256 digests, so a run started before cannot be "
        "continued with the same results"
    ),
}

_SEAL = re.compile(rb',"sha256":"([0-9a-f]{64})"\}')
_SEAL_LENGTH = len(',"sha256":""}') + 64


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


def restart_hint(state_dir: Path) -> str:
    """How to recover from a damaged or foreign state: start the run again from scratch."""
    return f"delete {state_dir} to restart this run from generation 0 (or use another --out)"


def write_state(path: Path, payload: str) -> None:
    """Write the state file ``path`` atomically: ``payload`` (a JSON object) sealed with its
    SHA-256 as the last key (one pass over the bytes for the digest, no copy)."""
    data = payload.encode("utf-8")
    if not data.endswith(b"}") or data == b"{}":
        raise ValueError("a state payload is a non-empty JSON object")
    digest = hashlib.sha256(data).hexdigest().encode("ascii")
    with atomic_output(path) as handle:
        handle.write(memoryview(data)[:-1])
        handle.write(b',"sha256":"' + digest + b'"}')


def _seal_matches(data: bytes) -> bool:
    if len(data) <= _SEAL_LENGTH:
        return False
    found = _SEAL.fullmatch(data, len(data) - _SEAL_LENGTH)
    if found is None:
        return False
    payload = data[: len(data) - _SEAL_LENGTH] + b"}"
    return hashlib.sha256(payload).hexdigest().encode("ascii") == found.group(1)


def load_state(path: Path, identity: Mapping[str, Any]) -> dict[str, Any]:
    """Read a state file and check that it belongs to this run; `InputError` naming the file
    if it is unreadable, corrupt or edited, of another format or version, or of another run."""
    hint = restart_hint(path.parent)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"{path}: cannot read the state file: {exc.strerror}") from None
    try:
        state = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError(f"{path}: the state file is not text (corrupt); {hint}") from None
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
    if not _seal_matches(data):
        raise InputError(
            f"{path}: the state file does not match its SHA-256 (edited or damaged); {hint}"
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
    required = {"generation", "journals"}
    if state.get("generation") != -1:
        required |= {"next_id", "population", "best", "random", "trackers"}
    missing = sorted(required - set(state))
    if missing:
        raise InputError(f"{path}: the state file is incomplete (missing {missing}); {hint}")
    return state
