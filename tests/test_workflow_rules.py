"""One test per Snakemake rule: the rule alone, on small inputs, in a temporary copy of the
workflow, its outputs checked by value. Plus: a bad config stops with the key named, and the
tiny study runs end to end, is then up to date, and gives a report."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from matplotlib.image import imread
from scipy import stats
from synthetic_runs import write_run, write_runs_table

from evomorph.analysis.aggregate import RunSource, aggregate_runs
from evomorph.analysis.io import write_csv_atomic

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "tiny_config.yaml"
CONDITIONS = ("plain_la", "plain_nola", "rough_nola")  # the tiny config's, in config order
SEEDS = (1, 2)
RUN_FILES = ("history.parquet", "evaluations.parquet", "final_population.json", "best.json")
#: The software record of the synthetic runs (as `evolution.provenance.software` writes it).
SOFTWARE = {
    "evomorph": "0.1.0",
    "git_commit": "0123abc",
    "git_dirty": False,
    "python": "3.11.7",
    "mujoco": "4.0.1",
    "neat-python": "2.0.0",
    "numpy": "2.4.6",
    "scipy": "1.17.1",
    "platform": "Linux-x86_64",
}

#: The one flagged evaluation of the synthetic study (rough_nola seed 2, a final individual).
FLAGGED = "robot–terrain penetration 0.03 m; bound 0.02 m"

pytestmark = pytest.mark.skipif(shutil.which("snakemake") is None, reason="needs snakemake")


def _copy_workflow(dest: Path) -> Path:
    dest.mkdir(parents=True)
    for name in ("Snakefile", "workflow", "report", "profiles", "config"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, symlinks=False)
        else:
            shutil.copy2(src, dest / name)
    (dest / "tests" / "data").mkdir(parents=True)
    shutil.copy2(TINY, dest / "tests" / "data" / TINY.name)
    return dest


def _snakemake(
    project: Path,
    *args: str,
    configfile: Path | str = TINY,
    check: bool = True,
    env: dict[str, str] | None = None,
) -> subprocess.CompletedProcess:
    cmd = ["snakemake", *args, "--cores", "2", "--configfile", str(configfile)]
    environ = {**os.environ, **(env or {})}
    result = subprocess.run(
        cmd, cwd=project, capture_output=True, text=True, timeout=900, env=environ
    )
    if check and result.returncode != 0:
        logs = "\n".join(p.read_text() for p in (project / "logs").rglob("*.log"))
        raise AssertionError(f"{' '.join(cmd)} failed:\n{result.stderr[-4000:]}\n{logs[-3000:]}")
    return result


def _age(paths, seconds_ago: float) -> None:
    t = 1_700_000_000 - seconds_ago
    for p in paths:
        os.utime(p, (t, t))


@pytest.fixture
def project(tmp_path: Path) -> Path:
    return _copy_workflow(tmp_path / "project")


def _plain_terrain(project: Path) -> Path:
    """results/terrains/ with the plain terrain in it, as `make_terrain` writes it."""
    terrains = project / "results" / "terrains"
    terrains.mkdir(parents=True)
    subprocess.run(
        ["evomorph", "terrain", "--spec", '{"kind": "plain"}', str(terrains / "plain.npz")],
        check=True,
        capture_output=True,
    )
    return terrains


def _synthetic_study(project: Path) -> tuple[Path, dict[tuple[str, int], pd.DataFrame]]:
    """Terrain files, run folders (all four outputs) and the aggregate tables, oldest first."""
    terrains = _plain_terrain(project)
    subprocess.run(
        [
            "evomorph",
            "terrain",
            "--spec",
            '{"kind": "rough", "size_m": 4, "seed": 3}',
            str(terrains / "rough.npz"),
        ],
        check=True,
        capture_output=True,
    )
    _age(terrains.iterdir(), 300)
    frames, sources, run_paths = {}, [], []
    for condition in CONDITIONS:
        for index, seed in enumerate(SEEDS):
            run_dir = project / "results" / "runs" / condition / f"seed_{seed}"
            shift = 0.3 if condition == "rough_nola" else 0.0
            kwargs = {"generations": 1, "mu": 4, "shift": shift, "la": condition == "plain_la"}
            kwargs["software"] = SOFTWARE
            path = write_run(run_dir, seed * 10 + index + len(condition), **kwargs)
            h = pd.read_parquet(path)
            flags = [""] * len(h)
            if (condition, seed) == ("rough_nola", 2):  # the first final individual
                flags[len(h) - 4] = FLAGGED
            pd.DataFrame({"id": h["id"], "fitness": h["fitness"], "flagged": flags}).to_parquet(
                run_dir / "evaluations.parquet"
            )
            frames[condition, seed] = pd.read_parquet(path)
            sources.append(
                RunSource(condition=condition, seed=seed, seed_index=index, history=path)
            )
            run_paths += [run_dir / f for f in RUN_FILES]
    _age(run_paths, 200)
    agg = project / "results" / "aggregate"
    agg.mkdir()
    runs, progression = aggregate_runs(sources)
    write_csv_atomic(runs, agg / "runs.csv")
    write_csv_atomic(progression, agg / "progression.csv")
    _age(agg.iterdir(), 100)
    return project, frames


def _check_png(path: Path, *, min_width: int) -> np.ndarray:
    image = imread(path)
    assert image.shape[1] >= min_width, image.shape
    assert image[..., :3].std() > 0.05, "the figure is blank"
    assert path.with_suffix(".pdf").read_bytes().startswith(b"%PDF")
    return image


def _run_rule_alone(project: Path, rule: str, *targets: str) -> None:
    _snakemake(project, *targets, "--allowed-rules", rule)


# -- terrain ------------------------------------------------------------------------------


def test_make_terrain(project: Path) -> None:
    from evomorph.sim.terrain import load_terrain, reference_terrain

    # the tiny config plus the reference mesh, the configs' rough terrain
    config = yaml.safe_load(TINY.read_text())
    config["terrains"]["hills"] = {"kind": "reference"}
    configfile = project / "with_reference.yaml"
    configfile.write_text(yaml.safe_dump(config))
    targets = [f"results/terrains/{name}.npz" for name in ("rough", "plain", "hills")]
    _snakemake(project, *targets, "--allowed-rules", "make_terrain", configfile=configfile)
    rough = load_terrain(project / "results/terrains/rough.npz")
    assert rough.kind == "rough" and rough.seed == 3 and rough.disc_radius_m == 3.3
    assert rough.size_m == pytest.approx(4.0) and rough.spacing_m == pytest.approx(0.125)
    assert 0.02 < float(rough.heights_m.max()) < 0.3  # hills of centimetres (docs/method.md §12.3)
    plain = load_terrain(project / "results/terrains/plain.npz")
    assert plain.kind == "plain" and float(np.abs(plain.heights_m).max()) == 0.0
    hills = load_terrain(project / "results/terrains/hills.npz")
    assert hills.kind == "reference" and hills.origin_m == (-3.875, -3.875)
    assert np.array_equal(hills.heights_m, reference_terrain().heights_m)
    for name in ("rough", "hills"):
        assert imread(project / f"results/terrains/{name}.png").shape[0] > 10
        assert (project / f"benchmarks/make_terrain/{name}.tsv").is_file()


# -- evolve -------------------------------------------------------------------------------


def test_evolve_population_and_resume(project: Path) -> None:
    _plain_terrain(project)
    target = "results/runs/plain_la/seed_2/history.parquet"
    _run_rule_alone(project, "evolve_population", target)
    run_dir = project / "results/runs/plain_la/seed_2"
    h = pd.read_parquet(run_dir / "history.parquet")
    assert sorted(h["generation"].unique()) == [0, 1]
    assert (h.groupby("generation").size() == 4).all()  # mu = 4
    final = json.loads((run_dir / "final_population.json").read_text())
    assert len(final["individuals"]) == 4
    last = h[h["generation"] == 1]
    assert sorted(i["id"] for i in final["individuals"]) == sorted(last["id"])
    assert json.loads((run_dir / "best.json").read_text())["body"]["type"] == "core"
    state = run_dir / "state" / "state.json"
    assert state.is_file(), "the state file stays next to the outputs"
    before = (run_dir / "history.parquet").read_bytes()
    # A rerun after the outputs were lost resumes from the state and gives the same records.
    for name in RUN_FILES:
        (run_dir / name).unlink()
    _run_rule_alone(project, "evolve_population", target)
    log = (project / "logs/evolve_population/plain_la/seed_2.log").read_text()
    assert "resuming from" in log
    pd.testing.assert_frame_equal(
        pd.read_parquet(run_dir / "history.parquet"),
        pd.read_parquet(__import__("io").BytesIO(before)),
    )


# -- analysis -----------------------------------------------------------------------------


def test_aggregate_runs(project: Path) -> None:
    _, frames = _synthetic_study(project)
    (project / "results/aggregate/runs.csv").unlink()
    _run_rule_alone(project, "aggregate_runs", "results/aggregate/runs.csv")
    runs = pd.read_csv(project / "results/aggregate/runs.csv")
    assert len(runs) == len(CONDITIONS) * len(SEEDS)
    row = runs[(runs["condition"] == "rough_nola") & (runs["seed"] == 2)].iloc[0]
    last = frames["rough_nola", 2][frames["rough_nola", 2]["generation"] == 1]
    assert row["seed_index"] == 1 and row["generation"] == 1
    assert row["mean_fitness"] == pytest.approx(last["fitness"].mean())
    assert row["max_fitness"] == pytest.approx(last["fitness"].max())
    assert row["coverage"] == pytest.approx(last["coverage"].mean())
    progression = pd.read_csv(project / "results/aggregate/progression.csv")
    assert len(progression) == len(CONDITIONS) * len(SEEDS) * 2
    software = pd.read_csv(project / "results/aggregate/software.csv", dtype=str)
    in_config_order = list(yaml.safe_load(TINY.read_text())["conditions"])
    assert sorted(in_config_order) == sorted(CONDITIONS)
    assert list(zip(software["condition"], software["seed"].astype(int), strict=True)) == [
        (c, s) for c in in_config_order for s in SEEDS
    ]
    assert (software["mujoco"] == "4.0.1").all() and (software["git_commit"] == "0123abc").all()
    assert (software["git_dirty"] == "false").all() and (software["other_software"] == "0").all()
    log = (project / "logs/aggregate_runs/aggregate_runs.log").read_text()
    assert "warning" not in log
    flagged = pd.read_csv(project / "results/aggregate/flagged.csv").set_index("condition")
    assert list(flagged.index) == in_config_order
    assert flagged.loc["rough_nola", ["n_evaluations", "flagged_evaluations"]].tolist() == [16, 1]
    assert flagged.loc["plain_la", ["n_final", "flagged_final", "flagged_best"]].tolist() == [
        8,
        0,
        0,
    ]


def test_aggregate_runs_warns_when_runs_of_an_experiment_differ_in_software(project) -> None:
    _synthetic_study(project)
    final = project / "results/runs/rough_nola/seed_2/final_population.json"
    data = json.loads(final.read_text())
    data["software"] = {**SOFTWARE, "mujoco": "4.1.0"}
    final.write_text(json.dumps(data))
    result = _snakemake(
        project, "results/aggregate/software.csv", "--allowed-rules", "aggregate_runs"
    )
    software = pd.read_csv(project / "results/aggregate/software.csv", dtype=str)
    assert sorted(software["mujoco"]) == ["4.0.1"] * 5 + ["4.1.0"]
    # exp2 (plain_nola vs rough_nola) has the odd run, exp1 (plain_la vs plain_nola) has not
    line = (
        "evomorph aggregate: warning: experiment exp2: the runs differ in mujoco: 4.0.1 "
        "(plain_nola seed 1, 2; rough_nola seed 1); 4.1.0 (rough_nola seed 2)"
    )
    assert line in result.stderr, result.stderr  # shown, and in the log
    assert line in (project / "logs/aggregate_runs/aggregate_runs.log").read_text()
    assert "warning: experiment exp1" not in result.stderr


def test_tabulate_validity(project: Path) -> None:
    _synthetic_study(project)
    _snakemake(
        project,
        "results/tables/validity.md",
        "--allowed-rules",
        "aggregate_runs",
        "tabulate_validity",
    )
    table = pd.read_csv(project / "results/tables/validity.csv").set_index("condition")
    rough = table.loc["rough_nola"]
    # 2 runs × 2 generations × 4 individuals; the flagged one is a final individual.
    assert rough["share_evaluations"] == pytest.approx(1 / 16)
    assert (rough["flagged_final"], rough["n_final"]) == (1, 8)
    assert rough["reasons_final"] == "robot–terrain penetration ×1"
    assert table.loc["plain_nola", "share_final"] == 0.0
    md = (project / "results/tables/validity.md").read_text()
    assert "| rough_nola | 2 | 1 / 16 (6.2%) |" in md
    assert (project / "benchmarks/tabulate_validity/tabulate_validity.tsv").is_file()


def test_tabulate_qualitative(project: Path) -> None:
    from synthetic_runs import SPIDER

    _synthetic_study(project)
    for seed in SEEDS:  # rough_nola's bodies branch; the others are the synthetic snakes
        run_dir = project / "results/runs/rough_nola" / f"seed_{seed}"
        final = json.loads((run_dir / "final_population.json").read_text())
        for individual in final["individuals"]:
            individual["body"] = SPIDER
        (run_dir / "final_population.json").write_text(json.dumps(final))
        (run_dir / "best.json").write_text(json.dumps({"body": SPIDER}))
    _run_rule_alone(project, "tabulate_qualitative", "results/tables/qualitative.md")
    table = pd.read_csv(project / "results/tables/qualitative.csv", keep_default_na=False)
    cond = table[table["kind"] == "condition"].set_index(["scope", "measure", "condition"])
    assert cond.loc[("final", "chain_share", "plain_nola"), "value"] == 1.0
    assert cond.loc[("final", "chain_share", "rough_nola"), "value"] == 0.0
    assert cond.loc[("final", "limbs", "rough_nola"), "value"] == 4.0
    assert cond.loc[("best", "modules", "plain_la"), "value"] == 3.0
    assert cond.loc[("final", "distinct_bodies", "plain_la"), "value"] == 1.0
    diff = table[table["kind"] == "difference"].set_index(["experiment", "scope", "measure"])
    chains = diff.loc[("exp2", "final", "chain_share")]
    # plain_nola (1, 1) against rough_nola (0, 0): delta 1; all tied, so R's normal rule:
    # W = 4, mean 2, variance 4/12 · (5 − 2 · (2³ − 2)/12) = 4/3, continuity 0.5.
    assert float(chains["delta"]) == 1.0
    assert float(chains["rank_sum_p"]) == pytest.approx(2 * stats.norm.sf(1.5 / np.sqrt(4 / 3)))
    md = (project / "results/tables/qualitative.md").read_text()
    assert "| share of chain-like bodies | 1 [1, 1] | 1 [1, 1] | 0 [0, 0] |" in md
    assert "| exp2 | final populations | share of chain-like bodies | plain_nola |" in md


def _exact_p_2_vs_2(a, b) -> float:
    """R's exact two-sided rank-sum p for 2 vs 2 distinct values: W = #(a_i > b_j) has the
    distribution 0, 1, 2, 2, 3, 4 over the 6 ways to split the pooled ranks."""
    w = sum(x > y for x in a for y in b)
    w_all = [0, 1, 2, 2, 3, 4]
    tail = min(sum(v <= w for v in w_all), sum(v >= w for v in w_all)) / 6
    return min(1.0, 2 * tail)


def test_compute_stats(project: Path) -> None:
    _synthetic_study(project)
    _run_rule_alone(project, "compute_stats", "results/tables/exp2.csv", "results/tables/exp1.md")
    table = pd.read_csv(project / "results/tables/exp2.csv").set_index("measure")
    runs = pd.read_csv(project / "results/aggregate/runs.csv")
    a = runs[runs["condition"] == "plain_nola"].sort_values("seed_index")["branching"]
    b = runs[runs["condition"] == "rough_nola"].sort_values("seed_index")["branching"]
    assert table.loc["branching", "rank_sum_p"] == pytest.approx(_exact_p_2_vs_2(a, b))
    assert table.loc["branching", "rank_sum_method"] == "exact"
    # Two pairs of the same sign: V = 3, p = 2 / 2^2 = 0.5; of opposite signs: p = 1.
    same_sign = np.sign(a.to_numpy() - b.to_numpy()).sum() != 0
    assert table.loc["branching", "signed_rank_p"] == pytest.approx(0.5 if same_sign else 1.0)
    assert "only 2 pairs" in table.loc["branching", "note"]
    assert list(table.index)[-1] == "mean_fitness" and len(table) == 9
    md = (project / "results/tables/exp2.md").read_text()
    assert "| Relative number of limbs |" in md and "p <" in md
    assert "Headline test (p <): Wilcoxon signed-rank" in md.splitlines()[0]  # exp2's choice
    assert "ran R's unpaired wilcox.test" in md.splitlines()[0]
    exp1 = (project / "results/tables/exp1.md").read_text().splitlines()[0]
    assert "Headline test (p <): Wilcoxon rank-sum" in exp1  # the default
    tex = (project / "results/tables/exp2.tex").read_text()
    assert r"\toprule" in tex and r"\bottomrule" in tex and "Absolute size" in tex


def test_compare_with_paper(project: Path) -> None:
    _synthetic_study(project)
    targets = [f"results/tables/{e}_vs_paper.csv" for e in ("exp1", "exp2")]
    _snakemake(project, *targets, "--allowed-rules", "compute_stats", "compare_with_paper")
    exp2 = pd.read_csv(project / "results/tables/exp2_vs_paper.csv").set_index("measure")
    stats2 = pd.read_csv(project / "results/tables/exp2.csv").set_index("measure")
    # The paper's Table 3, as printed; no fitness p for Experiment 2.
    assert exp2.loc["limbs", "paper_p"] == pytest.approx(8.3e-8)
    assert exp2.loc["size", "paper_p"] == pytest.approx(0.0066)
    assert exp2.loc["limbs", "paper_verdict"] == "significant"
    assert exp2.loc["mean_fitness", "paper_verdict"] == "not reported"
    assert exp2.loc["mean_fitness", "rank_sum_agreement"] == "not compared"
    # Two runs per condition cannot reach p < 0.05 (the smallest exact p is 1/3): disagree.
    assert exp2.loc["limbs", "rank_sum_p"] == pytest.approx(stats2.loc["limbs", "rank_sum_p"])
    assert exp2.loc["limbs", "rank_sum_verdict"] == "not significant"
    descriptors = exp2.drop(index="mean_fitness")
    tested = descriptors["rank_sum_p"].notna()
    assert (descriptors.loc[tested, "rank_sum_agreement"] == "disagree").all() and tested.any()
    assert (descriptors.loc[~tested, "rank_sum_agreement"] == "not compared").all()
    effect = stats2.loc["coverage", "rank_sum_effect"]
    assert exp2.loc["coverage", "rank_sum_effect"] == pytest.approx(effect)
    assert exp2.loc["coverage", "rank_sum_direction"] == (
        "a_greater" if effect > 0 else "b_greater" if effect < 0 else "none"
    )
    # Experiment 1: the paper finds nothing significant, nor do two runs: all nine agree.
    exp1 = pd.read_csv(project / "results/tables/exp1_vs_paper.csv").set_index("measure")
    assert exp1.loc["mean_fitness", "paper_p"] == pytest.approx(0.85)
    tested = exp1["rank_sum_p"].notna()
    assert (exp1.loc[tested, "rank_sum_agreement"] == "agree").all() and len(exp1) == 9
    md = (project / "results/tables/exp1_vs_paper.md").read_text()
    assert f"Rank-sum: agrees with the paper on {tested.sum()} of {tested.sum()} rows." in md
    assert "| Fitness | 0.85 | not significant |" in md
    # An experiment the paper did not run: an empty table that says so.
    cfg = yaml.safe_load(TINY.read_text())
    cfg["experiments"]["exp3"] = {"conditions": ["plain_la", "rough_nola"]}
    extra = project / "extra.yaml"
    extra.write_text(yaml.safe_dump(cfg))
    target = "results/tables/exp3_vs_paper.csv"
    _snakemake(
        project,
        target,
        "--allowed-rules",
        "compute_stats",
        "compare_with_paper",
        configfile=extra,
    )
    exp3 = pd.read_csv(project / target)
    assert exp3.empty and "rank_sum_agreement" in exp3.columns
    md = (project / "results/tables/exp3_vs_paper.md").read_text()
    assert "The paper did not run this experiment" in md


def _with_ablation(project: Path, arms: dict[str, str]) -> Path:
    """The tiny config with an ablation section: its exp2 in the ``arms`` (name -> path)."""
    cfg = yaml.safe_load(TINY.read_text())
    cfg["ablation"] = {"experiment": "exp2", "arms": arms}
    path = project / "ablation.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return path


def test_compare_arms(project: Path) -> None:
    # 3 v 3 runs, every measure alike: separated (U = 0, delta -1, R's exact p = 2/20) and
    # mixed (A > B in 5 of 9 pairs, A < B in 4: delta 1/9, p = 1).
    a, b = "plain_nola", "rough_nola"
    write_runs_table(project / "arms/sep/runs.csv", {a: [0.1, 0.2, 0.3], b: [0.4, 0.5, 0.6]})
    write_runs_table(project / "arms/mixed/runs.csv", {a: [0.1, 0.4, 0.6], b: [0.2, 0.3, 0.5]})
    arms = {"sep": "arms/sep/runs.csv", "mixed": "arms/mixed/runs.csv"}
    config = _with_ablation(project, arms)
    # The default target of a config with the section has it; of one without, not.
    assert _jobs(_snakemake(project, "-n", configfile=config)).get("compare_arms") == 1
    assert "compare_arms" not in _jobs(_snakemake(project, "-n"))
    _snakemake(
        project, "ablation", "--allowed-rules", "compare_arms", "ablation", configfile=config
    )
    table = pd.read_csv(project / "results/tables/ablation.csv").set_index("measure")
    assert list(table.columns[:2]) == ["label", "paper_p"]
    assert table["sep_p"].tolist() == pytest.approx([0.1] * 9)
    assert table["mixed_delta"].tolist() == pytest.approx([1 / 9] * 9)
    assert table.loc["limbs", "paper_p"] == pytest.approx(8.3e-8)  # exp2 is the paper's
    md = (project / "results/tables/ablation.md").read_text()
    assert "sep: arms/sep/runs.csv (3 v 3 runs); mixed: arms/mixed/runs.csv" in md
    _check_png(project / "results/figures/ablation.png", min_width=800)
    assert (project / "logs/compare_arms/compare_arms.log").exists()


def test_a_missing_arm_file_stops_the_workflow_naming_the_arm_key_and_path(project) -> None:
    write_runs_table(project / "arms/sep/runs.csv", {"plain_nola": [1, 2], "rough_nola": [3, 4]})
    config = _with_ablation(project, {"sep": "arms/sep/runs.csv", "v9": "arms/v9/runs.csv"})
    result = _snakemake(project, "-n", "ablation", configfile=config, check=False)
    assert result.returncode != 0
    output = result.stderr + result.stdout  # Snakemake prints the input function's error
    assert "config key ablation.arms.v9: arms/v9/runs.csv: no such file" in output
    cfg = yaml.safe_load(config.read_text())
    cfg["ablation"]["experiment"] = "exp9"
    config.write_text(yaml.safe_dump(cfg))
    result = _snakemake(project, "-n", "ablation", configfile=config, check=False)
    assert result.returncode != 0
    output = result.stderr + result.stdout
    assert "config key ablation.experiment: unknown experiment 'exp9'" in output


# -- figures ------------------------------------------------------------------------------


def test_plot_fitness(project: Path) -> None:
    _synthetic_study(project)
    _run_rule_alone(project, "plot_fitness", "results/figures/fitness_exp1.png")
    png = project / "results/figures/fitness_exp1.png"
    _check_png(png, min_width=800)
    first = png.read_bytes()
    target = str(png.relative_to(project))
    _snakemake(project, target, "--allowed-rules", "plot_fitness", "--forcerun", "plot_fitness")
    assert png.read_bytes() == first, "a rerun writes the same bytes"


def test_plot_la_count(project: Path) -> None:
    _synthetic_study(project)
    _run_rule_alone(project, "plot_la_count", "results/figures/la_count_exp1.png")
    _check_png(project / "results/figures/la_count_exp1.png", min_width=800)
    # exp2 has no condition with linear actuators, so the study does not ask for its figure.
    dry = _snakemake(project, "-n", "--forceall")
    assert "la_count_exp1.png" in dry.stdout and "la_count_exp2" not in dry.stdout


def test_plot_descriptor_progression(project: Path) -> None:
    _synthetic_study(project)
    target = "results/figures/exp1_progression.png"
    _run_rule_alone(project, "plot_descriptor_progression", target)
    png = project / target
    image = _check_png(png, min_width=1900)
    assert image.shape[:2] == (8 * 200, 10 * 200)  # 3 x 3 panels, 10 x 8 in at 200 dpi
    first = png.read_bytes()
    _snakemake(
        project,
        target,
        "--allowed-rules",
        "plot_descriptor_progression",
        "--forcerun",
        "plot_descriptor_progression",
    )
    assert png.read_bytes() == first, "a rerun writes the same bytes"
    dry = _snakemake(project, "-n", "--forceall")
    for name in ("exp1", "exp2"):
        assert f"{name}_progression.png" in dry.stdout
        assert f"{name}_vs_paper.csv" in dry.stdout


def test_plot_descriptors(project: Path) -> None:
    _synthetic_study(project)
    _run_rule_alone(project, "plot_descriptors", "results/figures/descriptors_exp2.png")
    _check_png(project / "results/figures/descriptors_exp2.png", min_width=1900)


def test_draw_best_bodies(project: Path) -> None:
    _synthetic_study(project)
    _run_rule_alone(project, "draw_best_bodies", "results/figures/best_rough_nola.png")
    image = _check_png(project / "results/figures/best_rough_nola.png", min_width=800)
    assert image.shape[1] == pytest.approx(2 * 2.2 * 200, abs=2)  # best_per_condition = 2


def test_plot_environments(project: Path) -> None:
    _synthetic_study(project)
    _run_rule_alone(project, "plot_environments", "results/figures/environments.png")
    image = _check_png(project / "results/figures/environments.png", min_width=1300)
    assert image.shape[1] == pytest.approx((2 * 3.4 + 0.8) * 200, abs=2)  # two terrains


def test_draw_modules(project: Path) -> None:
    _run_rule_alone(project, "draw_modules", "results/figures/modules.png")
    image = _check_png(project / "results/figures/modules.png", min_width=2000)
    assert image.shape[1] == pytest.approx(5 * 2.2 * 200, abs=2)  # C, B, A1, A2, LA


def test_a_conditions_linear_actuator_reaches_the_figures_as_the_config_builds_it(
    project: Path,
) -> None:
    """common.smk writes a condition's linear_actuator block as --la-* flags by the one mapping
    (`evomorph.body.modules.LA_OVERRIDES`), and the CLI reads them back into the catalogue
    that the config builds for that condition."""
    from evomorph.cli import build_parser
    from evomorph.cli.options import catalogue_from_args
    from evomorph.config import study_config_from_dict

    override = "conditions={plain_la: {linear_actuator: {length_m: 0.1, stroke_m: 0.05}}}"
    dry = _snakemake(project, "results/figures/modules.png", "-n", "-p", "--config", override)
    (command,) = [line for line in dry.stdout.splitlines() if "evomorph figures modules" in line]
    flags = re.findall(r"--la-[a-z]+ \S+", command)
    assert flags == ["--la-force 2.0", "--la-length 0.1", "--la-stroke 0.05"]
    argv = ["figures", "modules", *" ".join(flags).split(), "--out", "modules.png"]
    cfg = yaml.safe_load(TINY.read_text())
    cfg["conditions"]["plain_la"]["linear_actuator"].update(length_m=0.1, stroke_m=0.05)
    expected = study_config_from_dict(cfg).simulation_settings("plain_la").catalogue
    assert catalogue_from_args(build_parser().parse_args(argv)) == expected


def test_tabulate_ea_parameters(project: Path) -> None:
    _run_rule_alone(project, "tabulate_ea_parameters", "results/tables/ea_parameters.md")
    md = (project / "results/tables/ea_parameters.md").read_text()
    assert "| Population size | 4 |" in md and "| Number of offspring | 2 |" in md
    assert "| Termination condition | 1 generations |" in md and "| Runs | 2 |" in md
    assert "| Evaluation time | 1 seconds |" in md
    assert "30° to east" in md
    tex = (project / "results/tables/ea_parameters.tex").read_text()
    assert r"Population size & 4 \\" in tex
    _check_png(project / "results/figures/ea_parameters.png", min_width=900)


# -- the DAG is a function of the config ------------------------------------------------


def _jobs(result: subprocess.CompletedProcess) -> dict[str, int]:
    """The job counts of a dry run's table."""
    table = result.stdout.split("Job stats:", 1)[1].split("\n\n", 1)[0]
    counts = {}
    for line in table.splitlines()[3:]:
        name, count = line.split()
        counts[name] = int(count)
    return counts


def test_dag_does_not_depend_on_results_videos(project: Path) -> None:
    before = _snakemake(project, "--dag").stdout
    jobs = _jobs(_snakemake(project, "-n", "--forceall"))
    videos = project / "results" / "videos" / "plain_la"
    videos.mkdir(parents=True)
    for name in ("rank_1.mp4", "contact_sheet.png", "../gl_backend.txt"):
        (videos / name).write_bytes(b"made before")
    assert _snakemake(project, "--dag").stdout == before
    assert _jobs(_snakemake(project, "-n", "--forceall")) == jobs
    assert not {"check_gl", "render_video", "render_contact_sheet"} & set(jobs)


def test_videos_come_from_the_config_or_the_videos_target(project: Path) -> None:
    config = yaml.safe_load(TINY.read_text())
    config["videos"] = {"enabled": True, "runs_per_condition": 1, "seconds": 2.5}
    enabled = project / "videos_on.yaml"
    enabled.write_text(yaml.safe_dump(config))
    jobs = _jobs(_snakemake(project, "-n", configfile=enabled))
    assert jobs["check_gl"] == 1 and jobs["render_contact_sheet"] == len(CONDITIONS)
    assert jobs["render_video"] == len(CONDITIONS)  # one run per condition
    dry = _snakemake(project, "-n", "-p", "results/videos/plain_la/rank_1.mp4", configfile=enabled)
    assert "--seconds 2.5" in dry.stdout and "--settings" in dry.stdout
    # off (the default): not in the default target, but `videos` still makes them all
    target = _jobs(_snakemake(project, "-n", "videos"))
    assert target["render_video"] == len(CONDITIONS) * len(SEEDS)  # 3 per condition, 2 seeds
    assert target["check_gl"] == 1 and target["render_contact_sheet"] == len(CONDITIONS)
    # videos.format: webp names .webp videos (and the contact sheets stay PNG)
    config["videos"]["format"] = "webp"
    webp = project / "videos_webp.yaml"
    webp.write_text(yaml.safe_dump(config))
    dry = _snakemake(project, "-n", "-p", configfile=webp).stdout
    videos = set(re.findall(r"results/videos/[a-z_]+/rank_\d+\.\w+", dry))
    assert videos == {f"results/videos/{c}/rank_1.webp" for c in CONDITIONS}
    assert f"--fps 30.0 --size 640x480 results/videos/{CONDITIONS[0]}/rank_1.webp" in dry


def test_check_gl_fails_with_its_one_line_and_nothing_stops_the_dry_run(project: Path) -> None:
    # glfw needs a display: with none, MuJoCo imports but cannot render
    no_gl = {"MUJOCO_GL": "glfw", "DISPLAY": ""}
    assert _snakemake(project, "-n", "videos", env=no_gl).returncode == 0  # no exit at parse
    result = _snakemake(project, "results/videos/gl_backend.txt", env=no_gl, check=False)
    assert result.returncode != 0
    assert "MUJOCO_GL=glfw does not work" in result.stderr
    assert not (project / "results/videos/gl_backend.txt").exists()
    probe = subprocess.run(["evomorph", "render", "--check-gl"], capture_output=True, text=True)
    if probe.returncode == 0:  # a GL backend works here: the sentinel names it
        _snakemake(project, "results/videos/gl_backend.txt")
        sentinel = (project / "results/videos/gl_backend.txt").read_text()
        assert sentinel == probe.stdout and sentinel.strip() in ("egl", "osmesa", "glfw")


def test_config_overrides_reach_the_evolve_job(project: Path) -> None:
    _plain_terrain(project)
    target = "results/runs/plain_nola/seed_1/history.parquet"
    override = "evolution={generations: 2, population_size: 3}"
    _snakemake(project, target, "--allowed-rules", "evolve_population", "--config", override)
    run = project / "results/runs/plain_nola/seed_1"
    history = pd.read_parquet(run / "history.parquet")
    assert sorted(history["generation"].unique()) == [0, 1, 2]  # the study file says 1
    assert (history.groupby("generation").size() == 3).all()  # and 4
    evolution = json.loads((run / "final_population.json").read_text())["evolution"]
    assert evolution["generations"] == 2 and evolution["offspring_size"] == 2  # merged
    # the job's params are what it read: the same override again is up to date, another not
    dry = _snakemake(project, target, "-n", "--config", override)
    assert "Nothing to be done" in dry.stdout + dry.stderr
    dry = _snakemake(project, target, "-n", "--config", "evolution={generations: 3}")
    assert "evolve_population" in dry.stdout and "params" in dry.stdout.lower()


# -- config and the whole workflow --------------------------------------------------------


@pytest.mark.parametrize(
    ("change", "named"),
    [
        (lambda c: c["evolution"].update(population_size="many"), "evolution.population_size"),
        (lambda c: c["simulation"].update(secnds=3), "secnds"),
        (lambda c: c["conditions"]["rough_nola"].update(terrain="hills"), "conditions.rough_nola"),
        (lambda c: c["experiments"]["exp1"].update(conditions=["plain_la", "nope"]), "nope"),
    ],
)
def test_bad_config_is_rejected_with_the_key_named(project: Path, change, named) -> None:
    cfg = yaml.safe_load(TINY.read_text())
    change(cfg)
    bad = project / "bad.yaml"
    bad.write_text(yaml.safe_dump(cfg))
    result = _snakemake(project, "-n", configfile=bad, check=False)
    assert result.returncode != 0
    assert named in result.stderr + result.stdout
    assert not (project / "results").exists(), "no job ran"


@pytest.mark.slow
def test_tiny_study_end_to_end_then_up_to_date_and_report(project: Path) -> None:
    _snakemake(project)
    for name in ("exp1", "exp2"):
        assert (project / f"results/tables/{name}.tex").is_file()
        assert (project / f"results/tables/{name}_vs_paper.md").is_file()
        assert (project / f"results/figures/{name}_progression.pdf").is_file()
    assert (project / "results/figures/best_plain_la.pdf").is_file()
    from evomorph.evolution.provenance import software

    here = software()
    final = json.loads((project / "results/runs/plain_la/seed_1/final_population.json").read_text())
    assert final["software"] == here and final["software_history"] == [here]
    table = pd.read_csv(project / "results/aggregate/software.csv", dtype=str)
    assert len(table) == len(CONDITIONS) * len(SEEDS)
    assert (table["mujoco"] == here["mujoco"]).all() and (table["numpy"] == here["numpy"]).all()
    assert (table["python"] == here["python"]).all()
    dry = _snakemake(project, "-n")
    assert "Nothing to be done" in dry.stdout + dry.stderr
    _snakemake(project, "--report", "results/report.html")
    html = (project / "results/report.html").read_text(errors="replace")
    assert "fitness_exp1.png" in html and "exp2.csv" in html
    assert "exp2_vs_paper.csv" in html and "exp1_progression.png" in html
    assert "software.csv" in html and "Software" in html
