"""Atomic output: a target appears only complete, a failed write leaves nothing behind and is
one `WriteError` naming the target; temporaries of a killed writer; an exclusive lock."""

from __future__ import annotations

import errno
import os
import subprocess
import sys
from pathlib import Path

import pytest

import evomorph.files as files_module
from evomorph.errors import InputError, WriteError
from evomorph.files import (
    atomic_output,
    atomic_path,
    exclusive_lock,
    read_json,
    remove_temporaries,
    remove_temporary_sets,
    write_all_or_none,
    write_text_atomic,
)


def test_text_is_written_whole_with_ordinary_permissions(tmp_path: Path) -> None:
    out = write_text_atomic(tmp_path / "table.md", "| a |\n")
    assert out.read_text() == "| a |\n"
    assert out.stat().st_mode & 0o777 == 0o644
    assert [p.name for p in tmp_path.iterdir()] == ["table.md"]


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    out = tmp_path / "state.json"
    out.write_text("generation 3")
    with pytest.raises(RuntimeError), atomic_output(out) as handle:
        handle.write(b"generation 4, half writ")
        raise RuntimeError("killed")
    assert out.read_text() == "generation 3"
    assert [p.name for p in tmp_path.iterdir()] == ["state.json"]


def test_writers_that_take_a_name_get_a_temporary_with_the_same_suffix(tmp_path: Path) -> None:
    out = tmp_path / "video.mp4"
    with atomic_path(out) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".mp4" and tmp != out
        assert not out.exists()
        tmp.write_bytes(b"frames")
    assert out.read_bytes() == b"frames"


def test_missing_folder_is_an_input_error_unless_parents_are_made(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="does not exist"):
        write_text_atomic(tmp_path / "no" / "x.txt", "x")
    out = write_text_atomic(tmp_path / "made" / "x.txt", "x", make_parents=True)
    assert out.read_text() == "x"


def test_read_json_names_the_file_on_every_failure(tmp_path: Path) -> None:
    good = tmp_path / "good.json"
    good.write_text('{"a": [1, 2]}')
    assert read_json(good) == {"a": [1, 2]}
    bad = tmp_path / "bad.json"
    bad.write_text('{"a": ')
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    for path, why in (
        (tmp_path / "missing.json", "cannot read"),
        (bad, "malformed JSON"),
        (deep, "nested too deeply"),
    ):
        with pytest.raises(InputError, match=why) as err:
            read_json(path)
        assert str(path) in str(err.value)


@pytest.mark.parametrize("where", ["write", "fsync"])
def test_a_full_disk_is_a_write_error_naming_the_target(tmp_path, monkeypatch, where) -> None:
    out = tmp_path / "table.csv"
    out.write_text("old")
    full = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def fsync(fd):
        raise full

    if where == "fsync":
        monkeypatch.setattr(files_module.os, "fsync", fsync)
    with pytest.raises(WriteError) as err, atomic_output(out) as handle:
        handle.write(b"new")
        if where == "write":
            raise full  # what a writer's handle.write raises on a full disk
    assert str(err.value) == f"{out}: cannot write: No space left on device"
    assert out.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["table.csv"]


def test_an_error_about_another_file_is_not_blamed_on_the_target(tmp_path) -> None:
    with pytest.raises(FileNotFoundError), atomic_path(tmp_path / "out.png"):
        (tmp_path / "missing-input.txt").read_text()


def test_temporaries_of_a_killed_writer_are_removed_and_nothing_else(tmp_path) -> None:
    out = tmp_path / "history.parquet"
    left = [tmp_path / ".history.ab_12cd3.parquet", tmp_path / ".history.zzzzzzzz.parquet"]
    others = [
        tmp_path / ".history.parquet",
        tmp_path / ".history.toolongname.parquet",
        tmp_path / ".history.abcdefgh.json",
        tmp_path / ".other.abcdefgh.parquet",
        out,
    ]
    for path in left + others:
        path.write_text("x")
    assert sorted(remove_temporaries(out)) == sorted(left)
    assert all(p.exists() for p in others) and not any(p.exists() for p in left)


def _writers(names: list[str], fail: str | None = None):
    def writer(name: str):
        def write(path: Path) -> None:
            if name == fail:
                path.write_bytes(b"half")
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            path.write_text(f"new {name}")

        return write

    return {name: writer(name) for name in names}


def test_a_set_of_files_replaces_the_earlier_set_whole(tmp_path) -> None:
    (tmp_path / "a.parquet").write_text("old a")
    (tmp_path / "notes.txt").write_text("mine")
    write_all_or_none(tmp_path, _writers(["a.parquet", "b.json"]))
    assert (tmp_path / "a.parquet").read_text() == "new a.parquet"
    assert (tmp_path / "b.json").read_text() == "new b.json"
    assert (tmp_path / "b.json").stat().st_mode & 0o777 == 0o644
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.parquet", "b.json", "notes.txt"]


@pytest.mark.parametrize("fail", ["a.parquet", "c.json"])
def test_a_failed_set_leaves_none_of_its_files(tmp_path, fail) -> None:
    """A write that fails, first or last: none of the set, new or old, and no temporary."""
    for name in ("a.parquet", "b.json"):
        (tmp_path / name).write_text("old")
    with pytest.raises(WriteError) as err:
        write_all_or_none(tmp_path, _writers(["a.parquet", "b.json", "c.json"], fail=fail))
    assert str(err.value) == f"{tmp_path / fail}: cannot write: No space left on device"
    assert list(tmp_path.iterdir()) == []


def test_a_failed_rename_removes_the_files_already_placed(tmp_path, monkeypatch) -> None:
    real = os.replace

    def replace(src, dst):
        if Path(dst).name == "b.json":
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(src, dst)

    monkeypatch.setattr(files_module.os, "replace", replace)
    with pytest.raises(WriteError, match="b.json: cannot write"):
        write_all_or_none(tmp_path, _writers(["a.parquet", "b.json"]))
    assert list(tmp_path.iterdir()) == []


def test_temporary_sets_of_a_killed_writer_are_removed_and_nothing_else(tmp_path) -> None:
    left = [tmp_path / ".outputs.ab_12cd3", tmp_path / ".outputs.zzzzzzzz"]
    others = [tmp_path / ".outputs.toolongname", tmp_path / "outputs.abcdefgh"]
    for folder in left + others:
        folder.mkdir()
        (folder / "best.json").write_text("x")
    (tmp_path / ".outputs.abcdefgh").write_text("a file, not a set")
    assert sorted(remove_temporary_sets(tmp_path)) == sorted(left)
    assert all(p.exists() for p in others) and not any(p.exists() for p in left)
    assert (tmp_path / ".outputs.abcdefgh").is_file()


def test_the_lock_refuses_a_second_holder_naming_the_first(tmp_path) -> None:
    lock = tmp_path / "run" / ".lock"
    lock.parent.mkdir()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            "from evomorph.files import exclusive_lock\n"
            f"with exclusive_lock({str(lock)!r}, holder='test'):\n"
            "    print('held', flush=True)\n"
            "    sys.stdin.readline()\n",
        ],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline() == "held\n"
        with pytest.raises(InputError) as err, exclusive_lock(lock, holder="test"):
            pass
        assert str(err.value).startswith(f"{lock.parent}: another test (PID {holder.pid}) is")
    finally:
        holder.communicate("\n", timeout=30)
    with exclusive_lock(lock, holder="test"):  # free again once the holder has gone
        assert lock.read_text() == f"{os.getpid()}\n"
    with (
        exclusive_lock(lock, holder="test"),  # a second holder in the same process is refused
        pytest.raises(InputError, match=f"PID {os.getpid()}"),
        exclusive_lock(lock, holder="test"),
    ):
        pass
