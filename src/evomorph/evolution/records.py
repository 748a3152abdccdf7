"""Run records: append-only JSON-lines journals during the run, Parquet files at the end.

Each journal line is a JSON array in column order. The state file stores each journal's
length in bytes, so a resumed run cuts off whatever a killed run appended after its last
state write and then appends exactly what the uninterrupted run would have. The Parquet
files are written from the journals with fixed settings (no timestamps), so equal journals
give byte-identical files.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from evomorph.body.descriptors import COUNT_NAMES, DESCRIPTOR_NAMES
from evomorph.errors import InputError
from evomorph.files import atomic_path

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
#: evaluations.parquet: one row per evaluation (= per individual ever born).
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
    ]
)


class Journal:
    """An append-only JSON-lines file whose committed length the state file remembers."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def reset(self, length: int) -> None:
        """Cut the file to ``length`` bytes (create it empty when ``length`` is 0)."""
        if length == 0:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.path.write_bytes(b"")
            return
        size = self.path.stat().st_size if self.path.exists() else -1
        if size < length:
            raise InputError(
                f"{self.path}: the journal has {max(size, 0)} bytes but the state file "
                f"records {length}; the run directory is inconsistent (delete it to start over)"
            )
        with self.path.open("r+b") as f:
            f.truncate(length)

    def append(self, rows: Iterable[Sequence[Any]]) -> int:
        """Append rows (flushed and synced); returns the new length in bytes."""
        text = "".join(json.dumps(list(row), allow_nan=True) + "\n" for row in rows)
        with self.path.open("ab") as f:
            f.write(text.encode())
            f.flush()
            os.fsync(f.fileno())
            return f.tell()

    def rows(self) -> list[list[Any]]:
        with self.path.open("rb") as f:
            return [json.loads(line) for line in f]


def write_parquet(rows: Sequence[Sequence[Any]], schema: pa.Schema, path: Path) -> None:
    """Write rows (sequences in schema order) as a Parquet file, atomically and reproducibly."""
    columns = list(zip(*rows, strict=True)) if rows else [() for _ in schema]
    table = pa.Table.from_arrays(
        [pa.array(list(col), type=f.type) for col, f in zip(columns, schema, strict=True)],
        schema=schema,
    )
    with atomic_path(path) as tmp:
        pq.write_table(
            table,
            tmp,
            compression="zstd",
            compression_level=3,
            use_dictionary=True,
            write_statistics=True,
            version="2.6",
        )
