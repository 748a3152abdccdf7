"""Files: atomic output (everything evomorph writes goes to a temporary file in the target's
folder first and is renamed onto the target only when complete, so that an interrupted job
never leaves a truncated output that looks finished), and JSON input whose errors name the
file."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from evomorph.errors import InputError


def read_text(path: str | Path, *, error: type[InputError] = InputError) -> str:
    """The text of the file ``path``; ``error`` naming the file if it cannot be read."""
    p = Path(path)
    try:
        return p.read_text()
    except OSError as exc:
        raise error(f"{p}: cannot read: {exc.strerror}") from None


def parse_json(text: str, *, error: type[InputError] = InputError) -> Any:
    """The decoded JSON ``text``; ``error`` ("malformed JSON: ...") if it is not JSON."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"malformed JSON: {exc}") from None
    except RecursionError:
        raise error("malformed JSON: nested too deeply") from None


def read_json(path: str | Path) -> Any:
    """The decoded JSON of the file ``path``; `InputError` naming the file if it cannot be
    read or is not JSON."""
    text = read_text(path)
    try:
        return parse_json(text)
    except InputError as exc:
        raise InputError(f"{Path(path)}: {exc}") from None


def _target(path: str | Path, make_parents: bool) -> Path:
    out = Path(path)
    if make_parents:
        out.parent.mkdir(parents=True, exist_ok=True)
    elif not out.parent.is_dir():
        raise InputError(f"{out}: the folder {out.parent} does not exist")
    return out


@contextmanager
def atomic_path(path: str | Path, *, make_parents: bool = False) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix) for writers that take a file name; on
    success it is synced and renamed onto ``path`` (mode 0644), on error it is removed."""
    out = _target(path, make_parents)
    fd, tmp_name = tempfile.mkstemp(dir=out.parent, prefix=f".{out.stem}.", suffix=out.suffix)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        with tmp.open("rb+") as handle:
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; outputs are ordinary files
        os.replace(tmp, out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


@contextmanager
def atomic_output(path: str | Path, *, make_parents: bool = False) -> Iterator[IO[bytes]]:
    """A binary handle on a temporary file that replaces ``path`` when the block completes."""
    with atomic_path(path, make_parents=make_parents) as tmp, tmp.open("wb") as handle:
        yield handle


def write_text_atomic(path: str | Path, text: str, *, make_parents: bool = False) -> Path:
    """Write UTF-8 ``text`` (``\\n`` line ends) to ``path`` atomically."""
    with atomic_output(path, make_parents=make_parents) as handle:
        handle.write(text.encode("utf-8"))
    return Path(path)
