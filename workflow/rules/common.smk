# Helpers shared by the rules: config validation, paths, and per-rule parameters.

import json
import re
import shlex
from pathlib import Path

from snakemake.exceptions import WorkflowError

from evomorph.body.modules import LA_OVERRIDES
from evomorph.config import (
    merge_config,
    run_settings,
    study_config_from_dict,
    typed_config_overrides,
)
from evomorph.errors import InputError
from evomorph.files import read_yaml
from evomorph.run_files import RunFiles

SCHEMA = "workflow/schemas/config.schema.yaml"
#: The study file read when no --configfile is given.
DEFAULT_CONFIG = "config/config.yaml"
RESULTS = "results"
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


def seeds():
    return list(STUDY.seeds)


def run_files(condition, seed):
    """The files of the run (condition, seed); wildcards such as "{condition}" work too."""
    return RunFiles(root=Path(RESULTS, "runs", condition, f"seed_{seed}"))


def run_dir(wildcards):
    """The directory of the evolve job's run."""
    return str(run_files(wildcards.condition, wildcards.seed).root)


def run_state(wildcards):
    """The state file of the evolve job's run (resume after a kill; not an output)."""
    return str(run_files(wildcards.condition, wildcards.seed).state)


def terrain_npz(name):
    return f"{RESULTS}/terrains/{name}.npz"


def figure_paths(stem):
    return [f"{RESULTS}/figures/{stem}.{ext}" for ext in FIGURE_FORMATS]


def terrain_spec(wildcards):
    """One config terrain's spec as the JSON that `evomorph terrain --spec` reads."""
    return json.dumps(STUDY.terrains[wildcards.terrain].to_dict(), sort_keys=True)


def evolve_settings(wildcards):
    """Everything a run of the condition depends on (evomorph.config.run_settings), as one
    JSON string: what `evomorph evolve --settings` reads, so --config overrides reach the
    job, and a params rerun trigger that changes only when this run's settings change (not
    for analysis keys, seeds or other conditions)."""
    condition = STUDY.condition(wildcards.condition).name
    return json.dumps(run_settings(config, condition), sort_keys=True)


def condition_terrain(wildcards):
    return terrain_npz(STUDY.condition(wildcards.condition).terrain)


def run_args(wildcards):
    """``--run CONDITION SEED INDEX HISTORY`` for every run of the study."""
    parts = []
    for condition in STUDY.conditions:
        for index, seed in enumerate(STUDY.seeds):
            history = run_files(condition, seed).history
            parts.append(f"--run {condition} {seed} {index} {history}")
    return " ".join(parts)


def all_histories(wildcards):
    return [str(run_files(c, s).history) for c in STUDY.conditions for s in STUDY.seeds]


def all_populations(wildcards):
    return [
        str(run_files(c, s).final_population)
        for c in STUDY.conditions
        for s in STUDY.seeds
    ]


def all_evaluations(wildcards):
    return [
        str(run_files(c, s).evaluations) for c in STUDY.conditions for s in STUDY.seeds
    ]


def evaluation_args(wildcards):
    """``--evaluations CONDITION SEED EVALUATIONS`` for every run of the study."""
    return " ".join(
        f"--evaluations {c} {s} {run_files(c, s).evaluations}"
        for c in STUDY.conditions
        for s in STUDY.seeds
    )


def all_bests(wildcards):
    return [str(run_files(c, s).best) for c in STUDY.conditions for s in STUDY.seeds]


def qualitative_args(wildcards):
    """``--run CONDITION SEED FINAL_POPULATION BEST`` for every run of the study."""
    return " ".join(
        f"--run {c} {s} {run_files(c, s).final_population} {run_files(c, s).best}"
        for c in STUDY.conditions
        for s in STUDY.seeds
    )


def population_args(wildcards):
    """``--population CONDITION SEED FINAL_POPULATION`` for every run of the study."""
    return " ".join(
        f"--population {c} {s} {run_files(c, s).final_population}"
        for c in STUDY.conditions
        for s in STUDY.seeds
    )


def experiment_args():
    """``--experiment NAME A B`` for every experiment of the study."""
    return " ".join(
        f"--experiment {name} {' '.join(e.conditions)}"
        for name, e in STUDY.experiments.items()
    )


def experiment(wildcards):
    return STUDY.experiments[wildcards.experiment]


def experiment_a(wildcards):
    """The experiment's first condition (A)."""
    return experiment(wildcards).conditions[0]


def experiment_b(wildcards):
    """The experiment's second condition (B)."""
    return experiment(wildcards).conditions[1]


def experiment_conditions(wildcards):
    """The experiment's two conditions, space-separated (``--conditions A B``)."""
    return " ".join(experiment(wildcards).conditions)


def experiment_title(wildcards):
    return experiment(wildcards).title


def experiment_headline(wildcards):
    return experiment(wildcards).headline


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
    """``--la-*`` overrides of a condition's linear actuator ('' for the reference module;
    evomorph.body.modules.LA_OVERRIDES maps the config keys to the flags)."""
    la = config["conditions"][condition_name].get("linear_actuator", {})
    flags = {o.key: o.flag for o in LA_OVERRIDES}
    return " ".join(f"{flags[k]} {v}" for k, v in sorted(la.items()))


def condition_la_args(wildcards):
    """`la_args` of the rule's condition."""
    return la_args(wildcards.condition)


def best_args(wildcards):
    return " ".join(
        f"--best {s} {run_files(wildcards.condition, s).final_population}"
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
    out = [
        f"{RESULTS}/aggregate/{name}.csv"
        for name in ("runs", "progression", "software", "flagged")
    ]
    out += [
        f"{RESULTS}/tables/{name}.{ext}"
        for name in ("qualitative", "validity")
        for ext in ("csv", "md")
    ]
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
    return out + ablation_outputs()


# --- the model study's ablation (analysis.smk) ---------------------------------------------


def ablation_outputs():
    """The ablation's table and forest plot where the config has an `ablation` section."""
    if STUDY.ablation is None:
        return []
    tables = [f"{RESULTS}/tables/ablation.{ext}" for ext in ("csv", "md")]
    return tables + figure_paths("ablation")


def ablation_experiment():
    return STUDY.experiments[STUDY.ablation.experiment]


def ablation_a(wildcards):
    """The ablation experiment's first condition (A)."""
    return ablation_experiment().conditions[0]


def ablation_b(wildcards):
    """The ablation experiment's second condition (B)."""
    return ablation_experiment().conditions[1]


def ablation_title(wildcards):
    return ablation_experiment().title


def ablation_runs(wildcards):
    """Each arm's runs table, named by its arm; a missing file stops the workflow with the
    arm, its config key and the path."""
    for arm, path in STUDY.ablation.arms.items():
        if not Path(path).is_file():
            raise WorkflowError(
                f"config key ablation.arms.{arm}: {path}: no such file (arm {arm}'s runs "
                f"table, docs/results/arms/ARM/runs.csv from that arm's study)"
            )
    return dict(STUDY.ablation.arms)


def ablation_arm_args(wildcards):
    """``--arm NAME RUNS.csv`` for every arm, in the config's order."""
    return " ".join(
        f"--arm {arm} {shlex.quote(path)}" for arm, path in STUDY.ablation.arms.items()
    )


def ablation_paper_arg(wildcards):
    """``--paper KEY`` where the ablation's experiment is the paper's, else ''."""
    key = ablation_experiment().paper
    return f"--paper {key}" if key else ""


def default_outputs():
    """The default target: every table and figure, and the videos where `videos.enabled`."""
    return all_outputs() + (video_outputs() if STUDY.videos.enabled else [])


# --- videos (render.smk) ---------------------------------------------------------------

#: The sentinel of check_gl: the GL backend that works (the render rules' input).
GL_SENTINEL = f"{RESULTS}/videos/gl_backend.txt"


def pixels(size):
    """``WIDTHxHEIGHT`` of a (width, height) in pixels."""
    return "x".join(str(n) for n in size)


def video_ranks():
    return list(range(1, min(STUDY.videos.runs_per_condition, len(STUDY.seeds)) + 1))


def video_outputs():
    """Every video and contact sheet of the `videos` target."""
    out = []
    for condition in STUDY.conditions:
        out += [
            f"{RESULTS}/videos/{condition}/rank_{k}.{STUDY.videos.format}"
            for k in video_ranks()
        ]
        out.append(f"{RESULTS}/videos/{condition}/contact_sheet.png")
    return out


def condition_populations(wildcards):
    return [str(run_files(wildcards.condition, s).final_population) for s in seeds()]
