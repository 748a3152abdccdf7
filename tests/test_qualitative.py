"""The bodies measured (chain-like share, diversity, complexity) and the validity rule's flagged
shares, on hand-made run files with hand-computed values (docs/method.md §13.4, §13.5)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest
from scipy import stats
from synthetic_runs import SNAKE, SPIDER

from evomorph.analysis.qualitative import (
    QualitativeRun,
    body_facts,
    mean_pairwise_distance,
    population_measures,
    qualitative_table,
)
from evomorph.analysis.stats import PERCENTILE, mean_ci
from evomorph.analysis.validity import (
    ValidityRun,
    count_flagged,
    reason_kinds,
    validity_table,
)
from evomorph.body.tree import parse_body
from evomorph.errors import InputError
from evomorph.sim.diagnostics import Diagnostics, ValidityRule

CORE = {"type": "core"}
#: The core with three bricks: no branching (the core needs 4 children), but 3 limbs.
TEE = {"type": "core", "children": {s: {"type": "brick"} for s in ("front", "left", "right")}}
#: SNAKE's descriptor vector minus CORE's (size / 10): joints 1, limbs 0.5, length of limbs 1,
#: proportion 1/3 − 1, size 0.3 − 0.1; branching, coverage and symmetry equal.
SNAKE_TO_CORE = math.sqrt(1 + 0.25 + 1 + (2 / 3) ** 2 + 0.2**2)


def test_counts_and_chains_follow_the_descriptors() -> None:
    snake, spider, core, tee = (body_facts(parse_body(b)) for b in (SNAKE, SPIDER, CORE, TEE))
    assert (snake.modules, snake.joints, snake.limbs, snake.chain) == (3, 1, 1, True)
    # 4 hinges with a child, 4 bricks without; the core's 4 children branch.
    assert (spider.modules, spider.joints, spider.limbs, spider.chain) == (9, 4, 4, False)
    assert (core.modules, core.joints, core.limbs, core.chain) == (1, 0, 0, True)
    assert (tee.modules, tee.joints, tee.limbs, tee.chain) == (4, 0, 3, False)
    assert mean_pairwise_distance([snake, core]) == pytest.approx(SNAKE_TO_CORE)
    assert math.isnan(mean_pairwise_distance([snake]))


def test_population_measures_by_hand() -> None:
    facts = [body_facts(parse_body(b)) for b in (SNAKE, SNAKE, CORE, TEE)]
    m = population_measures(facts)
    assert m["chain_share"] == 0.75
    assert m["distinct_bodies"] == 3
    assert m["modules"] == pytest.approx((3 + 3 + 1 + 4) / 4)
    assert m["joints"] == pytest.approx(2 / 4) and m["limbs"] == pytest.approx(5 / 4)
    # 6 pairs: S–S 0, S–C twice, S–T twice, C–T once.
    snake, _, core, tee = facts
    pairs = [0, SNAKE_TO_CORE, SNAKE_TO_CORE]
    pairs += [mean_pairwise_distance([snake, tee])] * 2 + [mean_pairwise_distance([core, tee])]
    assert m["mean_distance"] == pytest.approx(sum(pairs) / 6)


def test_mean_ci_of_equal_values_is_the_value_by_percentile() -> None:
    ci = mean_ci([0.5, 0.5, 0.5])
    assert (ci.low, ci.high, ci.method) == (0.5, 0.5, PERCENTILE)
    assert math.isnan(mean_ci([1.0]).low)


def _run(tmp: Path, condition: str, seed: int, bodies: list[dict], best: dict) -> QualitativeRun:
    folder = tmp / condition / f"seed_{seed}"
    folder.mkdir(parents=True)
    individuals = [{"id": i, "body": b, "fitness": 0.1} for i, b in enumerate(bodies)]
    (folder / "final_population.json").write_text(json.dumps({"individuals": individuals}))
    (folder / "best.json").write_text(json.dumps({"body": best}))
    return QualitativeRun(
        condition=condition,
        seed=seed,
        final_population=folder / "final_population.json",
        best=folder / "best.json",
    )


def test_qualitative_table_per_condition_and_difference(tmp_path: Path) -> None:
    runs = [
        _run(tmp_path, "plain", 1, [SNAKE, SNAKE], SNAKE),
        _run(tmp_path, "plain", 2, [SNAKE, CORE], CORE),
        _run(tmp_path, "rough", 1, [SPIDER, TEE], SPIDER),
        _run(tmp_path, "rough", 2, [SPIDER, SNAKE], SPIDER),
    ]
    table = qualitative_table(runs, {"exp": ("plain", "rough")})
    cond = table[table["kind"] == "condition"].set_index(["scope", "measure", "condition"])
    assert cond.loc[("final", "chain_share", "plain"), "value"] == 1.0
    assert cond.loc[("final", "chain_share", "rough"), "value"] == 0.25  # runs: 0 and 1/2
    assert cond.loc[("final", "distinct_bodies", "plain"), "value"] == 1.5  # runs: 1 and 2
    assert cond.loc[("final", "mean_distance", "plain"), "value"] == pytest.approx(
        SNAKE_TO_CORE / 2
    )
    assert cond.loc[("final", "modules", "rough"), "value"] == pytest.approx((13 / 2 + 6) / 2)
    assert cond.loc[("best", "modules", "plain"), "value"] == 2.0  # 3 and 1
    assert cond.loc[("best", "chain_share", "rough"), "value"] == 0.0
    # The best robots as a set: two equal spiders, one distinct body, distance 0.
    assert cond.loc[("best", "distinct_bodies", "rough"), "value"] == 1
    assert cond.loc[("best", "mean_distance", "rough"), "value"] == 0.0
    assert cond.loc[("best", "mean_distance", "rough"), "ci_method"] == ""
    # Equal per-run values: the percentile interval is the value.
    row = cond.loc[("final", "chain_share", "plain")]
    assert (row["ci_low"], row["ci_high"], row["ci_method"]) == (1.0, 1.0, PERCENTILE)
    diff = table[table["kind"] == "difference"].set_index(["scope", "measure"])
    chains = diff.loc[("final", "chain_share")]
    assert (chains["condition"], chains["condition_b"]) == ("plain", "rough")
    # plain (1, 1) against rough (0, 0.5): every pair A > B, delta 1. The tie makes R's test
    # normal: W = 4, mean 2, variance 4/12 · (5 − (2³ − 2)/12) = 1.5, continuity 0.5.
    assert chains["delta"] == 1.0
    assert chains["rank_sum_method"] == "normal"
    assert chains["rank_sum_p"] == pytest.approx(2 * stats.norm.sf(1.5 / math.sqrt(1.5)))


def test_qualitative_table_names_an_experiment_without_runs(tmp_path: Path) -> None:
    runs = [_run(tmp_path, "plain", 1, [SNAKE], SNAKE)]
    with pytest.raises(InputError, match="experiment exp: no runs of condition 'rough'"):
        qualitative_table(runs, {"exp": ("plain", "rough")})


def test_reason_kinds_of_the_rules_own_reasons() -> None:
    rule = ValidityRule()
    both = rule.flag(
        Diagnostics(warnings={"BADQACC": 2, "CONTACTFULL": 1}, self_penetration_m=0.03)
    )
    assert reason_kinds(both) == [
        "MuJoCo warning BADQACC",
        "MuJoCo warning CONTACTFULL",
        "robot–robot penetration",
    ]
    start = rule.flag(Diagnostics(start_penetration_m=0.055, terrain_penetration_m=0.03))
    assert reason_kinds(start) == ["starts inside the terrain"]
    assert reason_kinds(rule.flag(Diagnostics(terrain_penetration_m=2.5e-2))) == [
        "robot–terrain penetration"
    ]
    assert reason_kinds("") == []


def _validity_run(
    tmp: Path, condition: str, seed: int, flags: list[str], final: list
) -> ValidityRun:
    folder = tmp / condition / f"seed_{seed}"
    folder.mkdir(parents=True)
    pd.DataFrame({"id": range(len(flags)), "flagged": flags}).to_parquet(
        folder / "evaluations.parquet"
    )
    individuals = [{"id": i, "fitness": f} for i, f in final]
    (folder / "final_population.json").write_text(json.dumps({"individuals": individuals}))
    return ValidityRun(
        condition=condition,
        seed=seed,
        evaluations=folder / "evaluations.parquet",
        final_population=folder / "final_population.json",
    )


def test_flagged_counts_and_shares_by_hand(tmp_path: Path) -> None:
    start = "starts 0.055 m inside the terrain; robot–robot penetration 0.03 m; bound 0.02 m"
    runs = [
        # ids 0-3; the final population 2 (flagged, fitness null), 3 (the best)
        _validity_run(
            tmp_path,
            "rough",
            1,
            ["", "MuJoCo warning BADQACC ×2", start, ""],
            [(2, None), (3, 0.4)],
        ),
        # ids 0-2; the best, 1, is flagged (the rule off: it kept its fitness)
        _validity_run(tmp_path, "rough", 2, [start, start, ""], [(1, 0.9), (2, 0.1)]),
        _validity_run(tmp_path, "plain", 1, ["", ""], [(0, 0.2), (1, 0.3)]),
    ]
    flagged = count_flagged(runs).set_index("condition")
    rough = flagged.loc["rough"]
    assert (rough["runs"], rough["n_evaluations"], rough["flagged_evaluations"]) == (2, 7, 4)
    assert (rough["n_final"], rough["flagged_final"]) == (4, 2)
    assert (rough["n_best"], rough["flagged_best"]) == (2, 1)
    assert json.loads(rough["reasons_evaluations"]) == {
        "robot–robot penetration": 3,
        "starts inside the terrain": 3,
        "MuJoCo warning BADQACC": 1,
    }
    table = validity_table(flagged.reset_index()).set_index("condition")
    assert table.loc["rough", "share_evaluations"] == pytest.approx(4 / 7)
    assert table.loc["rough", "share_best"] == 0.5
    assert table.loc["plain", "share_final"] == 0.0
    assert table.loc["rough", "reasons_final"] == (
        "robot–robot penetration ×2; starts inside the terrain ×2"
    )
    assert table.loc["plain", "reasons_evaluations"] == ""


def test_a_final_individual_without_an_evaluation_is_named(tmp_path: Path) -> None:
    runs = [_validity_run(tmp_path, "plain", 1, ["", ""], [(0, 0.2), (7, 0.3)])]
    with pytest.raises(InputError, match="no evaluation of id 7"):
        count_flagged(runs)


def test_cli_aggregate_out_flagged_needs_the_evaluations_of_every_run(tmp_path: Path, capsys):
    from synthetic_runs import write_run

    from evomorph.cli import main

    history = write_run(tmp_path / "plain" / "seed_1", 1)
    final = tmp_path / "plain" / "seed_1" / "final_population.json"
    args = ["aggregate", "--run", "plain", "1", "0", str(history)]
    args += ["--population", "plain", "1", str(final), "--out-flagged", str(tmp_path / "f.csv")]
    args += ["--out-runs", str(tmp_path / "r.csv"), "--out-progression", str(tmp_path / "p.csv")]
    assert main(args) == 2
    assert "--out-flagged needs one --evaluations per --run: none for plain seed 1" in (
        capsys.readouterr().err
    )
    ids = pd.read_parquet(history)["id"]
    flags = ["MuJoCo warning BADQPOS ×1" if i == 0 else "" for i in ids]
    evaluations = tmp_path / "plain" / "seed_1" / "evaluations.parquet"
    pd.DataFrame({"id": ids, "flagged": flags}).to_parquet(evaluations)
    assert main([*args, "--evaluations", "plain", "1", str(evaluations)]) == 0
    row = pd.read_csv(tmp_path / "f.csv").iloc[0]
    assert (row["n_evaluations"], row["flagged_evaluations"], row["flagged_final"]) == (16, 1, 0)
