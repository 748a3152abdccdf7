"""Wall time of rendering a 30 s video (the acceptance: <= 60 s on the 2-core dev machine).

    python bench/render.py [--robot tests/data/render_walker.json] [--terrain plain reference]
                           [--seconds 30] [--fps 30] [--size 640x480] [--out-dir /tmp]

Renders the robot's video on each terrain ('plain', 'reference' = the configs' rough terrain,
the study's hills mesh, or a terrain .npz) through the same code path as `evomorph render`,
and prints one JSON line per terrain: GL backend, frames, wall time of the whole render
(simulation, drawing, H.264 encoding, atomic write), of the simulation alone, and per frame.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from evomorph.sim.evaluator import SimulationSettings, evaluate_robot
from evomorph.sim.terrain import terrain_from_argument
from evomorph.viz.frames import View, parse_size
from evomorph.viz.ranking import load_ranked_robots
from evomorph.viz.video import render_video


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="tests/data/render_walker.json")
    parser.add_argument("--terrain", nargs="+", default=["plain", "reference"])
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--out-dir", default=None, help="keep the videos here (default: temp)")
    args = parser.parse_args()
    robot = load_ranked_robots([args.robot])[0].robot
    width, height = parse_size(args.size)
    view = View(width=width, height=height, fps=args.fps)
    settings = SimulationSettings(seconds=args.seconds)
    with tempfile.TemporaryDirectory() as tmp:
        out_dir = Path(args.out_dir or tmp)
        for spec in args.terrain:
            terrain = terrain_from_argument(spec)
            start = time.perf_counter()
            evaluate_robot(robot, terrain, settings)
            sim_s = time.perf_counter() - start
            name = Path(spec).stem
            result = render_video(
                robot, terrain, out_dir / f"{name}.mp4", settings=settings, view=view
            )
            print(
                json.dumps(
                    {
                        "terrain": spec,
                        "backend": result.backend,
                        "seconds": args.seconds,
                        "fps": args.fps,
                        "size": args.size,
                        "frames": result.frames,
                        "render_wall_s": round(result.wall_s, 2),
                        "simulation_only_s": round(sim_s, 3),
                        "ms_per_frame": round(1000 * result.wall_s / result.frames, 1),
                        "mp4_bytes": (out_dir / f"{name}.mp4").stat().st_size,
                    }
                ),
                flush=True,
            )


if __name__ == "__main__":
    main()
