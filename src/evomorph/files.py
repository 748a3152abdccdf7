"""Files: atomic output (everything evomorph writes goes to a temporary file in the target's
folder first and is renamed onto the target only when complete, so that an interrupted job
never leaves a truncated output that looks finished; a write that fails, e.g. on a full disk,
is a `WriteError` naming the path), a set of files written all or none, strict JSON and YAML
input whose errors name the file (UTF-8 only; duplicate keys and non-finite numbers
rejected), standard JSON output, and an exclusive lock on a folder."""

from __future__ import annotations

import contextlib
import errno
import glob
import json
import math
import os
import re
import shutil
import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

import yaml

from evomorph.errors import InputError, WriteError

try:
    import fcntl
except ImportError:  # not POSIX: no locking
    fcntl = None  # type: ignore[assignment]  # the module is absent off POSIX


def read_text(path: str | Path, *, error: type[InputError] = InputError) -> str:
    """The UTF-8 text of the file ``path``; ``error`` naming the file if it cannot be read, is
    a folder, or is not UTF-8 (binary, latin-1, UTF-16)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except IsADirectoryError:
        raise error(f"{p}: is a folder, not a file") from None
    except OSError as exc:
        raise error(f"{p}: cannot read: {exc.strerror}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{p}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); "
            "give a UTF-8 text file"
        ) from None


class _StrictJsonError(ValueError):
    """A JSON text that the standard allows to parse but evomorph refuses."""


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _StrictJsonError(f"duplicate key {key!r} in one object")
        out[key] = value
    return out


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _StrictJsonError(f"the number {text} is out of range (not a finite double)")
    return value


def _no_constant(name: str) -> Any:
    raise _StrictJsonError(f"{name} is not a JSON number (not standard JSON)")


def parse_json(text: str, *, error: type[InputError] = InputError) -> Any:
    """The decoded JSON ``text``; ``error`` ("malformed JSON: ...") if it is not JSON, has a
    duplicate key in an object, or a non-finite number (NaN, Infinity, 1e999)."""
    try:
        return json.loads(
            text,
            object_pairs_hook=_unique_keys,
            parse_float=_finite_float,
            parse_constant=_no_constant,
        )
    except _StrictJsonError as exc:
        raise error(f"malformed JSON: {exc}") from None
    except json.JSONDecodeError as exc:
        raise error(f"malformed JSON: {exc}") from None
    except RecursionError:
        raise error("malformed JSON: nested too deeply") from None


def read_json(path: str | Path, *, error: type[InputError] = InputError) -> Any:
    """The decoded JSON of the file ``path`` (`parse_json`); ``error`` naming the file if it
    cannot be read or is not strict JSON."""
    text = read_text(path, error=error)
    try:
        return parse_json(text, error=error)
    except InputError as exc:
        raise error(f"{Path(path)}: {exc}") from None


def dumps_json(data: Any, **kwargs: Any) -> str:
    """``data`` as standard JSON (never NaN or Infinity: a non-finite number is a bug)."""
    return json.dumps(data, allow_nan=False, **kwargs)


class _StrictYamlLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing a key given twice in one mapping."""


def _unique_mapping(
    loader: _StrictYamlLoader, node: yaml.MappingNode, deep: bool = False
) -> dict[Any, Any]:
    first: dict[Any, int] = {}
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=True)
        try:
            seen = key in first
        except TypeError:  # an unhashable key: the safe constructor says so below
            continue
        if seen:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"duplicate key {key!r} (first given on line {first[key] + 1})",
                key_node.start_mark,
            )
        first[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_StrictYamlLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


def yaml_error_text(exc: yaml.YAMLError) -> str:
    """One line for a YAML error: "line L, column C: what" where the parser knows the place."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None)
    if problem is None:
        return " ".join(str(exc).split())
    context = getattr(exc, "context", None)
    what = f"{problem} ({context})" if context else problem
    if mark is None:
        return what
    return f"line {mark.line + 1}, column {mark.column + 1}: {what}"


def parse_yaml(text: str, *, source: str | Path, error: type[InputError] = InputError) -> Any:
    """The decoded YAML ``text`` (safe types only); ``error`` naming ``source``, the line and
    the column on a syntax error or a key given twice in one mapping."""
    try:
        return yaml.load(text, Loader=_StrictYamlLoader)
    except yaml.YAMLError as exc:
        raise error(f"{source}: malformed YAML: {yaml_error_text(exc)}") from None
    except RecursionError:
        raise error(f"{source}: malformed YAML: nested too deeply") from None


def read_yaml(path: str | Path, *, error: type[InputError] = InputError) -> Any:
    """The decoded YAML of the file ``path`` (`parse_yaml`); errors name the file."""
    return parse_yaml(read_text(path, error=error), source=Path(path), error=error)


def check_output_file(path: str | Path) -> Path:
    """``path`` as a `Path`; `InputError` if it is an existing folder (an output must be a
    file), checked before any work starts."""
    out = Path(path)
    if out.is_dir():
        raise InputError(f"{out}: is a folder; the output must be a file path")
    return out


def write_error(path: str | Path, exc: OSError) -> WriteError:
    """The `WriteError` for ``exc`` raised while writing ``path``: one line naming the path."""
    reason = exc.strerror or (os.strerror(exc.errno) if exc.errno else str(exc).splitlines()[0])
    return WriteError(f"{path}: cannot write: {reason}")


def _target(path: str | Path, make_parents: bool) -> Path:
    out = check_output_file(path)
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


def remove_file(path: str | Path) -> bool:
    """Remove the file ``path`` if there is one; whether there was. `WriteError` naming it if
    it cannot be removed."""
    try:
        Path(path).unlink()
    except FileNotFoundError:
        return False
    except OSError as exc:
        raise write_error(path, exc) from None
    return True


def _remove_leftovers(folder: Path, prefix: str, suffix: str, *, folders: bool) -> list[Path]:
    """Remove the files (or ``folders``) in ``folder`` named PREFIX + 8 characters of a
    `tempfile` name + SUFFIX; those removed."""
    pattern = re.compile(re.escape(prefix) + "[a-z0-9_]{8}" + re.escape(suffix))
    removed = []
    for candidate in folder.glob(f"{glob.escape(prefix)}*{glob.escape(suffix)}"):
        if not pattern.fullmatch(candidate.name):
            continue
        if folders and candidate.is_dir():
            try:
                shutil.rmtree(candidate)
            except FileNotFoundError:
                continue
            except OSError as exc:
                raise write_error(candidate, exc) from None
            removed.append(candidate)
        elif not folders and candidate.is_file() and remove_file(candidate):
            removed.append(candidate)
    return removed


def remove_temporaries(path: str | Path) -> list[Path]:
    """Remove the temporaries that `atomic_path` left beside ``path`` when its process was
    killed (only while nothing else writes ``path``); the files removed."""
    out = Path(path)
    return _remove_leftovers(out.parent, *_temporary_name(out), folders=False)


#: The prefix of the temporary folder in which `write_all_or_none` writes a set of files.
_SET_PREFIX = ".outputs."


def write_all_or_none(folder: str | Path, writers: Mapping[str, Callable[[Path], object]]) -> None:
    """Write the files ``folder``/NAME, each by ``writers[NAME](path)``, so that after a failure
    none of them is in ``folder``, and after a kill either all of them or only some are, never
    a mix with an earlier set. `WriteError` naming the file whose write failed.

    The earlier set is removed first (this also frees its space). Each file is written and
    synced in a temporary folder in ``folder`` (`remove_temporary_sets`), and only when all
    are complete is each renamed into place, in the order of ``writers``; a failed rename
    removes those already placed. So a reader that finds every name present finds one whole
    set; a kill between two renames leaves an incomplete set, which a reader can detect."""
    out = Path(folder)
    targets = {name: out / name for name in writers}
    for target in targets.values():
        remove_file(target)
    try:
        staging = Path(tempfile.mkdtemp(dir=out, prefix=_SET_PREFIX))
    except OSError as exc:
        raise write_error(out, exc) from None
    placed: list[Path] = []
    try:
        for name, write in writers.items():
            tmp = staging / name
            try:
                write(tmp)
                with tmp.open("rb+") as handle:
                    os.fsync(handle.fileno())
                os.chmod(tmp, 0o644)
            except OSError as exc:
                if exc.filename not in (None, str(tmp)):
                    raise  # about some other file the writer read
                raise write_error(targets[name], exc) from None
        for name, target in targets.items():
            try:
                os.replace(staging / name, target)
            except OSError as exc:
                raise write_error(target, exc) from None
            placed.append(target)
    except BaseException:
        for target in placed:
            with contextlib.suppress(OSError):  # the error being raised says what went wrong
                target.unlink()
        raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def remove_temporary_sets(folder: str | Path) -> list[Path]:
    """Remove the temporary folders that `write_all_or_none` left in ``folder`` when its
    process was killed (only while nothing else writes there); the folders removed."""
    return _remove_leftovers(Path(folder), _SET_PREFIX, "", folders=True)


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
