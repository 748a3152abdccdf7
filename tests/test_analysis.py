"""Aggregation, tables and figures of the analysis package, on synthetic records."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from synthetic_runs import history, write_run

from evomorph.analysis.aggregate import RunSource, aggregate_runs
from evomorph.analysis.figures import (
    plot_descriptor_boxes,
    plot_descriptor_progression,
    plot_progression,
    progression_envelope,
)
from evomorph.analysis.stats import compare_conditions
from evomorph.analysis.tables import (
    TableSpec,
    format_p_latex,
    format_p_markdown,
    latex_escape,
    to_latex,
    to_markdown,
)
from evomorph.cli import main
from evomorph.errors import InputError


def _sources(tmp_path: Path, conditions=("a", "b"), seeds=(3, 5, 7)) -> list[RunSource]:
    out = []
    for c in conditions:
        for i, s in enumerate(seeds):
            path = write_run(tmp_path / c / f"seed_{s}", s + len(c), shift=0.2 * (c == "b"))
            out.append(RunSource(condition=c, seed=s, seed_index=i, history=path))
    return out


def test_aggregate_takes_the_last_generation_and_ignores_invalid_fitness(tmp_path: Path) -> None:
    h = history(1, generations=2, mu=4)
    h.loc[(h["generation"] == 2) & (h["id"] == h["id"].max()), "fitness"] = -math.inf
    path = tmp_path / "history.parquet"
    h.sample(frac=1.0, random_state=0).to_parquet(path)  # row order must not matter
    runs, progression = aggregate_runs(
        [RunSource(condition="x", seed=9, seed_index=0, history=path)]
    )
    last = h[h["generation"] == 2]
    valid = last[np.isfinite(last["fitness"])]
    row = runs.iloc[0]
    assert (row["generation"], row["population"], row["invalid"]) == (2, 4, 1)
    assert row["mean_fitness"] == pytest.approx(valid["fitness"].mean())
    assert row["max_fitness"] == pytest.approx(valid["fitness"].max())
    assert row["symmetry"] == pytest.approx(valid["symmetry"].mean())
    assert row["bricks"] == pytest.approx(valid["bricks"].mean())
    assert list(progression["generation"]) == [0, 1, 2]
    g0 = h[h["generation"] == 0]
    assert progression.iloc[0]["linear_actuators"] == pytest.approx(g0["linear_actuators"].mean())


def test_run_means_leave_out_invalid_individuals_by_hand(tmp_path: Path) -> None:
    # Generation 0: sizes 2, 4 (valid) and 10 (fitness -inf); generation 1: nobody is valid.
    h = history(2, generations=1, mu=3)
    h["fitness"] = [0.5, 1.5, -math.inf, -math.inf, -math.inf, -math.inf]
    h["size"] = [2, 4, 10, 3, 3, 3]
    h["branching"] = [0.2, 0.4, 1.0, 0.5, 0.5, 0.5]
    h["linear_actuators"] = [0, 2, 7, 1, 1, 1]
    path = tmp_path / "history.parquet"
    h.to_parquet(path)
    runs, progression = aggregate_runs(
        [RunSource(condition="x", seed=2, seed_index=0, history=path)]
    )
    g0 = progression.iloc[0]
    assert (g0["population"], g0["invalid"]) == (3, 1)
    assert g0["size"] == 3.0 and g0["branching"] == pytest.approx(0.3)
    assert g0["linear_actuators"] == 1.0 and g0["mean_fitness"] == 1.0
    last = runs.iloc[0]
    assert (last["population"], last["invalid"]) == (3, 3)
    assert math.isnan(last["size"]) and math.isnan(last["mean_fitness"])


def test_aggregate_rejects_missing_columns_and_duplicates(tmp_path: Path) -> None:
    path = tmp_path / "h.parquet"
    history(1).drop(columns=["symmetry"]).to_parquet(path)
    with pytest.raises(InputError, match="missing column.*symmetry"):
        aggregate_runs([RunSource(condition="x", seed=1, seed_index=0, history=path)])
    good = _sources(tmp_path)[0]
    with pytest.raises(InputError, match="listed twice"):
        aggregate_runs([good, good])
    with pytest.raises(InputError, match="no such file"):
        aggregate_runs(
            [RunSource(condition="x", seed=1, seed_index=0, history=tmp_path / "n.parquet")]
        )


def test_p_formats_follow_the_paper() -> None:
    assert format_p_markdown(0.82) == "0.82"
    assert format_p_markdown(0.0066) == "0.0066"
    assert format_p_markdown(1.3e-6) == "1.3·10⁻⁶"
    assert format_p_latex(1.3e-6) == r"1.3 \cdot 10^{-6}"
    assert format_p_markdown(float("nan")) == "n/a"
    assert latex_escape("plain_la & 50%") == r"plain\_la \& 50\%"


def test_tables_bold_significant_p_and_keep_the_paper_rows(tmp_path: Path) -> None:
    runs, _ = aggregate_runs(_sources(tmp_path, seeds=tuple(range(1, 9))))
    table = compare_conditions(runs, "a", "b")
    spec = TableSpec(
        title="A vs. B", condition_a="a", condition_b="b", headline="signed_rank", alpha=0.05
    )
    md = to_markdown(table, spec)
    rows = [line for line in md.splitlines() if line.startswith("| ") and "Descriptor" not in line]
    assert [r.split(" | ")[0][2:] for r in rows] == list(table["label"])
    for r, p in zip(rows, table["signed_rank_p"], strict=True):
        cell = r.split(" | ")[3]
        assert cell.startswith("**") == (p < 0.05), (cell, p)
    tex = to_latex(table, spec)
    assert tex.count(r"\\") >= 11 and r"\midrule" in tex
    assert (r"$\mathbf{" in tex) == bool((table["signed_rank_p"] < 0.05).any())
    with pytest.raises(InputError, match="headline"):
        TableSpec(title="", condition_a="a", condition_b="b", headline="t_test", alpha=0.05)


def test_progression_envelope_is_median_and_quartiles_over_runs() -> None:
    prog = pd.DataFrame(
        {
            "condition": ["a"] * 4,
            "seed": [1, 2, 3, 4],
            "generation": [0] * 4,
            "mean_fitness": [1.0, 2.0, 3.0, 10.0],
        }
    )
    env = progression_envelope(prog, "mean_fitness").iloc[0]
    assert env["median"] == 2.5 and env["runs"] == 4  # not the mean, 4.0
    # R's quantile(type 7): 1 + 0.75 (2 - 1) and 3 + 0.25 (10 - 3).
    assert env["q25"] == pytest.approx(1.75) and env["q75"] == pytest.approx(4.75)
    prog.loc[3, "mean_fitness"] = float("nan")  # a run without a valid individual
    env = progression_envelope(prog, "mean_fitness").iloc[0]
    assert env["median"] == 2.0 and env["runs"] == 3


def test_figures_are_byte_identical_on_rerun(tmp_path: Path) -> None:
    runs, progression = aggregate_runs(_sources(tmp_path))
    out = [tmp_path / "f.png", tmp_path / "f.pdf"]
    plot_progression(progression, ["a", "b"], "mean_fitness", out, ylabel="fitness")
    first = [p.read_bytes() for p in out]
    plot_progression(progression, ["a", "b"], "mean_fitness", out, ylabel="fitness")
    assert [p.read_bytes() for p in out] == first
    plot_descriptor_progression(progression, ["a", "b"], out)
    first = [p.read_bytes() for p in out]
    plot_descriptor_progression(progression, ["a", "b"], out)
    assert [p.read_bytes() for p in out] == first
    with pytest.raises(InputError, match="no rows of condition 'c'"):
        plot_descriptor_progression(progression, ["a", "c"], out)
    with pytest.raises(InputError, match="no rows of condition 'c'"):
        plot_descriptor_boxes(runs, ["a", "c"], [tmp_path / "d.png"])
    with pytest.raises(InputError, match="unsupported figure format"):
        plot_descriptor_boxes(runs, ["a", "b"], [tmp_path / "d.svg"])


def test_cli_aggregate_and_stats_write_the_tables(tmp_path: Path, capsys) -> None:
    args = []
    for s in _sources(tmp_path, seeds=(1, 2, 3, 4, 5, 6)):
        args += ["--run", s.condition, str(s.seed), str(s.seed_index), str(s.history)]
    runs_csv, prog_csv = tmp_path / "runs.csv", tmp_path / "prog.csv"
    assert (
        main(["aggregate", *args, "--out-runs", str(runs_csv), "--out-progression", str(prog_csv)])
        == 0
    )
    assert len(pd.read_csv(runs_csv)) == 12
    out = [str(tmp_path / f"t.{e}") for e in ("csv", "md", "tex")]

    def stats(*conditions: str) -> int:
        return main(
            ["stats", "--runs", str(runs_csv), "--conditions", *conditions]
            + ["--out-csv", out[0], "--out-md", out[1], "--out-tex", out[2]]
        )

    assert stats("a", "b") == 0 and len(pd.read_csv(out[0])) == 9
    assert stats("a", "z") == 2
    assert "no runs of condition 'z'" in capsys.readouterr().err
