"""Evaluator throughput (SPEC.md §6): 20 fixed robots (10 modules, hinges and linear actuators
mixed), 30 s each, on plain and on rough terrain.

    python bench/evaluator.py [--json] [--repeats 2] [--robots 20]

For T in (plain, rough) it measures the evaluator on 1 and 2 worker threads (model compile,
CPG, control loop, scoring: everything) and bare ``mj_step(m, d, nstep)`` of the same compiled
models (no control, no Python loop), and reports

* ``T_evals_per_s_1``, ``T_evals_per_s_2``, ``T_raw_evals_per_s_1``;
* ``T_ratio_to_raw`` = evaluator 1 worker / raw 1 worker; ``T_scaling`` = 2 workers / 1 (1 and 2
  workers are timed back to back in each repeat, so drifts in what the host leaves hit both);
* ``two_process_probe``: throughput per process of two busy processes relative to one (≈1 on
  two free cores; lower when the host takes the second core, which caps any scaling);
* ``paper_study_hours``: 906,000 evaluations split 2:1 plain:rough at the 2-worker rates;
  ``paper_study_hours_2_free_cores``: the same from the 1-worker CPU time per evaluation,
  assuming two free cores (what the study costs when nothing else runs);
* ``T_cpu_s_per_eval_1``, ``T_cpu_ratio_to_raw``: CPU-time versions, and the load average, so
  that a run on a busy machine can be recognised;
* ``T_cpu_ratio_to_raw_controlled``: evaluator vs the same models stepped with their CPG
  controls from a minimal loop: the evaluator's own overhead, separated from the extra physics
  cost of robots that move (raw stepping leaves them resting).

Rates are the best of ``--repeats`` (default 5) runs (less sensitive to other load on the machine).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import time

import mujoco
import numpy as np

from evomorph.body.grid import place
from evomorph.body.modules import ModuleType
from evomorph.brain.weights import CpgWeights
from evomorph.sim.evaluator import Evaluator, Robot, SimulationSettings, prepare
from evomorph.sim.random_bodies import random_body
from evomorph.sim.terrain import plain_terrain, rough_terrain

PAPER_EVALUATIONS = 906_000
SEED = 20220601


def bench_robots(n: int = 20, *, seed: int = SEED) -> list[Robot]:
    """``n`` fixed 10-module robots, each with at least one hinge and one linear actuator."""
    rng = np.random.default_rng(seed)
    robots: list[Robot] = []
    while len(robots) < n:
        tree = random_body(rng, modules=10)
        body = place(tree)
        kinds = {m.type for m in body.actuators}
        if {ModuleType.HINGE, ModuleType.LINEAR_ACTUATOR} <= kinds:
            robots.append(Robot(tree, CpgWeights.random(body, rng)))
    return robots


def _evaluator_rates(terrain, settings, robots, repeats: int) -> dict[str, float]:
    """Evaluator on 1 and on 2 workers and raw stepping, measured back to back in each repeat
    (so that a change in what the host leaves us hits all three alike), the 2-worker pool
    started before timing. Returns the best wall-clock rates, the best 1-worker CPU-time rate
    and the best raw rates (wall, CPU)."""
    best = {"one": 0.0, "two": 0.0, "one_cpu": 0.0, "raw": 0.0, "raw_cpu": 0.0}
    with (
        Evaluator(terrain, settings, threads=1) as one,
        Evaluator(terrain, settings, threads=2) as two,
    ):
        two.evaluate(robots[:2])  # start the worker processes
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.thread_time()
            results = one.evaluate(robots)
            rate_one = len(robots) / (time.perf_counter() - t0)
            best["one_cpu"] = max(best["one_cpu"], len(robots) / (time.thread_time() - c0))
            t0 = time.perf_counter()
            results_two = two.evaluate(robots)
            rate_two = len(robots) / (time.perf_counter() - t0)
            best["one"] = max(best["one"], rate_one)
            best["two"] = max(best["two"], rate_two)
            raw, raw_cpu = _raw_rate(terrain, settings, robots, 1)
            best["raw"], best["raw_cpu"] = max(best["raw"], raw), max(best["raw_cpu"], raw_cpu)
    assert all(r.valid for r in results), [r.reason for r in results if not r.valid]
    assert [r.fitness for r in results] == [r.fitness for r in results_two]
    return best


def _raw_rate(terrain, settings, robots, repeats: int) -> tuple[float, float]:
    """Bare ``mj_step(m, d, nstep)`` of the compiled models: (wall rate, CPU-time rate)."""
    models = [prepare(r, terrain, settings).model for r in robots]
    best = best_cpu = 0.0
    for _ in range(repeats):
        datas = [mujoco.MjData(m) for m in models]
        t0, c0 = time.perf_counter(), time.thread_time()
        for m, d in zip(models, datas, strict=True):
            mujoco.mj_step(m, d, settings.total_steps)
        best = max(best, len(models) / (time.perf_counter() - t0))
        best_cpu = max(best_cpu, len(models) / max(time.thread_time() - c0, 1e-9))
    return best, best_cpu


def _controlled_rate(terrain, settings, robots, repeats: int) -> float:
    """Diagnostic: the same models driven by their precomputed (unsteered) CPG controls from a
    minimal loop, one ``mj_step(m, d, 25)`` per tick: the physics of moving robots, without the
    evaluator's compile, sampling, steering and scoring (CPU-time rate)."""
    preps = [prepare(r, terrain, settings) for r in robots]
    per_tick = round(1.0 / settings.control_hz / settings.timestep_s)
    best = 0.0
    for _ in range(repeats):
        datas = [mujoco.MjData(p.model) for p in preps]
        c0 = time.thread_time()
        for p, d in zip(preps, datas, strict=True):
            ctrl, m = d.ctrl, p.model
            for row in p.base:
                ctrl[:] = row
                mujoco.mj_step(m, d, per_tick)
        best = max(best, len(preps) / max(time.thread_time() - c0, 1e-9))
    return best


def _busy(seconds: float) -> float:
    """Work units done by a CPU-bound loop in ``seconds`` (per process)."""
    x, n, end = 0.0, 0, time.perf_counter() + seconds
    while time.perf_counter() < end:
        for i in range(10_000):
            x += i * 1e-9
        n += 1
    return float(n)


def two_process_probe(seconds: float = 2.0) -> float:
    """Per-process speed of two concurrent busy processes relative to one alone."""
    ctx = mp.get_context("spawn")
    with ctx.Pool(1) as pool:
        one = pool.apply(_busy, (seconds,))
    with ctx.Pool(2) as pool:
        two = pool.map(_busy, [seconds, seconds])
    return float(np.mean(two) / one)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print only the JSON object")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--robots", type=int, default=20)
    parser.add_argument("--seconds", type=float, default=30.0)
    args = parser.parse_args()
    settings = SimulationSettings(seconds=args.seconds)
    robots = bench_robots(args.robots)
    out: dict = {
        "robots": len(robots),
        "modules": 10,
        "seconds": args.seconds,
        "timestep_s": settings.timestep_s,
        "cone": settings.cone,
        "impratio": settings.impratio,
        "mujoco": mujoco.__version__,
        "cpu_count": os.cpu_count(),
        "load_average_1min_before": round(os.getloadavg()[0], 2),
        "two_process_probe": round(two_process_probe(), 3),
    }
    terrains = {"plain": plain_terrain(), "rough": rough_terrain(seed=1)}
    for name, terrain in terrains.items():
        rates = _evaluator_rates(terrain, settings, robots, args.repeats)
        one, two, one_cpu = rates["one"], rates["two"], rates["one_cpu"]
        raw, raw_cpu = rates["raw"], rates["raw_cpu"]
        controlled_cpu = _controlled_rate(terrain, settings, robots, args.repeats)
        out[f"{name}_evals_per_s_1"] = round(one, 3)
        out[f"{name}_evals_per_s_2"] = round(two, 3)
        out[f"{name}_raw_evals_per_s_1"] = round(raw, 3)
        out[f"{name}_ratio_to_raw"] = round(one / raw, 3)
        out[f"{name}_scaling"] = round(two / one, 3)
        # CPU-time views (less sensitive to other load on the machine)
        out[f"{name}_cpu_s_per_eval_1"] = round(1.0 / one_cpu, 4)
        out[f"{name}_cpu_ratio_to_raw"] = round(one_cpu / raw_cpu, 3)
        out[f"{name}_cpu_ratio_to_raw_controlled"] = round(one_cpu / controlled_cpu, 3)
        if not args.json:
            print(f"{name}: {one:.2f} evals/s (1 worker), {two:.2f} (2), raw {raw:.2f}")
    plain_share = PAPER_EVALUATIONS * 2 / 3
    rough_share = PAPER_EVALUATIONS / 3
    seconds = plain_share / out["plain_evals_per_s_2"] + rough_share / out["rough_evals_per_s_2"]
    out["paper_study_hours"] = round(seconds / 3600, 2)
    ideal = (
        plain_share * out["plain_cpu_s_per_eval_1"] + rough_share * out["rough_cpu_s_per_eval_1"]
    )
    out["paper_study_hours_2_free_cores"] = round(ideal / 2 / 3600, 2)
    out["load_average_1min_after"] = round(os.getloadavg()[0], 2)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
