"""The paper's reported numbers (the shipped data file, checked on load) and the comparison of an
experiment's statistics with them, on hand-built tables."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from evomorph.analysis.comparison import (
    COMPARISON_COLUMNS,
    ComparisonSpec,
    compare_with_paper,
    comparison_markdown,
)
from evomorph.analysis.paper import (
    MEASURE_LABELS,
    PaperCondition,
    PaperExperiment,
    load_paper_results,
    paper_results,
)
from evomorph.analysis.stats import MEASURES, STATS_COLUMNS
from evomorph.cli import main
from evomorph.config import config_schema
from evomorph.errors import InputError


def test_the_shipped_file_holds_tables_2_and_3_and_the_fitness_p() -> None:
    results = paper_results()
    assert results.alpha == 0.05
    exp1, exp2 = results.experiment("exp1"), results.experiment("exp2")
    assert exp1.p == {
        "branching": 0.82,
        "coverage": 0.12,
        "joints": 0.063,
        "limbs": 0.31,
        "length_of_limbs": 0.21,
        "proportion": 0.35,
        "size": 0.85,
        "symmetry": 0.85,
        "mean_fitness": 0.85,
    }
    assert exp2.p == {
        "branching": 1.3e-6,
        "coverage": 7.6e-7,
        "joints": 4.5e-6,
        "limbs": 8.3e-8,
        "length_of_limbs": 1.6e-6,
        "proportion": 2.4e-6,
        "size": 0.0066,
        "symmetry": 2.0e-6,
    }
    assert exp1.directions == {} and exp2.directions == {}  # the paper states none
    assert exp1.conditions == (
        PaperCondition(terrain="plain", linear_actuator=True),
        PaperCondition(terrain="plain", linear_actuator=False),
    )
    assert [c.terrain for c in exp2.conditions] == ["plain", "rough"]
    with pytest.raises(InputError, match="no experiment 'exp3'; it has: exp1, exp2"):
        results.experiment("exp3")


def test_names_map_explicitly_and_the_schema_knows_the_papers_experiments() -> None:
    assert tuple(MEASURE_LABELS) == MEASURES
    assert MEASURE_LABELS["size"] == "Absolute size" and MEASURE_LABELS["joints"] == (
        "Relative number of joints"
    )
    enum = config_schema()["$defs"]["experiment"]["properties"]["paper"]["enum"]
    assert enum == list(paper_results().experiments)


def _write(tmp_path: Path, change) -> Path:
    data = yaml.safe_load(
        (Path(__file__).parents[1] / "src/evomorph/data/paper_results.yaml").read_text()
    )
    change(data)
    path = tmp_path / "paper.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda d: d["experiments"]["exp1"]["p"].update({"Size": 0.5}),
            r"experiments\.exp1\.p: unknown row 'Size'; the paper's rows: Branching",
        ),
        (
            lambda d: d["experiments"]["exp2"]["p"].update({"Coverage": 0.0}),
            r"experiments\.exp2\.p\.Coverage: a p-value must be in \(0, 1\]",
        ),
        (
            lambda d: d["experiments"]["exp2"]["directions"].update({"Symmetry": "up"}),
            r"experiments\.exp2\.directions\.Symmetry: 'up' is not one of",
        ),
        (
            lambda d: d["experiments"]["exp1"].pop("conditions"),
            r"experiments\.exp1: missing conditions",
        ),
        (
            lambda d: d["experiments"]["exp1"]["conditions"][0].update(terrain="moon"),
            r"experiments\.exp1\.conditions\[0\]\.terrain: 'moon' is not one of",
        ),
        (lambda d: d.update(alpha=5), "alpha must be a number in"),
    ],
)
def test_a_malformed_file_names_the_file_and_the_key(tmp_path: Path, change, message) -> None:
    path = _write(tmp_path, change)
    with pytest.raises(InputError, match=message) as error:
        load_paper_results(path)
    assert str(error.value).startswith(f"{path}: ")
    assert load_paper_results(_write(tmp_path, lambda d: None)) == paper_results()


def _stats_table(rows: dict[str, tuple[float, float, float, float]]) -> pd.DataFrame:
    """A statistics table with (rank-sum p, δ, signed-rank p, r) per measure."""
    records = []
    for measure, (rs_p, rs_e, sr_p, sr_e) in rows.items():
        record = {c: math.nan for c in STATS_COLUMNS}
        record |= {
            "measure": measure,
            "label": MEASURE_LABELS[measure],
            "rank_sum_p": rs_p,
            "rank_sum_effect": rs_e,
            "signed_rank_p": sr_p,
            "signed_rank_effect": sr_e,
            "note": "",
        }
        records.append(record)
    return pd.DataFrame(records)[list(STATS_COLUMNS)]


PAPER = PaperExperiment(
    key="exp9",
    title="Paper experiment 9",
    conditions=(
        PaperCondition(terrain="plain", linear_actuator=False),
        PaperCondition(terrain="rough", linear_actuator=False),
    ),
    p={"branching": 0.001, "coverage": 0.001, "size": 0.3, "symmetry": 0.01, "limbs": 0.02},
    directions={"branching": "a_greater", "coverage": "a_greater"},
)


def test_agree_means_the_same_verdict_and_the_stated_direction() -> None:
    table = _stats_table(
        {
            "branching": (0.01, 0.6, 0.2, 0.4),  # significant, A larger: agrees
            "coverage": (0.01, -0.6, 0.03, -0.5),  # significant but B larger: disagrees
            "size": (0.4, 0.1, 0.04, 0.7),  # both not significant; signed-rank is
            "symmetry": (0.2, -0.3, math.nan, math.nan),  # paper significant, ours not
            "limbs": (0.049, -0.4, 0.05, -0.4),  # no direction stated; 0.05 is not < 0.05
            "mean_fitness": (0.01, 0.9, 0.01, 1.0),  # the paper reports no p
        }
    )
    out = compare_with_paper(table, PAPER, alpha=0.05).set_index("measure")
    assert tuple(out.reset_index().columns) == COMPARISON_COLUMNS
    assert list(out["rank_sum_agreement"]) == [
        "agree",
        "disagree",
        "agree",
        "disagree",
        "agree",
        "not compared",
    ]
    assert "signed_rank_agreement" not in out.columns  # unrelated pairs: not compared
    assert out.loc["coverage", "rank_sum_direction"] == "b_greater"
    assert out.loc["coverage", "paper_direction"] == "a_greater"
    assert out.loc["limbs", "paper_direction"] == "not stated"
    assert out.loc["mean_fitness", "paper_verdict"] == "not reported"
    assert math.isnan(out.loc["mean_fitness", "paper_p"])
    # A stricter alpha turns the paper's 0.01 and 0.02 into "not significant".
    strict = compare_with_paper(table, PAPER, alpha=0.005).set_index("measure")
    assert strict.loc["symmetry", "paper_verdict"] == "not significant"
    assert strict.loc["symmetry", "rank_sum_agreement"] == "agree"
    spec = ComparisonSpec(
        title="E", condition_a="plain", condition_b="rough", alpha=0.05, paper=PAPER
    )
    md = comparison_markdown(out.reset_index(), spec)
    assert "Direction stated by the paper: Branching plain > rough, Coverage plain > rough." in md
    assert "| Coverage | 0.001 | significant | 82 | 0.590 | yes |" in md
    assert "| 0.01 | significant | -0.60 | disagree |" in md
    assert "- Rank-sum: agrees with the paper on 3 of 5 rows." in md
    # Without a runs table the authors' six tests are empty.
    assert "| not in data | not in data | not in data |" in md


def test_an_experiment_the_paper_did_not_run_gives_an_empty_table_that_says_so() -> None:
    table = _stats_table({"branching": (0.01, 0.6, 0.2, 0.4)})
    out = compare_with_paper(table, None, alpha=0.05)
    assert out.empty and tuple(out.columns) == COMPARISON_COLUMNS
    spec = ComparisonSpec(title="E3", condition_a="a", condition_b="b", alpha=0.05, paper=None)
    assert "The paper did not run this experiment" in comparison_markdown(out, spec)
    with pytest.raises(
        InputError, match="no row for coverage, limbs, size, symmetry, which the paper's exp9"
    ):
        compare_with_paper(table, PAPER, alpha=0.05)


def test_cli_compare_paper_rejects_an_unknown_paper_experiment(tmp_path: Path, capsys) -> None:
    stats_csv = tmp_path / "t.csv"
    _stats_table({m: (0.5, 0.0, 0.5, 0.0) for m in MEASURES}).to_csv(stats_csv, index=False)
    out = [str(tmp_path / "c.csv"), str(tmp_path / "c.md")]
    args = ["compare-paper", "--stats", str(stats_csv), "--conditions", "a", "b"]
    assert main([*args, "--paper", "exp1", "--out-csv", out[0], "--out-md", out[1]]) == 0
    assert (pd.read_csv(out[0])["rank_sum_agreement"] == "agree").all()
    assert main([*args, "--paper", "exp7", "--out-csv", out[0], "--out-md", out[1]]) == 2
    assert "the paper has no experiment 'exp7'" in capsys.readouterr().err
