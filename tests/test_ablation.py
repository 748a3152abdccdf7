"""`evomorph ablation`: one experiment's rank-sum p and Cliff's delta (95 % bootstrap CI) in
each arm beside the paper's p and the |delta| it implies, on hand-computed 3 v 3 runs; and a
missing or bad arm file named in the error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread
from synthetic_runs import write_runs_table

from evomorph.analysis.stats import cliffs_delta_ci
from evomorph.cli import main

A, B = "plain_nola", "rough_nola"
#: Complete separation: U = 0, delta = −1; R's exact two-sided p = 2 · 1/C(6, 3) = 0.1.
SEPARATED = {A: [0.1, 0.2, 0.3], B: [0.4, 0.5, 0.6]}
#: A > B in 5 of the 9 pairs, A < B in 4: delta = 1/9, U = 5 (of 0 … 9, mean 4.5): p = 1.
MIXED = {A: [0.1, 0.4, 0.6], B: [0.2, 0.3, 0.5]}


def _ablation(tmp_path: Path, *arms: tuple[str, Path], extra: tuple[str, ...] = ()) -> int:
    args = ["ablation", "--conditions", A, B, "--paper", "exp2", "--alpha", "0.2", *extra]
    for name, path in arms:
        args += ["--arm", name, str(path)]
    out = [str(tmp_path / f"ablation.{ext}") for ext in ("csv", "md")]
    figures = [str(tmp_path / "ablation.png"), str(tmp_path / "ablation.pdf")]
    return main([*args, "--out-csv", out[0], "--out-md", out[1], "--out-figure", *figures])


def test_each_arms_p_and_delta_beside_the_papers(tmp_path: Path) -> None:
    separated = write_runs_table(tmp_path / "sep" / "runs.csv", SEPARATED)
    mixed = write_runs_table(tmp_path / "mixed" / "runs.csv", MIXED)
    assert _ablation(tmp_path, ("sep", separated), ("mixed", mixed)) == 0
    table = pd.read_csv(tmp_path / "ablation.csv").set_index("measure")
    assert len(table) == 9 and table.index[-1] == "mean_fitness"
    assert table["sep_p"].tolist() == pytest.approx([0.1] * 9)
    assert (table["sep_delta"] == -1.0).all()
    # Every resample is separated too: BCa is undefined, the percentile interval is [-1, -1].
    assert (table["sep_delta_ci_low"] == -1.0).all() and (table["sep_delta_ci_high"] == -1.0).all()
    assert (table["sep_delta_ci_method"] == "percentile").all()
    assert table["mixed_p"].tolist() == pytest.approx([1.0] * 9)
    assert table["mixed_delta"].tolist() == pytest.approx([1 / 9] * 9)
    ci = cliffs_delta_ci(MIXED[A], MIXED[B])
    assert table.loc["coverage", "mixed_delta_ci_low"] == pytest.approx(ci.low)
    assert table.loc["coverage", "mixed_delta_ci_high"] == pytest.approx(ci.high)
    assert ci.low < 1 / 9 < ci.high
    assert (table[["sep_n_a", "sep_n_b", "mixed_n_a", "mixed_n_b"]] == 3).all().all()
    # The paper's Table 3: branching p 1.3e-6 at 20 v 20 is no U's exact p; U = 35 and 36
    # bracket it: |delta| 1 - 2 * 36/400 = 0.82 to 1 - 2 * 35/400 = 0.825. Coverage 7.6e-7:
    # U = 33, |delta| 0.835. No fitness p.
    assert table.loc["branching", "paper_p"] == pytest.approx(1.3e-6)
    assert table.loc["branching", ["paper_u_low", "paper_u_high"]].tolist() == [35, 36]
    assert table.loc["branching", "paper_delta_low"] == pytest.approx(0.82)
    assert table.loc["branching", "paper_delta_high"] == pytest.approx(0.825)
    assert table.loc["coverage", "paper_delta_low"] == pytest.approx(0.835)
    assert np.isnan(table.loc["mean_fitness", "paper_p"])
    assert table.loc["mean_fitness", "paper_attainable"] == "not reported"
    md = (tmp_path / "ablation.md").read_text()
    assert "| Measure | paper p | \\|δ\\| implied | sep p | sep δ [95 % CI] | mixed p |" in md
    assert "| Branching | 1.3·10⁻⁶ | 0.820–0.825 | **0.1** | -1.00 [-1.00, -1.00] | 1 |" in md
    assert "| Coverage | 7.6·10⁻⁷ | 0.835 |" in md
    assert "| Fitness | — | — | **0.1** |" in md
    assert f"sep: {separated} (3 v 3 runs)" in md
    image = imread(tmp_path / "ablation.png")
    assert image.shape[1] > 800 and image[..., :3].std() > 0.05
    assert (tmp_path / "ablation.pdf").read_bytes().startswith(b"%PDF")


def test_an_experiment_the_paper_did_not_run_has_no_paper_columns(tmp_path: Path) -> None:
    runs = write_runs_table(tmp_path / "runs.csv", MIXED)
    args = ["ablation", "--conditions", A, B, "--arm", "x", str(runs)]
    out = ["--out-csv", str(tmp_path / "t.csv"), "--out-md", str(tmp_path / "t.md")]
    assert main([*args, *out, "--out-figure", str(tmp_path / "t.png")]) == 0
    table = pd.read_csv(tmp_path / "t.csv")
    assert table["paper_p"].isna().all() and (table["paper_attainable"] == "not reported").all()
    assert "the paper did not run it" in (tmp_path / "t.md").read_text()


def test_a_missing_or_bad_arm_file_is_named_with_its_arm(tmp_path: Path, capsys) -> None:
    good = write_runs_table(tmp_path / "good.csv", MIXED)
    missing = tmp_path / "arms" / "v9" / "runs.csv"
    assert _ablation(tmp_path, ("good", good), ("v9", missing)) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        f"evomorph ablation: error: arm v9: {missing}: no such file; expected a runs table "
        "(one row per run: evomorph aggregate --out-runs)"
    )
    assert not (tmp_path / "ablation.csv").exists()
    # A progression table where a runs table belongs.
    bad = tmp_path / "bad.csv"
    frame = pd.read_csv(good)
    pd.concat([frame, frame.assign(generation=0)]).to_csv(bad, index=False)
    assert _ablation(tmp_path, ("bad", bad)) == 2
    err = capsys.readouterr().err
    assert "arm bad: " in err and "several rows for one run" in err
    # An arm without one of the experiment's conditions.
    only_a = write_runs_table(tmp_path / "only_a.csv", {A: MIXED[A]})
    assert _ablation(tmp_path, ("a_only", only_a)) == 2
    err = capsys.readouterr().err
    assert f"arm a_only ({only_a}): no runs of condition 'rough_nola'" in err
    # An arm named twice.
    assert _ablation(tmp_path, ("x", good), ("x", good)) == 2
    assert "--arm x is given twice" in capsys.readouterr().err
