"""Evaluator CPU time of this checkout against another commit, side by side in one run.

    python bench/compare.py [--against 41acd96] [--robots DIR] [--count N] [--repeats 3]
                            [--seconds 30] [--terrains plain rough] [--json]

The other commit is checked out with ``git worktree add --detach`` into a temporary directory
(removed at the end). Each tree gets a worker process (``python -c`` with that tree's ``src``
first on ``PYTHONPATH``; each worker checks that it imported its own tree's evomorph) that
compiles and evaluates one robot at a time with its own `evomorph.sim.evaluator.Evaluator`
(one worker, as an evolution job with ``threads: 1`` evaluates: compile, CPG, control loop,
scoring), and reports the CPU time of that evaluation. Only one worker runs at a time, robot by
robot: robot i on this checkout, then robot i on the other (the order swapped every other
robot), for every robot, terrain and repeat, so that a drift of the host's speed (±20 % within
seconds on a shared host) hits both alike. A robot's CPU time is its best over the repeats.

Robots: ``--robots DIR``, every ``*.json`` robot file in DIR (sorted by name; keys other than
``body`` and ``brain``, e.g. ``id`` or ``fitness`` of an evolved individual, are ignored), or by
default the 20 fixed robots of bench/evaluator.py; ``--count N`` takes the first N. A DIR with
a ``manifest.json`` (bench/evolved_set.py's evolved set, e.g. bench/robots/evolved) gives each
robot its condition's terrain: each is evaluated on that terrain only. Terrains:
``plain``; ``rough``, the reference hills mesh (the configs' rough terrain); ``procedural``, the
procedural field (seed 1, 8 × 8 m), as in bench/evaluator.py.

Per terrain it prints the CPU seconds per evaluation of each tree (mean over the robots) and
``ratio`` = other / this: the evaluation rate of this checkout relative to the other (> 1: this
checkout is faster), the median of the per-robot ratios, and on how many robots the two trees
gave the same fitness. Both trees must offer ``evomorph.robot.robot_from_dict``,
``Evaluator(terrain, settings, threads=1).evaluate`` and ``SimulationSettings(seconds=)``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
TERRAINS = ("plain", "rough", "procedural")

#: The worker: reads its setup (one JSON line), builds its evaluators, then answers each
#: request ``[terrain, robot index]`` with the CPU time of that evaluation and its outcome.
WORKER = r"""
import json, math, os, sys, time
reply = os.fdopen(os.dup(1), "w")
os.dup2(2, 1)  # anything else printed goes to stderr, not into the replies
import evomorph
from evomorph.robot import robot_from_dict
from evomorph.sim import terrain as T
from evomorph.sim.evaluator import Evaluator, SimulationSettings
import mujoco

setup = json.loads(sys.stdin.readline())
robots = [robot_from_dict(r) for r in setup["robots"]]
settings = SimulationSettings(seconds=setup["seconds"])
build = {
    "plain": T.plain_terrain,
    "rough": T.reference_terrain,
    "procedural": lambda: T.rough_terrain(seed=1),
}
evaluators = {}
for name in setup["terrains"]:
    evaluators[name] = Evaluator(build[name](), settings, threads=1)
    evaluators[name].evaluate(robots[:1])  # terrain caches warm, as in a running job
print(json.dumps({"evomorph": evomorph.__file__, "mujoco": mujoco.__version__}), file=reply,
      flush=True)
for line in sys.stdin:
    name, i = json.loads(line)
    c0 = time.process_time()
    result = evaluators[name].evaluate([robots[i]])[0]
    cpu = time.process_time() - c0
    fitness = result.fitness if math.isfinite(result.fitness) else None
    print(json.dumps({"cpu_s": cpu, "fitness": fitness, "valid": result.valid}), file=reply,
          flush=True)
"""


class Worker:
    """One tree's worker process."""

    def __init__(self, tree: Path, setup: dict[str, Any], cwd: Path) -> None:
        self.tree = tree
        env = {**os.environ, "PYTHONPATH": str(tree / "src")}
        self.proc = subprocess.Popen(
            [sys.executable, "-c", WORKER],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=env,
            cwd=cwd,
        )
        self.info = self._ask(json.dumps(setup))
        imported = Path(self.info["evomorph"]).resolve()
        if not imported.is_relative_to((tree / "src").resolve()):
            self.close()
            raise SystemExit(f"the worker of {tree} imported evomorph from {imported}")

    def _ask(self, line: str) -> dict[str, Any]:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        reply = self.proc.stdout.readline()
        if not reply:
            raise SystemExit(f"the worker of {self.tree} died (its error is above)")
        return dict(json.loads(reply))

    def evaluate(self, terrain: str, index: int) -> dict[str, Any]:
        return self._ask(json.dumps([terrain, index]))

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        self.proc.wait()


def own_terrains(directory: Path | None) -> dict[str, str]:
    """Robot file name → the terrain (plain, rough) of its condition, from ``directory``'s
    ``manifest.json`` (bench/evolved_set.py); empty without one."""
    if directory is None or not (directory / "manifest.json").is_file():
        return {}
    manifest = json.loads((directory / "manifest.json").read_text())
    kinds = {"plain": "plain", "reference": "rough"}
    conditions = manifest["conditions"]
    return {
        r["file"]: kinds[conditions[r["condition"]]["terrain"]["kind"]] for r in manifest["robots"]
    }


def robot_set(directory: Path | None, count: int | None) -> list[dict[str, Any]]:
    """Robot JSON ({"body", "brain"}, and "terrain" where the set's manifest gives the robot's
    own) of the robot files in ``directory`` (sorted by name), or of bench/evaluator.py's
    fixed robots; the first ``count``."""
    if directory is None:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from evaluator import bench_robots

        robots = [r.to_dict() for r in bench_robots()]
    else:
        own = own_terrains(directory)
        files = sorted(p for p in directory.glob("*.json") if p.name != "manifest.json")
        if not files:
            raise SystemExit(f"--robots {directory}: no *.json robot files there")
        robots = []
        for path in files:
            data = json.loads(path.read_text())
            if not isinstance(data, dict) or not {"body", "brain"} <= set(data):
                raise SystemExit(f"{path}: not a robot file (an object with body and brain)")
            robot = {"body": data["body"], "brain": data["brain"]}
            if path.name in own:
                robot["terrain"] = own[path.name]
            robots.append(robot)
    return robots[:count] if count is not None else robots


def _git(*args: str) -> str:
    done = subprocess.run(
        ["git", "-C", str(ROOT), *args], capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        raise SystemExit(f"git {' '.join(args)}: {done.stderr.strip()}")
    return done.stdout.strip()


def compare(
    other: Path, robots: list[dict[str, Any]], terrains: list[str], repeats: int, seconds: float
) -> dict[str, Any]:
    """Per terrain: CPU s per evaluation of this checkout and of ``other``, and their ratio."""
    bodies = [{"body": r["body"], "brain": r["brain"]} for r in robots]
    setup = {"robots": bodies, "terrains": terrains, "seconds": seconds}
    on = {t: [i for i, r in enumerate(robots) if r.get("terrain", t) == t] for t in terrains}
    with tempfile.TemporaryDirectory() as cwd:
        workers = {"this": Worker(ROOT, setup, Path(cwd)), "other": Worker(other, setup, Path(cwd))}
        try:
            best: dict[tuple[str, str, int], float] = {}
            fitness: dict[tuple[str, str, int], Any] = {}
            step = 0
            for _ in range(repeats):
                for terrain in terrains:
                    for i in on[terrain]:
                        order = ("this", "other") if step % 2 == 0 else ("other", "this")
                        step += 1
                        for side in order:
                            r = workers[side].evaluate(terrain, i)
                            key = (side, terrain, i)
                            best[key] = min(best.get(key, math.inf), r["cpu_s"])
                            fitness[key] = r["fitness"]
        finally:
            for w in workers.values():
                w.close()
    out: dict[str, Any] = {"mujoco": {k: w.info["mujoco"] for k, w in workers.items()}}
    for terrain in terrains:
        n = len(on[terrain])
        if not n:
            continue
        this = [best["this", terrain, i] for i in on[terrain]]
        that = [best["other", terrain, i] for i in on[terrain]]
        out[terrain] = {
            "robots": n,
            "this_cpu_s_per_eval": round(sum(this) / n, 4),
            "other_cpu_s_per_eval": round(sum(that) / n, 4),
            "ratio": round(sum(that) / sum(this), 3),
            "median_robot_ratio": round(
                statistics.median(b / a for a, b in zip(this, that, strict=True)), 3
            ),
            "same_fitness": sum(
                fitness["this", terrain, i] == fitness["other", terrain, i] for i in on[terrain]
            ),
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", default="41acd96", metavar="REV", help="the other commit")
    parser.add_argument("--robots", type=Path, default=None, metavar="DIR")
    parser.add_argument("--count", type=int, default=None, metavar="N")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument(
        "--terrains", nargs="+", choices=TERRAINS, default=["plain", "rough"], metavar="T"
    )
    parser.add_argument("--json", action="store_true", help="print only the JSON object")
    args = parser.parse_args()
    if args.repeats < 1 or (args.count is not None and args.count < 1):
        raise SystemExit("--repeats and --count must be at least 1")
    robots = robot_set(args.robots, args.count)
    commit = _git("rev-parse", "--short", args.against + "^{commit}")
    head = _git("rev-parse", "--short", "HEAD")
    dirty = bool(_git("status", "--porcelain", "--untracked-files=no"))
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        _git("worktree", "add", "--detach", str(tree), commit)
        try:
            result = compare(tree, robots, args.terrains, args.repeats, args.seconds)
        finally:
            _git("worktree", "remove", "--force", str(tree))
    out = {
        "this": head + ("+dirty" if dirty else ""),
        "other": commit,
        "robots": len(robots),
        "robot_set": str(args.robots) if args.robots else "bench/evaluator.py fixed set",
        "repeats": args.repeats,
        "seconds": args.seconds,
        "load_average_1min": round(os.getloadavg()[0], 2),
        **result,
    }
    if not args.json:
        for terrain in (t for t in args.terrains if t in out):
            t = out[terrain]
            print(
                f"{terrain}: this {t['this_cpu_s_per_eval']:.4f} CPU s/eval, {commit} "
                f"{t['other_cpu_s_per_eval']:.4f}: ratio {t['ratio']:.3f} (median robot "
                f"{t['median_robot_ratio']:.3f}; same fitness on {t['same_fitness']} of "
                f"{t['robots']})"
            )
    print(json.dumps(out))


if __name__ == "__main__":
    main()
