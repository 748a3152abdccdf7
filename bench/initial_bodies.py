"""Statistics of the bodies that random initial genomes decode to.

Draws N initial body genomes exactly as generation 0 of a run does (MultiNEAT's initial
genome: inputs fully connected to outputs with weight 0, then ``initial_mutations``
mutations) and reports the share of core-only bodies, of bodies at the 10-module cap, and the
mean size, next to the figures reported for Revolve2's equivalent v1 decoder (112/300
core-only, 186/300 at the cap), whose CPPNs start with no links. ``--unconnected`` starts
from no links too; ``--reference-bugs`` reproduces bugs of the reference code.

    python bench/initial_bodies.py [--n 300] [--seeds 1 2 3] [--mutations 10] [--la]
        [--unconnected] [--reference-bugs NAME ...]
"""

from __future__ import annotations

import argparse
import json
import statistics

from evomorph.body.modules import MAX_MODULES, ModuleType
from evomorph.genome import body_space, develop_body, neat_random, random_state_for
from evomorph.genome.operators import CPPN_REFERENCE_BUGS

REFERENCE = {"n": 300, "core_only": 112, "at_cap": 186}


def initial_body_sizes(
    n: int,
    seed: int,
    mutations: int,
    modules,
    *,
    unconnected: bool = False,
    reference_bugs: tuple[str, ...] = (),
) -> list[int]:
    """Sizes of the bodies of ``n`` initial genomes drawn with the run seed ``seed``."""
    space = body_space(modules, reference_bugs=reference_bugs)
    sizes = []
    with neat_random(random_state_for(seed, "neat")):
        for key in range(n):
            if unconnected:
                genome = space.new_genome(key, 0)
                genome.connections.clear()
                for _ in range(mutations):
                    space.mutate(genome)
            else:
                genome = space.new_genome(key, mutations)
            sizes.append(develop_body(space, genome, modules).count())
    return sizes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--mutations", type=int, default=10)
    parser.add_argument("--la", action="store_true", help="allow linear actuators (6 outputs)")
    parser.add_argument(
        "--unconnected", action="store_true", help="start with no links (as Revolve2 does)"
    )
    parser.add_argument(
        "--reference-bugs", nargs="*", default=[], choices=sorted(CPPN_REFERENCE_BUGS)
    )
    args = parser.parse_args()
    modules = (ModuleType.BRICK, ModuleType.HINGE)
    if args.la:
        modules += (ModuleType.LINEAR_ACTUATOR,)
    bugs = tuple(args.reference_bugs)
    rows = []
    for seed in args.seeds:
        sizes = initial_body_sizes(
            args.n, seed, args.mutations, modules, unconnected=args.unconnected, reference_bugs=bugs
        )
        rows.append(
            {
                "seed": seed,
                "n": args.n,
                "core_only": sum(s == 1 for s in sizes),
                "at_cap": sum(s == MAX_MODULES for s in sizes),
                "mean_size": round(statistics.fmean(sizes), 3),
            }
        )
        print(json.dumps(rows[-1]))
    print(
        json.dumps(
            {
                "modules": [str(m) for m in modules],
                "unconnected": args.unconnected,
                "reference_bugs": list(bugs),
                "mean_core_only": statistics.fmean(r["core_only"] for r in rows),
                "mean_at_cap": statistics.fmean(r["at_cap"] for r in rows),
                "mean_size": round(statistics.fmean(r["mean_size"] for r in rows), 3),
                "reference": REFERENCE,
            }
        )
    )


if __name__ == "__main__":
    main()
