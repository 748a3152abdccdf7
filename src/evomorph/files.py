"""Files: atomic output (everything evomorph writes goes to a temporary file in the target's
folder first and is renamed onto the target only when complete, so that an interrupted job
never leaves a truncated output that looks finished; a write that fails, e.g. on a full disk,
is a `WriteError` naming the path), JSON input whose errors name the file, and an exclusive
lock on a folder."""

from __future__ import annotations

import errno
import glob
import json
import os
import re
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from evomorph.errors import InputError, WriteError

try:
    import fcntl
except ImportError:  # not POSIX: no locking
    fcntl = None  # type: ignore[assignment]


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


def write_error(path: str | Path, exc: OSError) -> WriteError:
    """The `WriteError` for ``exc`` raised while writing ``path``: one line naming the path."""
    reason = exc.strerror or (os.strerror(exc.errno) if exc.errno else str(exc).splitlines()[0])
    return WriteError(f"{path}: cannot write: {reason}")


def _target(path: str | Path, make_parents: bool) -> Path:
    out = Path(path)
    if make_parents:
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise write_error(out.parent, exc) from None
    elif not out.parent.is_dir():
        raise InputError(f"{out}: the folder {out.parent} does not exist")
    return out


def _temporary_name(out: Path) -> tuple[str, str]:
    return f".{out.stem}.", out.suffix


@contextmanager
def atomic_path(path: str | Path, *, make_parents: bool = False) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix) for writers that take a file name; on
    success it is synced and renamed onto ``path`` (mode 0644), on error it is removed.

    An `OSError` of the write (from the block too, unless it names another file) becomes a
    `WriteError` naming ``path``."""
    out = _target(path, make_parents)
    prefix, suffix = _temporary_name(out)
    try:
        fd, tmp_name = tempfile.mkstemp(dir=out.parent, prefix=prefix, suffix=suffix)
    except OSError as exc:
        raise write_error(out, exc) from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        try:
            yield tmp
        except OSError as exc:
            if exc.filename not in (None, tmp_name, str(out)):
                raise  # about some other file the block read or wrote
            raise write_error(out, exc) from None
        try:
            with tmp.open("rb+") as handle:
                os.fsync(handle.fileno())
            os.chmod(tmp, 0o644)  # mkstemp creates 0600; outputs are ordinary files
            os.replace(tmp, out)
        except OSError as exc:
            raise write_error(out, exc) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def remove_temporaries(path: str | Path) -> list[Path]:
    """Remove the temporaries that `atomic_path` left beside ``path`` when its process was
    killed (only while nothing else writes ``path``); the files removed."""
    out = Path(path)
    prefix, suffix = _temporary_name(out)
    pattern = re.compile(re.escape(prefix) + "[a-z0-9_]{8}" + re.escape(suffix))
    removed = []
    for candidate in out.parent.glob(f"{glob.escape(prefix)}*{glob.escape(suffix)}"):
        if pattern.fullmatch(candidate.name) and candidate.is_file():
            try:
                candidate.unlink()
            except FileNotFoundError:
                continue
            except OSError as exc:
                raise write_error(candidate, exc) from None
            removed.append(candidate)
    return removed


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


@contextmanager
def exclusive_lock(path: str | Path, *, holder: str) -> Iterator[None]:
    """Hold an exclusive lock (``flock``) on the file ``path`` for the block; the file (made if
    missing, kept afterwards) holds the holder's PID. If another process holds the lock, an
    `InputError` at once naming its PID; ``holder`` says what kind of process that is
    (e.g. "evomorph evolve"). The lock goes with the process: a killed holder leaves none.
    Without ``fcntl`` (not POSIX) there is no lock."""
    lock = Path(path)
    if fcntl is None:
        yield
        return
    try:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise write_error(lock, exc) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise write_error(lock, exc) from None
            pid = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            raise InputError(
                f"{lock.parent}: another {holder} (PID {pid}) is writing here; wait for it to "
                f"finish or stop it, then run again (lock file {lock.name})"
            ) from None
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except OSError as exc:
            raise write_error(lock, exc) from None
        yield
    finally:
        os.close(fd)
