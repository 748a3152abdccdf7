"""The statistical figures of the records (docs/method.md §13.3) in PNG and PDF, with fixed
metadata so reruns write the same bytes: fitness, linear-actuator and descriptor progressions with
quartile envelopes, descriptor box plots and the EA-parameter table. Figures that picture robots
or terrains (the best morphologies, the environments, the module set) are `evomorph.viz.figures`.

Progressions are drawn as the reference's ``experiments/EC_students/plots.R`` draws them: per
generation the median over runs of each run's population mean (lines 265, 324), shaded between the
runs' 25 % and 75 % quantiles (lines 282-284, 320-322; R's default quantile, which is pandas').

Figures are built on `matplotlib.figure.Figure` (no pyplot state) in seaborn's style.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd
import seaborn as sns
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from evomorph.analysis.paper import MEASURE_LABELS
from evomorph.body.descriptors import DESCRIPTOR_NAMES
from evomorph.errors import InputError
from evomorph.figure_style import check_outputs, figure_style, save_figures


def condition_palette(conditions: Sequence[str]) -> dict[str, tuple[float, float, float]]:
    """One fixed colour per condition (colour-blind palette, in the given order)."""
    colors = sns.color_palette("colorblind", max(len(conditions), 3))
    return {c: tuple(colors[i]) for i, c in enumerate(conditions)}


def _require(frame: pd.DataFrame, columns: Sequence[str], what: str) -> None:
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise InputError(f"the {what} table lacks column(s) {', '.join(missing)}")


def _check_conditions(frame: pd.DataFrame, conditions: Sequence[str], what: str) -> None:
    present = set(map(str, frame["condition"].unique()))
    for condition in conditions:
        if condition not in present:
            raise InputError(
                f"the {what} table has no rows of condition {condition!r} "
                f"(it has: {', '.join(sorted(present))})"
            )


def progression_envelope(progression: pd.DataFrame, measure: str) -> pd.DataFrame:
    """Per condition and generation: the median over runs of ``measure`` (a per-run mean) and
    its lower and upper quartiles over runs (columns condition, generation, median, q25, q75,
    runs); runs with NaN (no valid individual) do not count."""
    _require(progression, ["condition", "seed", "generation", measure], "progression")
    grouped = progression.groupby(["condition", "generation"], sort=False)[measure]
    out = grouped.agg(
        median="median",
        q25=lambda s: s.quantile(0.25),
        q75=lambda s: s.quantile(0.75),
        runs="count",
    )
    return out.reset_index()


def _draw_envelopes(
    ax: Axes,
    env: pd.DataFrame,
    conditions: Sequence[str],
    palette: Mapping[str, tuple[float, float, float]],
) -> None:
    for condition in conditions:
        part = env[env["condition"] == condition].sort_values("generation")
        color = palette[condition]
        runs = int(part["runs"].max())
        ax.fill_between(part["generation"], part["q25"], part["q75"], color=color, alpha=0.25)
        ax.plot(part["generation"], part["median"], color=color, label=f"{condition} ({runs} runs)")


def plot_progression(
    progression: pd.DataFrame,
    conditions: Sequence[str],
    measure: str,
    out: Sequence[str | Path],
    *,
    ylabel: str,
    title: str = "",
    palette: Mapping[str, tuple[float, float, float]] | None = None,
) -> list[Path]:
    """Median over runs of a per-run measure (e.g. ``mean_fitness``, ``linear_actuators``) over
    generations, one curve per condition, shaded between the lower and upper quartiles."""
    paths = check_outputs(out)
    _require(progression, ["condition"], "progression")
    _check_conditions(progression, conditions, "progression")
    palette = palette or condition_palette(conditions)
    env = progression_envelope(progression[progression["condition"].isin(conditions)], measure)
    with figure_style():
        fig = Figure(figsize=(4.2, 3.0))
        ax = fig.add_subplot()
        _draw_envelopes(ax, env, conditions, palette)
        ax.set_xlabel("generation")
        ax.set_ylabel(ylabel)
        if title:
            ax.set_title(title)
        ax.legend(frameon=False)
        fig.tight_layout()
    return save_figures(fig, paths)


#: The panels of the descriptor progression: the 8 descriptors, then the mean fitness.
PROGRESSION_PANELS: tuple[str, ...] = (*DESCRIPTOR_NAMES, "mean_fitness")


def plot_descriptor_progression(
    progression: pd.DataFrame,
    conditions: Sequence[str],
    out: Sequence[str | Path],
    *,
    title: str = "",
    palette: Mapping[str, tuple[float, float, float]] | None = None,
) -> list[Path]:
    """One panel per descriptor and one for the mean fitness (3 × 3): per condition, the median
    over runs of the per-run population mean over generations, shaded between the quartiles; a
    dotted line marks the last generation, where the statistics are taken."""
    paths = check_outputs(out)
    _require(progression, ["condition", *PROGRESSION_PANELS], "progression")
    _check_conditions(progression, conditions, "progression")
    palette = palette or condition_palette(conditions)
    data = progression[progression["condition"].isin(conditions)]
    last = int(data["generation"].max())
    with figure_style():
        fig = Figure(figsize=(10.0, 8.0))
        axes = fig.subplots(3, 3, sharex=True)
        for ax, name in zip(axes.flat, PROGRESSION_PANELS, strict=True):
            _draw_envelopes(ax, progression_envelope(data, name), conditions, palette)
            ax.axvline(last, color="0.5", linestyle=":", linewidth=0.8)
            ax.set_title(MEASURE_LABELS[name], fontsize=9)
        for ax in axes[-1]:
            ax.set_xlabel("generation")
        handles, labels = axes.flat[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=len(conditions), frameon=False)
        if title:
            fig.suptitle(title)
        fig.tight_layout(rect=(0, 0.04, 1, 1))
    return save_figures(fig, paths)


def plot_descriptor_boxes(
    runs: pd.DataFrame,
    conditions: Sequence[str],
    out: Sequence[str | Path],
    *,
    title: str = "",
    palette: Mapping[str, tuple[float, float, float]] | None = None,
) -> list[Path]:
    """Box plots of the 8 descriptors (each run's population mean in the last generation),
    one panel per descriptor, one box per condition, the runs drawn as points."""
    paths = check_outputs(out)
    _require(runs, ["condition", *DESCRIPTOR_NAMES], "runs")
    _check_conditions(runs, conditions, "runs")
    palette = palette or condition_palette(conditions)
    data = runs[runs["condition"].isin(conditions)].copy()
    data["condition"] = pd.Categorical(data["condition"].astype(str), categories=list(conditions))
    with figure_style():
        fig = Figure(figsize=(10.0, 4.8))
        axes = fig.subplots(2, 4)
        for ax, name in zip(axes.flat, DESCRIPTOR_NAMES, strict=True):
            sns.boxplot(
                data=data,
                x="condition",
                y=name,
                hue="condition",
                palette=palette,
                ax=ax,
                legend=False,
                showfliers=False,
                width=0.6,
            )
            sns.stripplot(
                data=data, x="condition", y=name, color="0.2", size=3, jitter=False, ax=ax
            )
            ax.set_title(MEASURE_LABELS[name], fontsize=9)
            ax.set_xlabel("")
            ax.set_ylabel("")
            ax.tick_params(axis="x", labelsize=7)
        if title:
            fig.suptitle(title)
        fig.tight_layout()
    return save_figures(fig, paths)


def plot_parameter_table(rows: Sequence[tuple[str, str]], out: Sequence[str | Path]) -> list[Path]:
    """The EA-parameter table (the paper's Table 1) drawn as a figure."""
    paths = check_outputs(out)
    fig = Figure(figsize=(5.0, 0.3 * (len(rows) + 1)))
    ax = fig.add_subplot()
    ax.set_axis_off()
    table = ax.table(
        cellText=[list(r) for r in rows],
        colLabels=["Parameter", "Value"],
        loc="center",
        cellLoc="left",
        colLoc="left",
    )
    table.auto_set_font_size(False)
    table.set_fontsize(8)
    table.scale(1.0, 1.2)
    for (row, _col), cell in table.get_celld().items():
        cell.set_edgecolor("0.7")
        if row == 0:
            cell.set_text_props(fontweight="bold")
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=0.98)
    return save_figures(fig, paths)


#: The arms' markers in the ablation's forest plot, in the order of the arms.
ARM_MARKERS: tuple[str, ...] = ("o", "s", "D", "^", "v", "P", "X", "*", "<", ">")
#: The band of the paper's implied |delta|: its colour, and its least width (delta units), so
#: that a range of one value (a single U) shows.
BAND_COLOR, BAND_MIN_WIDTH = "0.55", 0.02


def plot_ablation(
    table: pd.DataFrame, arms: Sequence[str], out: Sequence[str | Path], *, title: str = ""
) -> list[Path]:
    """The ablation as a forest plot: a row per measure (`evomorph.analysis.ablation.
    ablation_table`), in it per arm Cliff's delta A − B as a mark and its 95 % CI as a line
    (one colour and marker per arm), and the |delta| range that the paper's p implies shaded
    on both sides of 0 (the paper states no direction), at least `BAND_MIN_WIDTH` wide."""
    from matplotlib.patches import Patch

    paths = check_outputs(out)
    _require(table, ["label", "paper_delta_low", "paper_delta_high"], "ablation")
    for arm in arms:
        _require(
            table, [f"{arm}_{f}" for f in ("delta", "delta_ci_low", "delta_ci_high")], "ablation"
        )
    palette = condition_palette(arms)
    rows = table.reset_index(drop=True)
    step = 0.7 / max(len(arms), 1)
    with figure_style():
        fig = Figure(figsize=(6.4, 1.0 + max(0.55, 0.13 * len(arms)) * len(rows)))
        ax = fig.add_subplot()
        for y, r in enumerate(rows.to_dict("records")):
            low, high = r["paper_delta_low"], r["paper_delta_high"]
            if not pd.isna(low):
                pad = max(0.0, BAND_MIN_WIDTH - (high - low)) / 2
                for a, b in ((low - pad, high + pad), (-high - pad, -low + pad)):
                    ax.fill_betweenx([y - 0.42, y + 0.42], a, b, color=BAND_COLOR, alpha=0.5, lw=0)
            for k, arm in enumerate(arms):
                yk = y - 0.35 + step * (k + 0.5)
                delta = r[f"{arm}_delta"]
                lo, hi = r[f"{arm}_delta_ci_low"], r[f"{arm}_delta_ci_high"]
                if not pd.isna(lo):
                    ax.plot([lo, hi], [yk, yk], color=palette[arm], lw=1.2)
                ax.plot(
                    [delta], [yk], marker=ARM_MARKERS[k % len(ARM_MARKERS)], color=palette[arm],
                    ms=4.5, ls="none",
                )  # fmt: skip
        ax.axvline(0.0, color="0.3", lw=0.8)
        ax.set_yticks(range(len(rows)), [str(v) for v in rows["label"]], fontsize=8)
        ax.set_ylim(len(rows) - 0.5, -0.5)
        ax.set_xlim(-1.05, 1.05)
        ax.set_xlabel("Cliff's delta A − B, 95 % bootstrap CI")
        handles: list[Artist] = [
            ax.plot([], [], marker=ARM_MARKERS[k % len(ARM_MARKERS)], color=palette[arm],
                    ls="-", lw=1.2, ms=4.5)[0]
            for k, arm in enumerate(arms)
        ]  # fmt: skip
        handles.append(Patch(color=BAND_COLOR, alpha=0.5))
        labels = [*arms, "|δ| the paper's p implies"]
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        if title:
            ax.set_title(title)
        fig.tight_layout()
    return save_figures(fig, paths)
