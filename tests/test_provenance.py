"""Provenance: the software a run records (evomorph, its git commit, Python, MuJoCo, neat-python,
numpy, scipy, the platform), the checkout it is read from, and how a run records it: in
final_population.json and the state, never in its identity (a run resumes under other
software and lists both)."""

from __future__ import annotations

import json
import platform
import shutil
import subprocess
from pathlib import Path

import mujoco
import numpy
import pytest
import scipy

import evomorph
from evomorph.errors import InputError
from evomorph.evolution import EvolutionSettings, evolve, provenance
from evomorph.evolution.provenance import FIELDS, checkout_state, software

ROOT = Path(__file__).resolve().parents[1]
needs_git = pytest.mark.skipif(shutil.which("git") is None, reason="needs git")


def test_software_names_the_versions_of_this_process() -> None:
    s = software()
    assert tuple(s) == FIELDS
    assert s["evomorph"] == evomorph.__version__
    assert s["python"] == platform.python_version()
    assert s["mujoco"] == mujoco.__version__
    assert s["numpy"] == numpy.__version__ and s["scipy"] == scipy.__version__
    assert s["neat-python"] is not None and s["platform"] == platform.platform()
    json.dumps(s)  # JSON-ready
    assert software() == s  # the same process, the same record


def _git(repo: Path, *args: str) -> str:
    done = subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def _repo(tmp_path: Path, layout: str) -> Path:
    repo = tmp_path / "repo"
    package = repo / layout
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("x = 1\n")
    _git(repo, "init", "-q")
    _git(repo, "add", ".")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t.invalid", "commit", "-qm", "one")
    return package


@needs_git
def test_checkout_commit_and_dirty_tree(tmp_path: Path) -> None:
    package = _repo(tmp_path, "src/evomorph")
    head = _git(package, "rev-parse", "HEAD")
    assert checkout_state(package) == (head, False)
    (package.parent.parent / "notes.txt").write_text("untracked\n")
    assert checkout_state(package) == (head, False), "untracked files do not count"
    (package / "__init__.py").write_text("x = 2\n")
    assert checkout_state(package) == (head, True)


@needs_git
def test_no_commit_outside_a_checkout_of_evomorph(tmp_path: Path) -> None:
    # a copy of the package inside some other repository (e.g. a venv in a project)
    assert checkout_state(_repo(tmp_path, "lib/site-packages/evomorph")) == (None, None)
    plain = tmp_path / "plain" / "src" / "evomorph"
    plain.mkdir(parents=True)
    assert checkout_state(plain) == (None, None)


@needs_git
def test_this_checkout_is_recorded_when_running_from_it() -> None:
    package = Path(provenance.__file__).resolve().parents[1]
    if package != ROOT / "src" / "evomorph" or not (ROOT / ".git").exists():
        pytest.skip("evomorph is not imported from this checkout")
    commit, dirty = checkout_state()
    assert commit == _git(ROOT, "rev-parse", "HEAD") and isinstance(dirty, bool)


def _final(run: Path) -> dict:
    return json.loads((run / "final_population.json").read_text())


def test_a_run_records_its_software_and_resumes_under_other_software(
    tmp_path, monkeypatch, size_fitness
):
    settings = EvolutionSettings(population_size=4, offspring_size=2, generations=2, seed=1)
    run = tmp_path / "run"
    calls = []

    def stop_in_generation_2(batch):
        calls.append(len(batch))
        if len(calls) == 3:  # generation 0, 1, then 2
            raise KeyboardInterrupt
        return size_fitness(batch)

    with pytest.raises(KeyboardInterrupt):
        evolve(settings, stop_in_generation_2, run, identity={"condition": "c"})
    here = software()
    state = json.loads((run / "state" / "state.json").read_text())
    assert state["generation"] == 1 and state["software"] == [here]
    assert "software" not in state["identity"]
    # Resumed on a patched Python: not refused, and both recorded (the one that started first).
    patched = {**here, "python": "3.11.99"}
    monkeypatch.setattr("evomorph.evolution.loop.software", lambda: dict(patched))
    assert evolve(settings, size_fitness, run, identity={"condition": "c"}).resumed_from == 1
    final = _final(run)
    assert final["software"] == patched and final["software_history"] == [here, patched]
    assert "software" not in json.dumps(final["evolution"])
    # Running the finished run again, under that software or the first, changes nothing: the
    # outputs name the software that wrote them.
    written = (run / "final_population.json").read_bytes()
    evolve(settings, size_fitness, run, identity={"condition": "c"})
    monkeypatch.setattr("evomorph.evolution.loop.software", lambda: dict(here))
    assert evolve(settings, size_fitness, run, identity={"condition": "c"}).resumed_from == 2
    assert (run / "final_population.json").read_bytes() == written


def test_an_uninterrupted_run_records_one_software(tmp_path, size_fitness) -> None:
    settings = EvolutionSettings(population_size=4, offspring_size=2, generations=1, seed=1)
    evolve(settings, size_fitness, tmp_path / "run", identity={"condition": "c"})
    final = _final(tmp_path / "run")
    assert final["software"] == software() and final["software_history"] == [software()]


def _write_final(path: Path, software: dict | None, history: list | None = None) -> Path:
    data: dict = {"generation": 1, "individuals": []}
    if software is not None:
        data["software"] = software
    if history is not None:
        data["software_history"] = history
    path.write_text(json.dumps(data))
    return path


def test_software_table_and_warnings_by_hand(tmp_path) -> None:
    from evomorph.analysis.software import read_run_software, software_table, software_warnings

    a = dict.fromkeys(FIELDS, "x")
    a.update(git_dirty=False, git_commit=None)
    b = {**a, "numpy": "y"}
    runs = [
        read_run_software("p", 1, _write_final(tmp_path / "1.json", a)),
        read_run_software("p", 2, _write_final(tmp_path / "2.json", a, [b, a])),
        read_run_software("q", 1, _write_final(tmp_path / "3.json", b)),
        read_run_software("r", 1, _write_final(tmp_path / "4.json", None)),  # before provenance
    ]
    table = software_table(runs)
    assert list(table["seed"]) == [1, 2, 1, 1] and list(table["numpy"]) == [
        "x",
        "x",
        "y",
        "unknown",
    ]
    assert list(table["git_dirty"])[:3] == ["false"] * 3 and table["git_commit"][0] == "unknown"
    assert list(table["other_software"]) == [0, 1, 0, 0]
    lines = software_warnings(table, {"e1": ("p", "q"), "e2": ("p", "p")})
    assert lines == [
        "experiment e1: the runs differ in numpy: x (p seed 1, 2); y (q seed 1)",
        "run p seed 2 was resumed under other software than it started with "
        "(software_history in its final_population.json)",
    ]
    assert software_warnings(table.iloc[:2]) == [lines[1]]  # all runs as one group
    # r differs in every field but git_commit (unknown in all four); and p seed 2 was resumed
    assert len(software_warnings(table)) == len(FIELDS) - 1 + 1
    (tmp_path / "bad.json").write_text("[1]")
    with pytest.raises(InputError, match="bad.json: not a final population"):
        read_run_software("p", 1, tmp_path / "bad.json")


def test_aggregate_needs_a_population_per_run(tmp_path, capsys) -> None:
    from synthetic_runs import write_run

    from evomorph.cli import main

    history = write_run(tmp_path / "run", 3, generations=1)
    base = ["aggregate", "--run", "c", "1", "0", str(history)]
    base += ["--out-runs", str(tmp_path / "r.csv"), "--out-progression", str(tmp_path / "p.csv")]
    assert main([*base, "--out-software", str(tmp_path / "s.csv")]) == 2
    assert "no --population for c seed 1" in capsys.readouterr().err
    population = str(tmp_path / "run" / "final_population.json")
    extra = ["--population", "c", "1", population, "--population", "d", "2", population]
    assert main([*base, "--out-software", str(tmp_path / "s.csv"), *extra]) == 2
    assert "--population of a run not given with --run: d seed 2" in capsys.readouterr().err
    assert not (tmp_path / "s.csv").exists() and not (tmp_path / "r.csv").exists()
    assert main([*base, "--out-software", str(tmp_path / "s.csv"), *extra[:4]]) == 0
    assert (tmp_path / "s.csv").read_text().splitlines()[1].startswith("c,1,unknown,")
