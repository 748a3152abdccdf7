"""How evolved robots move: each robot simulated as its condition's runs simulated it, then
again with its actuators held still, with only its linear actuators held, and with only its
hinges held, with the diagnostics of every episode (docs/method.md §4.6) and the turning of
its core.

    python docs/results/how_they_move.py --config CONFIG.yaml --condition NAME ROBOT.json ...
                                         [--out FILE.json]

Held: the actuator's CPG output is 0 for the whole episode (a hinge at 0 rad, a linear
actuator at mid-stroke), so the robot keeps its start pose under its own servos; steering
has nothing to scale then. For each episode: fitness, the core's displacement (m) from start
to end, its path length (m), how many whole turns its core made (the summed angle between its
orientations at successive 8 Hz control ticks, / 2π), the share of ticks at which the core is
upside down (its up axis below the horizontal), and the diagnostics' deepest penetrations,
start depth, peak speeds and warnings.

What a reader can tell from them: a robot that travels as far held as free moves by gravity
(sliding or rolling off its start pose on a slope), not by a gait; a core that turns over many
times rolls; a displacement made while the deepest terrain penetration is beyond the validity
rule's bound comes from the solver pushing boxes out of the ground.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from evomorph.config import load_study_config
from evomorph.files import read_json
from evomorph.robot import robot_from_dict
from evomorph.sim.evaluator import make_schedule, prepare, run_episode
from evomorph.sim.timers import timers_off


def _episode(prepared, settings, controls=None) -> dict:
    """One episode's outcome, with the core's turning read at every control tick."""
    quats: list[np.ndarray] = []
    core = prepared.info.core_body_id

    def tick(model, data, t):
        quats.append(data.xquat[core].copy())

    schedule = make_schedule(settings, frame_hz=settings.control_hz)
    result = run_episode(prepared, settings, controls=controls, schedule=schedule, on_frame=tick)
    turned = 0.0
    upside_down = 0
    for a, b in zip(quats, quats[1:], strict=False):
        turned += 2.0 * math.acos(min(1.0, abs(float(np.dot(a, b)))))
    for q in quats:
        w, x, y, _ = q
        up_z = 1.0 - 2.0 * (x * x + y * y)  # the body z axis' world z component
        upside_down += up_z < 0.0
    start, end = np.array(result.start_xy), np.array(result.end_xy)
    diagnostics = result.diagnostics.to_dict() if result.diagnostics is not None else {}
    return {
        "fitness": result.fitness,
        "valid": result.valid,
        "flagged": result.flagged,
        "displacement_m": round(float(np.linalg.norm(end - start)), 4),
        "path_length_m": round(float(result.path_length_m), 4),
        "core_turns": round(turned / (2.0 * math.pi), 2),
        "upside_down_share": round(upside_down / max(len(quats), 1), 3),
        **diagnostics,
    }


def how_it_moves(path: Path, study, condition: str) -> dict:
    """The four episodes of one robot file."""
    settings = study.simulation_settings(condition)
    terrain = study.terrain_of(condition)
    data = read_json(path)  # a run's best.json, or a robot of bench/robots/evolved
    robot = robot_from_dict({"body": data["body"], "brain": data["brain"]})
    prepared = prepare(robot, terrain, settings)
    if isinstance(prepared, str):
        return {"robot": str(path), "invalid": prepared}
    kinds = np.array(prepared.info.actuator_kinds)
    neutral = np.broadcast_to(prepared.info.ctrl_offset, prepared.base.shape)
    out = {
        "robot": str(path),
        "modules": robot.body.count(),
        "hinges": int(np.sum(kinds == "hinge")),
        "linear_actuators": int(np.sum(kinds == "linear_actuator")),
        "free": _episode(prepared, settings),
        "all_held": _episode(prepared, settings, controls=neutral),
    }
    for held in ("linear_actuator", "hinge"):
        if np.any(kinds == held) and np.any(kinds != held):
            controls = prepared.base.copy()
            controls[:, kinds == held] = neutral[:, kinds == held]
            out[f"{held}s_held"] = _episode(prepared, settings, controls=controls)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True, type=Path)
    parser.add_argument("--condition", required=True)
    parser.add_argument("robots", nargs="+", type=Path)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    study = load_study_config(args.config)
    with timers_off():
        rows = [how_it_moves(p, study, args.condition) for p in args.robots]
    text = json.dumps(rows, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    else:
        print(text)


if __name__ == "__main__":
    main()
