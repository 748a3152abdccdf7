"""Every reference switch off is evomorph's earlier model, byte for byte: the MJCF of twelve
bodies on three terrains and the records of a tiny study of two conditions are those that
commit 41acd96 wrote (tests/data/earlier_model.json, made by tests/earlier_model.py there)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from earlier_model import DIAGNOSTICS, check_records, fingerprint

from evomorph.sim.diagnostics import COLUMNS

GOLDEN = json.loads((Path(__file__).parent / "data" / "earlier_model.json").read_text())


@pytest.fixture(scope="module")
def now() -> dict:
    return fingerprint(GOLDEN["bodies"])


def test_every_switch_off_compiles_the_earlier_mjcf(now: dict) -> None:
    assert now["mjcf"] == GOLDEN["mjcf"]


@pytest.mark.parametrize("name", sorted(GOLDEN["records"]))
def test_every_switch_off_evolves_the_earlier_records(now: dict, name: str) -> None:
    check_records(GOLDEN["records"][name], now["records"][name])


def test_the_comparison_leaves_out_exactly_the_diagnostics_columns() -> None:
    assert tuple(name for name, _ in COLUMNS) == DIAGNOSTICS
