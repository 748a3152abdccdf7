"""Draw the benchmark's evolved robot set from a finished study: per condition, the ``--best``
fittest valid individuals of all its runs' final populations and ``--random`` others drawn at
random (seeded), written as robot JSON with where each came from.

    python bench/evolved_set.py RESULTS_DIR [--out bench/robots/evolved] [--best 10]
                                [--random 10] [--seed 20221]

RESULTS_DIR is a study's ``results/`` folder (``runs/{condition}/seed_{s}/final_population.json``).
Each file ``{condition}_{best|random}_{k}.json`` holds ``{"body", "brain", "condition",
"terrain", "fitness", "source"}``; ``manifest.json`` lists them with the study's software and
settings, so that `bench/evaluator.py --evolved DIR` can evaluate each robot on its own
condition's terrain with its study's settings.
"""

from __future__ import annotations

import argparse
import json
import random
from pathlib import Path

from evomorph.files import dumps_json, read_json, write_text_atomic


def _individuals(results: Path) -> dict[str, list[dict]]:
    """Every valid individual of every run's final population, by condition."""
    found: dict[str, list[dict]] = {}
    for path in sorted(results.glob("runs/*/seed_*/final_population.json")):
        data = read_json(path)
        condition = path.parent.parent.name
        for ind in data["individuals"]:
            if ind.get("valid") and ind.get("fitness") is not None:
                found.setdefault(condition, []).append(
                    {
                        "body": ind["body"],
                        "brain": ind["brain"],
                        "condition": condition,
                        "terrain": data["terrain"],
                        "fitness": ind["fitness"],
                        "source": f"{path.relative_to(results)}: id {ind['id']}",
                        "simulation": data["simulation"],
                        "software": data["software"],
                    }
                )
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path)
    parser.add_argument("--out", type=Path, default=Path("bench/robots/evolved"))
    parser.add_argument("--best", type=int, default=10)
    parser.add_argument("--random", type=int, default=10)
    parser.add_argument("--seed", type=int, default=20221)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    manifest: dict = {"robots": []}
    for condition, individuals in _individuals(args.results).items():
        ranked = sorted(individuals, key=lambda ind: (-ind["fitness"], ind["source"]))
        best, rest = ranked[: args.best], ranked[args.best :]
        drawn = rng.sample(rest, min(args.random, len(rest)))
        for kind, chosen in (("best", best), ("random", drawn)):
            for k, ind in enumerate(chosen):
                name = f"{condition}_{kind}_{k:02d}.json"
                robot = {key: ind[key] for key in ("body", "brain", "condition", "fitness")}
                robot["source"] = ind["source"]
                write_text_atomic(args.out / name, dumps_json(robot) + "\n", make_parents=True)
                manifest["robots"].append({"file": name, "condition": condition})
        manifest.setdefault("conditions", {})[condition] = {
            "terrain": individuals[0]["terrain"],
            "simulation": individuals[0]["simulation"],
        }
        manifest["software"] = individuals[0]["software"]
    write_text_atomic(args.out / "manifest.json", json.dumps(manifest, indent=1) + "\n")
    print(f"{len(manifest['robots'])} robots in {args.out}")


if __name__ == "__main__":
    main()
