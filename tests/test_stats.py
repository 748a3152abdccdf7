"""Statistics against scipy on known data: ties, zero differences, n < 6, all-equal data."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from evomorph.analysis.stats import (
    MEASURES,
    cliffs_delta,
    compare_conditions,
    compare_measure,
    holm,
    matched_pairs_rank_biserial,
)
from evomorph.errors import InputError

A = [0.42, 0.50, 0.31, 0.77, 0.60, 0.55, 0.48, 0.66]
B = [0.40, 0.30, 0.31, 0.52, 0.61, 0.35, 0.20, 0.50]  # one zero difference, tied |d|s


def _pairs(a, b) -> pd.DataFrame:
    return pd.DataFrame({"a": a, "b": b})


def test_signed_rank_and_rank_sum_match_scipy_with_ties_and_a_zero_difference() -> None:
    row = compare_measure(pd.Series(A), pd.Series(B), _pairs(A, B))
    expected_sr = stats.wilcoxon(A, B, alternative="two-sided")
    expected_rs = stats.mannwhitneyu(A, B, alternative="two-sided")
    assert row["signed_rank_p"] == pytest.approx(expected_sr.pvalue, rel=1e-12)
    assert row["signed_rank_statistic"] == pytest.approx(expected_sr.statistic)
    assert row["rank_sum_p"] == pytest.approx(expected_rs.pvalue, rel=1e-12)
    assert row["rank_sum_statistic"] == pytest.approx(expected_rs.statistic)
    assert row["n_pairs"] == 8
    assert "1 zero difference(s) dropped" in row["note"]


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


def test_fewer_than_six_pairs_gives_scipy_p_with_a_note() -> None:
    a, b = [1.0, 2.0, 3.0, 4.0, 5.0], [0.0, 0.5, 1.0, 1.5, 2.0]
    row = compare_measure(pd.Series(a), pd.Series(b), _pairs(a, b))
    assert row["signed_rank_p"] == pytest.approx(stats.wilcoxon(a, b).pvalue)
    assert row["signed_rank_p"] == pytest.approx(0.0625)  # the smallest p with 5 pairs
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
        stats.wilcoxon(va["coverage"], vb["coverage"]).pvalue
    )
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
