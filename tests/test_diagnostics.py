"""Each evaluation's physics diagnostics and the validity rule (docs/method.md §4.6): a
robot made unstable on purpose and one that starts inside a hill are flagged with their
reason, a normal snake is not; the rule's switch; the diagnostics do not depend on the
number of workers."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from evomorph.body.grid import place
from evomorph.body.tree import parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.errors import InputError
from evomorph.reference import ReferenceSwitches
from evomorph.robot import Robot
from evomorph.sim.diagnostics import Diagnostics, ValidityRule
from evomorph.sim.evaluator import Evaluator, SimulationSettings, prepare, run_episode
from evomorph.sim.terrain import Terrain, TerrainSpec, plain_terrain, reference_terrain

PLAIN = plain_terrain()
SPAWN_BUG = ReferenceSwitches(bugs=frozenset({"spawn_ignores_terrain"}))
RULE_OFF = ValidityRule(enabled=False)


def _chain(n: int, slot: str = "front") -> dict:
    """The core and ``n`` hinges in a line from its ``slot``."""
    node: dict | None = None
    for _ in range(n):
        node = {"type": "hinge", **({"children": {"front": node}} if node else {})}
    return {"type": "core", "children": {slot: node}}


def _robot(data: dict, seed: int = 0) -> Robot:
    tree = parse_body(data)
    return Robot(tree, CpgWeights.random(place(tree), np.random.default_rng(seed)))


def _plateau(height_m: float) -> Terrain:
    """A 3 × 3 m field ``height_m`` high everywhere but one far corner vertex (0)."""
    heights = np.full((25, 25), height_m)
    heights[0, 0] = 0.0
    spec = TerrainSpec(kind="rough", size_m=3.0, seed=0)
    return Terrain(spec=spec, heights_m=heights, spacing_m=0.125)


def test_a_snake_on_the_plain_is_not_flagged_and_its_diagnostics_are_plausible() -> None:
    result = Evaluator(PLAIN, SimulationSettings(seconds=5.0)).evaluate([_robot(_chain(8))])[0]
    assert result.valid and result.flagged == ""
    d = result.diagnostics
    assert d is not None and d.warnings == {}
    assert d.start_penetration_m == 0.0  # 3 cm above the plain
    assert 0.0 < d.terrain_penetration_m < 0.005  # it rests on soft contacts: a few mm
    assert d.self_penetration_m < 0.02
    # the servo commands at most 5.236 rad/s; the joints follow it within a few per cent
    assert 4.0 < d.peak_hinge_speed_rad_s < 1.1 * 5.236
    assert math.isnan(d.peak_la_speed_m_s)  # no linear actuator
    assert 0.0 < d.peak_core_speed_m_s < 5.0
    summary = result.to_dict()
    assert summary["flagged"] == "" and summary["diagnostics"]["warnings"] == {}
    assert summary["diagnostics"]["peak_la_speed_m_s"] is None
    json.dumps(summary, allow_nan=False)  # strict JSON


def test_a_robot_unstable_on_purpose_is_flagged_for_the_warning() -> None:
    settings = SimulationSettings(seconds=3.0)
    prepared = prepare(_robot(_chain(8)), PLAIN, settings)
    assert not isinstance(prepared, str)
    prepared.model.body_mass[1:] *= 1e-9  # weightless links under the same contact forces
    prepared.model.body_inertia[1:] *= 1e-9
    result = run_episode(prepared, settings)
    assert not result.valid and "BADQACC" in result.reason
    assert result.diagnostics is not None and result.diagnostics.warnings["BADQACC"] >= 1
    assert result.flagged.startswith("MuJoCo warning BADQACC ×")


def test_the_start_depth_in_a_plateau_is_its_height_less_the_clearance() -> None:
    """With the bug the lowest box starts 3 cm above z = 0, whatever the ground: on an
    8 cm plateau it starts 5 cm inside; without the bug 3 cm above the plateau."""
    robot = _robot(_chain(3))
    bug = prepare(robot, _plateau(0.08), SimulationSettings(reference=SPAWN_BUG))
    fixed = prepare(robot, _plateau(0.08), SimulationSettings())
    assert not isinstance(bug, str) and not isinstance(fixed, str)
    assert bug.start_depth_m == pytest.approx(0.05, abs=1e-9)
    assert fixed.start_depth_m == 0.0


def test_a_chain_that_starts_inside_a_hill_is_flagged_and_invalid_unless_the_rule_is_off() -> None:
    """The bug spawn_ignores_terrain starts a 9-hinge chain that reaches back from the core
    inside the hill behind it; without the bug the same chain starts clear."""
    hills = reference_terrain()
    robot = _robot(_chain(9, "back"))
    on = SimulationSettings(seconds=2.0, reference=SPAWN_BUG)
    off = dataclasses.replace(on, validity=RULE_OFF)
    fixed = SimulationSettings(seconds=2.0)
    flagged, kept, clear = (Evaluator(hills, s).evaluate([robot])[0] for s in (on, off, fixed))
    assert flagged.diagnostics is not None and flagged.diagnostics.start_penetration_m > 0.02
    assert flagged.flagged.startswith("starts 0.0") and "inside the terrain" in flagged.flagged
    assert not flagged.valid and flagged.fitness == -math.inf
    assert flagged.reason == f"flagged by the validity rule: {flagged.flagged}"
    # the rule off (the reference had none): the same flag, but it keeps its fitness
    assert kept.valid and kept.flagged == flagged.flagged and math.isfinite(kept.fitness)
    assert kept.diagnostics == flagged.diagnostics
    assert clear.valid and clear.flagged == ""
    assert clear.diagnostics is not None and clear.diagnostics.start_penetration_m == 0.0


def test_the_rule_names_each_reason_and_its_bound() -> None:
    rule = ValidityRule(max_penetration_m=0.01)
    assert rule.flag(Diagnostics(terrain_penetration_m=0.01, self_penetration_m=0.002)) == ""
    assert rule.flag(Diagnostics(warnings={"BADQACC": 2, "CONTACTFULL": 1})) == (
        "MuJoCo warning BADQACC ×2, CONTACTFULL ×1"
    )
    assert rule.flag(Diagnostics(terrain_penetration_m=0.015, self_penetration_m=0.03)) == (
        "robot–terrain penetration 0.015 m; robot–robot penetration 0.03 m; bound 0.01 m"
    )
    # a start inside the terrain is named as such (the depth at t = 0 is a penetration too)
    assert rule.flag(Diagnostics(start_penetration_m=0.02, terrain_penetration_m=0.02)) == (
        "starts 0.02 m inside the terrain; bound 0.01 m"
    )
    for bad in ({"max_penetration_m": 0.0}, {"max_penetration_m": 2.0}, {"enabled": 1}):
        with pytest.raises(InputError, match="simulation.validity"):
            ValidityRule(**bad)  # type: ignore[arg-type]


def test_diagnostics_are_the_same_on_one_and_two_workers() -> None:
    hills = reference_terrain()
    settings = SimulationSettings(seconds=2.0, reference=SPAWN_BUG, validity=RULE_OFF)
    robots = [_robot(_chain(n, slot), seed=n) for n in (3, 9) for slot in ("front", "back")]
    with Evaluator(hills, settings, threads=1) as one, Evaluator(hills, settings, threads=2) as two:
        a, b = one.evaluate(robots), two.evaluate(robots)
    assert [r.to_dict() for r in a] == [r.to_dict() for r in b]
    assert any(r.flagged for r in a) and all(r.valid for r in a)
