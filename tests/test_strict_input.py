"""Strict input: every bad value is refused with exit status 2 and one line naming the file, the
key or flag, the value and what is allowed; nothing is coerced, nothing silently ignored."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))
from synthetic_runs import history, write_run  # noqa: E402

from evomorph import limits  # noqa: E402
from evomorph.analysis.aggregate import RunSource, aggregate_runs  # noqa: E402
from evomorph.analysis.io import write_csv_atomic  # noqa: E402
from evomorph.body.modules import DEFAULT_CATALOGUE, MAX_MODULES, catalogue_for  # noqa: E402
from evomorph.brain.weights import CpgWeights  # noqa: E402
from evomorph.cli import main  # noqa: E402
from evomorph.config import (  # noqa: E402
    config_schema,
    load_study_config,
    merge_config,
    study_config_from_dict,
    typed_config_overrides,
)
from evomorph.errors import InputError  # noqa: E402
from evomorph.files import dumps_json, parse_json, parse_yaml  # noqa: E402
from evomorph.reference import NONE  # noqa: E402
from evomorph.robot import robot_from_dict  # noqa: E402
from evomorph.sim.evaluator import (  # noqa: E402
    Evaluator,
    SimulationSettings,
    prepare,
    run_episode,
)
from evomorph.sim.terrain import (  # noqa: E402
    TerrainSpec,
    load_terrain,
    plain_terrain,
    rough_terrain,
    save_terrain,
)

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "tiny_config.yaml"
BODY = {"type": "core", "children": {"front": {"type": "hinge"}, "left": {"type": "hinge"}}}
LA_BODY = {"type": "core", "children": {"front": {"type": "linear_actuator"}}}


def _brain(body: dict) -> dict:
    from evomorph.body.grid import place
    from evomorph.body.tree import parse_body

    return CpgWeights.random(place(parse_body(body)), np.random.default_rng(1)).to_dict()


def _cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _refused(capsys, *argv: str, match: str) -> str:
    """Run the CLI; assert exit 2, empty stdout, one stderr line containing ``match``."""
    code, out, err = _cli(capsys, *argv)
    assert code == 2, (code, out, err)
    assert out == "", out
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    assert match in err, err
    return err


def _tiny() -> dict:
    return yaml.safe_load(TINY.read_text())


def _config_error(cfg: dict) -> str:
    with pytest.raises(InputError) as info:
        study_config_from_dict(cfg)
    return str(info.value)


# -- duplicate keys ----------------------------------------------------------------------------


def test_a_key_given_twice_in_json_is_an_error(tmp_path, capsys) -> None:
    body = tmp_path / "body.json"
    body.write_text('{"type": "brick", "type": "core"}')  # json.loads keeps the last: a core
    _refused(capsys, "describe", str(body), match=f"{body}: malformed JSON: duplicate key 'type'")
    robot = tmp_path / "robot.json"
    robot.write_text(
        '{"body": {"type": "core"}, "brain": {"own": [], "own": [1.0]}, "brain": {"own": []}}'
    )
    _refused(capsys, "simulate", str(robot), match="duplicate key 'own'")


def test_a_key_given_twice_in_yaml_is_an_error_with_its_line(tmp_path) -> None:
    path = tmp_path / "twice.yaml"
    path.write_text(TINY.read_text() + "evolution:\n  generations: 40\n")
    lines = path.read_text().splitlines()
    first = lines.index("evolution:") + 1
    with pytest.raises(InputError) as info:
        load_study_config(path)
    message = str(info.value)
    assert message.startswith(f"{path}: malformed YAML: line {len(lines) - 1}, column 1: ")
    assert f"duplicate key 'evolution' (first given on line {first})" in message
    # nested mappings too, and merge keys are not duplicates
    with pytest.raises(InputError, match="line 3, column 3: duplicate key 'a'"):
        parse_yaml("x:\n  a: 1\n  a: 2\n", source="s")
    assert parse_yaml("b: &b {a: 1}\nc:\n  <<: *b\n  d: 2\n", source="s")["c"] == {"a": 1, "d": 2}


def test_a_yaml_syntax_error_names_the_line_and_column(tmp_path, capsys) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("seeds: [1, 2\nterrains: {}\n")
    _refused(capsys, "check-config", str(path), match=f"{path}: malformed YAML: line 2, column 9")


# -- non-finite numbers ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("section", "key", "value"),
    [
        ("simulation", "target_angle_deg", math.nan),  # made every robot invalid, exit 0
        ("simulation", "fitness_cap", math.nan),  # silently disabled the cap
        ("simulation", "seconds", math.inf),
        ("evolution", "population_size", -math.inf),
        ("analysis", "alpha", math.nan),
    ],
)
def test_non_finite_config_numbers_are_refused(section, key, value) -> None:
    cfg = _tiny()
    cfg.setdefault(section, {})[key] = value
    assert f"config key {section}.{key}: {value!r} is not allowed" in _config_error(cfg)


def test_non_finite_numbers_in_a_config_file_are_refused(tmp_path) -> None:
    path = tmp_path / "nan.yaml"
    path.write_text(TINY.read_text().replace("seconds: 1.0", "seconds: .nan"))
    with pytest.raises(InputError, match=rf"{path}: config key simulation.seconds: nan"):
        load_study_config(path)


@pytest.mark.parametrize("text", ["NaN", "Infinity", "-Infinity", "1e999", "-1e400"])
def test_non_finite_numbers_in_robot_files_are_refused(tmp_path, capsys, text) -> None:
    robot = tmp_path / "robot.json"
    robot.write_text(f'{{"body": {json.dumps(BODY)}, "brain": {{"own": [{text}, 0.5]}}}}')
    err = _refused(capsys, "simulate", str(robot), match=f"{robot}: malformed JSON: ")
    assert text.lstrip("-") in err


@pytest.mark.parametrize("flag", ["--la-force", "--seconds", "--timestep", "--la-mass"])
@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_flags_are_refused(tmp_path, capsys, flag, value) -> None:
    robot = tmp_path / "robot.json"
    robot.write_text(json.dumps({"body": BODY, "brain": _brain(BODY)}))
    _refused(capsys, "simulate", str(robot), f"{flag}={value}", match=f"{flag}: {value} is not")


def test_output_is_standard_json(tmp_path, capsys) -> None:
    # `terrain --roughness 1e308` printed Infinity; now the roughness is bounded ...
    _refused(
        capsys,
        "terrain",
        "--spec",
        '{"kind": "rough", "seed": 1, "roughness": 1e308}',
        str(tmp_path / "t.npz"),
        match="--spec: roughness: 1e+308 is not allowed; allowed: a finite number >= 0 and <= 10",
    )
    assert not (tmp_path / "t.npz").exists()
    # ... and what evomorph prints never holds NaN or Infinity (a bug would say so loudly)
    with pytest.raises(ValueError, match="Out of range float values are not JSON compliant"):
        dumps_json({"x": math.inf})
    code, out, _ = _cli(
        capsys,
        "terrain",
        "--spec",
        '{"kind": "rough", "seed": 1, "size_m": 2, "roughness": 10}',
        str(tmp_path / "t.npz"),
    )
    assert code == 0
    parse_json(out)  # strict: no NaN/Infinity constants


# -- robot JSON types are exact ----------------------------------------------------------------


def _set(path: tuple, value):
    def change(brain: dict) -> dict:
        node = brain
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value(node[path[-1]]) if callable(value) else value
        return brain

    return change


@pytest.mark.parametrize(
    ("change", "named"),
    [
        (_set(("own", 0), "5"), "brain.own[0]: a weight must be a finite number, got '5'"),
        (_set(("own", 0), True), "brain.own[0]: a weight must be a finite number, got True"),
        (_set(("own",), {"0": 1, "1": 2}), "brain.own: must be a list, got dict"),
        (_set(("coupling", 0, 0), lambda i: i + 0.9), "brain.coupling[0][0]: an oscillator index"),
        (_set(("coupling", 0, 1), lambda j: j + 0.7), "brain.coupling[0][1]: an oscillator index"),
        (_set(("coupling", 0, 1), lambda j: bool(j)), "brain.coupling[0][1]: an oscillator index"),
        (_set(("coupling", 0, 2), "0.5"), "brain.coupling[0][2]: a weight must be a finite"),
        (_set(("coupling", 0), lambda c: c[:2]), "brain.coupling[0]: must be [i, j, w]"),
        (_set(("bias",), 1.0), "brain: unknown key(s) ['bias']; allowed: own, coupling"),
    ],
)
def test_robot_json_types_are_exact(tmp_path, capsys, change, named) -> None:
    """Each brain is the valid one with one value of the wrong type, which was coerced ("5" →
    5.0, true → 1.0, {"0": 1, "1": 2} → [0.0, 1.0], indices 0.9 and 1.7 → 0 and 1) or
    ignored (an unknown key)."""
    brain = _brain(BODY)
    assert len(brain["own"]) == 2 and len(brain["coupling"]) == 1
    robot = tmp_path / "robot.json"
    robot.write_text(json.dumps({"body": BODY, "brain": change(brain)}))
    _refused(capsys, "simulate", str(robot), "--seconds", "0.5", match=f"{robot}: {named}")


def test_body_orientation_is_an_integer(tmp_path, capsys) -> None:
    body = tmp_path / "body.json"
    body.write_text(
        json.dumps({"type": "core", "children": {"front": {"type": "hinge", "orientation": 90.0}}})
    )
    _refused(capsys, "describe", str(body), match="children.front: orientation must be 0 or 90")


# -- one validation for each value, wherever it enters ----------------------------------------


def _schema_node(key: str) -> dict:
    schema = config_schema()
    props = schema["properties"]
    head, *rest = key.split(".")
    if head == "terrains":
        return schema["$defs"]["terrain"]["then"]["properties"][rest[-1]]
    if head == "conditions":
        return schema["$defs"]["linear_actuator"]["properties"][rest[-1]]
    if head == "seeds[*]":
        return props["seeds"]["items"]
    node = props[head]
    for name in rest:
        node = node["properties"][name]
    return node


@pytest.mark.parametrize("key", sorted(limits.BOUNDS))
def test_the_schema_states_the_bounds_of_evomorph_limits(key) -> None:
    """The config schema and the CLI flags (which check `evomorph.limits`) allow the same."""
    bound, node = limits.BOUNDS[key], _schema_node(key)
    assert ("integer" if bound.integer else "number") in np.atleast_1d(node["type"])
    low = node.get("exclusiveMinimum", node.get("minimum"))
    high = node.get("exclusiveMaximum", node.get("maximum"))
    assert (low, "exclusiveMinimum" in node) == (bound.low, bound.open_low)
    assert (high, "exclusiveMaximum" in node) == (bound.high, bound.open_high)


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["--la-force", "-1"], "argument --la-force: -1 is not allowed"),  # was accepted
        (["--la-force", "-5"], "argument --la-force: -5 is not allowed"),  # crashed in MuJoCo
        (["--la-force", "1e6"], "allowed: a finite number > 0 and <= 1000 (N)"),
        (["--la-mass", "0"], "argument --la-mass: 0 is not allowed"),
        (["--la-stroke", "0.2"], "--la-*: linear actuator stroke_m: 0.2 m is longer than its"),
        (["--seconds", "1e9"], "argument --seconds: 1e9 is not allowed"),  # asked for 119 GiB
        (["--timestep", "1e-8"], "argument --timestep: 1e-8 is not allowed"),  # hung
        (["--timestep", "0.1"], "allowed: a finite number >= 0.0001 and <= 0.05 (s)"),
        (["--threads", "0"], "argument --threads: 0 is not allowed"),
        (["--random-brain", "-1"], "argument --random-brain: -1 is not allowed"),
    ],
)
def test_simulate_flags_obey_the_config_bounds(tmp_path, capsys, argv, named) -> None:
    robot = tmp_path / "robot.json"
    robot.write_text(json.dumps({"body": LA_BODY, "brain": _brain(LA_BODY)}))
    _refused(capsys, "simulate", str(robot), *argv, match=named)


def test_flags_and_the_config_do_not_mix_silently(tmp_path, capsys) -> None:
    robot = tmp_path / "robot.json"
    robot.write_text(json.dumps({"body": LA_BODY, "brain": _brain(LA_BODY)}))
    config = tmp_path / "fast.yaml"
    config.write_text(TINY.read_text().replace("seconds: 1.0", "seconds: 1.0\n  control_hz: 50"))
    given = ["simulate", str(robot), "--config", str(config), "--condition", "plain_la"]
    _refused(capsys, *given, "--la-force", "5", match="--la-force: not with --config")
    # each flag within its bounds, but a 0.05 s step is slower than the config's 50 Hz control
    _refused(
        capsys,
        *given,
        "--timestep",
        "0.05",
        "--seconds",
        "1",
        match="--seconds 1 --timestep 0.05: simulation.control_hz: 50 Hz is faster than the "
        "physics steps; allowed: at most 1 / timestep_s = 20 Hz",
    )


@pytest.mark.parametrize(
    ("spec", "named"),
    [
        ('{"kind": "plain", "size_m": 3}', "kind 'plain' (a flat plane) takes no size_m"),
        ('{"kind": "plain", "roughness": 2}', "takes no roughness"),
        ('{"kind": "plain", "seed": 4}', "takes no seed"),
        ('{"kind": "reference", "seed": 4}', "kind 'reference' (the study's hills mesh)"),
        ('{"kind": "rough", "size_m": 2000}', "--spec: size_m: 2000 is not allowed"),
        ('{"kind": "rough", "spacing_m": 0.001}', "--spec: spacing_m: 0.001 is not allowed"),
        ('{"kind": "rough", "size_m": 64, "spacing_m": 0.01}', "vertices"),
        ('{"kind": "rough", "size_m": 4.03}', "must be a multiple (>= 2)"),
        ('{"kind": "rough", "seed": -1}', "--spec: seed: -1 is not allowed"),
        ('{"kind": "rough", "seed": true}', "--spec: seed: True is not allowed"),
    ],
)
def test_terrain_specs_are_checked_and_never_ignored(tmp_path, capsys, spec, named) -> None:
    out = tmp_path / "t.npz"
    _refused(capsys, "terrain", "--spec", spec, str(out), match=named)
    assert not out.exists()


# -- physical and resource bounds --------------------------------------------------------------


def test_time_step_and_rates_are_bounded_with_the_right_key_named() -> None:
    with pytest.raises(InputError, match="simulation.timestep_s: 1e-08 is not allowed"):
        SimulationSettings(timestep_s=1e-8)
    with pytest.raises(InputError, match="simulation.control_hz: 1000000000.0 is not allowed"):
        SimulationSettings(control_hz=1e9)
    # within the bounds of each key, but faster than the steps: control_hz is named, and why
    with pytest.raises(
        InputError,
        match=r"simulation.control_hz: 500.0 Hz is faster than the physics steps; "
        r"allowed: at most 1 / timestep_s = 200 Hz",
    ):
        SimulationSettings(control_hz=500.0)
    cfg = _tiny()
    cfg["simulation"]["control_hz"] = 1e9
    assert "config key simulation.control_hz: 1000000000.0 is greater than the maximum" in (
        _config_error(cfg)
    )
    cfg["simulation"]["control_hz"] = 500.0  # within the key's bounds, not the step's
    assert "config key simulation.control_hz: 500.0 Hz is faster than the physics steps" in (
        _config_error(cfg)
    )


def test_an_episode_that_would_not_fit_in_memory_is_refused_before_it_starts() -> None:
    settings = dict(seconds=600.0, timestep_s=1e-4, control_hz=1e4, sample_hz=1e4)
    with pytest.raises(InputError, match=r"would need about \d\.\d GiB of memory, more than the"):
        SimulationSettings(**settings)
    cfg = _tiny()
    cfg["simulation"].update(settings)
    assert "config key simulation: an episode of 600 s with control_hz 10000" in _config_error(cfg)


def test_the_memory_estimate_of_an_episode_covers_what_it_uses() -> None:
    """The estimate is an upper bound of the measured peak, and not a loose one."""
    settings = SimulationSettings(seconds=20.0, timestep_s=1e-3, control_hz=1000, sample_hz=500)
    robot = robot_from_dict({"body": BODY, "brain": _brain(BODY)})
    prepared = prepare(robot, plain_terrain(), settings)
    tracemalloc.start()
    run_episode(prepare(robot, plain_terrain(), settings), settings)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert not isinstance(prepared, str)
    estimate = settings.memory_bytes()  # for MAX_MODULES - 1 actuators; this robot has 2
    assert peak < estimate < 4 * peak + 2**20, (peak, estimate)
    assert MAX_MODULES - 1 > 2


def test_the_memory_estimate_of_a_terrain_covers_what_it_uses(tmp_path) -> None:
    from evomorph.sim.terrain import grid_memory_bytes, terrain_statistics

    tracemalloc.start()
    terrain = rough_terrain(size_m=8.0, seed=1, spacing_m=0.03125)
    terrain_statistics(terrain)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    ny, nx = terrain.shape
    assert peak < grid_memory_bytes(nx, ny, terrain.spacing_m), peak


@pytest.mark.parametrize(
    ("section", "key", "value", "named"),
    [
        ("evolution", "population_size", 10**8, "evolution.population_size"),  # hung
        ("evolution", "offspring_size", 10**6, "evolution.offspring_size"),
        ("evolution", "initial_mutations", 10**5, "evolution.initial_mutations"),
        ("evolution", "generations", 10**30, "evolution.generations"),
        ("simulation", "seconds", 1e9, "simulation.seconds"),
        ("simulation", "timestep_s", 1e-8, "simulation.timestep_s"),
    ],
)
def test_config_resource_bounds(section, key, value, named) -> None:
    cfg = _tiny()
    cfg[section][key] = value
    assert f"config key {named}: {value!r} is greater" in _config_error(cfg) or (
        f"config key {named}: {value!r} is less" in _config_error(cfg)
    )


@pytest.mark.parametrize(
    ("change", "named"),
    [
        ({"size_m": 2000.0}, "terrains.rough.size_m: 2000.0 is greater than the maximum of 64"),
        ({"size_m": 4.03}, "terrains.rough: size_m (4.03) must be a multiple"),
        ({"spacing_m": 0.5}, "terrains.rough.spacing_m: 0.5 is greater than the maximum of 0.125"),
        ({"size_m": 64.0, "spacing_m": 0.01}, "terrains.rough: the grid would have 6401 × 6401"),
        ({"roughness": 1e308}, "terrains.rough.roughness: 1e+308 is greater than the maximum"),
    ],
)
def test_terrain_config_checks_run_when_the_config_loads(change, named) -> None:
    cfg = _tiny()
    cfg["terrains"]["rough"].update(change)
    assert f"config key {named}" in _config_error(cfg)


def test_plain_terrains_take_no_parameters_in_the_config_either() -> None:
    cfg = _tiny()
    cfg["terrains"]["plain"]["size_m"] = 3.0
    assert "kind 'plain' takes no other key" in _config_error(cfg)


@pytest.mark.parametrize(
    ("la", "named"),
    [
        ({"stroke_m": 0.1}, "stroke_m: 0.1 m is longer than its length_m 0.059 m"),
        ({"length_m": 0.1, "stroke_m": 0.1}, None),  # the paper's 10 cm LA
        ({"mass_kg": 1e6}, "conditions.plain_la.linear_actuator.mass_kg: 1000000.0 is greater"),
        ({"force_n": -5.0}, "conditions.plain_la.linear_actuator.force_n: -5.0 is less than"),
    ],
)
def test_linear_actuator_bounds(la, named) -> None:
    cfg = _tiny()
    cfg["conditions"]["plain_la"]["linear_actuator"] = la
    if named is None:
        study_config_from_dict(cfg)
    else:
        assert named in _config_error(cfg)


def test_the_shipped_and_test_configs_are_within_the_bounds() -> None:
    for path in [*sorted((ROOT / "config").glob("*.yaml")), TINY]:
        load_study_config(path)
    paper = (ROOT / "config" / "paper.yaml").read_text()
    # the commented examples too: the stronger LA, the 10 cm LA and the roughness sweep
    assert "#     length_m: 0.10\n  #     stroke_m: 0.10\n  #     mass_kg: 0.0717" in paper
    limits.check("conditions.*.linear_actuator.mass_kg", 0.0717)
    DEFAULT_CATALOGUE.with_linear_actuator(length_m=0.10, stroke_m=0.10, mass_kg=0.0717)
    DEFAULT_CATALOGUE.with_linear_actuator(max_force_n=2.0)
    for roughness in (0.5, 2.0):
        TerrainSpec(kind="rough", roughness=roughness)


# -- terrain files -----------------------------------------------------------------------------


def _rewrite_npz(path: Path, **changes) -> None:
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["metadata"]))
    for key, value in changes.pop("meta", {}).items():
        meta[key] = value
    arrays["metadata"] = np.array(json.dumps(meta))
    for key, value in changes.items():
        if value is None:
            arrays.pop(key)
        else:
            arrays[key] = value
    np.savez(path, **arrays)


@pytest.mark.parametrize(
    ("changes", "named"),
    [
        ({"heights_m": None}, "not an evomorph terrain (missing ['heights_m'])"),
        ({"heights_m": np.zeros((1, 17)), "meta": {"shape": [1, 17]}}, "at least 2 × 2"),
        ({"meta": {"spec": {"kind": "rough", "size_m": 1.0, "seed": 1}}}, "describes a 9 × 9"),
        ({"meta": {"shape": [9, 9]}}, "metadata shape [9, 9] does not match heights_m [17, 17]"),
        ({"spacing_m": np.float64(0.0625)}, "0.125 m, but heights_m is 17 × 17 spaced 0.0625"),
        ({"heights_m": np.full((17, 17), np.nan)}, "heights_m contains NaN or infinite values"),
        ({"heights_m": np.full((17, 17), 100.0)}, "heights_m reaches 100 m; allowed: |height|"),
        ({"meta": {"spec": {"kind": "rough", "roughness": "5"}}}, "spec: roughness: '5' is not"),
        ({"meta": {"spec": {"kind": "hills"}}}, "metadata spec: terrain kind must be one of"),
        ({"meta": {"spec": None}}, "metadata spec: a terrain spec is an object with the key kind"),
        ({"metadata": np.array('{"format": "evomorph.terrain/2", "spec": NaN}')}, "NaN"),
        # a grid 10^28 m away, which made the environments figure's 3-D axes singular
        ({"meta": {"origin_m": [-0.5, 1e28]}}, "allowed: x and y within ±64 m of the world"),
    ],
)
def test_terrain_files_are_validated_on_load(tmp_path, capsys, changes, named) -> None:
    path = tmp_path / "t.npz"
    save_terrain(rough_terrain(size_m=2.0, seed=1), path)
    _rewrite_npz(path, **changes)
    with pytest.raises(InputError) as info:
        load_terrain(path)
    assert str(info.value).startswith(f"terrain file {path}: ") and named in str(info.value)
    robot = tmp_path / "robot.json"
    robot.write_text(json.dumps({"body": BODY, "brain": _brain(BODY)}))
    _refused(capsys, "simulate", str(robot), "--terrain", str(path), match=named)


def test_a_plain_terrain_file_is_the_zero_grid(tmp_path) -> None:
    path = tmp_path / "p.npz"
    save_terrain(plain_terrain(), path)
    _rewrite_npz(path, heights_m=np.ones((1, 1)))
    with pytest.raises(InputError, match="a plain terrain is the 1 × 1 zero grid"):
        load_terrain(path)


# -- analysis inputs ---------------------------------------------------------------------------


@pytest.fixture
def tables(tmp_path: Path) -> dict[str, str]:
    sources = []
    for c in ("a", "b"):
        for i, s in enumerate((3, 5, 7)):
            path = write_run(tmp_path / c / f"seed_{s}", s + len(c), shift=0.2 * (c == "b"))
            sources.append(RunSource(condition=c, seed=s, seed_index=i, history=path))
    runs, progression = aggregate_runs(sources)
    write_csv_atomic(runs, tmp_path / "runs.csv")
    write_csv_atomic(progression, tmp_path / "progression.csv")
    return {
        "runs": str(tmp_path / "runs.csv"),
        "progression": str(tmp_path / "progression.csv"),
        "dir": str(tmp_path),
        "history": str(sources[0].history),
    }


def _stats_args(tables, *extra: str) -> list[str]:
    d = tables["dir"]
    return [
        "stats",
        "--runs",
        tables["runs"],
        "--out-csv",
        f"{d}/s.csv",
        "--out-md",
        f"{d}/s.md",
        "--out-tex",
        f"{d}/s.tex",
        *extra,
    ]


def test_stats_refuses_a_condition_against_itself_and_a_bad_alpha(tables, capsys) -> None:
    _refused(
        capsys,
        *_stats_args(tables, "--conditions", "a", "a"),
        match="--conditions a a: compares a condition with itself",
    )
    for alpha in ("0", "1", "1.5", "nan", "-0.1"):
        _refused(
            capsys,
            *_stats_args(tables, "--conditions", "a", "b", "--alpha", alpha),
            match=f"argument --alpha: {alpha} is not allowed; allowed: a finite number > 0 and < 1",
        )
    assert _cli(capsys, *_stats_args(tables, "--conditions", "a", "b", "--alpha", "0.01"))[0] == 0


def test_aggregate_refuses_one_file_under_two_seeds(tables, capsys) -> None:
    h = tables["history"]
    d = tables["dir"]
    _refused(
        capsys,
        "aggregate",
        "--run",
        "a",
        "3",
        "0",
        h,
        "--run",
        "a",
        "5",
        "1",
        h,
        "--out-runs",
        f"{d}/r.csv",
        "--out-progression",
        f"{d}/p.csv",
        match=f"{h}: listed for two runs (a seed 3 and a seed 5)",
    )
    _refused(
        capsys,
        "aggregate",
        "--run",
        "a",
        "3",
        "-1",
        h,
        "--out-runs",
        f"{d}/r.csv",
        "--out-progression",
        f"{d}/p.csv",
        match="run a seed 3: the seed index must be an integer >= 0, got -1",
    )


@pytest.mark.parametrize(
    ("change", "named"),
    [
        (lambda h: h.assign(generation=h["generation"] + 0.5), "column generation must hold int"),
        (lambda h: h.assign(generation=h["generation"] - 1), "column generation must be >= 0"),
        (lambda h: h.assign(fitness=h["fitness"].astype(str)), "column fitness must hold numbers"),
        (lambda h: h.assign(branching=h["branching"].astype(str)), "column branching must hold"),
        (lambda h: h.assign(size=h["size"] > 3), "column size must hold numbers, not bool"),
    ],
)
def test_aggregate_refuses_bad_history_columns(tmp_path, capsys, change, named) -> None:
    path = tmp_path / "history.parquet"
    change(history(1)).to_parquet(path)
    _refused(
        capsys,
        "aggregate",
        "--run",
        "a",
        "1",
        "0",
        str(path),
        "--out-runs",
        str(tmp_path / "r.csv"),
        "--out-progression",
        str(tmp_path / "p.csv"),
        match=f"{path}: {named}",
    )


def test_figures_refuse_a_table_of_the_wrong_kind(tables, capsys) -> None:
    out = str(Path(tables["dir"]) / "f.png")
    _refused(
        capsys,
        "figures",
        "descriptors",
        "--runs",
        tables["progression"],
        "--conditions",
        "a",
        "b",
        "--out",
        out,
        match="several rows for one run (a progression table?); expected a runs table",
    )
    _refused(
        capsys,
        "figures",
        "progression",
        "--progression",
        tables["runs"],
        "--conditions",
        "a",
        "b",
        "--out",
        out,
        match="(a runs table?); expected a progression table",
    )
    stats = _stats_args(tables, "--conditions", "a", "b")
    assert _cli(capsys, *stats)[0] == 0
    _refused(
        capsys,
        "figures",
        "descriptors",
        "--runs",
        f"{tables['dir']}/s.csv",
        "--conditions",
        "a",
        "b",
        "--out",
        out,
        match="missing column(s) condition, seed, seed_index",
    )
    _refused(
        capsys,
        "compare-paper",
        "--stats",
        tables["runs"],
        "--conditions",
        "a",
        "b",
        "--out-csv",
        f"{tables['dir']}/c.csv",
        "--out-md",
        f"{tables['dir']}/c.md",
        match="expected a statistics table (evomorph stats --out-csv)",
    )


# -- encoding and paths ------------------------------------------------------------------------

ENCODINGS = {
    "binary": bytes(range(256)),
    "latin-1": '{"type": "core", "note": "façade"}'.encode("latin-1"),
    "utf-16": '{"type": "core"}'.encode("utf-16"),
}


@pytest.mark.parametrize("encoding", sorted(ENCODINGS))
def test_non_utf8_input_is_a_clean_error_everywhere(tmp_path, capsys, encoding) -> None:
    path = tmp_path / "input"
    path.write_bytes(ENCODINGS[encoding])
    p = str(path)
    d = tmp_path
    for argv in (
        ["describe", p],
        ["draw", p, str(d / "o.png")],
        ["simulate", p],
        ["check-config", p],
        ["evolve", "--config", p, "--condition", "x", "--seed", "1", "--out", str(d / "run")],
        ["figures", "best", "--best", "1", p, "--out", str(d / "b.png")],
        ["render", p, str(d / "o.png")],
    ):
        err = _refused(capsys, *argv, match=f"{p}: not UTF-8 text (byte 0x")
        assert argv[0] in err
    assert sorted(q.name for q in tmp_path.iterdir()) == ["input"]


def test_an_output_path_that_is_a_folder_is_a_clean_error(tmp_path, capsys) -> None:
    body = tmp_path / "body.json"
    body.write_text(json.dumps(BODY))
    folder = tmp_path / "out.png"
    folder.mkdir()
    _refused(capsys, "draw", str(body), str(folder), match=f"{folder}: is a folder")
    npz = tmp_path / "t.npz"
    npz.mkdir()
    plain = '{"kind": "plain"}'
    _refused(capsys, "terrain", "--spec", plain, str(npz), match=f"{npz}: is a folder")
    _refused(capsys, "describe", str(tmp_path), match=f"{tmp_path}: is a folder, not a file")


def test_a_model_mujoco_cannot_compile_is_an_invalid_robot_and_the_batch_goes_on() -> None:
    # a negative force range, which the config's bounds never let through, on evomorph's
    # earlier position servo (the velocity servo has no force range to refuse)
    earlier = catalogue_for(())
    la = dataclasses.replace(earlier.linear_actuator, max_force_n=-5.0)
    settings = SimulationSettings(
        seconds=0.5,
        catalogue=dataclasses.replace(earlier, linear_actuator=la),
        reference=NONE,
    )
    robots = [robot_from_dict({"body": b, "brain": _brain(b)}) for b in (LA_BODY, BODY)]
    with Evaluator(plain_terrain(), settings) as evaluator:
        bad, good = evaluator.evaluate(robots)
    assert not bad.valid and bad.fitness == -math.inf
    assert bad.reason.startswith("MuJoCo cannot compile the robot: ")
    assert "\n" not in bad.reason
    assert good.valid


# -- Snakemake's --config ----------------------------------------------------------------------


def test_config_overrides_get_yaml_types() -> None:
    """What Snakemake's parse_config gives for ``--config analysis='{alpha: 0.01}' seeds=[1]
    threads=2 title=x`` (its base loader reads nested scalars as strings)."""
    parsed = {"analysis": {"alpha": "0.01"}, "seeds": ["1"], "threads": 2, "x": "07"}
    args = ["analysis={alpha: 0.01}", "seeds=[1]", "threads=2", "x='07'"]
    typed = typed_config_overrides(parsed, args)
    assert typed == {"analysis": {"alpha": 0.01}, "seeds": [1], "threads": 2, "x": "07"}
    cfg = merge_config(_tiny(), {k: v for k, v in typed.items() if k != "x"})
    assert cfg["analysis"] == {"alpha": 0.01, "best_per_condition": 2}
    assert study_config_from_dict(cfg).analysis.alpha == 0.01
    with pytest.raises(InputError, match="--config analysis: malformed YAML: .*duplicate key"):
        typed_config_overrides(parsed, ["analysis={alpha: 1, alpha: 2}"])
