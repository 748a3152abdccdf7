"""The run directory of `evomorph evolve` is checked, not trusted: one writer at a time, the
journals and the state file verified against their recorded SHA-256 before anything is
computed, no fresh start over finished generations, workers that die with the main process,
temporaries of a killed run removed, and a full disk or a read-only folder reported in one
line that names the file, with nothing already computed lost."""

from __future__ import annotations

import builtins
import contextlib
import errno
import io
import json
import logging
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_evolve import OUTPUTS, evolve_cli, outputs, write_config

import evomorph.evolution.records as records_module
import evomorph.files as files_module
from evomorph.cli import main
from evomorph.errors import InputError
from evomorph.evolution import EvolutionSettings, evolve

SETTINGS = EvolutionSettings(population_size=8, offspring_size=4, generations=5, seed=11)


class _Outcome:
    def __init__(self, fitness: float) -> None:
        self.fitness, self.valid, self.reason = fitness, fitness > 3, "small"


class _Crash(RuntimeError):
    pass


class Fitness:
    """A test-only batch fitness that counts its calls and can crash at the n-th batch."""

    def __init__(self, crash_at: int | None = None) -> None:
        self.calls = 0
        self.crash_at = crash_at

    def __call__(self, batch):
        self.calls += 1
        if self.calls == self.crash_at:
            raise _Crash
        return [_Outcome(b.count() + 0.01 * sum(w.own)) for b, w in batch]


@pytest.fixture(scope="module")
def whole(tmp_path_factory) -> Path:
    """An uninterrupted in-process run of SETTINGS."""
    out = tmp_path_factory.mktemp("whole") / "run"
    evolve(SETTINGS, Fitness(), out)
    return out


def crashed(out: Path, batch: int = 4) -> Path:
    """A run directory whose run crashed in its ``batch``-th evaluation (generations
    0 … batch − 2 finished)."""
    with pytest.raises(_Crash):
        evolve(SETTINGS, Fitness(crash_at=batch), out)
    return out


def snapshot(run: Path) -> dict[str, bytes]:
    """Every file of a run directory (the lock file aside): name -> bytes."""
    return {
        str(p.relative_to(run)): p.read_bytes()
        for p in sorted(run.rglob("*"))
        if p.is_file() and p.name != ".evolve.lock"
    }


def refused(out: Path, match: str) -> str:
    """Resume ``out``; it must fail before evaluating anything, with nothing changed."""
    before = snapshot(out)
    fitness = Fitness()
    with pytest.raises(InputError, match=match) as err:
        evolve(SETTINGS, fitness, out)
    assert fitness.calls == 0, "it computed before it checked"
    assert snapshot(out) == before
    return str(err.value)


def cmd(config: Path, out: Path, *extra: str) -> list[str]:
    command = [sys.executable, "-m", "evomorph.cli", "evolve", "--config", str(config)]
    return [*command, "--condition", "plain_la", "--seed", "1", "--out", str(out), *extra]


# --- one writer -----------------------------------------------------------------------------


def test_a_second_evolve_on_one_directory_exits_2_at_once_and_the_run_is_unharmed(
    tmp_path, capsys
) -> None:
    config = write_config(tmp_path, generations=150)
    out = tmp_path / "shared"
    first = subprocess.Popen(cmd(config, out), stderr=subprocess.DEVNULL)
    try:
        lock = out / ".evolve.lock"
        deadline = time.monotonic() + 60
        while not (lock.exists() and lock.read_text().strip() == str(first.pid)):
            assert first.poll() is None and time.monotonic() < deadline
            time.sleep(0.005)
        capsys.readouterr()
        started = time.monotonic()
        assert evolve_cli(config, out) == 2
        took = time.monotonic() - started
        assert first.poll() is None, "the first run ended too soon to test anything"
        err = capsys.readouterr().err
        assert len(err.splitlines()) == 1
        assert f"another evomorph evolve (PID {first.pid})" in err and str(out) in err
        assert took < 10
        assert first.wait(timeout=300) == 0
    finally:
        if first.poll() is None:
            first.kill()
    assert evolve_cli(config, tmp_path / "solo") == 0
    assert outputs(out) == outputs(tmp_path / "solo")


# --- journals and state are checked -----------------------------------------------------------


def _edit_one_digit(line: bytes) -> bytes:
    """``line`` with the last digit of its first number changed (still valid JSON)."""
    m = re.search(rb"\d(?=\D)", line)
    assert m is not None
    digit = b"%d" % ((int(m.group()) + 1) % 10)
    edited = line[: m.start()] + digit + line[m.end() :]
    json.loads(edited)
    return edited


@pytest.mark.parametrize("journal", ["history.jsonl", "evaluations.jsonl"])
@pytest.mark.parametrize("damage", ["garbage", "one digit"])
def test_a_damaged_journal_is_refused_before_anything_is_computed(tmp_path, journal, damage):
    out = crashed(tmp_path / "run")
    path = out / "state" / journal
    lines = path.read_bytes().splitlines(keepends=True)
    middle = len(lines) // 2
    line = lines[middle]
    garbage = (b"\x00garbage{" * len(line))[: len(line) - 1] + b"\n"  # same length
    lines[middle] = garbage if damage == "garbage" else _edit_one_digit(line)
    path.write_bytes(b"".join(lines))
    message = refused(out, "SHA-256")
    assert str(path) in message and f"delete {out / 'state'}" in message


def test_a_deleted_journal_is_refused(tmp_path) -> None:
    out = crashed(tmp_path / "run")
    (out / "state" / "history.jsonl").unlink()
    assert "history.jsonl: the journal is missing" in refused(out, "state file records")


@pytest.mark.parametrize("field", ["next_id", "fitness"])
def test_a_one_digit_edit_of_the_state_file_is_refused(tmp_path, field) -> None:
    out = crashed(tmp_path / "run")
    state = out / "state" / "state.json"
    data = state.read_bytes()
    m = re.search(rb'"%s":(\d)' % field.encode(), data)
    assert m is not None
    digit = b"%d" % ((int(m.group(1)) + 1) % 10)
    edited = data[: m.start(1)] + digit + data[m.end(1) :]
    json.loads(edited)
    state.write_bytes(edited)
    message = refused(out, "does not match its SHA-256")
    assert str(state) in message and f"delete {out / 'state'}" in message


def test_the_cli_reports_damage_in_one_line_and_every_rerun_says_the_same(tmp_path, capsys):
    config = write_config(tmp_path)
    out = tmp_path / "run"
    assert evolve_cli(config, out) == 0
    journal = out / "state" / "evaluations.jsonl"
    with journal.open("r+b") as f:
        f.seek(journal.stat().st_size // 2)
        f.write(b"#")
    capsys.readouterr()
    before = snapshot(out)
    for _ in range(2):
        assert evolve_cli(config, out) == 2
        err = capsys.readouterr().err
        assert err.startswith("evomorph evolve: error: ") and len(err.splitlines()) == 1
        assert str(journal) in err and f"delete {out / 'state'}" in err
    assert snapshot(out) == before


def test_a_journal_changed_during_the_run_is_refused_at_the_end(tmp_path, whole) -> None:
    """What the Parquet files hold is read back only if it is what the run wrote."""
    out = tmp_path / "run"
    fitness = Fitness()

    def meddle(batch):
        if fitness.calls == 3:  # generation 2: rewrite one byte of finished generation 0
            path = out / "state" / "history.jsonl"
            data = bytearray(path.read_bytes())
            data[5] = ord("9") if data[5] != ord("9") else ord("8")
            path.write_bytes(bytes(data))
        return fitness(batch)

    with pytest.raises(InputError, match="history.jsonl: the journal was changed"):
        evolve(SETTINGS, meddle, out)
    assert not (out / "history.parquet").exists()


# --- a missing state ---------------------------------------------------------------------------


def test_journals_without_a_state_file_are_an_error_not_a_fresh_start(tmp_path) -> None:
    out = crashed(tmp_path / "run")
    (out / "state" / "state.json").unlink()
    message = refused(out, "state.json: missing")
    assert "history.jsonl holds finished generations" in message
    assert f"delete {out / 'state'}" in message


def test_a_kill_inside_the_first_commit_restarts_cleanly(tmp_path, whole, monkeypatch) -> None:
    """The state file (generation −1) exists before the journals get their first rows, so a run
    killed between those writes is resumable, not an orphaned journal."""
    out = tmp_path / "run"
    real = records_module.Journal.append

    def append(self, rows):
        if self.path.name == "history.jsonl":
            raise _Crash
        return real(self, rows)

    monkeypatch.setattr(records_module.Journal, "append", append)
    with pytest.raises(_Crash):
        evolve(SETTINGS, Fitness(), out)
    monkeypatch.undo()
    state = json.loads((out / "state" / "state.json").read_text())
    assert state["generation"] == -1
    assert (out / "state" / "evaluations.jsonl").stat().st_size > 0
    result = evolve(SETTINGS, Fitness(), out)
    assert result.resumed_from is None
    assert outputs(out) == outputs(whole)


# --- leftovers of a kill -----------------------------------------------------------------------


def test_temporaries_of_a_killed_run_are_removed_on_the_next_start(tmp_path, whole) -> None:
    out = crashed(tmp_path / "run")
    leftovers = [
        out / ".history.k2x_9qab.parquet",
        out / ".evaluations.a1b2c3d4.parquet",
        out / ".final_population.zz_zz_zz.json",
        out / ".best.q1w2e3r4.json",
        out / "state" / ".state.m9n8b7v6.json",
    ]
    kept = [out / "notes.txt", out / ".history.parquet.bak", out / "state" / ".state.json"]
    for path in leftovers + kept:
        path.write_bytes(b"partial")
    evolve(SETTINGS, Fitness(), out)
    assert not [p for p in leftovers if p.exists()]
    assert all(p.read_bytes() == b"partial" for p in kept)
    assert outputs(out) == outputs(whole)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_killing_the_main_process_kills_its_workers(tmp_path) -> None:
    """A pipe reader of `evolve --threads 2` sees EOF soon after the main process is killed:
    no worker survives it holding stdout and stderr open."""
    config = write_config(tmp_path, generations=2_000)
    proc = subprocess.Popen(
        cmd(config, tmp_path / "run", "--threads", "2"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    children_file = Path(f"/proc/{proc.pid}/task/{proc.pid}/children")
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 60
        while len(workers) < 2:
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.01)
            workers = [int(p) for p in children_file.read_text().split()]
        os.kill(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=10)  # EOF on both pipes: the workers are gone
        for pid in workers:
            deadline = time.monotonic() + 5
            while Path(f"/proc/{pid}").exists() and _state_of(pid) != "Z":
                assert time.monotonic() < deadline, f"worker {pid} outlived the main process"
                time.sleep(0.01)
    finally:
        if proc.poll() is None:
            proc.kill()
        run_dir = str(tmp_path / "run").encode()
        for pid in workers:  # only if still ours: a forked worker has its parent's command line
            with contextlib.suppress(OSError):
                if run_dir in Path(f"/proc/{pid}/cmdline").read_bytes():
                    os.kill(pid, signal.SIGKILL)
        proc.wait(timeout=10)


@pytest.mark.parametrize(("target", "threads"), [("the main process", 1), ("its group", 2)])
def test_sigterm_ends_with_143_and_one_line_then_the_run_resumes(tmp_path, target, threads):
    """SIGTERM (``kill``; SLURM at the end of a job's time signals every process of the job)
    ends the run as Ctrl-C does: status 143 (as a shell reports a process the signal
    killed), one line saying how to go on, no traceback from the main process or a worker."""
    config = write_config(tmp_path, generations=30)
    assert evolve_cli(config, tmp_path / "solo") == 0
    out = tmp_path / "run"
    proc = subprocess.Popen(
        cmd(config, out, "--threads", str(threads)),
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    state = out / "state" / "state.json"
    try:
        deadline = time.monotonic() + 60
        while not (state.is_file() and json.loads(state.read_text())["generation"] >= 1):
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.01)
        if target == "its group":
            os.killpg(proc.pid, signal.SIGTERM)
        else:
            proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
    assert proc.returncode == 143, err
    assert err.splitlines()[-1] == "evomorph evolve: terminated; resume with the same command"
    assert "Traceback" not in err
    assert not (out / "best.json").exists(), "the run ended before the signal"
    resumed = subprocess.run(cmd(config, out), capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    assert outputs(out) == outputs(tmp_path / "solo")


def _state_of(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return "Z"


# --- a full disk, a read-only folder -----------------------------------------------------------


def test_a_full_disk_is_one_line_and_the_run_resumes_from_what_was_kept(
    tmp_path, capsys, monkeypatch
) -> None:
    config = write_config(tmp_path, generations=4)
    assert evolve_cli(config, tmp_path / "solo") == 0
    out = tmp_path / "run"
    state = out / "state" / "state.json"
    real = os.replace
    writes = {"state": 0}

    def replace(src, dst, *args, **kwargs):
        if Path(dst) == state:
            writes["state"] += 1
            if writes["state"] == 4:  # generation 2's state (after the generation −1 one)
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(src, dst, *args, **kwargs)

    monkeypatch.setattr(files_module.os, "replace", replace)
    capsys.readouterr()
    assert evolve_cli(config, out) == 2
    err = capsys.readouterr().err
    assert err.splitlines()[-1] == (
        f"evomorph evolve: error: {state}: cannot write: No space left on device"
    )
    assert "Traceback" not in err
    assert json.loads(state.read_text())["generation"] == 1  # the last good state is kept
    assert not [p.name for p in state.parent.iterdir() if p.name.startswith(".state.")]
    monkeypatch.undo()
    assert evolve_cli(config, out) == 0
    assert outputs(out) == outputs(tmp_path / "solo")


def _temporaries(run: Path) -> list[str]:
    return [p.name for p in run.rglob(".*") if p.name != ".evolve.lock"]


@pytest.mark.parametrize("where", ["write", "rename"])
def test_a_full_disk_while_the_final_outputs_are_written_leaves_none_of_them(
    tmp_path, capsys, monkeypatch, where
) -> None:
    """The disk fills while final_population.json is written (the Parquet files are complete)
    or put in place (the Parquet files are placed): none of the four outputs is left, so the
    run does not look finished, and the next start writes them all."""
    config = write_config(tmp_path, generations=2)
    assert evolve_cli(config, tmp_path / "solo") == 0
    out = tmp_path / "run"
    full = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    real_replace, real_fsync = os.replace, os.fsync

    def replace(src, dst, *args, **kwargs):
        if Path(dst) == out / "final_population.json":
            raise full
        return real_replace(src, dst, *args, **kwargs)

    def fsync(fd):  # the sync of final_population.json's data, wherever it is written
        if "final_population" in Path(f"/proc/self/fd/{fd}").readlink().name:
            raise full
        return real_fsync(fd)

    if where == "rename":
        monkeypatch.setattr(files_module.os, "replace", replace)
    else:
        if not Path("/proc/self/fd").is_dir():
            pytest.skip("needs /proc/self/fd to tell the file of an fsync")
        monkeypatch.setattr(files_module.os, "fsync", fsync)
    capsys.readouterr()
    assert evolve_cli(config, out) == 2
    err = capsys.readouterr().err
    assert err.splitlines()[-1] == (
        f"evomorph evolve: error: {out / 'final_population.json'}: cannot write: "
        "No space left on device"
    )
    assert "Traceback" not in err
    assert [name for name in OUTPUTS if (out / name).exists()] == []
    assert _temporaries(out) == []
    assert json.loads((out / "state" / "state.json").read_text())["generation"] == 2
    monkeypatch.undo()
    assert evolve_cli(config, out) == 0
    assert outputs(out) == outputs(tmp_path / "solo")


def test_outputs_of_an_earlier_run_are_removed_when_the_folder_runs_again(tmp_path, whole):
    """After ``state/`` is deleted (the way to restart a run), the earlier run's outputs go
    before the new run computes, so that a killed new run never leaves a set of four that
    looks finished but is not its own."""
    out = tmp_path / "run"
    evolve(SETTINGS, Fitness(), out)
    shutil.rmtree(out / "state")
    crashed(out)
    assert [name for name in OUTPUTS if (out / name).exists()] == []
    evolve(SETTINGS, Fitness(), out)
    assert outputs(out) == outputs(whole)


def read_only(monkeypatch, root: Path) -> None:
    """Every write under ``root`` fails with EROFS, as on a read-only file system (root
    ignores permission bits, so a chmod would not do): creating, opening for writing,
    renaming, removing, truncating and chmod-ing a file or a folder."""
    refused = OSError(errno.EROFS, os.strerror(errno.EROFS))

    def inside(path) -> bool:
        return isinstance(path, str | bytes | os.PathLike) and (
            Path(os.fsdecode(path)).absolute().is_relative_to(root)
        )

    def guard(func, *, paths: int = 1, write=lambda *args, **kwargs: True):
        def guarded(*args, **kwargs):
            if write(*args, **kwargs) and any(inside(p) for p in args[:paths]):
                raise refused
            return func(*args, **kwargs)

        return guarded

    writes = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND

    def open_writes(path, flags, *args, **kwargs) -> bool:
        return bool(flags & writes)

    def io_writes(file, mode="r", *args, **kwargs) -> bool:
        return any(c in mode for c in "wax+")

    monkeypatch.setattr(os, "open", guard(os.open, write=open_writes))
    for name in ("mkdir", "rmdir", "unlink", "remove", "truncate", "chmod"):
        monkeypatch.setattr(os, name, guard(getattr(os, name)))
    for name in ("replace", "rename"):
        monkeypatch.setattr(os, name, guard(getattr(os, name), paths=2))
    opener = guard(io.open, write=io_writes)
    monkeypatch.setattr(io, "open", opener)
    monkeypatch.setattr(builtins, "open", opener)


def test_a_finished_run_in_a_read_only_folder_runs_again_as_a_no_op(tmp_path, caplog):
    config = write_config(tmp_path, generations=1)
    out = tmp_path / "run"
    assert evolve_cli(config, out) == 0
    finished = snapshot(out)
    with pytest.MonkeyPatch.context() as monkeypatch:
        read_only(monkeypatch, tmp_path)
        with pytest.raises(OSError, match="Read-only"):  # the simulation works
            (out / "probe").write_bytes(b"")
        with caplog.at_level(logging.INFO, logger="evomorph.evolve"):
            assert evolve_cli(config, out) == 0
    assert f"{out}: finished (generation 1); nothing to do" in caplog.text
    assert snapshot(out) == finished


def test_an_unfinished_run_in_a_read_only_folder_is_one_line_naming_the_file(tmp_path, capsys):
    config = write_config(tmp_path, generations=1)
    out = tmp_path / "run"
    assert evolve_cli(config, out) == 0
    (out / "best.json").unlink()  # not finished: the outputs must be written again
    before = snapshot(out)
    with pytest.MonkeyPatch.context() as monkeypatch:
        read_only(monkeypatch, tmp_path)
        capsys.readouterr()
        assert evolve_cli(config, out) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == [
        f"evomorph evolve: error: {out / '.evolve.lock'}: cannot write: Read-only file system"
    ]
    assert snapshot(out) == before


def test_a_file_size_limit_in_a_real_process_is_one_line_then_resume_is_identical(tmp_path):
    """RLIMIT_FSIZE makes writes past the limit fail with EFBIG, as a full disk fails them
    with ENOSPC (and it binds root too): a real process hits it in a journal or state write."""
    config = write_config(tmp_path, generations=25)
    assert evolve_cli(config, tmp_path / "solo") == 0
    out = tmp_path / "run"

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (40_000, 40_000))

    proc = subprocess.run(
        cmd(config, out), preexec_fn=limit, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2, proc.stderr
    errors = [line for line in proc.stderr.splitlines() if "error" in line.lower()]
    assert len(errors) == 1 and "Traceback" not in proc.stderr
    assert re.fullmatch(
        rf"evomorph evolve: error: {re.escape(str(out))}/\S+: cannot write: File too large",
        errors[0],
    )
    resumed = subprocess.run(cmd(config, out), capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    assert outputs(out) == outputs(tmp_path / "solo")


def test_an_unmapped_os_error_is_still_one_line(monkeypatch, capsys) -> None:
    import evomorph.cli.body as cli_body

    def describe(args):
        raise OSError(errno.EIO, os.strerror(errno.EIO), "/some/where.json")

    monkeypatch.setattr(cli_body, "_describe", describe)
    assert main(["describe", "x.json"]) == 2
    assert capsys.readouterr().err == (
        "evomorph describe: error: /some/where.json: Input/output error\n"
    )
