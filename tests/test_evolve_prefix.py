"""A run's first generations do not depend on how many generations it is set to run: the
records of generations 0 … G of a run stopped at G equal those of the same run continued to a
larger number (so a study's 50 generations are the first 50 of its 300-generation arm)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import yaml

from evomorph.cli import main
from evomorph.evolution import EvolutionSettings, evolve

SHORT, LONG = 2, 4


def _records(run: Path, last: int) -> dict[str, pd.DataFrame]:
    """history.parquet and evaluations.parquet, the rows of generations 0 … ``last``."""
    out = {}
    for name in ("history", "evaluations"):
        frame = pd.read_parquet(run / f"{name}.parquet")
        out[name] = frame[frame["generation"] <= last].reset_index(drop=True)
    return out


def _assert_same_prefix(short: Path, long: Path) -> None:
    a, b = _records(short, SHORT), _records(long, SHORT)
    for name in a:
        assert len(a[name]) > 0
        pd.testing.assert_frame_equal(a[name], b[name], check_exact=True)
    # The long run went on: it has generations the short one has not.
    assert pd.read_parquet(long / "history.parquet")["generation"].max() == LONG


def test_the_first_generations_do_not_depend_on_the_number_of_generations(tmp_path, size_fitness):
    for generations in (SHORT, LONG):
        settings = EvolutionSettings(
            population_size=6, offspring_size=3, generations=generations, seed=5,
            condition="plain_nola",
        )  # fmt: skip
        evolve(settings, size_fitness, tmp_path / f"g{generations}")
    _assert_same_prefix(tmp_path / f"g{SHORT}", tmp_path / f"g{LONG}")


def test_the_first_generations_of_evomorph_evolve_with_every_reference_switch(tmp_path):
    """The same through `evomorph evolve` and the simulator, with every reference behaviour
    and bug on (as the as-run arms) on the procedural rough terrain."""
    from evomorph.reference import BUGS, PHYSICS

    runs = {}
    for generations in (SHORT, LONG):
        config = {
            "seeds": [1],
            "reference": {"physics": sorted(PHYSICS), "bugs": sorted(BUGS)},
            "evolution": {
                "population_size": 4,
                "offspring_size": 2,
                "generations": generations,
                "initial_mutations": 10,
            },
            "simulation": {"seconds": 1.0},
            "terrains": {"hills": {"kind": "rough", "size_m": 3.0, "seed": 5}},
            "conditions": {"rough": {"terrain": "hills"}},
            "experiments": {},
        }
        path = tmp_path / f"config_{generations}.yaml"
        path.write_text(yaml.safe_dump(config))
        runs[generations] = tmp_path / f"run_{generations}"
        args = ["evolve", "--config", str(path), "--condition", "rough", "--seed", "1"]
        assert main([*args, "--out", str(runs[generations])]) == 0
    _assert_same_prefix(runs[SHORT], runs[LONG])
