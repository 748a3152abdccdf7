"""Statistics on hand-computed cases: R's wilcox.test (exact distributions enumerated here, the
normal approximation with ties written out), ties, zero differences, n < 6, all-equal data."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from evomorph.analysis.stats import (
    MEASURES,
    attainable_sizes,
    cliffs_delta,
    cliffs_delta_ci,
    compare_conditions,
    compare_measure,
    exact_rank_sum_p_values,
    holm,
    implied_effect,
    iqr_filtered,
    matched_pairs_rank_biserial,
    rank_sum_test,
    signed_rank_test,
)
from evomorph.errors import InputError

A = [0.42, 0.50, 0.31, 0.77, 0.60, 0.55, 0.48, 0.66]
B = [0.40, 0.30, 0.31, 0.52, 0.61, 0.35, 0.20, 0.50]  # one zero difference, tied |d|s


def _pairs(a, b) -> pd.DataFrame:
    return pd.DataFrame({"a": a, "b": b})


def _exact_rank_sum_p(x, y) -> float:
    """Two-sided p of R's exact rank-sum test: W counted over every way to give n_x of the
    ranks 1..N to x (no ties), p = min(1, 2 min(P(W <= w), P(W >= w)))."""
    nx, n = len(x), len(x) + len(y)
    ranks = stats.rankdata(np.r_[x, y])
    w = ranks[:nx].sum() - nx * (nx + 1) / 2
    # counts[k][s]: subsets of k of the ranks seen so far with rank sum s.
    counts = [[0] * (n * (n + 1) // 2 + 1) for _ in range(nx + 1)]
    counts[0][0] = 1
    for r in range(1, n + 1):
        for k in range(min(r, nx), 0, -1):
            for total in range(len(counts[k]) - 1, r - 1, -1):
                counts[k][total] += counts[k - 1][total - r]
    offset = nx * (nx + 1) // 2
    ws = {total - offset: c for total, c in enumerate(counts[nx]) if c}
    all_ = sum(ws.values())
    lower = sum(c for v, c in ws.items() if v <= w) / all_
    upper = sum(c for v, c in ws.items() if v >= w) / all_
    return min(1.0, 2 * min(lower, upper))


def _normal_rank_sum_p(x, y) -> float:
    """R's normal approximation: z = (W − n_x n_y / 2 − sign · 0.5) / sigma, sigma with the
    tie correction, p = 2 min(Phi(z), 1 − Phi(z))."""
    nx, ny = len(x), len(y)
    pooled = np.r_[x, y]
    ranks = stats.rankdata(pooled)
    w = ranks[:nx].sum() - nx * (nx + 1) / 2
    _, t = np.unique(pooled, return_counts=True)
    n = nx + ny
    sigma = math.sqrt(nx * ny / 12 * ((n + 1) - (t**3 - t).sum() / (n * (n - 1))))
    z = w - nx * ny / 2
    z = (z - math.copysign(0.5, z) * (z != 0)) / sigma
    return 2 * min(stats.norm.cdf(z), stats.norm.sf(z))


def test_rank_sum_is_exact_without_ties_as_r_with_the_distribution_enumerated() -> None:
    # 3 vs 4: x has ranks 1, 3, 4, so W = 8 - 6 = 2; enumerate all 35 rank sets of x.
    x, y = [1.0, 3.5, 4.5], [2.0, 6.0, 7.0, 8.0]
    w_all = [sum(c) - 6 for c in itertools.combinations(range(1, 8), 3)]
    assert len(w_all) == 35
    result = rank_sum_test(x, y)
    assert result.method == "exact" and result.statistic == 2.0  # ranks 1, 3, 4
    lower = sum(w <= 2 for w in w_all) / 35  # W = 0, 1, 2, 2 -> 4/35
    assert result.p == pytest.approx(min(1.0, 2 * lower), rel=1e-12)
    assert result.p == pytest.approx(8 / 35, rel=1e-12)
    # 10 vs 10 without ties: R is exact, scipy's default would use the normal approximation.
    rng = np.random.default_rng(7)
    a, b = rng.normal(size=10), rng.normal(size=10) + 1.0
    result = rank_sum_test(a, b)
    assert result.method == "exact"
    assert result.p == pytest.approx(_exact_rank_sum_p(a, b), rel=1e-9)
    assert result.p != pytest.approx(stats.mannwhitneyu(a, b).pvalue, rel=1e-3)
    # W above its mean: the upper tail.
    assert rank_sum_test(b, a).p == pytest.approx(result.p, rel=1e-12)
    assert rank_sum_test(b, a).statistic == 100 - result.statistic


def test_rank_sum_with_ties_or_50_values_is_normal_with_continuity_correction() -> None:
    x, y = [1.0, 2.0, 2.0, 3.0, 5.0], [2.0, 3.0, 4.0, 4.0, 6.0, 7.0]
    result = rank_sum_test(x, y)
    assert result.method == "normal" and result.statistic == 6.5
    # By hand: ties (2 x3, 3 x2, 4 x2), sigma^2 = 30/12 (12 - (24 + 6 + 6) / 110); W < 15.
    sigma = math.sqrt(30 / 12 * (12 - 36 / 110))
    z = (6.5 - 15 + 0.5) / sigma
    assert result.p == pytest.approx(2 * stats.norm.cdf(z), rel=1e-12)
    assert result.p == pytest.approx(_normal_rank_sum_p(x, y), rel=1e-12)
    # W above the mean: the correction goes the other way.
    flipped = rank_sum_test(y, x)
    assert flipped.statistic == 30 - 6.5
    assert flipped.p == pytest.approx(result.p, rel=1e-12)
    # 50 values in one sample, no ties: normal (R's limit is n < 50).
    big, small = np.arange(50) * 1.0, np.array([10.5, 20.5, 55.0])
    result = rank_sum_test(big, small)
    assert result.method == "normal"
    assert result.p == pytest.approx(_normal_rank_sum_p(big, small), rel=1e-12)
    assert rank_sum_test(big[:49], small).method == "exact"


def test_paper_table_3_p_values_cannot_come_from_20_pairs() -> None:
    # The smallest two-sided signed-rank p with 20 pairs is 2 / 2^20 = 1.9e-6 (exact), above
    # the paper's 8.3e-8 and 7.6e-7; the rank-sum test of 20 vs 20 runs goes down to 2 / C(40, 20).
    ups = np.arange(1, 21) / 10.0
    assert signed_rank_test(ups).p == pytest.approx(2 / 2**20, rel=1e-12)
    assert signed_rank_test(ups).p > 7.6e-7
    separated = rank_sum_test(ups, ups + 10.0)
    assert separated.p == pytest.approx(2 / math.comb(40, 20), rel=1e-9)


def test_signed_rank_is_r_exact_or_normal_with_correction() -> None:
    # Exact (no zero, no tie): enumerate the 2^5 sign patterns of ranks 1..5.
    d = np.array([0.4, -0.1, 0.9, 0.25, 0.6])  # |d| ranks 3, 1, 5, 2, 4; V = 3 + 5 + 2 + 4 = 14
    result = signed_rank_test(d)
    assert result.method == "exact" and result.statistic == 14.0
    v_all = [
        sum(r for r, s in zip(range(1, 6), signs, strict=True) if s)
        for signs in itertools.product((0, 1), repeat=5)
    ]
    upper = sum(v >= 14 for v in v_all) / 32  # V = 14, 15 -> 2 / 32
    assert result.p == pytest.approx(min(1.0, 2 * upper), rel=1e-12)
    assert result.p == pytest.approx(0.125, rel=1e-12)
    # A zero and a tie: normal, zeros dropped, tie-corrected sigma, continuity correction.
    d = np.array([0.5, -0.2, 0.3, 0.3, -0.1, 0.7, 0.0, 0.9])
    result = signed_rank_test(d)
    # Non-zero |d| ranks: 0.1 -> 1, 0.2 -> 2, 0.3 -> 3.5 (x2), 0.5 -> 5, 0.7 -> 6, 0.9 -> 7.
    n, v = 7, 5 + 3.5 + 3.5 + 6 + 7
    assert result.method == "normal" and result.statistic == v
    sigma = math.sqrt(n * (n + 1) * (2 * n + 1) / 24 - (2**3 - 2) / 48)
    z = (v - n * (n + 1) / 4 - 0.5) / sigma
    assert result.p == pytest.approx(2 * stats.norm.sf(z), rel=1e-12)
    assert result.p != pytest.approx(stats.wilcoxon(d).pvalue, rel=1e-3)  # scipy's default


def test_compare_measure_uses_r_tests_and_notes_ties() -> None:
    row = compare_measure(pd.Series(A), pd.Series(B), _pairs(A, B))
    d = np.array(A) - np.array(B)
    assert row["signed_rank_p"] == pytest.approx(signed_rank_test(d).p, rel=1e-12)
    assert row["signed_rank_method"] == "normal"  # one zero difference
    assert row["rank_sum_p"] == pytest.approx(_normal_rank_sum_p(A, B), rel=1e-12)
    assert row["rank_sum_statistic"] == pytest.approx(stats.mannwhitneyu(A, B).statistic)
    assert row["rank_sum_method"] == "normal"  # 0.31, 0.50 occur twice
    assert row["n_pairs"] == 8
    assert "1 zero difference(s) dropped" in row["note"]
    assert "rank-sum: tied values, normal approximation (as R)" in row["note"]


def test_effect_sizes_by_hand() -> None:
    # d = (+1, +2, -3): ranks 1, 2, 3 -> (3 - 3) / 6 = 0.
    assert matched_pairs_rank_biserial(np.array([1.0, 2.0, -3.0])) == 0.0
    # Ties in |d| share the average rank: d = (1, -1, 2): ranks 1.5, 1.5, 3 -> (4.5 - 1.5) / 6.
    assert matched_pairs_rank_biserial(np.array([1.0, -1.0, 2.0, 0.0])) == pytest.approx(0.5)
    assert math.isnan(matched_pairs_rank_biserial(np.zeros(4)))
    # 2 wins, 1 tie, 1 loss of 4 pairs -> (2 - 1) / 4.
    assert cliffs_delta(np.array([1.0, 3.0]), np.array([1.0, 2.0])) == pytest.approx(0.25)
    u = stats.mannwhitneyu(A, B).statistic
    assert cliffs_delta(np.array(A), np.array(B)) == pytest.approx(2 * u / 64 - 1)


def test_fewer_than_six_pairs_gives_the_exact_p_with_a_note() -> None:
    a, b = [1.0, 2.0, 3.0, 4.0, 5.0], [0.0, 0.5, 1.0, 1.5, 2.0]
    row = compare_measure(pd.Series(a), pd.Series(b), _pairs(a, b))
    assert row["signed_rank_p"] == pytest.approx(0.0625)  # 2 / 2^5, the smallest p with 5 pairs
    assert row["signed_rank_effect"] == 1.0
    assert "only 5 pairs" in row["note"]


def test_all_zero_differences_and_all_equal_values_give_nan_with_notes() -> None:
    same = [0.5] * 6
    row = compare_measure(pd.Series(same), pd.Series(same), _pairs(same, same))
    for key in ("signed_rank_p", "signed_rank_effect", "rank_sum_p", "rank_sum_effect"):
        assert math.isnan(row[key]), key
    assert "all paired differences are zero" in row["note"]
    assert "all values are equal" in row["note"]


def test_one_pair_is_not_testable() -> None:
    row = compare_measure(pd.Series([1.0]), pd.Series([2.0]), _pairs([1.0], [2.0]))
    assert math.isnan(row["signed_rank_p"]) and math.isnan(row["rank_sum_p"])
    assert "1 pair)" in row["note"]


def test_holm_matches_hand_values_and_skips_nan() -> None:
    p = [0.01, 0.04, float("nan"), 0.03, 0.5]
    # m = 4 valid: sorted 0.01, 0.03, 0.04, 0.5 -> 0.04, 0.09, max(0.09, 0.08), max(., 0.5).
    np.testing.assert_allclose(holm(p), [0.04, 0.09, np.nan, 0.09, 0.5])
    assert np.all(holm([0.9, 0.8]) == [1.0, 1.0])
    assert np.isnan(holm([float("nan")])).all()


def _runs(values_a: dict, values_b: dict, seeds=range(6)) -> pd.DataFrame:
    rows = []
    for cond, values in (("a", values_a), ("b", values_b)):
        for i in seeds:
            rows.append(
                {
                    "condition": cond,
                    "seed": 10 + i,
                    "seed_index": i,
                    **{m: values[m][i] for m in MEASURES},
                }
            )
    return pd.DataFrame(rows)


def test_experiment_table_pairs_by_seed_index_and_adjusts_over_nine_rows() -> None:
    rng = np.random.default_rng(3)
    va = {m: rng.uniform(size=6) for m in MEASURES}
    vb = {m: rng.uniform(size=6) + 0.5 for m in MEASURES}
    va["size"] = np.full(6, 7.0)
    vb["size"] = np.full(6, 7.0)  # all equal: NaN, not counted by Holm
    runs = _runs(va, vb).sample(frac=1.0, random_state=1)  # order must not matter
    table = compare_conditions(runs, "a", "b")
    assert list(table["measure"]) == list(MEASURES)
    assert table["label"].iloc[-1] == "Fitness" and table["label"].iloc[2] == (
        "Relative number of joints"
    )
    row = table.set_index("measure").loc["coverage"]
    assert row["signed_rank_p"] == pytest.approx(
        signed_rank_test(va["coverage"] - vb["coverage"]).p
    )
    assert row["rank_sum_p"] == pytest.approx(_exact_rank_sum_p(va["coverage"], vb["coverage"]))
    assert row["mean_b"] == pytest.approx(vb["coverage"].mean())
    assert math.isnan(table.set_index("measure").loc["size", "signed_rank_p"])
    np.testing.assert_allclose(table["rank_sum_p_holm"], holm(table["rank_sum_p"]))
    valid = table["signed_rank_p"].notna().sum()
    smallest = table["signed_rank_p"].min()
    assert table["signed_rank_p_holm"].min() == pytest.approx(min(1.0, valid * smallest))


def test_missing_condition_is_an_input_error() -> None:
    va = {m: np.ones(6) for m in MEASURES}
    with pytest.raises(InputError, match="no runs of condition 'c'"):
        compare_conditions(_runs(va, va), "a", "c")


def test_exact_p_of_3_against_3_and_the_u_a_printed_p_implies() -> None:
    # 3 v 3: the 20 rank sets of A give U = 0..9 with counts 1,1,2,3,3,3,3,2,1,1 (by hand:
    # the q-binomial [6 choose 3]); p(U) = min(1, 2·min(P(<=U), P(>=U))).
    ps = exact_rank_sum_p_values(3, 3)
    assert ps == pytest.approx([0.1, 0.2, 0.4, 0.7, 1.0, 1.0, 0.7, 0.4, 0.2, 0.1])
    for u, p in enumerate(ps):  # the same as R's test on a sample with that U
        x, y = np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0])
        combo = list(itertools.combinations(range(6), 3))
        for c in combo:
            values = np.arange(6.0)
            a, b = values[list(c)], np.delete(values, list(c))
            if rank_sum_test(a, b).statistic == u:
                assert rank_sum_test(a, b).p == pytest.approx(p)
                break
    assert rank_sum_test(x, y).p == pytest.approx(0.1)
    # p printed 0.4 is U = 2 (or 7): |delta| = 1 - 4/9.
    e = implied_effect(0.4, 3, 3)
    assert (e.u_low, e.u_high, e.attainable) == (2, 2, True)
    assert e.delta_low == e.delta_high == pytest.approx(5 / 9)
    # 0.3 lies between p(U=1) = 0.2 and p(U=2) = 0.4: not attainable, U bracketed by 1 and 2.
    e = implied_effect(0.3, 3, 3)
    assert (e.u_low, e.u_high, e.attainable) == (1, 2, False)
    assert (e.delta_low, e.delta_high) == pytest.approx((5 / 9, 7 / 9))
    with pytest.raises(InputError, match="outside the p-values of 3 against 3"):
        implied_effect(0.05, 3, 3)  # below the smallest p, 0.1


def test_the_papers_four_unattainable_p_values_and_their_delta_range() -> None:
    # Table 3: 7.6e-7, 8.3e-8, 2.4e-6, 2e-6 are exact p of 20 v 20 (U 33, 23, 39, 38);
    # 1.3e-6 (branching), 4.5e-6 (joints), 1.6e-6 (length), 0.0066 (size) are not.
    assert [implied_effect(p, 20, 20).u_low for p in (7.6e-7, 8.3e-8, 2.4e-6, 2e-6)] == [
        33, 23, 39, 38,
    ]  # fmt: skip
    for p, (lo, hi) in {
        1.3e-6: (35, 36),
        4.5e-6: (42, 43),
        1.6e-6: (36, 37),
        0.0066: (100, 101),
    }.items():
        e = implied_effect(p, 20, 20)
        assert (e.u_low, e.u_high, e.attainable) == (lo, hi, False)
        assert attainable_sizes(p, 20)  # attainable with fewer runs on a side
        assert all(n_a + n_b < 40 for n_a, n_b in attainable_sizes(p, 20))
    assert implied_effect(4.5e-6, 20, 20).delta_low == pytest.approx(0.785)
    assert implied_effect(8.3e-8, 20, 20).delta_high == pytest.approx(0.885)


def test_bootstrap_ci_of_cliffs_delta_is_seeded_bca_with_a_percentile_fallback() -> None:
    rng = np.random.default_rng(3)
    a, b = rng.normal(1.0, 1.0, 12), rng.normal(0.0, 1.0, 12)
    ci = cliffs_delta_ci(a, b)
    assert ci.method == "BCa" and ci.low < cliffs_delta(a, b) < ci.high
    assert cliffs_delta_ci(a, b) == ci  # fixed seed: the same interval
    assert -1 <= ci.low < ci.high <= 1
    # Complete separation: every resample has delta = 1, BCa is undefined -> percentile [1, 1].
    separated = cliffs_delta_ci([5.0, 6.0, 7.0], [1.0, 2.0, 3.0])
    assert (separated.low, separated.high, separated.method) == (1.0, 1.0, "percentile")
    assert math.isnan(cliffs_delta_ci([1.0], [2.0, 3.0]).low)


def test_iqr_filter_drops_values_beyond_1_5_iqr_as_r_quantile_type_7() -> None:
    # 1..8 and 30: R's quantile gives Q1 = 3, Q3 = 7, IQR 4: keep [-3, 13].
    values = [1, 2, 3, 4, 5, 6, 7, 8, 30.0]
    assert list(iqr_filtered(values)) == [1, 2, 3, 4, 5, 6, 7, 8]
    assert list(iqr_filtered([1.0, 2.0, np.nan])) == [1.0, 2.0]
