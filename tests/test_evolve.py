"""`evomorph evolve` end to end on a tiny study: outputs, determinism (twice, 1 vs 2 threads,
killed with SIGKILL and resumed), refusal of corrupt or foreign state files, replay of the
best robot with `evomorph simulate`, and no linear actuator where a condition forbids it."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import random
import signal
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

from evomorph.body.descriptors import COUNT_NAMES, DESCRIPTOR_NAMES
from evomorph.cli import main
from evomorph.errors import InputError
from evomorph.evolution import EvolutionSettings, evolve, loop
from evomorph.evolution.provenance import software
from evomorph.run_files import RunFiles
from evomorph.sim.diagnostics import COLUMNS as DIAGNOSTIC_COLUMNS

OUTPUTS = ("history.parquet", "evaluations.parquet", "final_population.json", "best.json")
MU, LAMBDA, GENERATIONS = 6, 3, 2


def write_config(
    tmp_path: Path, generations: int = GENERATIONS, *, bugs: tuple[str, ...] = (), **evolution
) -> Path:
    """The tiny study; ``bugs``: its reference bugs; ``evolution``: other keys of its
    evolution section."""
    config = {
        "seeds": [1],
        "threads": 1,
        "reference": {"bugs": list(bugs)},
        "evolution": {
            "population_size": MU,
            "offspring_size": LAMBDA,
            "generations": generations,
            "initial_mutations": 10,
            **evolution,
        },
        "simulation": {"seconds": 2.0},
        "terrains": {
            "flat": {"kind": "plain"},
            "hills": {"kind": "rough", "size_m": 3.0, "seed": 5},
        },
        "conditions": {
            "plain": {"terrain": "flat"},
            "plain_la": {"terrain": "flat", "modules": ["brick", "hinge", "linear_actuator"]},
            "rough": {"terrain": "hills"},
        },
        "experiments": {"e": {"conditions": ["plain", "plain_la"]}},
    }
    path = tmp_path / f"config_{generations}.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def evolve_cli(config: Path, out: Path, *extra: str, condition: str = "plain_la") -> int:
    args = ["evolve", "--config", str(config), "--condition", condition, "--seed", "1"]
    return main([*args, "--out", str(out), *extra])


def outputs(run: Path) -> dict[str, bytes]:
    return {name: (run / name).read_bytes() for name in OUTPUTS}


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[Path, Path]:
    """One uninterrupted run (threads 1) of the tiny config: (config, run directory)."""
    tmp = tmp_path_factory.mktemp("reference")
    config = write_config(tmp)
    assert evolve_cli(config, tmp / "run") == 0
    return config, tmp / "run"


def test_records_have_the_agreed_columns_and_rows(reference):
    _, run = reference
    history = pq.read_table(run / "history.parquet").to_pylist()
    evaluations = pq.read_table(run / "evaluations.parquet").to_pylist()
    morph = [*DESCRIPTOR_NAMES, *COUNT_NAMES]
    assert list(history[0]) == ["generation", "id", "parent1", "parent2", "fitness", *morph]
    assert list(evaluations[0])[:7] == [
        "id", "generation", "parent1", "parent2", "fitness", "valid", "reason"
    ]  # fmt: skip
    assert set(morph) <= set(evaluations[0])
    assert len(history) == MU * (GENERATIONS + 1)
    assert len(evaluations) == MU + LAMBDA * GENERATIONS
    assert [e["id"] for e in evaluations] == list(range(len(evaluations)))
    gen0 = [h for h in history if h["generation"] == 0]
    assert [h["id"] for h in gen0] == list(range(MU))
    assert all(h["parent1"] is None for h in gen0)
    born = {e["id"]: e for e in evaluations}
    for g in range(1, GENERATIONS + 1):
        ids = [h["id"] for h in history if h["generation"] == g]
        assert len(ids) == len(set(ids)) == MU  # survivors are distinct
        alive_before = {h["id"] for h in history if h["generation"] == g - 1}
        offspring = {e["id"] for e in evaluations if e["generation"] == g}
        assert set(ids) <= alive_before | offspring
        for e in evaluations:
            if e["generation"] == g:
                assert e["parent1"] != e["parent2"]
                assert {e["parent1"], e["parent2"]} <= alive_before
    for h in history:
        assert h["fitness"] == born[h["id"]]["fitness"]  # no re-evaluation
    for e in evaluations:
        assert e["valid"] or e["fitness"] == -math.inf
    # the physics diagnostics of each evaluation (docs/method.md §4.6), after the body and brain
    diagnostics = [name for name, _ in DIAGNOSTIC_COLUMNS]
    assert list(evaluations[0])[-len(diagnostics) :] == diagnostics
    ran = [e for e in evaluations if not math.isnan(e["peak_core_speed_m_s"])]
    assert ran  # every robot that reached its episode (an overlap rejects some bodies)
    for e in ran:
        assert json.loads(e["warnings"]) == {} and e["flagged"] == ""
        assert e["start_penetration_m"] == 0.0  # 3 cm above the plain
        assert 0.0 <= e["terrain_penetration_m"] < 0.02 and e["self_penetration_m"] >= 0.0
        assert e["peak_core_speed_m_s"] >= 0.0
    assert any(e["terrain_penetration_m"] > 0.0 for e in ran)  # they touch the ground
    assert any(e["peak_la_speed_m_s"] > 0.0 for e in ran)  # the condition has LAs
    for e in evaluations:
        if math.isnan(e["peak_core_speed_m_s"]):  # rejected before its episode
            assert not e["valid"] and e["flagged"] == "" and e["warnings"] == "{}"
    final = json.loads((run / "final_population.json").read_text())
    assert [i["id"] for i in final["individuals"]] == [
        h["id"] for h in history if h["generation"] == GENERATIONS
    ]
    assert {"body_genome", "brain_genome", "body", "brain"} <= set(final["individuals"][0])
    assert final["best_ever"]["fitness"] == max(e["fitness"] for e in evaluations)
    assert final["best"]["fitness"] == max(
        h["fitness"] for h in history if h["generation"] == GENERATIONS
    )


def test_run_files_name_exactly_the_files_a_finished_run_wrote(reference):
    _, run = reference
    files = RunFiles(root=run)
    written = {p.relative_to(run).as_posix() for p in run.rglob("*") if p.is_file()}
    assert written == {
        "history.parquet",
        "evaluations.parquet",
        "final_population.json",
        "best.json",
        "state/state.json",
        "state/history.jsonl",
        "state/evaluations.jsonl",
        ".evolve.lock",
    }
    named = (
        *files.outputs,
        files.state,
        files.history_journal,
        files.evaluations_journal,
        files.lock,
    )
    assert sorted(p.relative_to(run).as_posix() for p in named) == sorted(written)
    assert [p.name for p in files.outputs] == list(OUTPUTS)  # the order they are placed in
    assert files.state.parent == files.state_dir == run / "state"


def test_same_seed_twice_and_with_two_threads_is_bit_identical(reference, tmp_path):
    config, run = reference
    assert evolve_cli(config, tmp_path / "again") == 0
    assert evolve_cli(config, tmp_path / "threads2", "--threads", "2") == 0
    expected = outputs(run)
    assert outputs(tmp_path / "again") == expected
    assert outputs(tmp_path / "threads2") == expected
    # re-running a finished run changes nothing
    assert evolve_cli(config, tmp_path / "again") == 0
    assert outputs(tmp_path / "again") == expected


def test_a_runs_settings_give_the_run_of_its_study_file(reference, tmp_path, capsys):
    """`--settings` (what the workflow passes: the run's part of the study) computes exactly
    the run that `--config` with the whole study file computes."""
    from evomorph.config import run_settings, validate_config

    config, run = reference
    settings = json.dumps(
        run_settings(validate_config(yaml.safe_load(config.read_text())), "plain_la")
    )
    args = ["evolve", "--settings", settings, "--condition", "plain_la", "--seed", "1"]
    assert main([*args, "--out", str(tmp_path / "from_settings")]) == 0
    assert outputs(tmp_path / "from_settings") == outputs(run)
    capsys.readouterr()
    assert main([*args[:2], "{}", *args[3:], "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert "evomorph evolve: error: --settings:" in err and "the keys reference, evolution" in err
    extra = json.dumps({**json.loads(settings), "seeds": [1]})
    assert main([*args[:2], extra, *args[3:], "--out", str(tmp_path / "bad")]) == 2
    assert capsys.readouterr().err == (
        "evomorph evolve: error: --settings: unknown key(s) ['seeds']; a run's settings are a "
        "JSON object with the keys reference, evolution, simulation, condition, terrain\n"
    )
    # one of --config and --settings, not both
    assert main([*args, "--config", str(config), "--out", str(tmp_path / "both")]) == 2
    assert "not allowed with argument" in capsys.readouterr().err


#: Runs `evomorph` (argv[3:]) and kills itself with SIGKILL at the argv[2]-th call of the
#: function that argv[1] names: a kill at one exact moment of a run, on any host.
KILLER = r"""
import contextlib, json, os, signal, sys

import evomorph.evolution.loop as loop
import evomorph.evolution.records as records
import evomorph.evolution.state as state
import evomorph.sim.evaluator as evaluator
from evomorph.cli import main

point, count = sys.argv[1], int(sys.argv[2])
calls = 0


def now():
    global calls
    calls += 1
    return calls == count


def die():
    os.kill(os.getpid(), signal.SIGKILL)


def before(owner, name):
    func = getattr(owner, name)

    def wrapper(*args, **kwargs):
        if now():
            die()
        return func(*args, **kwargs)

    setattr(owner, name, wrapper)


def torn_journal(self, rows):
    rows = list(rows)
    if now():  # half of the rows' bytes reach the journal
        data = "".join(json.dumps(list(r), allow_nan=True) + "\n" for r in rows).encode()
        with self.path.open("ab") as f:
            f.write(data[: len(data) // 2])
            f.flush()
            os.fsync(f.fileno())
        die()
    return append(self, rows)


@contextlib.contextmanager
def torn_state(path, **kwargs):
    with atomic_output(path, **kwargs) as handle:
        if now():  # the state's payload is written, its seal and the rename are not
            class Handle:
                def __init__(self):
                    self.writes = 0

                def write(self, data):
                    self.writes += 1
                    if self.writes == 2:
                        handle.flush()
                        die()
                    return handle.write(data)

            yield Handle()
        else:
            yield handle


if point == "evaluate":
    before(evaluator.Evaluator, "evaluate")
elif point == "journal":
    before(records.Journal, "append")
elif point == "torn_journal":
    append = records.Journal.append
    records.Journal.append = torn_journal
elif point == "state":
    before(loop, "write_state")
elif point == "torn_state":
    atomic_output = state.atomic_output
    state.atomic_output = torn_state
elif point == "outputs":  # os.replace is what evomorph.files calls to place each output
    replace = os.replace

    def placing(src, dst, *args, **kwargs):
        if os.path.basename(dst) == "final_population.json" and now():
            die()
        return replace(src, dst, *args, **kwargs)

    os.replace = placing
else:
    raise SystemExit(f"unknown kill point {point}")
sys.exit(main(sys.argv[3:]))
"""


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> tuple[Path, dict[str, bytes]]:
    """A 4-generation run of the tiny config, in one go: (config, its outputs)."""
    tmp = tmp_path_factory.mktemp("uninterrupted")
    config = write_config(tmp, generations=4)
    assert evolve_cli(config, tmp / "run") == 0
    return config, outputs(tmp / "run")


@pytest.mark.parametrize(
    ("point", "count", "what", "saved"),
    [
        ("evaluate", 3, "while generation 2 is evaluated", 1),
        ("journal", 6, "between generation 2's two journals", 1),
        ("torn_journal", 6, "half-way through a journal's rows", 1),
        ("state", 4, "after generation 2's journals, before its state", 1),
        ("torn_state", 4, "half-way through writing the state", 1),
        ("outputs", 1, "after the Parquet files are placed, before final_population.json", 4),
    ],
)
def test_sigkill_then_resume_is_bit_identical(uninterrupted, tmp_path, point, count, what, saved):
    """SIGKILL at one exact moment (the process kills itself there), then resume: the same
    bytes as the run that was never killed."""
    config, expected = uninterrupted
    out = tmp_path / "killed"
    command = ["evolve", "--config", str(config), "--condition", "plain_la", "--seed", "1"]
    command += ["--out", str(out)]
    killed = subprocess.run(
        [sys.executable, "-c", KILLER, point, str(count), *command],
        stderr=subprocess.PIPE,
        text=True,
        timeout=120,
    )
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    assert not (out / "final_population.json").exists(), f"the run ended before it was {what}"
    state = out / "state" / "state.json"
    assert json.loads(state.read_text())["generation"] == saved
    leftovers = [p.name for p in out.rglob(".*") if p.name != ".evolve.lock"]
    # a temporary state file, or the folder of the final outputs not yet placed
    assert bool(leftovers) == (point in ("torn_state", "outputs")), leftovers
    if point == "outputs":  # an incomplete set: the next start must see it is not finished
        assert {p.name for p in out.glob("*.parquet")} == {"history.parquet", "evaluations.parquet"}
    history = out / "state" / "history.jsonl"
    torn = not history.read_bytes().endswith(b"\n")
    assert torn == (point == "torn_journal")
    resumed = subprocess.run(
        [sys.executable, "-m", "evomorph.cli", *command], stderr=subprocess.PIPE, text=True
    )
    assert resumed.returncode == 0, resumed.stderr
    assert "resuming" in resumed.stderr
    assert outputs(out) == expected
    assert not [p for p in out.rglob("*") if p.name.startswith(".") and p.name != ".evolve.lock"]


def test_corrupt_or_foreign_state_is_refused_naming_the_file(reference, tmp_path, capsys):
    config, _ = reference
    run = tmp_path / "run"
    assert evolve_cli(config, run) == 0
    state = run / "state" / "state.json"
    good = state.read_text()
    capsys.readouterr()
    # another seed (a foreign run) in the same directory
    assert main(["evolve", "--config", str(config), "--condition", "plain_la", "--seed", "2",
                 "--out", str(run)]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert str(state) in err and "another run" in err and "seed" in err
    # another condition
    assert evolve_cli(config, run, condition="plain") == 2
    assert str(state) in capsys.readouterr().err
    # a state file of version 1 (before the reference's CPG, selection and streams): refused
    # with the reason
    state.write_text(json.dumps({**json.loads(good), "version": 1}))
    assert evolve_cli(config, run) == 2
    err = capsys.readouterr().err
    assert str(state) in err and "version 1" in err and "reads version 4" in err
    assert "reference's robots" in err
    assert "survivor selection" in err and "cannot be continued" in err
    # corrupt (truncated) and foreign-format files
    for text in (good[: len(good) // 2], '{"format": "something-else"}', "\x00\xff garbage"):
        state.write_text(text)
        assert evolve_cli(config, run) == 2
        err = capsys.readouterr().err
        assert str(state) in err and "error" in err


def test_simulate_replays_the_best_fitness(reference, capsys):
    _, run = reference
    recorded = json.loads((run / "final_population.json").read_text())["best"]["fitness"]
    capsys.readouterr()
    assert main(["simulate", str(run / "best.json"), "--seconds", "2"]) == 0
    replay = json.loads(capsys.readouterr().out.splitlines()[0])
    assert replay["fitness"] == recorded


def test_no_linear_actuator_where_the_condition_forbids_it(reference, tmp_path):
    config, run = reference
    assert evolve_cli(config, tmp_path / "nola", condition="plain") == 0
    nola = pq.read_table(tmp_path / "nola" / "evaluations.parquet").column("linear_actuators")
    assert sum(nola.to_pylist()) == 0
    la = pq.read_table(run / "evaluations.parquet").column("linear_actuators")
    assert sum(la.to_pylist()) > 0


def test_rough_terrain_from_the_config_or_the_workflows_file_is_the_same_run(tmp_path):
    from evomorph.sim.terrain import rough_terrain, save_terrain

    config = write_config(tmp_path, generations=1)
    assert evolve_cli(config, tmp_path / "generated", condition="rough") == 0
    terrain = tmp_path / "hills.npz"
    save_terrain(rough_terrain(size_m=3.0, roughness=1.0, seed=5, spacing_m=0.125), terrain)
    run = tmp_path / "from_file"
    assert evolve_cli(config, run, "--terrain", str(terrain), condition="rough") == 0
    assert outputs(run) == outputs(tmp_path / "generated")


def _initial_genomes(study, condition: str, out: Path, evaluate) -> list:
    """The body and brain genomes of generation 0 of seed 3 of ``condition``: the final
    population of its run stopped there."""
    import dataclasses

    settings = dataclasses.replace(study.evolution_settings(condition, 3), generations=0)
    evolve(settings, evaluate, out)
    final = json.loads((out / "final_population.json").read_text())
    return [(i["body_genome"], i["brain_genome"]) for i in final["individuals"]]


@pytest.mark.parametrize("streams", ["independent", "common"])
def test_random_streams_of_two_conditions_with_one_seed(tmp_path, streams, size_fitness):
    """Default: plain and rough runs of seed 3 start from different genomes (streams from
    (condition, seed)); with random_streams: common they start from the same ones."""
    from evomorph.config import load_study_config

    config = yaml.safe_load(write_config(tmp_path).read_text())
    if streams == "common":
        config["evolution"]["random_streams"] = "common"
    path = tmp_path / "streams.yaml"
    path.write_text(yaml.safe_dump(config))
    study = load_study_config(path)
    assert study.evolution.random_streams == streams
    plain = _initial_genomes(study, "plain", tmp_path / "plain", size_fitness)
    rough = _initial_genomes(study, "rough", tmp_path / "rough", size_fitness)
    assert len(plain) == len(rough) == MU
    assert (plain == rough) == (streams == "common")
    again = _initial_genomes(study, "plain", tmp_path / "again", size_fitness)
    assert again == plain  # and each is reproducible
    settings = study.evolution_settings("plain", 3)
    assert settings.identity()["random_streams"] == streams
    neat, selection = settings.random_state("neat"), settings.random_state("selection")
    assert neat != selection


def test_random_streams_are_a_stable_hash_of_condition_and_seed():
    """The independent streams are seeded with the SHA-256 of ["evomorph", condition, seed,
    stream] (not Python's salted hash()), so they are the same in every process."""
    import hashlib

    settings = EvolutionSettings(population_size=2, offspring_size=1, generations=0, seed=7,
                                 condition="plain_nola")  # fmt: skip
    digest = hashlib.sha256(b'["evomorph", "plain_nola", 7, "selection"]').digest()
    expected = random.Random(int.from_bytes(digest, "big")).random()
    rng = random.Random()
    rng.setstate(settings.random_state("selection"))
    assert rng.random() == expected
    code = (
        "from evomorph.evolution import EvolutionSettings as S; import random; r = random.Random();"
        "r.setstate(S(population_size=2, offspring_size=1, generations=0, seed=7,"
        " condition='plain_nola').random_state('selection')); print(repr(r.random()))"
    )
    env = {**os.environ, "PYTHONHASHSEED": "123"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.stdout.strip() == repr(expected)
    with pytest.raises(InputError, match="random_streams"):
        EvolutionSettings(population_size=2, offspring_size=1, generations=0, seed=7,
                          random_streams="shared")  # fmt: skip


class _Crash(RuntimeError):
    pass


class _Outcome:
    """A test-only outcome: valid above 3."""

    def __init__(self, fitness):
        self.fitness, self.valid, self.reason = fitness, fitness > 3, "small"


def test_loop_resumes_exactly_after_a_crash_in_any_generation(tmp_path):
    """In-process variant with a test-only fitness: crash in generation k, resume, compare."""
    Outcome = _Outcome
    calls = {"n": 0, "crash_at": None}

    def fitness(batch):
        calls["n"] += 1
        if calls["n"] == calls["crash_at"]:
            raise _Crash
        return [Outcome(b.count() + 0.01 * sum(w.own)) for b, w in batch]

    settings = EvolutionSettings(population_size=8, offspring_size=4, generations=5, seed=11)
    evolve(settings, fitness, tmp_path / "whole")
    for crash_at in (1, 2, 4, 6):
        calls.update(n=0, crash_at=crash_at)
        with pytest.raises(_Crash):
            evolve(settings, fitness, tmp_path / f"crash{crash_at}")
        calls.update(n=0, crash_at=None)
        evolve(settings, fitness, tmp_path / f"crash{crash_at}")
        assert outputs(tmp_path / f"crash{crash_at}") == outputs(tmp_path / "whole")


@pytest.mark.parametrize("bugs", [[], ["copy_parent_1"]])
def test_the_evaluation_cache_changes_no_record(tmp_path, bugs):
    """With the cache on, an individual whose body and brain equal an earlier one's is not
    simulated again (its outcome is known), and the records are byte-identical to those of
    the run that simulates every individual."""
    runs, known = {}, {}
    for cache in (True, False):
        where = tmp_path / f"cache_{cache}"
        where.mkdir()
        config = write_config(
            where,
            generations=4,
            population_size=8,
            offspring_size=4,
            bugs=tuple(bugs),
            evaluation_cache=cache,
        )
        assert evolve_cli(config, where / "run", condition="rough") == 0
        runs[cache] = outputs(where / "run")
        state = json.loads((where / "run" / "state" / "state.json").read_text())
        known[cache] = state["evaluation_cache"]["known"]
    assert known[False] == 0
    assert known[True] > 0  # this run has individuals that repeat an earlier one
    assert runs[True] == runs[False]


def _robot_key(body, brain) -> tuple[str, str]:
    """(body, brain) as evaluations.parquet records them."""
    return (
        json.dumps(body.to_dict(), separators=(",", ":")),
        json.dumps(brain.to_dict(), separators=(",", ":")),
    )


def _crash_and_resume(tmp_path, *, resumed_software=None, monkeypatch=None):
    """A copy_parent_1 run (mu 8, lambda 4, 10 generations) with a test-only fitness, cache off,
    and the same run with the cache on, crashed in generation 5 and resumed (under
    ``resumed_software`` if given). Returns (run directories off and on, robots simulated
    before and after the crash, the resumed result)."""
    settings = EvolutionSettings(
        population_size=8,
        offspring_size=4,
        generations=10,
        seed=11,
        reference_bugs=("copy_parent_1",),
    )
    simulated: list[tuple[str, str]] = []
    calls = {"n": 0, "crash_at": None}

    def fitness(batch):
        calls["n"] += 1
        if calls["n"] == calls["crash_at"]:
            raise _Crash
        simulated.extend(_robot_key(b, w) for b, w in batch)
        return [_Outcome(b.count() + 0.01 * sum(w.own)) for b, w in batch]

    off = tmp_path / "off"
    evolve(dataclasses.replace(settings, evaluation_cache=False), fitness, off)
    assert len(simulated) == 8 + 4 * 10  # every individual simulated
    simulated.clear()
    calls.update(n=0, crash_at=6)
    on = tmp_path / "on"
    with pytest.raises(_Crash):
        evolve(settings, fitness, on)
    before = list(simulated)
    simulated.clear()
    calls.update(crash_at=None)
    if resumed_software is not None:
        monkeypatch.setattr(loop, "software", lambda: resumed_software)
    result = evolve(settings, fitness, on)
    return off, on, before, list(simulated), result


def test_a_known_outcome_is_not_simulated_again_even_after_a_crash(tmp_path):
    """The cache lives in the run's state: the resumed run rebuilds it from the evaluations
    journal, so no robot is simulated twice, also across the crash."""
    off, on, before, after, result = _crash_and_resume(tmp_path)
    assert outputs(on) == outputs(off)
    simulated = before + after
    assert len(simulated) == len(set(simulated))
    assert len(simulated) + result.known == 8 + 4 * 10
    rows = pq.read_table(on / "evaluations.parquet").to_pylist()
    born_after = [(r["body"], r["brain"]) for r in rows if r["generation"] >= 5]
    # some individuals born after the crash repeat one simulated before it
    assert set(born_after) & set(before)


def test_outcomes_of_other_software_are_simulated_again(tmp_path, monkeypatch):
    """A run resumed under other software does not take the outcomes that the earlier software
    computed: a robot known from before the crash is simulated again."""
    other = {**software(), "evomorph": "0.0.0-other"}
    off, on, before, after, _ = _crash_and_resume(
        tmp_path, resumed_software=other, monkeypatch=monkeypatch
    )
    for name in ("history.parquet", "evaluations.parquet", "best.json"):
        assert (on / name).read_bytes() == (off / name).read_bytes()
    assert set(after) & set(before)
    assert len(after) == len(set(after))  # its own outcomes it does reuse
    state = json.loads((on / "state" / "state.json").read_text())
    assert state["evaluation_cache"]["software"] == other
