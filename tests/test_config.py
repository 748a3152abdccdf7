"""The study config: defaults from the schema, errors that name the key, typed settings."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from evomorph.body.modules import ModuleType
from evomorph.config import load_study_config, study_config_from_dict
from evomorph.errors import InputError
from evomorph.reference import ReferenceSwitches
from evomorph.sim.diagnostics import ValidityRule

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
    assert study.simulation_settings("a").reference == ReferenceSwitches()  # reference physics
    assert not study.simulation_settings("a").reference.on("la_target_metres")
    assert study.simulation.validity == ValidityRule(enabled=True, max_penetration_m=0.02)


def test_condition_overrides_reach_the_simulation_settings() -> None:
    study = study_config_from_dict(minimal())
    la = study.simulation_settings("b").catalogue.linear_actuator
    assert (la.max_force_n, la.stroke_m, la.length_m) == (2.0, 0.1, 0.12)
    assert study.simulation_settings("a").catalogue.linear_actuator.max_force_n == 0.17658
    assert study.conditions["b"].allows_linear_actuator
    assert not study.conditions["a"].allows_linear_actuator


def test_reference_switches_reach_the_settings() -> None:
    study = study_config_from_dict(
        minimal(
            reference={"physics": ["hinge_plate"], "bugs": ["la_target_metres"]},
            evolution={"random_streams": "common"},
        )
    )
    for condition in ("a", "b"):
        settings = study.simulation_settings(condition)
        assert settings.reference.on("la_target_metres") and settings.reference.on("hinge_plate")
        assert not settings.reference.on("velocity_servo")
        # the catalogue follows the body switches: the plate on, the earlier geometry
        assert settings.catalogue.hinge.plate is not None
        assert settings.catalogue.hinge.axis_offset_m == 0.0175
    assert study.simulation_settings("b").catalogue.linear_actuator.max_force_n == 2.0
    assert study.evolution_settings("a", seed=1).random_streams == "common"
    assert study.evolution_settings("a", seed=1).reference_bugs == ("la_target_metres",)


def test_the_earlier_reference_bugs_key_says_where_it_went() -> None:
    with pytest.raises(InputError, match="now the key reference.bugs"):
        study_config_from_dict(minimal(evolution={"reference_bugs": []}))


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
        ({"reference": {"bugs": ["typo"]}}, r"config key reference.bugs\[0\]"),
        ({"reference": {"physics": ["typo"]}}, r"config key reference.physics\[0\]"),
        ({"evolution": {"crossover": False}}, "config key evolution: unknown key"),
        (
            {"simulation": {"validity": {"max_penetration_m": 0}}},
            "config key simulation.validity.max_penetration_m",
        ),
        (
            {"simulation": {"validity": {"enabled": "yes"}}},
            "config key simulation.validity.enabled",
        ),
    ],
)
def test_bad_values_name_the_key(change, key) -> None:
    with pytest.raises(InputError, match=key.replace(".", r"\.")):
        study_config_from_dict(minimal(**change))


def test_reference_bugs_reach_the_run_settings_and_identity() -> None:
    from evomorph.config import config_schema
    from evomorph.evolution.settings import EvolutionSettings
    from evomorph.reference import BUGS as REFERENCE_BUGS

    bugs = ["one_activation_step", "copy_parent_1"]
    study = study_config_from_dict(minimal(reference={"bugs": bugs}))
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
    items = config_schema()["properties"]["reference"]["properties"]["bugs"]["items"]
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
    replication = load_study_config(ROOT / "config/replication.yaml")
    assert len(replication.seeds) == 20
    assert replication.evolution.population_size == 2 * replication.evolution.offspring_size
    assert replication.simulation.seconds == 30.0
    assert replication.terrains["rough"].kind == "reference"
    assert replication.condition("plain_la_strong").catalogue.linear_actuator.max_force_n == 2.0
    assert {e.paper for e in replication.experiments.values()} == {"exp1", "exp2", None}
    for study in (default, paper, replication):
        assert study.simulation.validity.enabled  # the validity rule, on by default
        assert {e.headline for e in study.experiments.values()} == {"rank_sum"}
        assert study.experiments["exp1_linear_actuator"].paper == "exp1"
        assert study.experiments["exp2_environment"].paper == "exp2"
    assert paper.experiments["exp3_la_rough"].paper is None
    # the reference had no validity rule: the as-run study keeps flagged evaluations
    assert not load_study_config(ROOT / "config/as_run.yaml").simulation.validity.enabled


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


def test_videos_are_off_by_default_with_the_default_sizes() -> None:
    videos = study_config_from_dict(minimal()).videos
    assert not videos.enabled
    assert (videos.seconds, videos.fps, videos.size) == (30.0, 30.0, (640, 480))
    assert (videos.runs_per_condition, videos.sheet_stills, videos.sheet_size) == (3, 6, (320, 240))
    given = {"enabled": True, "seconds": 5, "fps": 24, "size": "320x200", "runs_per_condition": 1}
    videos = study_config_from_dict(minimal(videos=given)).videos
    assert videos.enabled and (videos.seconds, videos.fps, videos.size) == (5.0, 24.0, (320, 200))
    assert videos.runs_per_condition == 1


@pytest.mark.parametrize(
    ("videos", "key"),
    [
        ({"enabled": "yes"}, "config key videos.enabled"),
        ({"size": "640*480"}, "config key videos.size"),
        ({"sheet_size": "0x10"}, "config key videos.sheet_size"),
        ({"fps": 0}, "config key videos.fps"),
        ({"runs_per_condition": 0}, "config key videos.runs_per_condition"),
        ({"length": 3}, "config key videos: unknown key"),
    ],
)
def test_bad_video_settings_name_the_key(videos, key) -> None:
    with pytest.raises(InputError, match=key.replace(".", r"\.")):
        study_config_from_dict(minimal(videos=videos))


def test_a_runs_settings_give_the_same_run_as_the_study() -> None:
    import json

    from evomorph.config import run_settings, study_of_run, validate_config

    config = validate_config(minimal(evolution={"generations": 7}, analysis={"alpha": 0.01}))
    settings = run_settings(config, "b")
    assert set(settings) == {"reference", "evolution", "simulation", "condition", "terrain"}
    assert settings["terrain"] == config["terrains"]["hills"]  # b's terrain, not the others
    study, one = study_config_from_dict(config), study_of_run(json.dumps(settings), "b", 7)
    assert one.evolution_settings("b", 7) == study.evolution_settings("b", 7)
    assert one.simulation_settings("b") == study.simulation_settings("b")
    assert one.terrains["hills"] == study.terrains["hills"]
    assert one.seeds == (7,) and one.evolution.generations == 7


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{not json", "malformed JSON"),
        ('{"evolution": {}}', "the keys reference, evolution, simulation, condition, terrain"),
        (
            '{"reference": {}, "evolution": {}, "simulation": {}, "condition": {"terrain": "t"}, '
            '"terrain": {"kind": "plain"}, "evolutoin": {}}',
            r"^unknown key\(s\) \['evolutoin'\]; a run's settings are a JSON object with the "
            "keys reference, evolution, simulation, condition, terrain$",
        ),
        (
            '{"reference": {}, "evolution": {}, "simulation": {}, "condition": {"terrain": "t"}}',
            r"^missing key\(s\) \['terrain'\]; a run's settings",
        ),
        (
            '{"reference": {}, "evolution": {"generatons": 3}, "simulation": {},'
            ' "condition": {"terrain": "t"}, "terrain": {"kind": "plain"}}',
            r"^config key evolution: unknown key \('generatons' was unexpected\); allowed: "
            "population_size, offspring_size, generations, initial_mutations, ",
        ),
        (
            '{"reference": {}, "evolution": {"generations": -1}, "simulation": {},'
            ' "condition": {"terrain": "t"}, "terrain": {"kind": "plain"}}',
            "config key evolution.generations",
        ),
        (
            '{"reference": {}, "evolution": {}, "simulation": {}, "condition": {},'
            ' "terrain": {"kind": "plain"}}',
            "condition.terrain",
        ),
    ],
)
def test_bad_run_settings_name_what_is_wrong(text, message) -> None:
    from evomorph.config import study_of_run

    with pytest.raises(InputError, match=message):
        study_of_run(text, "c", 1)


def test_a_negative_seed_is_named_as_the_seed() -> None:
    from evomorph.config import run_settings, study_of_run, validate_config

    settings = run_settings(validate_config(minimal()), "a")
    with pytest.raises(InputError, match="the run seed must be >= 0, got -1"):
        study_of_run(settings, "a", -1)


def test_one_config_hierarchy_the_study_holds_the_settings_themselves() -> None:
    """The study's ``evolution`` and ``simulation`` are the EA's and the evaluator's own
    settings types (each field declared once); a run's settings add only what is its own."""
    import dataclasses

    from evomorph.body.modules import DEFAULT_CATALOGUE
    from evomorph.evolution.settings import EASettings, EvolutionSettings
    from evomorph.sim.evaluator import SimulationSettings

    study = study_config_from_dict(minimal(evolution={"generations": 7}))
    assert type(study.evolution) is EASettings and type(study.simulation) is SimulationSettings
    assert study.simulation.catalogue == DEFAULT_CATALOGUE
    run = study.evolution_settings("b", seed=3)
    assert run == EvolutionSettings(
        population_size=100,
        offspring_size=50,
        generations=7,
        seed=3,
        condition="b",
        modules=(ModuleType.BRICK, ModuleType.HINGE, ModuleType.LINEAR_ACTUATOR),
    )
    shared = {f.name for f in dataclasses.fields(EASettings)}
    assert {f.name for f in dataclasses.fields(EvolutionSettings)} - shared == {
        "seed",
        "condition",
        "modules",
    }
    b = study.simulation_settings("b")
    assert b == dataclasses.replace(study.simulation, catalogue=study.conditions["b"].catalogue)
    assert b.catalogue != DEFAULT_CATALOGUE


def test_the_linear_actuator_overrides_have_one_mapping() -> None:
    """Config key -> `LinearActuatorSpec` field -> flag, in one table: the schema's keys are its
    keys, and a condition's block resizes the module as `resized` does with the fields."""
    from evomorph.body.modules import (
        DEFAULT_CATALOGUE,
        LA_OVERRIDES,
        catalogue_with_linear_actuator,
    )
    from evomorph.config import config_schema

    schema = config_schema()["$defs"]["linear_actuator"]["properties"]
    assert [o.key for o in LA_OVERRIDES] == list(schema)
    assert [o.flag for o in LA_OVERRIDES] == [
        "--la-length",
        "--la-stroke",
        "--la-mass",
        "--la-force",
    ]
    block = {"force_n": 2.0, "stroke_m": 0.1, "length_m": 0.12, "mass_kg": 0.05}
    la = catalogue_with_linear_actuator(block).linear_actuator
    assert la == DEFAULT_CATALOGUE.linear_actuator.resized(
        max_force_n=2.0, stroke_m=0.1, length_m=0.12, mass_kg=0.05
    )
    assert study_config_from_dict(minimal()).conditions["b"].catalogue.linear_actuator == (
        DEFAULT_CATALOGUE.linear_actuator.resized(max_force_n=2.0, stroke_m=0.1, length_m=0.12)
    )
    assert catalogue_with_linear_actuator({}) is DEFAULT_CATALOGUE
    with pytest.raises(InputError, match=r"unknown linear actuator key\(s\) \['max_force_n'\]"):
        catalogue_with_linear_actuator({"max_force_n": 2.0})
