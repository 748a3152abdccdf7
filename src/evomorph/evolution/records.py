"""Run records: append-only JSON-lines journals during the run, Parquet files at the end.

Each journal line is a JSON array in column order. The state file stores each journal's
length in bytes and the SHA-256 of its content up to there, so a resumed run refuses a
journal that was edited or damaged, cuts off whatever a killed run appended after its last
state write, and then appends exactly what the uninterrupted run would have. The Parquet
files are written from the journals with fixed settings (no timestamps), so equal journals
give byte-identical files.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from evomorph.body.descriptors import COUNT_NAMES, DESCRIPTOR_NAMES
from evomorph.errors import InputError
from evomorph.files import write_error
from evomorph.sim.diagnostics import COLUMNS as DIAGNOSTIC_COLUMNS

_DESCRIPTOR_TYPES = {
    name: pa.int64() if name == "size" else pa.float64() for name in DESCRIPTOR_NAMES
}
_MORPHOLOGY_FIELDS = [pa.field(n, t) for n, t in _DESCRIPTOR_TYPES.items()] + [
    pa.field(n, pa.int64()) for n in COUNT_NAMES
]

#: history.parquet: one row per member of each generation's population after selection.
HISTORY_SCHEMA = pa.schema(
    [
        pa.field("generation", pa.int64()),
        pa.field("id", pa.int64()),
        pa.field("parent1", pa.int64()),
        pa.field("parent2", pa.int64()),
        pa.field("fitness", pa.float64()),
        *_MORPHOLOGY_FIELDS,
    ]
)
#: evaluations.parquet: one row per evaluation (= per individual ever born), the physics
#: diagnostics (`evomorph.sim.diagnostics.COLUMNS`) after the body and brain.
EVALUATIONS_SCHEMA = pa.schema(
    [
        pa.field("id", pa.int64()),
        pa.field("generation", pa.int64()),
        pa.field("parent1", pa.int64()),
        pa.field("parent2", pa.int64()),
        pa.field("fitness", pa.float64()),
        pa.field("valid", pa.bool_()),
        pa.field("reason", pa.string()),
        *_MORPHOLOGY_FIELDS,
        pa.field("body", pa.string()),
        pa.field("brain", pa.string()),
        *(
            pa.field(name, pa.string() if kind is str else pa.float64())
            for name, kind in DIAGNOSTIC_COLUMNS
        ),
    ]
)


class Journal:
    """An append-only JSON-lines file whose committed length and SHA-256 the state file keeps.

    The SHA-256 of the content runs along as rows are appended (no re-reading). A resumed run
    checks the file against the state's record before it computes anything (`verify`) and
    then cuts off what a killed run appended after its last state write (`truncate`); the
    rows for the Parquet files are read only from content that still matches (`rows`).
    ``recovery`` ends each error message: how to start over.
    """

    def __init__(self, path: Path, *, recovery: str) -> None:
        self.path = path
        self.recovery = recovery
        self.length = 0
        self._sha256 = hashlib.sha256()

    def record(self) -> dict[str, Any]:
        """What the state file keeps: ``{"bytes": length, "sha256": hex digest}``."""
        return {"bytes": self.length, "sha256": self._sha256.hexdigest()}

    def start(self) -> None:
        """Make the file empty (a run from generation 0)."""
        try:
            self.path.write_bytes(b"")
        except OSError as exc:
            raise write_error(self.path, exc) from None
        self.length = 0
        self._sha256 = hashlib.sha256()

    def verify(self, record: Any) -> None:
        """Check that the file starts with the content that ``record`` (what `record` gave the
        state file) describes, and go on from there; `InputError` naming the file if not. Reads
        that prefix once."""
        if (
            not isinstance(record, dict)
            or set(record) != {"bytes", "sha256"}
            or isinstance(record["bytes"], bool)
            or not isinstance(record["bytes"], int)
            or record["bytes"] < 0
            or not isinstance(record["sha256"], str)
        ):
            raise InputError(
                f"{self.path}: the state file's record of this journal is malformed; "
                f"{self.recovery}"
            )
        length = record["bytes"]
        size = self.path.stat().st_size if self.path.is_file() else None
        if size is None and length > 0:
            raise InputError(
                f"{self.path}: the journal is missing, but the state file records {length} "
                f"bytes of it; {self.recovery}"
            )
        if size is not None and size < length:
            raise InputError(
                f"{self.path}: the journal has {size} bytes but the state file records "
                f"{length} (cut short or edited); {self.recovery}"
            )
        sha256 = hashlib.sha256()
        if length:
            with self.path.open("rb") as f:
                while chunk := f.read(min(length - f.tell(), 1 << 20)):
                    sha256.update(chunk)
        if sha256.hexdigest() != record["sha256"]:
            raise InputError(
                f"{self.path}: the journal does not match the SHA-256 that the state file "
                f"records for its first {length} bytes (edited or damaged); {self.recovery}"
            )
        self.length = length
        self._sha256 = sha256

    def truncate(self) -> None:
        """Cut the file to the verified length (create it when that is 0)."""
        try:
            with self.path.open("r+b" if self.length else "ab") as f:
                f.truncate(self.length)
        except OSError as exc:
            raise write_error(self.path, exc) from None

    def append(self, rows: Iterable[Sequence[Any]]) -> int:
        """Append rows (flushed and synced); returns the new length in bytes."""
        data = "".join(json.dumps(list(row), allow_nan=True) + "\n" for row in rows).encode()
        try:
            with self.path.open("ab") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
                end = f.tell()
        except OSError as exc:
            raise write_error(self.path, exc) from None
        if end != self.length + len(data):
            raise InputError(
                f"{self.path}: the journal was changed by another program while this run "
                f"wrote it ({end - len(data)} bytes, expected {self.length}); {self.recovery}"
            )
        self._sha256.update(data)
        self.length = end
        return end

    def rows(self) -> list[list[Any]]:
        """The rows, once the file is found to hold exactly what this run wrote."""
        sha256 = hashlib.sha256()
        lines = []
        length = 0
        with self.path.open("rb") as f:
            for line in f:
                sha256.update(line)
                length += len(line)
                lines.append(line)
        if length != self.length or sha256.hexdigest() != self._sha256.hexdigest():
            raise InputError(
                f"{self.path}: the journal was changed by another program during the run "
                f"(it no longer matches what this run wrote); {self.recovery}"
            )
        return [json.loads(line) for line in lines]


def write_parquet(rows: Sequence[Sequence[Any]], schema: pa.Schema, path: Path) -> None:
    """Write rows (sequences in schema order) as the Parquet file ``path``, reproducibly; not
    atomic by itself (the run's outputs are written with `evomorph.files.write_all_or_none`)."""
    columns = list(zip(*rows, strict=True)) if rows else [() for _ in schema]
    table = pa.Table.from_arrays(
        [pa.array(list(col), type=f.type) for col, f in zip(columns, schema, strict=True)],
        schema=schema,
    )
    pq.write_table(
        table,
        path,
        compression="zstd",
        compression_level=3,
        use_dictionary=True,
        write_statistics=True,
        version="2.6",
    )
