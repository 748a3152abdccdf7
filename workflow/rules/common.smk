# Helpers shared by the rules: config validation, paths, and per-rule parameters.

import json
import os
import re
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError

from evomorph.config import merge_config, study_config_from_dict, typed_config_overrides
from evomorph.errors import InputError
from evomorph.files import read_yaml

SCHEMA = "workflow/schemas/config.schema.yaml"
#: The study file read when no --configfile is given.
DEFAULT_CONFIG = "config/config.yaml"
RESULTS = "results"
RUN_DIR = "results/runs/{condition}/seed_{seed}"
RUN_FILES = (
    "history.parquet",
    "evaluations.parquet",
    "final_population.json",
    "best.json",
)
#: The state file of a run (resume after a kill): not an output, so a failed job keeps it.
STATE_FILE = "state/state.json"
FIGURE_FORMATS = ("png", "pdf")


wildcard_constraints:
    experiment="[A-Za-z0-9_]+",
    condition="[A-Za-z0-9_]+",
    terrain="[A-Za-z0-9_]+",
    seed="[0-9]+",


def check_study_file(path):
    """Read a study file with evomorph's strict reader, which Snakemake's own does not do: a
    key given twice (Snakemake keeps the last) or a YAML syntax error stops the workflow with
    the file, the line and the column."""
    try:
        read_yaml(path)
    except InputError as exc:
        raise WorkflowError(f"invalid config: {exc}") from None


def load_study(cfg):
    """Check the study files strictly, give the --config overrides YAML's types, validate the
    config (filling the schema's defaults into it) and build the typed study, which runs every
    check a job would make; a wrong key, type or value stops the workflow before any job
    with a message naming the key."""
    for path in workflow.config_settings.configfiles:
        check_study_file(path)
    settings = workflow.config_settings
    try:
        overrides = typed_config_overrides(settings.config, settings.config_args or ())
    except InputError as exc:
        raise WorkflowError(f"invalid config: {exc}") from None
    merge_config(cfg, overrides)
    try:
        validate(cfg, SCHEMA, set_default=True)
        return study_config_from_dict(cfg)
    except (WorkflowError, InputError) as exc:
        # evomorph's own check names the first bad key in one line.
        try:
            study_config_from_dict(cfg)
        except InputError as named:
            raise WorkflowError(f"invalid config: {named}") from None
        raise exc


def evolve_config_file():
    """The YAML file that the evolve jobs read (the study file given, else the default).
    A job reads the sections that decide a run's result from that file, so they cannot come
    from --config or a second --configfile (``seeds`` can: a job gets its seed from the
    command line)."""
    given = workflow.config_settings.configfiles
    overrides = set(workflow.config_settings.config or {})
    relevant = overrides & {
        "evolution",
        "simulation",
        "terrains",
        "conditions",
    }
    if len(given) > 1 or relevant:
        raise WorkflowError(
            "evolve jobs read one study file: give exactly one --configfile and put "
            f"{', '.join(sorted(relevant)) or 'every key'} into it (not --config)"
        )
    # Relative to the working directory, so that moving the project changes no params.
    return os.path.relpath(given[0]) if given else DEFAULT_CONFIG


def seeds():
    return list(STUDY.seeds)


def seed_index(seed):
    return STUDY.seeds.index(int(seed))


def run_file(condition, seed, name):
    return f"{RESULTS}/runs/{condition}/seed_{seed}/{name}"


def terrain_npz(name):
    return f"{RESULTS}/terrains/{name}.npz"


def figure_paths(stem):
    return [f"{RESULTS}/figures/{stem}.{ext}" for ext in FIGURE_FORMATS]


def terrain_args(wildcards):
    """The options of `evomorph terrain` that build one config terrain."""
    t = STUDY.terrains[wildcards.terrain]
    if t.kind != "rough":
        return f"--kind {t.kind}"
    return (
        f"--kind rough --size {t.size_m} --roughness {t.roughness} --seed {t.seed}"
        f" --spacing {t.spacing_m} --disc-radius {t.disc_radius_m}"
    )


def evolve_settings(wildcards):
    """Everything a run's result depends on, as one JSON string: a params rerun trigger that
    changes only when this run's settings change (not for analysis keys or other conditions).
    """
    condition = STUDY.condition(wildcards.condition)
    terrain = STUDY.terrains[condition.terrain]
    return json.dumps(
        {
            "evolution": config["evolution"],
            "simulation": config["simulation"],
            "condition": config["conditions"][condition.name],
            "terrain": config["terrains"][terrain.name],
        },
        sort_keys=True,
    )


def condition_terrain(wildcards):
    return terrain_npz(STUDY.condition(wildcards.condition).terrain)


def run_args(wildcards):
    """``--run CONDITION SEED INDEX HISTORY`` for every run of the study."""
    parts = []
    for condition in STUDY.conditions:
        for index, seed in enumerate(STUDY.seeds):
            history = run_file(condition, seed, "history.parquet")
            parts.append(f"--run {condition} {seed} {index} {history}")
    return " ".join(parts)


def all_histories(wildcards):
    return [
        run_file(c, s, "history.parquet") for c in STUDY.conditions for s in STUDY.seeds
    ]


def experiment(wildcards):
    return STUDY.experiments[wildcards.experiment]


def experiment_pattern():
    """A wildcard constraint matching the configured experiments only (so that
    `{experiment}.csv` cannot match `exp1_vs_paper.csv`)."""
    return "|".join(re.escape(name) for name in STUDY.experiments) or "(?!)"


def paper_arg(wildcards):
    """``--paper KEY`` for an experiment the paper ran, else ''."""
    key = experiment(wildcards).paper
    return f"--paper {key}" if key else ""


def la_experiments():
    """Experiments with a condition that may place linear actuators."""
    return [
        name
        for name, e in STUDY.experiments.items()
        if any(STUDY.conditions[c].allows_linear_actuator for c in e.conditions)
    ]


def palette_arg():
    return " ".join(STUDY.conditions)


def la_args(condition_name):
    """``--la-*`` overrides of a condition's linear actuator ('' for the reference module)."""
    la = config["conditions"][condition_name].get("linear_actuator", {})
    flags = {
        "length_m": "--la-length",
        "stroke_m": "--la-stroke",
        "mass_kg": "--la-mass",
    }
    flags["force_n"] = "--la-force"
    return " ".join(f"{flags[k]} {v}" for k, v in sorted(la.items()))


def best_args(wildcards):
    return " ".join(
        f"--best {s} {run_file(wildcards.condition, s, 'final_population.json')}"
        for s in STUDY.seeds
    )


def modules_condition():
    """The first condition that allows a linear actuator (its LA is drawn), else the first."""
    for name, c in STUDY.conditions.items():
        if c.allows_linear_actuator:
            return name
    return next(iter(STUDY.conditions))


def all_outputs():
    """Every table and figure of the study."""
    out = [f"{RESULTS}/aggregate/runs.csv", f"{RESULTS}/aggregate/progression.csv"]
    for name in STUDY.experiments:
        out += [f"{RESULTS}/tables/{name}.{ext}" for ext in ("csv", "md", "tex")]
        out += [f"{RESULTS}/tables/{name}_vs_paper.{ext}" for ext in ("csv", "md")]
        out += figure_paths(f"fitness_{name}") + figure_paths(f"descriptors_{name}")
        out += figure_paths(f"{name}_progression")
    for name in la_experiments():
        out += figure_paths(f"la_count_{name}")
    for name in STUDY.conditions:
        out += figure_paths(f"best_{name}")
    out += figure_paths("environments") + figure_paths("modules")
    out += figure_paths("ea_parameters")
    out += [f"{RESULTS}/tables/ea_parameters.md", f"{RESULTS}/tables/ea_parameters.tex"]
    return out


# --- videos (render.smk) ---------------------------------------------------------------

#: Length (s) and frame rate (Hz) of each video; how many of a condition's best runs get one.
VIDEO_SECONDS = 30.0
VIDEO_FPS = 30
VIDEO_SIZE = "640x480"
VIDEO_RUNS = 3
SHEET_STILLS = 6
SHEET_SIZE = "320x240"


def video_ranks():
    return list(range(1, min(VIDEO_RUNS, len(STUDY.seeds)) + 1))


def video_outputs():
    """Every video and contact sheet of the `videos` target."""
    out = []
    for condition in STUDY.conditions:
        out += [f"{RESULTS}/videos/{condition}/rank_{k}.mp4" for k in video_ranks()]
        out.append(f"{RESULTS}/videos/{condition}/contact_sheet.png")
    return out


def built_videos():
    """The videos and contact sheets that `snakemake videos` has made: `all` keeps them up to
    date and the report includes them, but `all` never renders them the first time."""
    return [path for path in video_outputs() if os.path.exists(path)]


def condition_populations(wildcards):
    return [run_file(wildcards.condition, s, "final_population.json") for s in seeds()]


def _videos_requested():
    """Whether `videos` or a video file is a target (the DAG settings are not set while the
    Snakefile is parsed, so the command line is read too)."""
    settings = getattr(workflow, "dag_settings", None)
    targets = set(getattr(settings, "targets", None) or ()) | set(sys.argv[1:])
    return any(
        t == "videos" or str(t).startswith(f"{RESULTS}/videos/") for t in targets
    )


def exit_unless_gl_available():
    """Stop the workflow with one line when no headless GL backend can render."""
    from evomorph.sim.gl import unavailable_reason

    why = unavailable_reason()
    if why:
        print(f"videos: {why}", file=sys.stderr)
        sys.exit(1)
