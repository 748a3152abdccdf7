"""The arms of the model study (config/arms/): each the replication's design, differing from
it only in the model (``reference``), in which experiments it runs and, for as_run_300, the
generations; and each builds the module catalogue of its physics switches."""

from __future__ import annotations

from pathlib import Path

import pytest

from evomorph.config import load_study_config
from evomorph.files import read_yaml
from evomorph.reference import BUGS, PHYSICS

ROOT = Path(__file__).resolve().parents[1]
EXP2 = ("exp2_environment",)
#: arm -> (physics left out of the full set, experiments, generations)
ARMS = {
    "as_run": ((), ("exp1_linear_actuator", *EXP2), 50),
    "ablation_a": (("hinge_plate", "self_collision"), EXP2, 50),
    "ablation_b": (("velocity_servo",), EXP2, 50),
    "ablation_c": (
        ("spawn_clearance", "joined_links_overlap", "module_geometry", "la_plate"),
        EXP2,
        50,
    ),
    "bugs_only": (tuple(PHYSICS), EXP2, 50),
    "as_run_300": ((), EXP2, 300),
}


def test_every_arm_file_is_listed() -> None:
    assert {p.stem for p in (ROOT / "config/arms").glob("*.yaml")} == set(ARMS)


@pytest.mark.parametrize("arm", list(ARMS))
def test_an_arm_is_the_replications_design_with_its_own_model(arm: str) -> None:
    left_out, experiments, generations = ARMS[arm]
    path = ROOT / "config/arms" / f"{arm}.yaml"
    data, replication = read_yaml(path), read_yaml(ROOT / "config/replication.yaml")
    for key in ("seeds", "threads", "terrains", "analysis"):
        assert data[key] == replication[key], key
    # As in the reference, which had no validity rule: flagged evaluations keep their fitness.
    validity = {"enabled": False, "max_penetration_m": 0.02}
    assert data["simulation"] == {**replication["simulation"], "validity": validity}
    assert data["evolution"] == {**replication["evolution"], "generations": generations}
    assert tuple(data["experiments"]) == experiments
    for name, experiment in data["experiments"].items():
        assert experiment == replication["experiments"][name]
    used = {c for e in data["experiments"].values() for c in e["conditions"]}
    assert set(data["conditions"]) == used
    for name, condition in data["conditions"].items():
        assert condition == replication["conditions"][name]
    assert set(data["reference"]["physics"]) == set(PHYSICS) - set(left_out)
    assert set(data["reference"]["bugs"]) == set(BUGS)
    assert f"snakemake -c2 --configfile config/arms/{arm}.yaml" in path.read_text().replace(
        "\n# ", " "
    )


def test_an_arms_catalogue_follows_its_physics_switches() -> None:
    """module_geometry sets the hinge's length (38.775 mm, else 38 mm), hinge_plate its plate."""
    hinge = {
        arm: load_study_config(ROOT / "config/arms" / f"{arm}.yaml").condition("rough_nola")
        for arm in ARMS
    }
    hinge = {arm: c.catalogue.hinge for arm, c in hinge.items()}
    assert hinge["as_run"].length_m == pytest.approx(0.038775)
    assert hinge["ablation_a"].length_m == pytest.approx(0.038775)
    assert hinge["ablation_c"].length_m == pytest.approx(0.038)
    assert hinge["bugs_only"].length_m == pytest.approx(0.038)
    assert hinge["as_run"].plate is not None and hinge["ablation_c"].plate is not None
    assert hinge["ablation_a"].plate is None and hinge["bugs_only"].plate is None
