"""I/O of the analysis: tables (CSV written atomically, checked reads) and figure files (PNG/PDF
written atomically with fixed metadata, so that a rerun writes the same bytes)."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from evomorph.errors import InputError
from evomorph.files import atomic_output, write_text_atomic

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Output formats by file suffix, with metadata that keeps reruns byte-identical.
FIGURE_FORMATS: dict[str, tuple[str, dict[str, None]]] = {
    ".png": ("png", {"Software": None}),
    ".pdf": ("pdf", {"CreationDate": None}),
}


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


def save_figure(fig: Figure, out_path: str | os.PathLike[str], *, dpi: int) -> Path:
    """Save ``fig`` as PNG or PDF (by suffix) atomically, with metadata fixed so that a rerun
    writes the same bytes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    out = Path(out_path)
    fmt = FIGURE_FORMATS.get(out.suffix.lower())
    if fmt is None:
        raise InputError(f"{out}: unsupported figure format {out.suffix!r}; use .png or .pdf")
    fmt_name, metadata = fmt
    FigureCanvasAgg(fig)
    with atomic_output(out) as handle:
        fig.savefig(handle, format=fmt_name, dpi=dpi, metadata=metadata)
    return out
