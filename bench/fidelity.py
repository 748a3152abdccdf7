"""Speed against fidelity (docs/performance.md, "Cheaper contacts"): simulation settings that
could make a step cheaper, each measured on the evolved set (bench/robots/evolved, each robot
on its own condition's terrain) against the default model, beside the simulation's own
sensitivity, the yardstick: the same robots started 0.1 mm higher.

    python bench/fidelity.py [--robots DIR] [--variants NAME ...] [--repeats 1] [--json]
                             [--out FILE] [--against FILE]
    python bench/fidelity.py --profile [--robots DIR]

For each terrain (plain, hills) and variant it prints the speed-up (the default model's CPU
seconds over the variant's, summed over the robots, variants interleaved robot by robot) and
the median and mean absolute relative change of fitness against the default model, and the
count of robots whose fitness is bit-identical. A variant is admissible only if its median
change is below the yardstick's on both terrains.

``--profile`` prints instead the share of each phase of ``mj_step`` in the default model's
steps, from MuJoCo's own timers (on for this only: they cost about a tenth of a plain step, so
the shares are of a slightly slower step).

``--out FILE`` writes every robot's fitness and CPU time; ``--against FILE`` compares this
run's default model with the one of FILE, written by another installation (for example another
MuJoCo release in another virtual environment): the speed-up is then between two runs, not
interleaved.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import time
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
from evaluator import evolved_robots

import evomorph.sim.mjcf as mjcf
from evomorph.body.modules import catalogue_for
from evomorph.reference import PHYSICS, ReferenceSwitches
from evomorph.sim.evaluator import (
    PreparedRobot,
    SimulationSettings,
    make_schedule,
    prepare,
    run_episode,
)
from evomorph.sim.terrain import plain_terrain, reference_terrain
from evomorph.sim.timers import timers_off

DEFAULT = SimulationSettings()
TERRAINS = {"plain": plain_terrain, "rough": reference_terrain}
#: The yardstick: the spawn height raised by this much (m).
YARDSTICK_M = 1e-4


def _options(**values: float | int) -> Callable[[PreparedRobot], None]:
    def apply(prepared: PreparedRobot) -> None:
        for key, value in values.items():
            setattr(prepared.model.opt, key, value)

    return apply


def _raise_spawn(prepared: PreparedRobot) -> None:
    prepared.model.qpos0[prepared.info.core_qpos_adr + 2] += YARDSTICK_M


def _without(*names: str) -> SimulationSettings:
    physics = frozenset(PHYSICS) - set(names)
    return dataclasses.replace(
        DEFAULT,
        reference=ReferenceSwitches(physics=physics),
        catalogue=catalogue_for(physics),
    )


def _broadphase_self_collision(xml: str) -> str:
    """The same model with self-collision left to MuJoCo's broad phase: robot boxes take part
    in contype/conaffinity collisions (same friction and condim as the explicit pairs), whose
    default filter skips boxes of one body and of a parent and its child (the links a joint
    joins), and only the robot-terrain pairs stay explicit."""
    head, rest = xml.split("<contact>", 1)
    pairs, tail = rest.split("</contact>", 1)
    terrain = [p for p in re.findall(r"<pair [^>]*/>", pairs) if not re.search(r'geom1="m\d', p)]
    head = re.sub(
        r'(name="m\d+_\w+"[^>]*?)contype="0" conaffinity="0"',
        r'\1contype="1" conaffinity="1" friction="1 0.005 0.0001"',
        head,
    )
    return f"{head}<contact>{''.join(terrain)}</contact>{tail}"


#: name → (settings, change applied to the compiled model, change to the MJCF text).
VARIANTS: dict[str, tuple[SimulationSettings, Callable | None, Callable | None]] = {
    "default": (DEFAULT, None, None),
    "yardstick: spawn +0.1 mm": (DEFAULT, _raise_spawn, None),
    "solver tolerance 1e-6": (DEFAULT, _options(tolerance=1e-6), None),
    "solver tolerance 1e-5": (DEFAULT, _options(tolerance=1e-5), None),
    "solver iterations 20": (DEFAULT, _options(iterations=20), None),
    "line-search iterations 10": (DEFAULT, _options(ls_iterations=10), None),
    "solver CG": (DEFAULT, _options(solver=int(mujoco.mjtSolver.mjSOL_CG)), None),
    "sparse Jacobian": (DEFAULT, _options(jacobian=int(mujoco.mjtJacobian.mjJAC_SPARSE)), None),
    "elliptic cone": (DEFAULT, _options(cone=int(mujoco.mjtCone.mjCONE_ELLIPTIC)), None),
    "convex tolerance 1e-4": (DEFAULT, _options(ccd_tolerance=1e-4), None),
    "convex iterations 10": (DEFAULT, _options(ccd_iterations=10), None),
    "libccd, not native": (
        DEFAULT,
        _options(disableflags=int(mujoco.mjtDisableBit.mjDSBL_NATIVECCD)),
        None,
    ),
    "self-collision in the broad phase": (DEFAULT, None, _broadphase_self_collision),
    "time step 6.25 ms": (dataclasses.replace(DEFAULT, timestep_s=0.00625), None, None),
    "time step 10 ms": (dataclasses.replace(DEFAULT, timestep_s=0.01), None, None),
    "cost: no self-collision": (_without("self_collision"), None, None),
    "cost: no hinge plate": (_without("hinge_plate"), None, None),
    "cost: no velocity servo": (_without("velocity_servo"), None, None),
    "cost: every physics switch off": (_without(*PHYSICS), None, None),
}


def _prepare(robot, terrain, settings, edit_xml) -> PreparedRobot | str:
    if edit_xml is None:
        return prepare(robot, terrain, settings)
    original = mjcf.mjcf_xml

    def edited(*args, **kwargs):
        xml, lay, z0 = original(*args, **kwargs)
        return edit_xml(xml), lay, z0

    mjcf.mjcf_xml = edited
    try:
        return prepare(robot, terrain, settings)
    finally:
        mjcf.mjcf_xml = original


def measure(directory: Path, names: list[str], repeats: int) -> dict[str, dict[str, list]]:
    """Per terrain and variant: each robot's fitness (NaN if invalid) and CPU seconds (the
    least over the repeats)."""
    robots = evolved_robots(directory)
    out: dict[str, dict[str, list]] = {}
    with timers_off():
        for kind, make in TERRAINS.items():
            terrain = make()
            rows = {n: {"fitness": [], "cpu_s": []} for n in names}
            for robot in robots[kind]:
                for name in names:
                    settings, edit_model, edit_xml = VARIANTS[name]
                    best, fitness = np.inf, np.nan
                    for _ in range(repeats):
                        prepared = _prepare(robot, terrain, settings, edit_xml)
                        if isinstance(prepared, str):
                            break
                        if edit_model is not None:
                            edit_model(prepared)
                        t0 = time.thread_time()
                        result = run_episode(prepared, settings)
                        best = min(best, time.thread_time() - t0)
                        fitness = result.fitness if result.valid else np.nan
                    rows[name]["fitness"].append(float(fitness))
                    rows[name]["cpu_s"].append(float(best) if np.isfinite(best) else 0.0)
            out[kind] = rows
    return out


def profile(directory: Path) -> dict[str, dict[str, float]]:
    """Per terrain: each ``mj_step`` phase's share of the step time over every robot's episode
    (MuJoCo's timers, ``mjtTimer``), and the mean counts of contacts and constraint rows."""
    robots = evolved_robots(directory)
    phases = sorted(
        (n for n in dir(mujoco.mjtTimer) if n.startswith("mjTIMER_")),
        key=lambda n: int(getattr(mujoco.mjtTimer, n)),
    )
    out: dict[str, dict[str, float]] = {}
    for kind, make in TERRAINS.items():
        terrain = make()
        total = np.zeros(len(phases))
        contacts, rows, steps = 0.0, 0.0, 0
        for robot in robots[kind]:
            prepared = prepare(robot, terrain, DEFAULT)
            if isinstance(prepared, str):
                continue
            data = mujoco.MjData(prepared.model)
            counts: list[tuple[int, int]] = []

            def count(model, data, t, counts=counts):
                counts.append((data.ncon, data.nefc))

            run_episode(
                prepared,
                DEFAULT,
                data=data,
                schedule=make_schedule(DEFAULT, frame_hz=DEFAULT.control_hz),
                on_frame=count,
            )
            total += [data.timer[int(getattr(mujoco.mjtTimer, n))].duration for n in phases]
            contacts += sum(c for c, _ in counts)
            rows += sum(r for _, r in counts)
            steps += len(counts)
        step = total[phases.index("mjTIMER_STEP")]
        shares = {
            n.removeprefix("mjTIMER_").lower(): round(float(v / step), 3)
            for n, v in zip(phases, total, strict=True)
        }
        shares["mean_contacts"] = round(contacts / steps, 2)
        shares["mean_constraint_rows"] = round(rows / steps, 2)
        out[kind] = shares
    return out


def summarise(rows: dict[str, list], baseline: dict[str, list]) -> dict[str, float]:
    """Speed-up and fitness change of one variant's rows against the baseline's."""
    f, b = np.array(rows["fitness"]), np.array(baseline["fitness"])
    change = np.abs(f - b) / np.maximum(np.abs(b), 1e-12)
    return {
        "speedup": round(float(np.sum(baseline["cpu_s"]) / np.sum(rows["cpu_s"])), 3),
        "median_abs_rel_change": round(float(np.nanmedian(change)), 4),
        "mean_abs_rel_change": round(float(np.nanmean(change)), 4),
        "identical": int(np.sum(f == b)),
        "invalid": int(np.sum(np.isnan(f))),
        "robots": len(f),
        "cpu_s_per_eval": round(float(np.mean(rows["cpu_s"])), 4),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=Path, default=Path("bench/robots/evolved"))
    parser.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--out", type=Path, help="write every robot's fitness and CPU time")
    parser.add_argument("--against", type=Path, help="another run's --out: its default model")
    parser.add_argument("--profile", action="store_true", help="the phases of mj_step")
    args = parser.parse_args()
    if args.profile:
        print(json.dumps({"mujoco": mujoco.__version__, **profile(args.robots)}, indent=1))
        return
    names = ["default"] + [n for n in args.variants if n != "default"]
    load_before = os.getloadavg()[0]
    rows = measure(args.robots, names, args.repeats)
    table: dict[str, dict] = {"mujoco": mujoco.__version__}
    for kind, variants in rows.items():
        table[kind] = {n: summarise(r, variants["default"]) for n, r in variants.items()}
        if args.against:
            other = json.loads(args.against.read_text())
            ref = other["rows"][kind]["default"]
            table[kind][f"default of {other['mujoco']} → this run"] = summarise(
                variants["default"], ref
            )
    table["load_average_1min"] = [round(load_before, 2), round(os.getloadavg()[0], 2)]
    if args.out:
        args.out.write_text(json.dumps({"mujoco": mujoco.__version__, "rows": rows}))
    if args.json:
        print(json.dumps(table, indent=1))
        return
    for kind in rows:
        print(f"{kind}: {'variant':36s} speed-up  median  mean    identical")
        for name, s in table[kind].items():
            print(
                f"  {name:42s} {s['speedup']:6.3f}  {s['median_abs_rel_change']:.4f}  "
                f"{s['mean_abs_rel_change']:.4f}  {s['identical']}/{s['robots']}"
            )


if __name__ == "__main__":
    main()
