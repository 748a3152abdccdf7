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

Each Cliff's delta comes with a 95 % bootstrap confidence interval (`cliffs_delta_ci`:
``scipy.stats.bootstrap``, BCa, a fixed seed; the percentile interval where BCa is undefined).
`implied_effect` inverts a printed p-value through R's exact null distribution: the range of U
and of |delta| consistent with it (docs/method.md §13).

Degenerate cases give NaN with a note instead of an exception: fewer than two values per group,
all paired differences zero, all values equal. With fewer than 6 pairs the signed-rank test
cannot reach p < 0.05 (two-sided); its p is still given, with a note.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from typing import Literal, ParamSpec, TypeVar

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
#: The bootstrap of every Cliff's delta: confidence level, resamples, and its fixed seed.
CI_LEVEL, CI_RESAMPLES, CI_SEED = 0.95, 9999, 20221
#: How a confidence interval was computed (the CSV's ``rank_sum_effect_ci_method``).
BCA, PERCENTILE = "BCa", "percentile"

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
    "rank_sum_effect_ci_low",
    "rank_sum_effect_ci_high",
    "rank_sum_effect_ci_method",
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


def _cliffs_delta_along(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
    """`cliffs_delta` of every resample at once (the vectorized statistic of the bootstrap)."""
    x, y = np.moveaxis(x, axis, -1), np.moveaxis(y, axis, -1)
    signs = np.sign(x[..., :, None] - y[..., None, :])
    delta: np.ndarray = signs.mean(axis=(-2, -1))
    return delta


@dataclass(frozen=True, kw_only=True)
class ConfidenceInterval:
    """A two-sided confidence interval and how it was computed (`BCA` or `PERCENTILE`)."""

    low: float
    high: float
    method: str


def bootstrap_ci(
    samples: Sequence[np.ndarray], statistic: Callable[..., np.ndarray], *, seed: int = CI_SEED
) -> ConfidenceInterval:
    """The `CI_LEVEL` bootstrap confidence interval of ``statistic`` (vectorized, with an
    ``axis`` keyword) of ``samples`` (``scipy.stats.bootstrap``: each sample resampled
    independently, `CI_RESAMPLES` resamples from ``seed``). BCa first; where BCa is undefined
    (every resample gives the same value, or its jackknife is degenerate: scipy returns NaN) the
    percentile interval of the same resamples."""

    def run(method: Literal["BCa", "percentile"], previous=None):  # type: ignore[no-untyped-def]
        return stats.bootstrap(
            tuple(samples),
            statistic,
            vectorized=True,
            n_resamples=0 if previous is not None else CI_RESAMPLES,
            confidence_level=CI_LEVEL,
            batch=1000,
            method=method,
            bootstrap_result=previous,
            rng=np.random.default_rng(seed),
        )

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # BCa's DegenerateDataWarning: handled below
        result = run("BCa")
        low, high = map(float, (result.confidence_interval.low, result.confidence_interval.high))
        if not (math.isnan(low) or math.isnan(high)):
            return ConfidenceInterval(low=low, high=high, method=BCA)
        result = run("percentile", result)
    ci = result.confidence_interval
    return ConfidenceInterval(low=float(ci.low), high=float(ci.high), method=PERCENTILE)


def cliffs_delta_ci(a: ArrayLike, b: ArrayLike, *, seed: int = CI_SEED) -> ConfidenceInterval:
    """The `bootstrap_ci` of Cliff's delta of ``a`` against ``b`` (e.g. complete separation
    gives the percentile interval). NaN values are dropped first; NaN bounds with fewer than
    two values in a sample."""
    x = np.asarray(a, dtype=float)
    y = np.asarray(b, dtype=float)
    x, y = x[~np.isnan(x)], y[~np.isnan(y)]
    if x.size < 2 or y.size < 2:
        return ConfidenceInterval(low=math.nan, high=math.nan, method="")
    return bootstrap_ci((x, y), _cliffs_delta_along, seed=seed)


def mean_ci(values: ArrayLike, *, seed: int = CI_SEED) -> ConfidenceInterval:
    """The `bootstrap_ci` of the mean of ``values`` (e.g. per-run statistics: the runs
    resampled). NaN values are dropped first; NaN bounds with fewer than two values."""
    x = np.asarray(values, dtype=float)
    x = x[~np.isnan(x)]
    if x.size < 2:
        return ConfidenceInterval(low=math.nan, high=math.nan, method="")
    return bootstrap_ci((x,), np.mean, seed=seed)


@cache
def exact_rank_sum_p_values(n_a: int, n_b: int) -> tuple[float, ...]:
    """R's exact two-sided p-value of the rank-sum test of n_a against n_b values without ties,
    for each U = 0 … n_a·n_b: p = min(1, 2·min(P(W <= U), P(W >= U))) under the null, the
    distribution counted exactly (the number of rank arrangements with each U)."""
    if n_a < 1 or n_b < 1:
        raise InputError(f"the rank-sum test needs values in both samples ({n_a}, {n_b})")
    # counts[u]: arrangements of i values of A among j of B with U = u, built up over j.
    table: list[list[tuple[int, ...]]] = [[(1,)] * (n_b + 1)]
    for i in range(1, n_a + 1):
        row: list[tuple[int, ...]] = [(1,)]
        for j in range(1, n_b + 1):
            # The largest value is A's (adds j to U) or B's.
            shorter_a, shorter_b = table[i - 1][j], row[j - 1]
            counts = [0] * (i * j + 1)
            for u, c in enumerate(shorter_a):
                counts[u + j] += c
            for u, c in enumerate(shorter_b):
                counts[u] += c
            row.append(tuple(counts))
        table.append(row)
    final = table[n_a][n_b]
    total = sum(final)
    lower = np.cumsum(final)
    upper = np.cumsum(final[::-1])[::-1]
    return tuple(
        min(1.0, 2 * float(min(lo, up)) / total) for lo, up in zip(lower, upper, strict=True)
    )


def printed_p(p: float) -> str:
    """A p-value as the paper prints it: two significant digits (C's ``%.2g``, the label of
    ggsignif's ``geom_signif``), e.g. 1.3e-06, 2e-06, 0.0066."""
    return f"{p:.2g}"


@dataclass(frozen=True, kw_only=True)
class ImpliedEffect:
    """What a printed p-value of R's exact rank-sum test of n_a against n_b values implies:
    the U (below its mean n_a·n_b/2; the mirror U' = n_a·n_b − U gives the same p) and the
    |Cliff's delta| = 1 − 2U/(n_a·n_b). ``attainable``: some U's exact p prints as the paper's;
    then [u_low, u_high] are those U. Otherwise no U does, and u_low, u_high are the two
    adjacent U whose p-values bracket it: the p lies between two attainable values."""

    n_a: int
    n_b: int
    u_low: int
    u_high: int
    attainable: bool

    @property
    def delta_low(self) -> float:
        """The smallest |delta| of the range (from ``u_high``)."""
        return 1 - 2 * self.u_high / (self.n_a * self.n_b)

    @property
    def delta_high(self) -> float:
        """The largest |delta| of the range (from ``u_low``)."""
        return 1 - 2 * self.u_low / (self.n_a * self.n_b)


def implied_effect(p: float, n_a: int, n_b: int) -> ImpliedEffect:
    """The U and |delta| range consistent with the printed p-value ``p`` (as `printed_p`
    rounds) of R's exact rank-sum test of n_a against n_b values without ties."""
    if not 0 < p <= 1:
        raise InputError(f"a p-value must be in (0, 1], got {p!r}")
    target = float(printed_p(p))
    half = n_a * n_b // 2
    p_of_u = exact_rank_sum_p_values(n_a, n_b)[: half + 1]  # increasing in U up to the mean
    matches = [u for u, q in enumerate(p_of_u) if float(printed_p(q)) == target]
    if matches:
        return ImpliedEffect(
            n_a=n_a, n_b=n_b, u_low=min(matches), u_high=max(matches), attainable=True
        )
    above = next((u for u, q in enumerate(p_of_u) if q > target), len(p_of_u))
    if above == 0 or above == len(p_of_u):
        raise InputError(
            f"p = {p:g} is outside the p-values of {n_a} against {n_b} values "
            f"({p_of_u[0]:.2g} to {p_of_u[-1]:.2g})"
        )
    return ImpliedEffect(n_a=n_a, n_b=n_b, u_low=above - 1, u_high=above, attainable=False)


def attainable_sizes(p: float, largest: int, smallest: int = 2) -> list[tuple[int, int]]:
    """Every (n_a, n_b), smallest <= n_b <= n_a <= largest, at which R's exact rank-sum test
    without ties has a p-value that prints as ``p``; largest n_a + n_b first."""
    sizes = [
        (n_a, n_b)
        for n_a in range(smallest, largest + 1)
        for n_b in range(smallest, n_a + 1)
        if implied_effect_or_none(p, n_a, n_b) is not None
    ]
    return sorted(sizes, key=lambda s: (-(s[0] + s[1]), -s[0]))


def implied_effect_or_none(p: float, n_a: int, n_b: int) -> ImpliedEffect | None:
    """`implied_effect` where ``p`` is attainable at n_a against n_b, else None."""
    try:
        effect = implied_effect(p, n_a, n_b)
    except InputError:
        return None
    return effect if effect.attainable else None


def iqr_filtered(values: ArrayLike) -> np.ndarray:
    """The values within [Q1 − 1.5·IQR, Q3 + 1.5·IQR] (R's default quantiles, type 7, which
    numpy's default "linear" method computes): the authors' "filtered" samples
    (``experiments/EC_students/plots.R:371-378``). NaN values are dropped first."""
    v: np.ndarray = np.asarray(values, dtype=float)
    v = v[~np.isnan(v)]
    if v.size == 0:
        return v
    q1, q3 = np.quantile(v, [0.25, 0.75])
    spread = 1.5 * (q3 - q1)
    kept: np.ndarray = v[(v >= q1 - spread) & (v <= q3 + spread)]
    return kept


_P = ParamSpec("_P")
_T = TypeVar("_T")


def _quiet(func: Callable[_P, _T], *args: _P.args, **kwargs: _P.kwargs) -> _T:
    """``func(*args, **kwargs)`` with its RuntimeWarnings silenced."""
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
    ci = ConfidenceInterval(low=nan, high=nan, method="")
    if x.size < 1 or y.size < 1 or x.size + y.size < 3:
        notes.append(f"rank-sum: n/a ({x.size} and {y.size} runs)")
    elif np.all(np.concatenate([x, y]) == x[0]):
        notes.append("rank-sum: n/a (all values are equal)")
    else:
        result = rank_sum_test(x, y)
        rs_stat, rs_p, rs_method = result.statistic, result.p, result.method
        rs_effect = cliffs_delta(x, y)
        ci = cliffs_delta_ci(x, y)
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
        rank_sum_effect_ci_low=ci.low,
        rank_sum_effect_ci_high=ci.high,
        rank_sum_effect_ci_method=ci.method,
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
