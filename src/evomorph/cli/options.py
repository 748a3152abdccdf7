"""Flags that several commands share: ``--config``/``--settings`` (a study, or one run's
settings), ``--la-*`` (the linear actuator's overrides) and the simulation inputs that
``simulate``, ``render`` and ``view`` build from them."""

from __future__ import annotations

import argparse
import dataclasses
from typing import TYPE_CHECKING

from evomorph import limits
from evomorph.body.modules import LA_OVERRIDES, LinearActuatorOverride
from evomorph.cli.parser import number
from evomorph.errors import InputError

if TYPE_CHECKING:
    from evomorph.body.modules import ModuleCatalogue
    from evomorph.config import StudyConfig
    from evomorph.sim.evaluator import SimulationSettings
    from evomorph.sim.terrain import Terrain


def add_study_args(p: argparse.ArgumentParser, *, required: bool) -> None:
    """``--config`` or ``--settings`` (exclusive; one of them if ``required``)."""
    g = p.add_mutually_exclusive_group(required=required)
    g.add_argument("--config", metavar="CONFIG.yaml", help="a study config file")
    g.add_argument(
        "--settings",
        metavar="JSON",
        help="instead of --config: one run's settings, {evolution, simulation, condition, "
        "terrain} as in a study config (what the workflow passes)",
    )


def study_of(args: argparse.Namespace, *, seed: int = 0) -> StudyConfig:
    """The study that ``--config FILE`` or ``--settings JSON`` (one run's settings, as the
    workflow passes them) gives, for ``--condition``."""
    from evomorph.config import load_study_config, study_of_run

    if args.settings is not None:
        try:
            return study_of_run(args.settings, args.condition, seed)
        except InputError as exc:
            raise InputError(f"--settings: {exc}") from None
    return load_study_config(args.config)


def _la_dest(override: LinearActuatorOverride) -> str:
    return f"la_{override.key}"


def add_catalogue_args(p: argparse.ArgumentParser) -> None:
    """The ``--la-*`` flags (`evomorph.body.modules.LA_OVERRIDES`), each within the bounds of
    its config key."""
    g = p.add_argument_group("linear actuator overrides (default: the reference module)")
    for o in LA_OVERRIDES:
        unit = limits.BOUNDS[o.bound_key].unit
        g.add_argument(
            o.flag,
            dest=_la_dest(o),
            type=number(o.bound_key),
            metavar=unit.upper(),
            help=f"{o.description}, {unit}",
        )


def catalogue_from_args(args: argparse.Namespace) -> ModuleCatalogue:
    """The module catalogue of the ``--la-*`` flags."""
    from evomorph.body.modules import catalogue_with_linear_actuator

    given = {o.key: getattr(args, _la_dest(o)) for o in LA_OVERRIDES}
    try:
        return catalogue_with_linear_actuator({k: v for k, v in given.items() if v is not None})
    except ValueError as exc:
        raise InputError(f"--la-*: {exc}") from None


def _la_given(args: argparse.Namespace) -> list[str]:
    return [o.flag for o in LA_OVERRIDES if getattr(args, _la_dest(o)) is not None]


def simulation_inputs(args: argparse.Namespace) -> tuple[Terrain, SimulationSettings]:
    """(terrain, simulation settings) of ``simulate``, ``render`` and ``view``: from
    --config/--condition (exactly as that condition's runs were simulated) or the defaults with
    --la-* overrides; then --terrain, --seconds and --timestep where given. The settings are
    checked (rates against the time step, memory) before the terrain is built."""
    from evomorph.sim.evaluator import SimulationSettings
    from evomorph.sim.terrain import terrain_from_argument

    if (args.config is None and args.settings is None) != (args.condition is None):
        raise InputError("--config and --condition go together (so do --settings and --condition)")
    study = condition = None
    if args.condition is not None:
        if _la_given(args):
            raise InputError(
                f"{', '.join(_la_given(args))}: not with --config or --settings, whose "
                "condition sets the linear actuator (conditions.NAME.linear_actuator)"
            )
        study = study_of(args)
        condition = study.condition(args.condition).name
        settings = study.simulation_settings(condition)
    else:
        settings = SimulationSettings(catalogue=catalogue_from_args(args))
    flags = {"seconds": args.seconds, "timestep_s": getattr(args, "timestep", None)}
    given = {k: v for k, v in flags.items() if v is not None}
    if given:
        try:
            settings = dataclasses.replace(settings, **given)
        except InputError as exc:
            names = {"seconds": "--seconds", "timestep_s": "--timestep"}
            shown = " ".join(f"{names[k]} {v:g}" for k, v in given.items())
            raise InputError(f"{shown}: {exc}") from None
    if getattr(args, "fps", None) is not None:  # render: the frames' schedule too
        settings.check_memory(frame_hz=args.fps)
    if args.terrain is not None:
        terrain = terrain_from_argument(args.terrain)
    elif study is not None and condition is not None:
        terrain = study.terrain_of(condition)
    else:
        terrain = terrain_from_argument("plain")
    return terrain, settings
