"""How every figure looks and is written, for the statistical figures (`evomorph.analysis`)
and the pictures of robots and terrains (`evomorph.viz`) alike: seaborn's style, the
resolution, and PNG/PDF files written atomically with fixed metadata, so that a rerun writes
the same bytes."""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from evomorph.errors import InputError
from evomorph.files import atomic_output

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Resolution (dots per inch) of the study's figures.
DPI = 200

#: Output formats by file suffix, with metadata that keeps reruns byte-identical.
FIGURE_FORMATS: dict[str, tuple[str, dict[str, None]]] = {
    ".png": ("png", {"Software": None}),
    ".pdf": ("pdf", {"CreationDate": None}),
}


@contextmanager
def figure_style() -> Iterator[None]:
    """seaborn's "whitegrid" style in its "paper" context, while a figure is drawn."""
    import seaborn as sns

    with sns.axes_style("whitegrid"), sns.plotting_context("paper"):
        yield


def check_outputs(paths: Sequence[str | Path]) -> list[Path]:
    """The output paths as `Path`s; `InputError` for an unknown suffix or a missing folder."""
    if not paths:
        raise InputError("no output file given")
    out = []
    for p in map(Path, paths):
        if p.suffix.lower() not in FIGURE_FORMATS:
            raise InputError(f"{p}: unsupported figure format {p.suffix!r}; use .png or .pdf")
        if not p.parent.is_dir():
            raise InputError(f"{p}: the folder {p.parent} does not exist")
        out.append(p)
    return out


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


def save_figures(fig: Figure, paths: Sequence[str | Path]) -> list[Path]:
    """Save ``fig`` to every path (PNG/PDF by suffix) at `DPI`, atomically, fixed metadata."""
    return [save_figure(fig, out, dpi=DPI) for out in check_outputs(paths)]
