"""Evaluator throughput (docs/method.md §4): 20 fixed robots (10 modules, hinges and linear
actuators mixed), 30 s each, on plain and on rough terrain.

    python bench/evaluator.py [--json] [--repeats 5] [--robots 20]
                              [--terrains plain rough procedural]

Terrains: ``plain``; ``rough``, the configs' rough terrain (the reference study's hills mesh,
kind ``reference``); ``procedural``, the procedural field (kind ``rough``, seed 1, 8 × 8 m).
For each terrain T given (default: all three) it measures the evaluator on 1 and 2 worker
threads (model compile, CPG, control loop, scoring: everything) and bare
``mj_step(m, d, nstep)`` of the same compiled models (no control, no Python loop), and reports

* ``T_evals_per_s_1``, ``T_evals_per_s_2``, ``T_raw_evals_per_s_1``;
* ``T_ratio_to_raw`` = evaluator 1 worker / raw 1 worker; ``T_scaling`` = 2 workers / 1. In each
  repeat the 1-worker evaluator and raw stepping alternate robot by robot (this host's speed
  drifts by ±20 % within seconds; interleaved, a drift hits both alike), and the 2-worker batch
  follows at once;
* ``two_process_probe``: throughput per process of two busy processes relative to one (≈1 on
  two free cores; lower when the host takes the second core, which caps any scaling);
* ``paper_study_hours``: 906,000 evaluations split 2:1 plain:rough at the 2-worker rates
  (only when plain and rough are both measured);
  ``paper_study_hours_2_free_cores``: the same from the 1-worker CPU time per evaluation,
  assuming two free cores (what the study costs when nothing else runs);
* ``T_cpu_s_per_eval_1``, ``T_cpu_ratio_to_raw``: CPU-time versions, and the load average, so
  that a run on a busy machine can be recognised;
* ``mujoco_timers_off``: whether MuJoCo's profiling timers were off (`evomorph.sim.timers`), for
  the evaluator and for raw stepping alike;
* ``T_cpu_ratio_to_raw_controlled``: evaluator vs the same models stepped with their CPG
  controls from a minimal loop: the evaluator's own overhead, separated from the extra physics
  cost of robots that move (raw stepping leaves them resting).

Each rate is that of the whole batch of robots, the best of ``--repeats`` (default 5) repeats
(less sensitive to other load on the machine).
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
from evomorph.robot import Robot
from evomorph.sim.evaluator import Evaluator, SimulationSettings, _VelocityServo, prepare
from evomorph.sim.random_bodies import random_body
from evomorph.sim.terrain import plain_terrain, reference_terrain, rough_terrain
from evomorph.sim.timers import python_callbacks_set, timers_off

PAPER_EVALUATIONS = 906_000
SEED = 20220601
TERRAINS = {
    "plain": plain_terrain,
    "rough": reference_terrain,
    "procedural": lambda: rough_terrain(seed=1),
}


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
    """The evaluator on 1 worker, raw stepping and the controlled diagnostic, interleaved robot
    by robot (so that this host's drifts, which are large within seconds, hit all three
    alike), then the evaluator on 2 workers over the whole batch (its pool started before
    timing), in each repeat. Returns the best rate of each over the repeats: 1-worker wall
    and CPU time, 2-worker wall, raw wall and CPU time, controlled CPU time."""
    best = dict.fromkeys(("one", "one_cpu", "two", "raw", "raw_cpu", "controlled_cpu"), 0.0)
    models = [prepare(r, terrain, settings) for r in robots]
    per_tick = round(1.0 / settings.control_hz / settings.timestep_s)
    clock = time.perf_counter
    cpu = time.thread_time
    with (
        Evaluator(terrain, settings, threads=1) as one,
        Evaluator(terrain, settings, threads=2) as two,
    ):
        two.evaluate(robots[:2])  # start the worker processes
        one.evaluate(robots[:1])
        for _ in range(repeats):
            wall = dict.fromkeys(("one", "raw"), 0.0)
            used = dict.fromkeys(("one", "raw", "controlled"), 0.0)
            results = []
            for robot, prepared in zip(robots, models, strict=True):
                t0, c0 = clock(), cpu()
                results += one.evaluate([robot])
                t1, c1 = clock(), cpu()
                wall["one"] += t1 - t0
                used["one"] += c1 - c0
                data = mujoco.MjData(prepared.model)
                with timers_off():  # as the evaluator steps
                    t0, c0 = clock(), cpu()
                    mujoco.mj_step(prepared.model, data, settings.total_steps)
                    t1, c1 = clock(), cpu()
                    used["controlled"] += _controlled_cpu_s(prepared, settings, per_tick)
                wall["raw"] += t1 - t0
                used["raw"] += c1 - c0
            t0 = clock()
            results_two = two.evaluate(robots)
            rate_two = len(robots) / (clock() - t0)
            n = len(robots)
            best["one"] = max(best["one"], n / wall["one"])
            best["one_cpu"] = max(best["one_cpu"], n / max(used["one"], 1e-9))
            best["two"] = max(best["two"], rate_two)
            best["raw"] = max(best["raw"], n / wall["raw"])
            best["raw_cpu"] = max(best["raw_cpu"], n / max(used["raw"], 1e-9))
            best["controlled_cpu"] = max(best["controlled_cpu"], n / max(used["controlled"], 1e-9))
    assert all(r.valid for r in results), [r.reason for r in results if not r.valid]
    assert [r.fitness for r in results] == [r.fitness for r in results_two]
    return best


def _controlled_cpu_s(prepared, settings, per_tick: int) -> float:
    """Diagnostic: CPU time (s) of the model driven by its precomputed (unsteered) CPG controls
    from a minimal loop, one ``mj_step(m, d, per_tick)`` per tick: the physics of a moving
    robot, without the evaluator's compile, sampling, steering and scoring. With the
    reference's velocity servo (no MuJoCo actuators) the controls are the servo's targets."""
    model = prepared.model
    data = mujoco.MjData(model)
    ctrl = data.ctrl
    servo = _VelocityServo(prepared.info, settings) if prepared.info.velocity_servo else None
    c0 = time.thread_time()
    for row in prepared.base:
        if servo is None:
            ctrl[:] = row
        else:
            servo.command(row, data.qpos, data.qvel)
        mujoco.mj_step(model, data, per_tick)
    return time.thread_time() - c0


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
    parser.add_argument(
        "--terrains", nargs="+", choices=TERRAINS, default=list(TERRAINS), metavar="T"
    )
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
    # as in the evaluator and in raw stepping (off unless a callback was set from Python)
    out["mujoco_timers_off"] = not python_callbacks_set()
    for name in args.terrains:
        terrain = TERRAINS[name]()
        rates = _evaluator_rates(terrain, settings, robots, args.repeats)
        one, two, one_cpu = rates["one"], rates["two"], rates["one_cpu"]
        raw, raw_cpu = rates["raw"], rates["raw_cpu"]
        controlled_cpu = rates["controlled_cpu"]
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
    if {"plain", "rough"} <= set(args.terrains):
        plain_share = PAPER_EVALUATIONS * 2 / 3
        rough_share = PAPER_EVALUATIONS / 3
        seconds = (
            plain_share / out["plain_evals_per_s_2"] + rough_share / out["rough_evals_per_s_2"]
        )
        out["paper_study_hours"] = round(seconds / 3600, 2)
        ideal = (
            plain_share * out["plain_cpu_s_per_eval_1"]
            + rough_share * out["rough_cpu_s_per_eval_1"]
        )
        out["paper_study_hours_2_free_cores"] = round(ideal / 2 / 3600, 2)
    out["load_average_1min_after"] = round(os.getloadavg()[0], 2)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
