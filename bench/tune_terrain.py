"""Fit the procedural rough terrain's generator to the reference hills mesh inside its disc.

    python bench/tune_terrain.py [--seeds 8] [--maxiter 3000] [--start default|PARAMS.json]

Minimises, with Nelder–Mead, the squared scaled differences between the reference's
`region_statistics` within its rough disc (radius 3.3 m) and their mean over seeds 0 … n−1 of
`rough_terrain` (8 × 8 m, 0.125 m grid, disc 3.3 m, roughness 1) within the same disc, over
the generator's height and scale parameters (`HillParameters`; ``edge_m`` and ``border_m``
stay fixed). The flat share is left out: the reference's flat vertices inside its disc lie at
its ragged edge, which a homogeneous field with a smooth fade does not have. Prints the fitted
parameters (rounded to 4 decimals, as `DEFAULT_HILLS` holds them) and, for the rounded
parameters, the statistics of the reference and of the seeds within 0.5, 1, 2 m, the disc and
the whole field, as one JSON object.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

import numpy as np
from scipy import optimize

from evomorph.sim.terrain import (
    DEFAULT_HILLS,
    REFERENCE_DISC_RADIUS_M,
    HillParameters,
    reference_terrain,
    region_statistics,
    rough_terrain,
    terrain_statistics,
)

#: Statistic → the difference that costs 1 (its units: m, per m², degrees).
SCALES = {
    "mean_height_m": 0.003,
    "std_height_m": 0.001,
    "min_height_m": 0.01,
    "max_height_m": 0.005,
    "peaks_per_m2": 0.3,
    "median_peak_height_m": 0.003,
    "autocorrelation_half_m": 0.01,
    "slope_median_deg": 0.3,
    "slope_p90_deg": 0.5,
    "slope_p99_deg": 1.0,
}
#: The fitted parameters, each searched on a log scale (all are positive).
FITTED = (
    "hill_sigma_m",
    "bump_sigma_m",
    "bump_share",
    "base_m",
    "up_gain_m",
    "up_exponent",
    "cap_m",
    "down_gain_m",
    "down_exponent",
)


def _disc(hills: HillParameters, seeds: range) -> dict[str, float]:
    rows = [
        region_statistics(rough_terrain(seed=s, hills=hills), REFERENCE_DISC_RADIUS_M)
        for s in seeds
    ]
    return {k: float(np.mean([r[k] or 0.0 for r in rows])) for k in SCALES}


def _hills(x: np.ndarray, start: HillParameters) -> HillParameters:
    values = dict(zip(FITTED, np.exp(x), strict=True))
    values["bump_share"] = min(values["bump_share"], 0.99)
    return dataclasses.replace(start, **values)


def _summary(stats: dict) -> dict:
    keys = ("flat_fraction", *SCALES)
    regions = {"whole": stats, **stats["within"]}
    return {name: {k: region[k] for k in keys} for name, region in regions.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--maxiter", type=int, default=3000)
    parser.add_argument("--start", default="default", help="'default' or a JSON of parameters")
    args = parser.parse_args()
    seeds = range(args.seeds)
    start = DEFAULT_HILLS
    if args.start != "default":
        with open(args.start) as f:
            start = dataclasses.replace(DEFAULT_HILLS, **json.load(f))
    reference = region_statistics(reference_terrain(), REFERENCE_DISC_RADIUS_M)

    def loss(x: np.ndarray) -> float:
        got = _disc(_hills(x, start), seeds)
        return sum(((got[k] - reference[k]) / s) ** 2 for k, s in SCALES.items())

    x0 = np.log([getattr(start, k) for k in FITTED])
    fit = optimize.minimize(
        loss,
        x0,
        method="Nelder-Mead",
        options={"maxiter": args.maxiter, "xatol": 1e-4, "fatol": 1e-3, "adaptive": True},
    )
    rounded = {k: round(v, 4) for k, v in dataclasses.asdict(_hills(fit.x, start)).items()}
    hills = HillParameters(**rounded)
    seeds_stats = [_summary(terrain_statistics(rough_terrain(seed=s, hills=hills))) for s in seeds]
    mean = {
        region: {
            k: float(np.mean([s[region][k] for s in seeds_stats if s[region][k] is not None]))
            for k in seeds_stats[0][region]
        }
        for region in seeds_stats[0]
    }
    out = {
        "loss_start": loss(x0),
        "loss": loss(np.log([getattr(hills, k) for k in FITTED])),
        "iterations": int(fit.nit),
        "parameters": rounded,
        "reference": _summary(terrain_statistics(reference_terrain())),
        "seeds_mean": mean,
        "seeds": seeds_stats,
    }
    print(json.dumps(out, indent=1, default=lambda v: None if math.isnan(v) else v))


if __name__ == "__main__":
    main()
