"""I/O of the analysis: tables (CSV written atomically, checked reads). Figure files:
`evomorph.figure_style`."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from evomorph.errors import InputError
from evomorph.files import write_text_atomic

if TYPE_CHECKING:
    pass


def write_csv_atomic(frame: pd.DataFrame, path: str | Path) -> Path:
    """A CSV (no index, full float precision, ``\\n`` line ends) written atomically."""
    return write_text_atomic(path, frame.to_csv(index=False, lineterminator="\n"))


def read_table(path: str | Path, required: Iterable[str] = ()) -> pd.DataFrame:
    """Read a .csv or .parquet table; `InputError` naming the file and any missing column."""
    p = Path(path)
    try:
        if p.suffix == ".parquet":
            frame = pd.read_parquet(p)
        elif p.suffix == ".csv":
            frame = pd.read_csv(p)
        else:
            raise InputError(f"{p}: unsupported table format {p.suffix!r}; use .csv or .parquet")
    except FileNotFoundError:
        raise InputError(f"{p}: no such file") from None
    except (OSError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{p}: cannot read table: {exc}") from None
    missing = [c for c in required if c not in frame.columns]
    if missing:
        raise InputError(f"{p}: missing column(s) {', '.join(missing)}")
    return frame
