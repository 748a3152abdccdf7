"""Atomic output: a target appears only complete, a failed write leaves nothing behind."""

from __future__ import annotations

from pathlib import Path

import pytest

from evomorph.errors import InputError
from evomorph.files import atomic_output, atomic_path, read_json, write_text_atomic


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
