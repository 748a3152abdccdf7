"""Per-experiment statistics: for each of the 8 descriptors and fitness, the Wilcoxon rank-sum
test (runs are independent; the test the authors' code ran, see below) and the Wilcoxon
signed-rank test (runs paired by seed index; the test the paper's text names), their effect sizes,
and Holm-adjusted p-values over the rows.

Both tests are computed as R's ``wilcox.test`` computes them with its defaults (R up to 4.5:
two-sided, ``exact = NULL``, ``correct = TRUE``): the paper's p-values come from ggsignif's
``geom_signif(test = "wilcox.test")`` in the reference's ``experiments/EC_students/plots.R:424``,
which calls ``wilcox.test(group_1, group_2)``, the unpaired rank-sum test. R uses the exact null
distribution when both samples have fewer than 50 values and there are no ties (signed-rank: fewer
than 50 non-zero differences, no zero and no tie), otherwise the normal approximation with the
tie-corrected variance and a continuity correction of 0.5 towards the mean; two-sided
p = min(1, 2 · min(lower, upper)). scipy.stats computes each of these branches; only the choice
of branch, the effect sizes and the Holm step-down are done here.

Degenerate cases give NaN with a note instead of an exception: fewer than two values per group,
all paired differences zero, all values equal. With fewer than 6 pairs the signed-rank test
cannot reach p < 0.05 (two-sided); its p is still given, with a note.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy import stats

from evomorph.analysis.paper import MEASURE_LABELS
from evomorph.body.descriptors import DESCRIPTOR_NAMES
from evomorph.errors import InputError

#: The measures compared, in table order: the 8 descriptors, then the final mean fitness.
MEASURES: tuple[str, ...] = (*DESCRIPTOR_NAMES, "mean_fitness")
#: The two tests, as the config's ``headline`` names them.
TESTS: tuple[str, ...] = ("signed_rank", "rank_sum")
#: Fewest pairs with which a two-sided signed-rank test can reach p < 0.05.
MIN_PAIRS_FOR_5_PERCENT = 6
#: R's wilcox.test uses the exact distribution only for samples smaller than this.
R_EXACT_BELOW = 50
#: How a p-value was computed (the CSV's ``*_method`` columns).
EXACT, NORMAL = "exact", "normal"

STATS_COLUMNS: tuple[str, ...] = (
    "measure",
    "label",
    "n_a",
    "n_b",
    "n_pairs",
    "mean_a",
    "mean_b",
    "median_a",
    "median_b",
    "signed_rank_statistic",
    "signed_rank_p",
    "signed_rank_p_holm",
    "signed_rank_effect",
    "signed_rank_method",
    "rank_sum_statistic",
    "rank_sum_p",
    "rank_sum_p_holm",
    "rank_sum_effect",
    "rank_sum_method",
    "note",
)


def holm(p_values: ArrayLike) -> np.ndarray:
    """Holm's step-down adjusted p-values; NaN entries stay NaN and do not count in m."""
    p = np.asarray(p_values, dtype=float)
    out = np.full(p.shape, np.nan)
    valid = np.flatnonzero(~np.isnan(p))
    m = valid.size
    if m == 0:
        return out
    order = valid[np.argsort(p[valid], kind="stable")]
    running = 0.0
    for rank, index in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[index]))
        out[index] = running
    return out


def matched_pairs_rank_biserial(differences: np.ndarray) -> float:
    """(R+ − R−) / (R+ + R−) over the non-zero differences (ranks of |d|, ties averaged), the
    effect size of the signed-rank test with zeros dropped; NaN if every difference is zero."""
    d = np.asarray(differences, dtype=float)
    d = d[d != 0]
    if d.size == 0:
        return float("nan")
    ranks = stats.rankdata(np.abs(d))
    plus, minus = ranks[d > 0].sum(), ranks[d < 0].sum()
    return float((plus - minus) / (plus + minus))


def cliffs_delta(a: np.ndarray, b: np.ndarray) -> float:
    """P(A > B) − P(A < B) over all pairs (= the rank-biserial correlation of the U test)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.size == 0 or b.size == 0:
        return float("nan")
    diff = a[:, None] - b[None, :]
    return float((np.sum(diff > 0) - np.sum(diff < 0)) / diff.size)


def _quiet(func, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return func(*args, **kwargs)


@dataclass(frozen=True, kw_only=True)
class WilcoxonResult:
    """One test: R's statistic (W of the rank-sum test, V of the signed-rank test), the two-sided
    p-value, and whether it came from the exact distribution or the normal approximation."""

    statistic: float
    p: float
    method: str


def _has_ties(values: np.ndarray) -> bool:
    return bool(np.unique(values).size < values.size)


def rank_sum_test(x: ArrayLike, y: ArrayLike) -> WilcoxonResult:
    """R's ``wilcox.test(x, y)``: W = the U statistic of ``x`` (ranks of ``x`` in the pooled
    sample minus n_x (n_x + 1) / 2); exact if both samples have fewer than 50 values and no value
    occurs twice in the pooled sample, else normal with tie-corrected variance and continuity
    correction. NaN values are dropped first, as R drops NA."""
    a = np.asarray(x, dtype=float)
    b = np.asarray(y, dtype=float)
    a, b = a[~np.isnan(a)], b[~np.isnan(b)]
    if a.size < 1 or b.size < 1:
        raise InputError(f"the rank-sum test needs values in both samples ({a.size}, {b.size})")
    exact = a.size < R_EXACT_BELOW and b.size < R_EXACT_BELOW and not _has_ties(np.r_[a, b])
    result = _quiet(
        stats.mannwhitneyu,
        a,
        b,
        alternative="two-sided",
        use_continuity=True,
        method="exact" if exact else "asymptotic",
    )
    return WilcoxonResult(
        statistic=float(result.statistic),
        p=float(result.pvalue),
        method=EXACT if exact else NORMAL,
    )


def signed_rank_test(differences: ArrayLike) -> WilcoxonResult:
    """R's ``wilcox.test(a, b, paired = TRUE)`` on ``differences`` = a − b: zero differences
    dropped (n counts the others); V = the sum of the ranks of |d| over the positive d; exact if
    n < 50 and there was no zero and no tie in |d|, else normal with tie-corrected variance and
    continuity correction. NaN values are dropped first."""
    d = np.asarray(differences, dtype=float)
    d = d[~np.isnan(d)]
    nonzero = d[d != 0]
    if nonzero.size < 1:
        raise InputError("the signed-rank test needs a non-zero difference")
    exact = (
        nonzero.size < R_EXACT_BELOW and nonzero.size == d.size and not _has_ties(np.abs(nonzero))
    )
    result = _quiet(
        stats.wilcoxon,
        nonzero,
        zero_method="wilcox",
        correction=True,
        alternative="two-sided",
        method="exact" if exact else "approx",
    )
    ranks = stats.rankdata(np.abs(nonzero))
    return WilcoxonResult(
        statistic=float(ranks[nonzero > 0].sum()),
        p=float(result.pvalue),
        method=EXACT if exact else NORMAL,
    )


def compare_measure(
    a: pd.Series, b: pd.Series, pairs: pd.DataFrame | None = None
) -> dict[str, float | int | str]:
    """Both tests and effect sizes for one measure. ``a``/``b`` are the runs' values of the two
    conditions; ``pairs`` (columns a, b) the values matched by seed index."""
    x = a.dropna().to_numpy(dtype=float)
    y = b.dropna().to_numpy(dtype=float)
    notes: list[str] = []
    nan = float("nan")
    row: dict[str, float | int | str] = {
        "n_a": int(x.size),
        "n_b": int(y.size),
        "mean_a": float(x.mean()) if x.size else nan,
        "mean_b": float(y.mean()) if y.size else nan,
        "median_a": float(np.median(x)) if x.size else nan,
        "median_b": float(np.median(y)) if y.size else nan,
    }
    # Signed rank, paired by seed index.
    if pairs is None:
        pairs = pd.DataFrame({"a": [], "b": []})
    pairs = pairs.dropna()
    differences = pairs["a"].to_numpy(dtype=float) - pairs["b"].to_numpy(dtype=float)
    n_pairs = int(differences.size)
    row["n_pairs"] = n_pairs
    sr_stat = sr_p = sr_effect = nan
    sr_method = ""
    if n_pairs < 2:
        notes.append(f"signed-rank: n/a ({n_pairs} pair{'s' if n_pairs != 1 else ''})")
    elif np.all(differences == 0):
        notes.append("signed-rank: n/a (all paired differences are zero)")
    else:
        result = signed_rank_test(differences)
        sr_stat, sr_p, sr_method = result.statistic, result.p, result.method
        sr_effect = matched_pairs_rank_biserial(differences)
        zeros = int(np.sum(differences == 0))
        if zeros:
            notes.append(f"signed-rank: {zeros} zero difference(s) dropped")
        if n_pairs < MIN_PAIRS_FOR_5_PERCENT:
            notes.append(f"signed-rank: only {n_pairs} pairs, p < 0.05 is unreachable")
    # Rank sum / Mann-Whitney U, independent samples.
    rs_stat = rs_p = rs_effect = nan
    rs_method = ""
    if x.size < 1 or y.size < 1 or x.size + y.size < 3:
        notes.append(f"rank-sum: n/a ({x.size} and {y.size} runs)")
    elif np.all(np.concatenate([x, y]) == x[0]):
        notes.append("rank-sum: n/a (all values are equal)")
    else:
        result = rank_sum_test(x, y)
        rs_stat, rs_p, rs_method = result.statistic, result.p, result.method
        rs_effect = cliffs_delta(x, y)
        if rs_method == NORMAL and x.size < R_EXACT_BELOW and y.size < R_EXACT_BELOW:
            notes.append("rank-sum: tied values, normal approximation (as R)")
    row.update(
        signed_rank_statistic=sr_stat,
        signed_rank_p=sr_p,
        signed_rank_effect=sr_effect,
        signed_rank_method=sr_method,
        rank_sum_statistic=rs_stat,
        rank_sum_p=rs_p,
        rank_sum_effect=rs_effect,
        rank_sum_method=rs_method,
        note="; ".join(notes),
    )
    return row


def compare_conditions(
    runs: pd.DataFrame, condition_a: str, condition_b: str, measures: Sequence[str] = MEASURES
) -> pd.DataFrame:
    """The statistics table of one experiment: a row per measure (columns `STATS_COLUMNS`),
    A − B differences, Holm adjustment over the rows for each test."""
    for column in ("condition", "seed_index", *measures):
        if column not in runs.columns:
            raise InputError(f"the runs table has no column {column!r}")
    groups = {}
    for condition in (condition_a, condition_b):
        group = runs[runs["condition"] == condition]
        if group.empty:
            present = ", ".join(sorted(map(str, runs["condition"].unique())))
            raise InputError(f"no runs of condition {condition!r} (the table has: {present})")
        if group["seed_index"].duplicated().any():
            raise InputError(f"condition {condition!r} has two runs with the same seed index")
        groups[condition] = group.set_index("seed_index")
    ga, gb = groups[condition_a], groups[condition_b]
    rows = []
    for measure in measures:
        pairs = pd.DataFrame({"a": ga[measure], "b": gb[measure]}).dropna()
        row = compare_measure(ga[measure], gb[measure], pairs)
        rows.append({"measure": measure, "label": MEASURE_LABELS.get(measure, measure), **row})
    table = pd.DataFrame(rows)
    for test in TESTS:
        table[f"{test}_p_holm"] = holm(table[f"{test}_p"].to_numpy())
    return table[list(STATS_COLUMNS)]


def is_significant(p: float, alpha: float) -> bool:
    """p < alpha, False for NaN."""
    return not math.isnan(p) and p < alpha
