"""A fingerprint of the simulated model with every reference switch off, to compare with what
evomorph computed before the switches existed (commit 41acd96).

`fingerprint()` compiles a fixed set of bodies on three terrains and runs a tiny evolution
of two conditions, and returns the SHA-256 of every MJCF text and of every record file,
with each record's values. `tests/data/earlier_model.json` is its output at 41acd96,
written by running this file there:

    git worktree add ../base 41acd96
    PYTHONPATH=../base/src python tests/earlier_model.py > tests/data/earlier_model.json

At 41acd96 there is no ``evomorph.reference``, and its model is the one every switch off
gives today; the test (tests/test_reference_switches.py) runs the same function here.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq

from evomorph.body.grid import place
from evomorph.body.tree import parse_body
from evomorph.cli import main
from evomorph.sim.mjcf import mjcf_xml
from evomorph.sim.random_bodies import random_body
from evomorph.sim.terrain import plain_terrain, reference_terrain, rough_terrain

try:  # today's code: the switches, all off
    from evomorph.body.modules import catalogue_for
    from evomorph.reference import NONE

    CATALOGUE = catalogue_for(NONE.physics)
    MJCF_OPTIONS: dict[str, Any] = {"reference": NONE}
    CONFIG_REFERENCE: dict[str, Any] = {"reference": {"physics": [], "bugs": []}}
except ImportError:  # 41acd96: no switches
    from evomorph.body.modules import DEFAULT_CATALOGUE as CATALOGUE

    MJCF_OPTIONS = {}
    CONFIG_REFERENCE = {}

#: The physics diagnostics columns that evaluations.parquet has gained since 41acd96
#: (`evomorph.sim.diagnostics.COLUMNS`): the comparison leaves them out, and the file written
#: again without them with the records' Parquet options is byte for byte the earlier one.
DIAGNOSTICS = (
    "flagged",
    "warnings",
    "start_penetration_m",
    "terrain_penetration_m",
    "self_penetration_m",
    "peak_hinge_speed_rad_s",
    "peak_la_speed_m_s",
    "peak_core_speed_m_s",
)
#: `evomorph.evolution.records.write_parquet`'s options.
PARQUET_OPTIONS: dict[str, Any] = {
    "compression": "zstd",
    "compression_level": 3,
    "use_dictionary": True,
    "write_statistics": True,
    "version": "2.6",
}

#: Bodies drawn at 41acd96 by `random_body` (seeds 0–11, 4–10 modules); stored in the golden
#: file, so that today's different overlap rule cannot change which bodies are drawn.
BODY_SEEDS = range(12)


def draw_bodies() -> list[dict[str, Any]]:
    """The bodies of `BODY_SEEDS`, as body JSON (run at 41acd96 to make the golden file)."""
    return [
        random_body(np.random.default_rng(seed), modules=4 + seed % 7).to_dict()
        for seed in BODY_SEEDS
    ]


def _sha(text: str | bytes) -> str:
    data = text.encode() if isinstance(text, str) else text
    return hashlib.sha256(data).hexdigest()


def mjcf_digests(bodies: list[dict[str, Any]], *, default: bool = False) -> dict[str, list[str]]:
    """SHA-256 of the MJCF text of each body on plain, the reference hills and a rough field
    (``default``: the default model's, else every switch off)."""
    terrains = {
        "plain": plain_terrain(),
        "reference": reference_terrain(),
        "rough": rough_terrain(size_m=4.0, seed=3),
    }
    return {
        name: [
            _sha(
                mjcf_xml(place(parse_body(b)), t)[0]
                if default
                else mjcf_xml(place(parse_body(b)), t, CATALOGUE, **MJCF_OPTIONS)[0]
            )
            for b in bodies
        ]
        for name, t in terrains.items()
    }


def tiny_runs(work: Path, *, default: bool = False) -> dict[str, Any]:
    """A two-generation run of a plain+LA and a rough condition: each record file's SHA-256
    and its rows (``default``: of the default model, every column; else every switch off,
    without the diagnostics columns)."""
    config = {
        "seeds": [1],
        "threads": 1,
        **({} if default else CONFIG_REFERENCE),
        "evolution": {
            "population_size": 6,
            "offspring_size": 3,
            "generations": 2,
            "initial_mutations": 10,
        },
        "simulation": {"seconds": 2.0},
        "terrains": {"flat": {"kind": "plain"}, "hills": {"kind": "reference"}},
        "conditions": {
            "plain_la": {"terrain": "flat", "modules": ["brick", "hinge", "linear_actuator"]},
            "rough": {"terrain": "hills"},
        },
        "experiments": {"e": {"conditions": ["plain_la", "rough"]}},
    }
    path = work / "config.json"
    path.write_text(json.dumps(config))
    out: dict[str, Any] = {}
    for condition in config["conditions"]:
        run = work / condition
        args = ["evolve", "--config", str(path), "--condition", condition, "--seed", "1"]
        if main([*args, "--out", str(run)]) != 0:
            raise RuntimeError(f"the tiny run of {condition} failed")
        for name in ("history.parquet", "evaluations.parquet"):
            table = pq.read_table(run / name)
            left_out = () if default else DIAGNOSTICS
            earlier = table.select([c for c in table.column_names if c not in left_out])
            if earlier.num_columns < table.num_columns:  # written again without them
                pq.write_table(earlier, work / "earlier.parquet", **PARQUET_OPTIONS)
                digest = _sha((work / "earlier.parquet").read_bytes())
            else:
                digest = _sha((run / name).read_bytes())
            out[f"{condition}/{name}"] = {
                "sha256": digest,
                "rows": json.loads(json.dumps(earlier.to_pylist(), default=str)),
            }
    return out


def same_values(a: object, b: object) -> bool:
    """Equal, floats to 1e-12 relative: the records are byte-identical on the CPU that wrote
    the golden file (the sha256 check), and another CPU's libraries may round differently."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or math.isclose(a, b, rel_tol=1e-12) or (math.isnan(a) and math.isnan(b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same_values(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same_values(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def check_records(golden: dict[str, Any], mine: dict[str, Any]) -> None:
    """Assert ``mine`` has ``golden``'s record values; skip (with the reason) where only the
    last bits of floats differ, so that the bytes differ on this CPU."""
    import pytest

    assert same_values(mine["rows"], golden["rows"])
    if mine["sha256"] != golden["sha256"]:
        pytest.skip("the values agree to 1e-12; the bytes differ on this CPU")


def fingerprint(bodies: list[dict[str, Any]], *, default: bool = False) -> dict[str, Any]:
    """The MJCF digests of ``bodies`` and the tiny runs' records (``default``: of the default
    model; else every switch off)."""
    with tempfile.TemporaryDirectory() as tmp:
        return {
            "bodies": bodies,
            "mjcf": mjcf_digests(bodies, default=default),
            "records": tiny_runs(Path(tmp), default=default),
        }


if __name__ == "__main__":
    # ``--default``: the default model's fingerprint (tests/data/default_model.json, written at
    # 3cfca41 by `PYTHONPATH=../base/src python tests/earlier_model.py --default`).
    default = sys.argv[1:] == ["--default"]
    json.dump(fingerprint(draw_bodies(), default=default), sys.stdout, indent=1, sort_keys=True)
    sys.stdout.write("\n")
