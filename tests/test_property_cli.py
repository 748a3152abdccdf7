"""Property test of the command line: random mutations of valid body, robot, config and terrain
files, fed to the commands that read them. Every run ends with exit status 0 and valid output
(strict JSON lines, the files it names), or exit status 2 with one line on stderr and nothing
on stdout; never a traceback (an exception out of `evomorph.cli.main` fails the test).

Bounded and deterministic (derandomized, no example database): about half a minute in all.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import logging
import math
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from evomorph.body.grid import place
from evomorph.body.tree import parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.cli import main
from evomorph.config import load_study_config
from evomorph.errors import InputError
from evomorph.files import parse_json
from evomorph.sim.terrain import rough_terrain, save_terrain
from evomorph.viz.gl import gl_available

BODY = {
    "type": "core",
    "children": {
        "front": {"type": "hinge", "orientation": 90, "children": {"front": {"type": "brick"}}},
        "left": {"type": "linear_actuator"},
    },
}
ROBOT = {
    "body": BODY,
    "brain": CpgWeights.random(place(parse_body(BODY)), np.random.default_rng(1)).to_dict(),
}
#: A study that evolves in well under a second: 2 + 1 evaluations of 0.2 s.
CONFIG = {
    "seeds": [1],
    "evolution": {"population_size": 2, "offspring_size": 1, "generations": 1},
    "simulation": {"seconds": 0.2, "target_angle_deg": 60.0, "fitness_cap": 50.0},
    "terrains": {"flat": {"kind": "plain"}, "hills": {"kind": "rough", "size_m": 1.0, "seed": 2}},
    "conditions": {
        "la": {"terrain": "flat", "modules": ["brick", "hinge", "linear_actuator"]},
        "rough": {"terrain": "hills", "linear_actuator": {"force_n": 2.0}},
    },
    "experiments": {"e": {"conditions": ["la", "rough"]}},
    "analysis": {"alpha": 0.05},
}

#: Values a mutation puts in place of a valid one: wrong types, non-finite and huge numbers,
#: values out of every bound, and a few that are valid somewhere (never an expensive one).
NASTY = [
    math.nan,
    math.inf,
    -math.inf,
    1e308,
    -1,
    0,
    0.5,
    1,
    2,
    10**30,
    -(10**30),
    0.9,
    "5",
    "",
    "core",
    "brick",
    True,
    False,
    None,
    [],
    {},
    [1, 2],
    {"type": "core"},
]
TEXT_NOISE = list("{}[],:\"'\n\t #&*!|>-?%@\\0123456789.eE") + ["\x00", "é", "\ufeff"]

SETTINGS = settings(
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _paths(data: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix]
    if isinstance(data, dict):
        for key, value in data.items():
            out += _paths(value, (*prefix, key))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            out += _paths(value, (*prefix, i))
    return out


def _get(data: Any, path: tuple) -> Any:
    for key in path:
        data = data[key]
    return data


def _dumps(data: Any, fmt: str) -> str:
    if fmt == "json":
        return json.dumps(data)
    return yaml.safe_dump(data, sort_keys=False)


@st.composite
def _mutated(draw, valid: Any, fmt: str) -> bytes:
    """The text of ``valid`` (JSON or YAML) after one random mutation."""
    data = copy.deepcopy(valid)
    how = draw(st.sampled_from(["tweak", "replace", "delete", "add", "twice", "text", "encoding"]))
    paths = _paths(data)
    numbers = [
        p
        for p in paths
        if isinstance(_get(data, p), int | float) and type(_get(data, p)) is not bool
    ]
    if how == "tweak" and numbers:  # a nearby number, often still valid
        path = draw(st.sampled_from(numbers))
        v = _get(data, path)
        _get(data, path[:-1])[path[-1]] = draw(st.sampled_from([v * 2, v + 1, v - 1, -v, 0, v / 2]))
    elif how == "replace":
        path = draw(st.sampled_from(paths))
        value = draw(st.sampled_from(NASTY) | st.floats() | st.integers() | st.text(max_size=4))
        if not path:
            data = value
        else:
            _get(data, path[:-1])[path[-1]] = value
    elif how == "delete":
        path = draw(st.sampled_from([p for p in paths if p]))
        parent = _get(data, path[:-1])
        del parent[path[-1]]
    elif how == "add":
        mappings = [p for p in paths if isinstance(_get(data, p), dict)]
        node = _get(data, draw(st.sampled_from(mappings)))
        key = draw(
            st.sampled_from(["extra", "type", "own", "kind", "seconds"]) | st.text(max_size=3)
        )
        node[key] = draw(st.sampled_from(NASTY))
    text = _dumps(data, fmt)
    if how == "twice":  # one key given twice in one mapping
        if fmt == "json":
            starts = [i for i in range(len(text) - 1) if text[i : i + 2] == '{"']
            if starts:
                i = draw(st.sampled_from(starts)) + 1
                key = text[i : text.index('"', i + 1) + 1]
                text = f"{text[:i]}{key}: 0, {text[i:]}"
        else:
            lines = text.splitlines()
            keyed = [i for i, line in enumerate(lines) if ":" in line and not line.startswith("-")]
            i = draw(st.sampled_from(keyed))
            lines.insert(i + 1, lines[i].split(":")[0] + ": 1")
            text = "\n".join(lines) + "\n"
    elif how == "text":
        for _ in range(draw(st.integers(1, 3))):
            i = draw(st.integers(0, len(text)))
            j = draw(st.integers(i, min(len(text), i + 3)))
            text = text[:i] + draw(st.sampled_from([*TEXT_NOISE, ""])) + text[j:]
    elif how == "encoding":
        encoding = draw(st.sampled_from(["latin-1", "utf-16", "bytes"]))
        if encoding == "bytes":
            return draw(st.binary(min_size=1, max_size=64))
        i = draw(st.integers(0, len(text)))
        return (text[:i] + "é" + text[i:]).encode(encoding, errors="replace")
    return text.encode("utf-8", errors="surrogatepass")


def _run(argv: list[str]) -> tuple[int, str, str]:
    """`main(argv)` with stdout and stderr captured, and the root logger free of handlers, so
    that ``evolve``'s log lines go to the captured stderr as they would in a shell."""
    root = logging.getLogger()
    handlers, level = root.handlers[:], root.level
    root.handlers.clear()
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    finally:
        root.handlers[:] = handlers
        root.setLevel(level)
    return code, out.getvalue(), err.getvalue()


def _check(argv: list[str], outputs: tuple[Path, ...] = ()) -> int:
    code, out, err = _run(argv)
    assert "Traceback" not in err, err
    assert code in (0, 2), (code, out, err)
    if code == 2:
        assert out == "", out
        assert len(err.splitlines()) == 1 and err.startswith("evomorph "), err
    else:
        for line in out.splitlines():
            parse_json(line)  # strict: no NaN, no Infinity, no key twice
        for path in outputs:
            assert path.is_file() and path.stat().st_size > 0, path
    return code


def _with_file(content: bytes, name: str, body: Callable[[Path, Path], None]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path = folder / name
        path.write_bytes(content)
        body(folder, path)


@settings(SETTINGS, max_examples=300)
@given(content=_mutated(BODY, "json"))
def test_describe_and_draw_mutated_bodies(content: bytes) -> None:
    def run(folder: Path, path: Path) -> None:
        if _check(["describe", str(path)]) == 0:
            png = folder / "body.png"
            _check(["draw", str(path), str(png)], (png,))

    _with_file(content, "body.json", run)


@settings(SETTINGS, max_examples=300)
@given(content=_mutated(ROBOT, "json"))
def test_simulate_mutated_robots(content: bytes) -> None:
    _with_file(
        content,
        "robot.json",
        lambda folder, path: _check(["simulate", str(path), "--seconds", "0.2"]),
    )


@settings(SETTINGS, max_examples=60)
@given(content=_mutated({**ROBOT, "fitness": 1.5}, "json"))
def test_figures_best_of_mutated_robots(content: bytes) -> None:
    def run(folder: Path, path: Path) -> None:
        png = folder / "best.png"
        _check(["figures", "best", "--best", "1", str(path), "--out", str(png)], (png,))

    _with_file(content, "robot.json", run)


@settings(SETTINGS, max_examples=300)
@given(content=_mutated(CONFIG, "yaml"))
def test_check_config_on_mutated_configs(content: bytes) -> None:
    _with_file(content, "config.yaml", lambda folder, path: _check(["check-config", str(path)]))


@settings(SETTINGS, max_examples=100)
@given(content=_mutated(CONFIG, "yaml"), condition=st.sampled_from(["la", "rough"]))
def test_simulate_with_mutated_configs(content: bytes, condition: str) -> None:
    def run(folder: Path, path: Path) -> None:
        robot = folder / "robot.json"
        robot.write_text(json.dumps(ROBOT))
        _check(["simulate", str(robot), "--config", str(path), "--condition", condition])

    _with_file(content, "config.yaml", run)


def _simulated_seconds(path: Path) -> float:
    """Seconds of simulation one run of the study ``path`` asks for (0 if it is invalid)."""
    try:
        study = load_study_config(path)
    except InputError:
        return 0.0
    ev = study.evolution
    return (ev.population_size + ev.generations * ev.offspring_size) * study.simulation.seconds


@settings(SETTINGS, max_examples=60)
@given(content=_mutated(CONFIG, "yaml"), condition=st.sampled_from(["la", "rough"]))
def test_evolve_mutated_configs(content: bytes, condition: str) -> None:
    def run(folder: Path, path: Path) -> None:
        if _simulated_seconds(path) > 5:  # a valid study, but a long one (e.g. the defaults)
            _check(["check-config", str(path)])
            return
        out = folder / "run"
        argv = ["evolve", "--config", str(path), "--condition", condition, "--seed", "1"]
        if _check([*argv, "--out", str(out)]) == 0:
            for name in ("history.parquet", "final_population.json", "best.json"):
                assert (out / name).is_file()
            parse_json((out / "best.json").read_text())

    _with_file(content, "config.yaml", run)


@pytest.mark.skipif(not gl_available(), reason="needs a headless GL backend (EGL or OSMesa)")
@settings(SETTINGS, max_examples=25)
@given(content=_mutated(ROBOT, "json"))
def test_render_stills_of_mutated_robots(content: bytes) -> None:
    def run(folder: Path, path: Path) -> None:
        png = folder / "still.png"
        _check(["render", str(path), str(png), "--size", "64x48", "--seconds", "0.2"], (png,))

    _with_file(content, "robot.json", run)


def _valid_terrain() -> dict[str, np.ndarray]:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "t.npz"
        save_terrain(rough_terrain(size_m=1.0, seed=2), path)
        with np.load(path) as data:
            return {k: data[k] for k in data.files}


TERRAIN = _valid_terrain()
NASTY_ARRAYS = [
    np.full((9, 9), np.nan),
    np.full((9, 9), 1e6),
    np.zeros((1, 9)),
    np.zeros((9, 9, 2)),
    np.zeros(0),
    np.array(["a", "b"]),
    np.array(-1.0),
    np.array(0.0),
    np.array([0.125, 0.125]),
    np.array(np.inf),
    np.zeros((3, 3)),
]


@st.composite
def _mutated_terrain(draw) -> bytes:
    arrays = dict(TERRAIN)
    how = draw(st.sampled_from(["array", "drop", "metadata", "bytes"]))
    if how == "array":
        arrays[draw(st.sampled_from(sorted(arrays)))] = draw(st.sampled_from(NASTY_ARRAYS))
    elif how == "drop":
        del arrays[draw(st.sampled_from(sorted(arrays)))]
    elif how == "metadata":
        meta = json.loads(str(arrays["metadata"]))
        text = draw(_mutated(meta, "json")).decode("utf-8", errors="replace")
        arrays["metadata"] = np.array(text)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    data = bytearray(buffer.getvalue())
    if how == "bytes":
        for _ in range(draw(st.integers(1, 4))):
            i = draw(st.integers(0, len(data) - 1))
            data[i] = draw(st.integers(0, 255))
        data = data[: draw(st.integers(1, len(data)))]
    return bytes(data)


@settings(SETTINGS, max_examples=200)
@given(content=_mutated_terrain())
def test_simulate_on_mutated_terrain_files(content: bytes) -> None:
    def run(folder: Path, path: Path) -> None:
        robot = folder / "robot.json"
        robot.write_text(json.dumps(ROBOT))
        _check(["simulate", str(robot), "--terrain", str(path), "--seconds", "0.2"])

    _with_file(content, "terrain.npz", run)


@settings(SETTINGS, max_examples=40)
@given(content=_mutated_terrain())
def test_figures_environments_of_mutated_terrain_files(content: bytes) -> None:
    def run(folder: Path, path: Path) -> None:
        png = folder / "env.png"
        argv = ["figures", "environments", "--terrain", "t", str(path), "--out", str(png)]
        _check([*argv, "--renderer", "matplotlib"], (png,))

    _with_file(content, "terrain.npz", run)


def test_the_unmutated_files_run() -> None:
    """The property tests start from files that work."""
    for content, name, argv in (
        (json.dumps(BODY).encode(), "b.json", ["describe"]),
        (json.dumps(ROBOT).encode(), "r.json", ["simulate", "--seconds", "0.2"]),
        (yaml.safe_dump(CONFIG).encode(), "c.yaml", ["check-config"]),
    ):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / name
            path.write_bytes(content)
            assert _run([argv[0], str(path), *argv[1:]])[0] == 0
