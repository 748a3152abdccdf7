"""EA overhead: a generation's wall time against the time its evaluations take.

Runs a short evolution with the real MuJoCo evaluator on a plain terrain (paper-sized
population by default) and prints, per generation, the wall time, the time inside
`Evaluator.evaluate` (one batch of lambda robots; with one thread this is the sum of the
evaluations' times, with more it is less, so the ratio is stricter), and their ratio; the
acceptance target is ratio ≤ 1.1.

    python bench/evolution_overhead.py [--mu 100] [--lam 50] [--generations 3]
        [--seconds 30] [--threads 1] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
from pathlib import Path

from evomorph.evolution.settings import EvolutionSettings
from evomorph.evolution.simulated import evolve_simulated
from evomorph.sim.evaluator import SimulationSettings
from evomorph.sim.terrain import plain_terrain


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mu", type=int, default=100)
    parser.add_argument("--lam", type=int, default=50)
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=None, help="run directory (default: temp)")
    args = parser.parse_args()
    settings = EvolutionSettings(
        population_size=args.mu,
        offspring_size=args.lam,
        generations=args.generations,
        seed=args.seed,
    )
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "run"
        result = evolve_simulated(
            settings,
            condition="bench",
            terrain=plain_terrain(),
            simulation=SimulationSettings(seconds=args.seconds),
            out_dir=out,
            threads=args.threads,
        )
    rows = []
    for g in result.generations:
        rows.append(
            {
                "generation": g.generation,
                "evaluations": g.evaluations,
                "known": g.known,
                "wall_s": round(g.wall_s, 4),
                "evaluate_s": round(g.evaluate_s, 4),
                "ea_s": round(g.wall_s - g.evaluate_s, 4),
                "ratio": round(g.wall_s / g.evaluate_s, 4),
            }
        )
        print(json.dumps(rows[-1]))
    later = rows[1:] or rows
    print(
        json.dumps(
            {
                "mu": args.mu,
                "lambda": args.lam,
                "seconds": args.seconds,
                "threads": args.threads,
                "mean_ratio_offspring_generations": round(
                    statistics.fmean(r["ratio"] for r in later), 4
                ),
                "max_ratio_offspring_generations": max(r["ratio"] for r in later),
                "mean_ea_s_per_generation": round(statistics.fmean(r["ea_s"] for r in later), 4),
            }
        )
    )


if __name__ == "__main__":
    main()
