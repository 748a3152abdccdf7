"""The study configuration: validated against the JSON Schema (defaults filled in, bad keys,
types and values rejected with the key named) and turned into typed, frozen dataclasses.

The same schema (``schemas/config.schema.yaml``, linked from ``workflow/schemas/``) is what
the Snakemake workflow validates with, so the CLI and the workflow read a config alike. A
config is read strictly (a key given twice, a non-finite number or a non-UTF-8 file is an
error), and loading it runs every check that a job of the study would make (the terrains'
grids, the simulation's rates and memory, each run's settings), so that a bad value stops the
study before its first job.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import jsonschema

from evomorph.body.modules import (
    ModuleCatalogue,
    ModuleType,
    catalogue_for,
    catalogue_with_linear_actuator,
)
from evomorph.errors import InputError
from evomorph.files import parse_json, parse_yaml, read_text
from evomorph.reference import ReferenceSwitches

if TYPE_CHECKING:
    from jsonschema.protocols import Validator

    from evomorph.evolution.settings import EASettings, EvolutionSettings
    from evomorph.sim.evaluator import SimulationSettings
    from evomorph.sim.terrain import Terrain, TerrainSpec


@cache
def config_schema() -> dict[str, Any]:
    """The JSON Schema of a study config."""
    text = resources.files("evomorph").joinpath("schemas/config.schema.yaml").read_text()
    schema: dict[str, Any] = parse_yaml(text, source="schemas/config.schema.yaml")
    return schema


def _with_defaults(validator_class: type[Validator]) -> type[Validator]:
    """A validator class that also fills in ``default`` values, as Snakemake's validate() does."""
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(
        validator: Validator, properties: dict[str, Any], instance: Any, schema: Any
    ) -> Iterator[jsonschema.ValidationError]:
        if isinstance(instance, dict):
            for name, subschema in properties.items():
                if "default" in subschema and name not in instance:
                    default = subschema["default"]
                    instance[name] = dict(default) if isinstance(default, dict) else default
        yield from validate_properties(validator, properties, instance, schema)

    # types-jsonschema leaves extend() untyped
    extended: type[Validator] = jsonschema.validators.extend(  # type: ignore[no-untyped-call]
        validator_class, {"properties": set_defaults}
    )
    return extended


def _key_path(path: Any) -> str:
    parts: list[str] = []
    for p in path:
        parts.append(f"[{p}]" if isinstance(p, int) else ("." if parts else "") + str(p))
    return "".join(parts) or "the config"


def _where(error: jsonschema.ValidationError) -> str:
    return _key_path(error.absolute_path)


def _check_plain_data(data: Any, path: tuple[Any, ...] = ()) -> None:
    """`InputError` for a non-finite number or a key that is not a string, anywhere in
    ``data`` (JSON Schema lets NaN through every bound, since NaN compares false)."""
    if isinstance(data, float) and not math.isfinite(data):
        raise InputError(
            f"config key {_key_path(path)}: {data!r} is not allowed; numbers must be finite"
        )
    if isinstance(data, Mapping):
        for key, value in data.items():
            if not isinstance(key, str):
                raise InputError(
                    f"config key {_key_path((*path, repr(key)))}: keys must be names (strings)"
                )
            _check_plain_data(value, (*path, key))
    elif isinstance(data, list | tuple):
        for i, value in enumerate(data):
            _check_plain_data(value, (*path, i))


def _plain_copy(data: Any) -> Any:
    """A deep copy of ``data`` with every mapping a dict and every sequence a list."""
    if isinstance(data, Mapping):
        return {key: _plain_copy(value) for key, value in data.items()}
    if isinstance(data, list | tuple):
        return [_plain_copy(value) for value in data]
    return data


def validate_config(data: Any) -> dict[str, Any]:
    """A copy of ``data`` with defaults filled in; `InputError` naming the first bad key."""
    if not isinstance(data, Mapping):
        raise InputError("the config must be a mapping of keys to values")
    _check_plain_data(data)
    instance: dict[str, Any] = _plain_copy(data)
    schema = config_schema()
    validator = _with_defaults(jsonschema.validators.validator_for(schema))(schema)
    errors = sorted(validator.iter_errors(instance), key=lambda e: list(e.absolute_path))
    if errors:
        error = errors[0]
        if error.validator == "additionalProperties":
            message = error.message.replace("Additional properties are not allowed", "unknown key")
            moved = isinstance(error.instance, Mapping) and "reference_bugs" in error.instance
            if list(error.absolute_path) == ["evolution"] and moved:
                message += "; the list of reference bugs is now the key reference.bugs"
            where = error.schema if isinstance(error.schema, Mapping) else {}
            allowed = where.get("properties")
            if allowed and "patternProperties" not in where:
                message += f"; allowed: {', '.join(allowed)}"
        elif error.validator == "unevaluatedProperties":
            message = error.message.replace("Unevaluated properties are not allowed", "unknown key")
            kind = error.instance.get("kind") if isinstance(error.instance, dict) else None
            if kind in ("plain", "reference"):
                message += f"; kind {kind!r} takes no other key (only 'rough' has parameters)"
        else:
            message = error.message
        raise InputError(f"config key {_where(error)}: {message}")
    return instance


@dataclass(frozen=True, kw_only=True)
class ConditionConfig:
    """One condition: a terrain, the module types evolution may use, and the LA's overrides."""

    name: str
    terrain: str
    modules: tuple[ModuleType, ...]
    catalogue: ModuleCatalogue

    @property
    def allows_linear_actuator(self) -> bool:
        return ModuleType.LINEAR_ACTUATOR in self.modules


@dataclass(frozen=True, kw_only=True)
class ExperimentConfig:
    """Two conditions compared, with the test whose p-values head the table, and the paper's
    experiment it reproduces (None: the paper did not run it)."""

    name: str
    title: str
    conditions: tuple[str, str]
    headline: str
    paper: str | None = None


@dataclass(frozen=True, kw_only=True)
class VideosConfig:
    """The videos of each condition's best robots: in the default target or not (``enabled``),
    seconds (s), file format (``mp4`` or ``webp``), frames per second (Hz), frame size (width,
    height; px), how many of a condition's best runs get one, and the contact sheets' stills per
    robot and still size."""

    enabled: bool
    seconds: float
    format: str
    fps: float
    size: tuple[int, int]
    runs_per_condition: int
    sheet_stills: int
    sheet_size: tuple[int, int]


def _pixels(text: str) -> tuple[int, int]:
    """(width, height) of a schema-checked ``WIDTHxHEIGHT``."""
    width, height = text.split("x")
    return int(width), int(height)


@dataclass(frozen=True, kw_only=True)
class AnalysisConfig:
    alpha: float
    best_per_condition: int


@dataclass(frozen=True, kw_only=True)
class AblationConfig:
    """The model study's ablation: the experiment compared in each arm, and each arm's runs
    table (arm name -> path, in the table's order)."""

    experiment: str
    arms: Mapping[str, str]


@dataclass(frozen=True, kw_only=True)
class StudyConfig:
    """A whole study, as validated from a config file."""

    seeds: tuple[int, ...]
    threads: int
    #: The EA that every run shares; `evolution_settings` adds a run's seed, condition, modules.
    evolution: EASettings
    #: How every robot is simulated, with the reference module catalogue; a condition's
    #: (`simulation_settings`) has its own linear actuator.
    simulation: SimulationSettings
    terrains: Mapping[str, TerrainSpec]
    conditions: Mapping[str, ConditionConfig]
    experiments: Mapping[str, ExperimentConfig]
    analysis: AnalysisConfig
    videos: VideosConfig
    #: None where the config has no ``ablation`` section.
    ablation: AblationConfig | None = None

    def condition(self, name: str) -> ConditionConfig:
        if name not in self.conditions:
            raise InputError(
                f"unknown condition {name!r}; the config defines: {', '.join(self.conditions)}"
            )
        return self.conditions[name]

    def evolution_settings(self, condition: str, seed: int) -> EvolutionSettings:
        """The EA's settings for one run (condition, seed)."""
        if seed < 0:
            raise InputError(f"the run seed must be >= 0, got {seed}")
        c = self.condition(condition)
        return self.evolution.for_run(seed=seed, condition=c.name, modules=c.modules)

    def terrain_of(self, condition: str) -> Terrain:
        """The terrain of one condition, built from its spec."""
        return self.terrains[self.condition(condition).terrain].build()

    def simulation_settings(self, condition: str) -> SimulationSettings:
        """The evaluator's settings for one condition (its module catalogue included)."""
        return dataclasses.replace(self.simulation, catalogue=self.condition(condition).catalogue)


def _check_paper_conditions(
    name: str,
    key: str,
    names: list[str],
    conditions: Mapping[str, ConditionConfig],
    terrains: Mapping[str, TerrainSpec],
) -> None:
    """An experiment marked as the paper's ``key`` must compare what the paper compared, in
    its order (plain or rough terrain, linear actuator allowed or not), or the directions
    would flip."""
    from evomorph.analysis.paper import PaperCondition, paper_results

    expected = paper_results().experiment(key).conditions
    for label, cond_name, want in zip(("A", "B"), names, expected, strict=True):
        c = conditions[cond_name]
        # The paper's rough ground is the reference mesh; a procedural field stands in for it.
        kind = "plain" if terrains[c.terrain].kind == "plain" else "rough"
        got = PaperCondition(terrain=kind, linear_actuator=c.allows_linear_actuator)
        if got != want:
            raise InputError(
                f"config key experiments.{name}.paper: the paper's {key} compares "
                f"{expected[0].describe()} (A) with {expected[1].describe()} (B), but "
                f"condition {cond_name} ({label}) has {got.describe()}"
            )


def study_config_from_dict(data: Any) -> StudyConfig:
    """Validate ``data`` and check cross-references (a condition's terrain, an experiment's
    conditions); `InputError` naming the key."""
    cfg = validate_config(data)
    reference = ReferenceSwitches(
        physics=frozenset(cfg["reference"]["physics"]), bugs=frozenset(cfg["reference"]["bugs"])
    )
    base = catalogue_for(reference.physics)
    terrains = _terrains(cfg["terrains"])
    conditions = _conditions(cfg["conditions"], terrains, base)
    experiments = _experiments(cfg["experiments"], conditions, terrains)
    simulation = _simulation(cfg["simulation"], base, reference)
    study = StudyConfig(
        seeds=tuple(cfg["seeds"]),
        threads=cfg["threads"],
        evolution=_evolution(cfg["evolution"], reference),
        simulation=simulation,
        terrains=terrains,
        conditions=conditions,
        experiments=experiments,
        analysis=AnalysisConfig(**cfg["analysis"]),
        videos=_videos(cfg["videos"]),
        ablation=_ablation(cfg.get("ablation"), experiments),
    )
    _check_runs(study)
    return study


def _terrains(entries: Mapping[str, Any]) -> dict[str, TerrainSpec]:
    """Each terrain entry's spec, checked as its grid will be (size a multiple of the
    spacing, vertices and memory)."""
    from evomorph.sim.terrain import TerrainSpec

    terrains = {}
    for name, entry in entries.items():
        try:
            terrains[name] = TerrainSpec.from_dict(entry)
        except InputError as exc:
            raise InputError(f"config key terrains.{name}: {exc}") from None
    return terrains


def _conditions(
    entries: Mapping[str, Any], terrains: Mapping[str, TerrainSpec], base: ModuleCatalogue
) -> dict[str, ConditionConfig]:
    """Each condition, its terrain defined and its linear actuator's overrides applied to
    ``base``."""
    conditions = {}
    for name, c in entries.items():
        if c["terrain"] not in terrains:
            raise InputError(
                f"config key conditions.{name}.terrain: unknown terrain {c['terrain']!r}; "
                f"defined: {', '.join(terrains)}"
            )
        try:
            catalogue = catalogue_with_linear_actuator(c.get("linear_actuator", {}), base)
        except ValueError as exc:
            raise InputError(f"config key conditions.{name}.linear_actuator: {exc}") from None
        conditions[name] = ConditionConfig(
            name=name,
            terrain=c["terrain"],
            modules=tuple(ModuleType(m) for m in c["modules"]),
            catalogue=catalogue,
        )
    return conditions


def _experiments(
    entries: Mapping[str, Any],
    conditions: Mapping[str, ConditionConfig],
    terrains: Mapping[str, TerrainSpec],
) -> dict[str, ExperimentConfig]:
    """Each experiment: two defined, different conditions (those the paper compared, where it
    names the paper's experiment)."""
    experiments = {}
    for name, e in entries.items():
        for i, cond in enumerate(e["conditions"]):
            if cond not in conditions:
                raise InputError(
                    f"config key experiments.{name}.conditions[{i}]: unknown condition "
                    f"{cond!r}; defined: {', '.join(conditions)}"
                )
        if e["conditions"][0] == e["conditions"][1]:
            raise InputError(
                f"config key experiments.{name}.conditions: compares a condition with itself"
            )
        if "paper" in e:
            _check_paper_conditions(name, e["paper"], e["conditions"], conditions, terrains)
        experiments[name] = ExperimentConfig(
            name=name,
            title=e.get("title", f"{e['conditions'][0]} vs. {e['conditions'][1]}"),
            conditions=(e["conditions"][0], e["conditions"][1]),
            headline=e["headline"],
            paper=e.get("paper"),
        )
    return experiments


def _simulation(
    sim: Mapping[str, Any], base: ModuleCatalogue, reference: ReferenceSwitches
) -> SimulationSettings:
    from evomorph.sim.diagnostics import ValidityRule
    from evomorph.sim.evaluator import SimulationSettings

    try:
        return SimulationSettings(
            seconds=sim["seconds"],
            timestep_s=sim["timestep_s"],
            control_hz=sim["control_hz"],
            sample_hz=sim["sample_hz"],
            target_angle_rad=math.radians(sim["target_angle_deg"]),
            steering=sim["steering"],
            fitness_cap=sim["fitness_cap"],
            catalogue=base,
            reference=reference,
            validity=ValidityRule(
                enabled=sim["validity"]["enabled"],
                max_penetration_m=sim["validity"]["max_penetration_m"],
            ),
        )
    except InputError as exc:
        raise _in_section("simulation", exc) from None


def _evolution(ev: Mapping[str, Any], reference: ReferenceSwitches) -> EASettings:
    from evomorph.evolution.settings import EASettings

    try:
        return EASettings(
            population_size=ev["population_size"],
            offspring_size=ev["offspring_size"],
            generations=ev["generations"],
            initial_mutations=ev["initial_mutations"],
            random_streams=ev["random_streams"],
            reference_bugs=tuple(sorted(reference.bugs)),
            evaluation_cache=ev["evaluation_cache"],
        )
    except InputError as exc:
        raise _in_section("evolution", exc) from None


def _videos(vid: Mapping[str, Any]) -> VideosConfig:
    return VideosConfig(
        enabled=vid["enabled"],
        seconds=float(vid["seconds"]),
        format=vid["format"],
        fps=float(vid["fps"]),
        size=_pixels(vid["size"]),
        runs_per_condition=vid["runs_per_condition"],
        sheet_stills=vid["sheet_stills"],
        sheet_size=_pixels(vid["sheet_size"]),
    )


def _ablation(
    entry: Mapping[str, Any] | None, experiments: Mapping[str, ExperimentConfig]
) -> AblationConfig | None:
    """The ablation section, its experiment defined (and not named ``ablation``, whose table
    would be the ablation's)."""
    if entry is None:
        return None
    if entry["experiment"] not in experiments:
        raise InputError(
            f"config key ablation.experiment: unknown experiment {entry['experiment']!r}; "
            f"defined: {', '.join(experiments) or 'none'}"
        )
    if "ablation" in experiments:
        raise InputError(
            "config key experiments.ablation: with an ablation section, no experiment may be "
            "named ablation (results/tables/ablation.* is the ablation's table)"
        )
    return AblationConfig(experiment=entry["experiment"], arms=dict(entry["arms"]))


def run_settings(config: Mapping[str, Any], condition: str) -> dict[str, Any]:
    """Everything one run of ``condition`` depends on, from a validated study config (defaults
    filled in): its ``reference``, ``evolution`` and ``simulation`` sections and the entries
    of the condition and of its terrain. Not the seeds, threads, analysis keys or other
    conditions. `study_of_run` reads it back (``evomorph evolve --settings``)."""
    entry = config["conditions"][condition]
    return {
        "reference": config["reference"],
        "evolution": config["evolution"],
        "simulation": config["simulation"],
        "condition": entry,
        "terrain": config["terrains"][entry["terrain"]],
    }


def study_of_run(settings: Any, condition: str, seed: int) -> StudyConfig:
    """The study of the one run (``condition``, ``seed``) whose `run_settings` are
    ``settings`` (a mapping, or its JSON text), validated as a study config is; `InputError`
    naming the key."""
    if isinstance(settings, str):
        settings = parse_json(settings)
    if seed < 0:
        raise InputError(f"the run seed must be >= 0, got {seed}")
    keys = ("reference", "evolution", "simulation", "condition", "terrain")
    what = f"a run's settings are a JSON object with the keys {', '.join(keys)}"
    if not isinstance(settings, Mapping):
        raise InputError(what)
    unknown = [k for k in settings if k not in keys]
    missing = [k for k in keys if k not in settings]
    if unknown or missing:
        wrong = [
            f"{kind} key(s) {names}"
            for kind, names in (("unknown", unknown), ("missing", missing))
            if names
        ]
        raise InputError(f"{', '.join(wrong)}; {what}")
    entry = settings["condition"]
    terrain = entry.get("terrain") if isinstance(entry, Mapping) else None
    if not isinstance(terrain, str):
        raise InputError("config key condition.terrain: the name of the condition's terrain")
    return study_config_from_dict(
        {
            "seeds": [seed],
            "reference": settings["reference"],
            "evolution": settings["evolution"],
            "simulation": settings["simulation"],
            "terrains": {terrain: settings["terrain"]},
            "conditions": {condition: entry},
            "experiments": {},
        }
    )


def _check_runs(study: StudyConfig) -> None:
    """Build every run's settings once, as its job will (simulation rates against the time
    step, the memory of an episode, the EA's bounds), so that a bad value stops the study
    before its first job; `InputError` naming the config section."""
    for name in study.conditions:
        try:
            study.simulation_settings(name)
        except InputError as exc:
            raise _in_section("simulation", exc) from None
        for seed in study.seeds:
            try:
                study.evolution_settings(name, seed)
            except InputError as exc:
                raise _in_section("evolution", exc) from None


def _in_section(section: str, exc: InputError) -> InputError:
    """``exc`` as a config error: "config key SECTION.KEY: ..." where its message names the
    key, else "config key SECTION: ..."."""
    text = str(exc)
    return InputError(
        f"config key {text if text.startswith(section + '.') else f'{section}: {text}'}"
    )


def typed_config_overrides(parsed: Mapping[str, Any], config_args: Sequence[str]) -> dict[str, Any]:
    """Snakemake's ``--config KEY=VALUE`` overrides with YAML's types: Snakemake reads a value
    that is not a plain number or boolean with YAML's base loader, so every scalar inside a
    mapping or list arrives as a string (``analysis='{alpha: 0.01}'`` gives ``'0.01'``). Such
    a value (``parsed[KEY]`` a string, list or mapping) is read again from its text
    (``config_args``, "KEY=VALUE") strictly (`evomorph.files.parse_yaml`); numbers and
    booleans stay as Snakemake read them."""
    out: dict[str, Any] = {}
    for entry in config_args:
        key, sep, text = entry.partition("=")
        if not sep or key not in parsed:
            continue
        value = parsed[key]
        if isinstance(value, str | list | Mapping):
            value = parse_yaml(text, source=f"--config {key}") if text else None
        out[key] = value
    return out


def merge_config(config: dict[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``config`` with ``overrides`` merged in as Snakemake merges ``--config``: mappings key by
    key, anything else replaced."""
    for key, value in overrides.items():
        if isinstance(value, Mapping) and isinstance(config.get(key), Mapping):
            config[key] = merge_config(dict(config[key]), value)
        else:
            config[key] = value
    return config


def load_study_config(path: str | Path) -> StudyConfig:
    """Read (strictly: UTF-8, every key once), validate and type a YAML config file; errors
    name the file and the key, or the line and column of a YAML syntax error."""
    path = Path(path)
    data = parse_yaml(read_text(path), source=path)
    try:
        return study_config_from_dict(data)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
