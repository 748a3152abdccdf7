"""The study config: defaults from the schema, errors that name the key, typed settings."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from evomorph.body.modules import ModuleType
from evomorph.config import load_study_config, study_config_from_dict
from evomorph.errors import InputError

ROOT = Path(__file__).resolve().parents[1]


def minimal(**extra):
    data = {
        "seeds": [1, 2],
        "terrains": {"plain": {"kind": "plain"}, "hills": {"kind": "rough", "size_m": 2.0}},
        "conditions": {
            "a": {"terrain": "plain"},
            "b": {
                "terrain": "hills",
                "modules": ["brick", "hinge", "linear_actuator"],
                "linear_actuator": {"force_n": 2.0, "stroke_m": 0.1, "length_m": 0.12},
            },
        },
        "experiments": {"e": {"conditions": ["a", "b"]}},
    }
    data.update(extra)
    return data


def test_defaults_are_the_papers_values() -> None:
    study = study_config_from_dict(minimal())
    assert (study.evolution.population_size, study.evolution.offspring_size) == (100, 50)
    assert study.evolution.generations == 300 and study.evolution.crossover
    assert study.evolution.reference_bugs == ()
    assert study.simulation.seconds == 30.0 and study.simulation.timestep_s == 0.005
    assert math.isclose(study.simulation.target_angle_rad, math.pi / 3)
    assert study.conditions["a"].modules == (ModuleType.BRICK, ModuleType.HINGE)
    assert study.experiments["e"].headline == "rank_sum"  # the test the authors' code ran
    assert study.experiments["e"].paper is None
    assert study.evolution.random_streams == "independent"
    assert study.evolution.reference_bugs == ()
    assert not study.simulation_settings("a").la_target_metres


def test_condition_overrides_reach_the_simulation_settings() -> None:
    study = study_config_from_dict(minimal())
    la = study.simulation_settings("b").catalogue.linear_actuator
    assert (la.max_force_n, la.stroke_m, la.length_m) == (2.0, 0.1, 0.12)
    assert study.simulation_settings("a").catalogue.linear_actuator.max_force_n == 0.17658
    assert study.conditions["b"].allows_linear_actuator
    assert not study.conditions["a"].allows_linear_actuator


def test_reference_bug_switches_reach_the_settings() -> None:
    study = study_config_from_dict(
        minimal(evolution={"reference_bugs": ["la_target_metres"], "random_streams": "common"})
    )
    assert study.simulation_settings("a").la_target_metres
    assert study.simulation_settings("b").la_target_metres
    assert study.evolution_settings("a", seed=1).random_streams == "common"


def test_run_settings_and_terrains_come_from_the_config() -> None:
    study = study_config_from_dict(minimal())
    run = study.evolution_settings("b", seed=7)
    assert run.seed == 7 and ModuleType.LINEAR_ACTUATOR in run.modules
    hills = study.terrain_of("b")
    assert hills.kind == "rough" and hills.size_m == 2.0 and hills.seed == 1
    assert study.terrain_of("a").kind == "plain"
    assert (run.condition, run.random_streams) == ("b", "independent")
    with pytest.raises(InputError, match="unknown condition 'c'"):
        study.evolution_settings("c", seed=1)
    with pytest.raises(InputError, match="seed must be >= 0"):
        study.evolution_settings("a", seed=-1)


@pytest.mark.parametrize(
    ("change", "key"),
    [
        ({"evolution": {"population_size": "many"}}, "config key evolution.population_size"),
        ({"evolution": {"generatons": 3}}, "config key evolution: unknown key"),
        ({"seeds": []}, "config key seeds"),
        ({"simulation": {"timestep_s": -0.01}}, "config key simulation.timestep_s"),
        ({"evolution": {"random_streams": "shared"}}, "config key evolution.random_streams"),
        ({"evolution": {"reference_bugs": ["typo"]}}, r"config key evolution.reference_bugs\[0\]"),
        ({"evolution": {"crossover": False}}, "config key evolution: unknown key"),
    ],
)
def test_bad_values_name_the_key(change, key) -> None:
    with pytest.raises(InputError, match=key.replace(".", r"\.")):
        study_config_from_dict(minimal(**change))


def test_reference_bugs_reach_the_run_settings_and_identity() -> None:
    from evomorph.config import config_schema
    from evomorph.evolution.settings import REFERENCE_BUGS, EvolutionSettings

    bugs = ["one_activation_step", "copy_parent_1"]
    study = study_config_from_dict(minimal(evolution={"reference_bugs": bugs}))
    assert not study.evolution.crossover
    run = study.evolution_settings("a", seed=1)
    assert run.reference_bugs == ("copy_parent_1", "one_activation_step") and not run.crossover
    assert run.cppn_bugs == {"one_activation_step"}
    assert run.identity()["reference_bugs"] == ["copy_parent_1", "one_activation_step"]
    assert "crossover" not in run.identity()
    default = study_config_from_dict(minimal()).evolution_settings("a", seed=1)
    assert default.identity() != run.identity()
    with pytest.raises(InputError, match="unknown name"):
        EvolutionSettings(
            population_size=2, offspring_size=1, generations=0, seed=0, reference_bugs=("typo",)
        )
    # the schema lists exactly the bugs evomorph can reproduce
    items = config_schema()["properties"]["evolution"]["properties"]["reference_bugs"]["items"]
    assert items["enum"] == list(REFERENCE_BUGS)


def test_cross_references_are_checked() -> None:
    data = minimal()
    data["conditions"]["a"]["terrain"] = "moon"
    with pytest.raises(InputError, match="conditions.a.terrain: unknown terrain 'moon'"):
        study_config_from_dict(data)
    data = minimal(experiments={"e": {"conditions": ["a", "z"]}})
    with pytest.raises(InputError, match=r"experiments.e.conditions\[1\]: unknown condition"):
        study_config_from_dict(data)
    data = minimal()
    data["conditions"]["a"]["modules"] = ["wheel"]
    with pytest.raises(InputError, match=r"conditions.a.modules\[0\]: 'wheel' is not one of"):
        study_config_from_dict(data)


def test_the_shipped_configs_validate() -> None:
    default = load_study_config(ROOT / "config/config.yaml")
    paper = load_study_config(ROOT / "config/paper.yaml")
    assert len(default.seeds) >= 6
    assert len(paper.seeds) == 20 and paper.evolution.population_size == 100
    assert paper.evolution.offspring_size == 50 and paper.evolution.generations == 300
    assert len(paper.experiments) == 3
    for study in (default, paper):
        assert {e.headline for e in study.experiments.values()} == {"rank_sum"}
        assert study.experiments["exp1_linear_actuator"].paper == "exp1"
        assert study.experiments["exp2_environment"].paper == "exp2"
    assert paper.experiments["exp3_la_rough"].paper is None


def test_paper_key_names_a_paper_experiment_with_its_conditions_in_order() -> None:
    data = minimal()
    data["conditions"]["c"] = {"terrain": "plain", "modules": ["brick", "hinge", "linear_actuator"]}
    data["experiments"] = {"e": {"conditions": ["c", "a"], "paper": "exp1"}}
    assert study_config_from_dict(data).experiments["e"].paper == "exp1"
    data["experiments"] = {"e": {"conditions": ["a", "c"], "paper": "exp1"}}
    with pytest.raises(
        InputError,
        match=r"experiments\.e\.paper: the paper's exp1 compares LA on plain terrain \(A\) "
        r"with no LA on plain terrain \(B\), but condition a \(A\) has no LA on plain terrain",
    ):
        study_config_from_dict(data)
    data["experiments"] = {"e": {"conditions": ["a", "b"], "paper": "exp2"}}
    with pytest.raises(InputError, match=r"condition b \(B\) has LA on rough terrain"):
        study_config_from_dict(data)
    data["experiments"] = {"e": {"conditions": ["a", "b"], "paper": "exp3"}}
    with pytest.raises(InputError, match=r"config key experiments\.e\.paper: 'exp3' is not one"):
        study_config_from_dict(data)


def test_unreadable_and_malformed_files_name_the_file(tmp_path) -> None:
    with pytest.raises(InputError, match="nope.yaml: cannot read"):
        load_study_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("seeds: [1,\n")
    with pytest.raises(InputError, match="bad.yaml: malformed YAML"):
        load_study_config(bad)
