"""Time-step convergence test (docs/method.md §4.4): mean |fitness| of 20 random robots at a step dt
against a 4x finer step, and NaN/blow-up counts.

    python bench/timestep.py [--terrain plain|reference|PATH.npz] [--robots 20] [--seed 0] \
        0.005 0.01
    python bench/timestep.py --robot-files results/runs/plain_*/seed_*/best.json -- 0.005

For every dt given it simulates the same robots at dt and dt/4 and prints one JSON line; the
acceptance is |mean|F|(dt) − mean|F|(dt/4)| ≤ 10 % of mean|F|(dt/4) and no invalid robot.
Also reported: mean final displacement |d| (m), a smoother measure of the same thing.
Random robots (`evomorph.sim.random_bodies`) hardly move; ``--robot-files`` runs the test on
robots that do, e.g. the best robots of a study's runs.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from evomorph.robot import Robot, load_robot
from evomorph.sim.evaluator import Evaluator, SimulationSettings
from evomorph.sim.random_bodies import random_robot_parts
from evomorph.sim.terrain import terrain_from_argument


def _stats(results) -> dict:
    valid = [r for r in results if r.valid]
    disp = [float(np.hypot(*np.subtract(r.end_xy, r.start_xy))) for r in valid]
    return {
        "mean_abs_fitness": float(np.mean([abs(r.fitness) for r in valid])) if valid else None,
        "mean_displacement_m": float(np.mean(disp)) if disp else None,
        "invalid": len(results) - len(valid),
        "reasons": sorted({r.reason for r in results if not r.valid}),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dts", nargs="+", type=float)
    parser.add_argument("--terrain", default="plain")
    parser.add_argument("--robots", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument(
        "--robot-files", nargs="+", metavar="ROBOT.json", help="these robots instead of random"
    )
    args = parser.parse_args()
    if args.robot_files:
        robots = [load_robot(path) for path in args.robot_files]
    else:
        rng = np.random.default_rng(args.seed)
        robots = [Robot(*random_robot_parts(rng)) for _ in range(args.robots)]
    terrain = terrain_from_argument(args.terrain)
    for dt in args.dts:
        row: dict = {"terrain": args.terrain, "dt": dt, "fine_dt": dt / 4}
        for key, step in (("coarse", dt), ("fine", dt / 4)):
            t0 = time.perf_counter()
            with Evaluator(
                terrain, SimulationSettings(timestep_s=step), threads=args.threads
            ) as ev:
                res = ev.evaluate(robots)
            row[key] = {**_stats(res), "wall_s": round(time.perf_counter() - t0, 2)}
        c, f = row["coarse"]["mean_abs_fitness"], row["fine"]["mean_abs_fitness"]
        row["rel_diff_fitness"] = abs(c - f) / f if c is not None and f else None
        cd, fd = row["coarse"]["mean_displacement_m"], row["fine"]["mean_displacement_m"]
        row["rel_diff_displacement"] = abs(cd - fd) / fd if cd is not None and fd else None
        row["passes"] = bool(
            row["rel_diff_fitness"] is not None
            and row["rel_diff_fitness"] <= 0.10
            and row["coarse"]["invalid"] == 0
            and row["fine"]["invalid"] == 0
        )
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
