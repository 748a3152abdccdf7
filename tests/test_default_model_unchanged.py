"""The default model is what it was before the house's refactors (the run layout's one home,
the split of the evolution loop, the strict types): the MJCF of twelve bodies on three terrains
and the records of a tiny study of two conditions are those that commit 3cfca41 wrote
(tests/data/default_model.json, made by `tests/earlier_model.py --default` there)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from earlier_model import check_records, fingerprint

GOLDEN = json.loads((Path(__file__).parent / "data" / "default_model.json").read_text())


@pytest.fixture(scope="module")
def now() -> dict:
    return fingerprint(GOLDEN["bodies"], default=True)


def test_the_default_model_compiles_the_same_mjcf(now: dict) -> None:
    assert now["mjcf"] == GOLDEN["mjcf"]


@pytest.mark.parametrize("name", sorted(GOLDEN["records"]))
def test_the_default_model_evolves_the_same_records(now: dict, name: str) -> None:
    check_records(GOLDEN["records"][name], now["records"][name])
