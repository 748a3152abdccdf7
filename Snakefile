# evomorph: the study of Oud & van der Pool (2022) end to end.
#
# snakemake -c2                                  the default, scaled-down study (config/config.yaml)
# snakemake --configfile config/paper.yaml ...   the paper's full study (+ Experiment 3)
# snakemake --report results/report.html         the HTML report, after a run


from snakemake.utils import min_version, validate

min_version("9.0")


include: "workflow/rules/common.smk"


# The default config is read only when no --configfile is given, so that another study file
# replaces it instead of being merged into it (Snakemake merges mappings key by key).
if not workflow.config_settings.configfiles:
    check_study_file(DEFAULT_CONFIG)

    configfile: DEFAULT_CONFIG


STUDY = load_study(config)


report: "report/workflow.rst"


include: "workflow/rules/terrain.smk"
include: "workflow/rules/evolve.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/render.smk"


rule all:
    default_target: True
    input:
        default_outputs(),
