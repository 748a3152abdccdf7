rule plot_fitness:
    """Fitness over generations per condition of an experiment: median over runs of the runs'
    mean fitness, quartile envelopes."""
    input:
        progression=rules.aggregate_runs.output.progression,
    output:
        png=report(
            "results/figures/fitness_{experiment}.png",
            caption="../../report/fitness.rst",
            category="Progression",
            labels={"figure": "mean fitness: {experiment}"},
        ),
        pdf="results/figures/fitness_{experiment}.pdf",
    log:
        "logs/plot_fitness/{experiment}.log",
    benchmark:
        "benchmarks/plot_fitness/{experiment}.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        conditions=experiment_conditions,
        title=experiment_title,
        palette=palette_arg(),
    shell:
        "evomorph figures progression --measure fitness --progression {input.progression:q}"
        " --conditions {params.conditions} --palette {params.palette}"
        " --title {params.title:q} --out {output.png:q} {output.pdf:q} > {log:q} 2>&1"


rule plot_la_count:
    """Number of linear actuators over generations per condition of an experiment: median
    over runs of the runs' mean, quartile envelopes."""
    input:
        progression=rules.aggregate_runs.output.progression,
    output:
        png=report(
            "results/figures/la_count_{experiment}.png",
            caption="../../report/la_count.rst",
            category="Progression",
            labels={"figure": "linear actuators: {experiment}"},
        ),
        pdf="results/figures/la_count_{experiment}.pdf",
    log:
        "logs/plot_la_count/{experiment}.log",
    benchmark:
        "benchmarks/plot_la_count/{experiment}.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        conditions=experiment_conditions,
        title=experiment_title,
        palette=palette_arg(),
    shell:
        "evomorph figures progression --measure linear_actuators"
        " --progression {input.progression:q} --conditions {params.conditions}"
        " --palette {params.palette} --title {params.title:q}"
        " --out {output.png:q} {output.pdf:q} > {log:q} 2>&1"


rule plot_descriptor_progression:
    """Every descriptor and the fitness over generations per condition of an experiment, a
    panel each: median over runs of the runs' means, quartile envelopes."""
    input:
        progression=rules.aggregate_runs.output.progression,
    output:
        png=report(
            "results/figures/{experiment}_progression.png",
            caption="../../report/progression.rst",
            category="Progression",
            labels={"figure": "descriptors over generations: {experiment}"},
        ),
        pdf="results/figures/{experiment}_progression.pdf",
    log:
        "logs/plot_descriptor_progression/{experiment}.log",
    benchmark:
        "benchmarks/plot_descriptor_progression/{experiment}.tsv"
    wildcard_constraints:
        experiment=experiment_pattern(),
    conda:
        "../envs/evomorph.yaml"
    params:
        conditions=experiment_conditions,
        title=experiment_title,
        palette=palette_arg(),
    shell:
        "evomorph figures descriptor-progression --progression {input.progression:q}"
        " --conditions {params.conditions} --palette {params.palette}"
        " --title {params.title:q} --out {output.png:q} {output.pdf:q} > {log:q} 2>&1"


rule plot_descriptors:
    """Box plots of the 8 descriptors (last-generation population means) of an experiment."""
    input:
        runs=rules.aggregate_runs.output.runs,
    output:
        png=report(
            "results/figures/descriptors_{experiment}.png",
            caption="../../report/descriptors.rst",
            category="Morphology",
            labels={"figure": "descriptor box plots: {experiment}"},
        ),
        pdf="results/figures/descriptors_{experiment}.pdf",
    log:
        "logs/plot_descriptors/{experiment}.log",
    benchmark:
        "benchmarks/plot_descriptors/{experiment}.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        conditions=experiment_conditions,
        title=experiment_title,
        palette=palette_arg(),
    shell:
        "evomorph figures descriptors --runs {input.runs:q} --conditions {params.conditions}"
        " --palette {params.palette} --title {params.title:q}"
        " --out {output.png:q} {output.pdf:q} > {log:q} 2>&1"


rule draw_best_bodies:
    """The best morphologies of a condition: the fittest of each run's last generation, the
    fittest few of those in one figure."""
    input:
        populations=condition_populations,
    output:
        png=report(
            "results/figures/best_{condition}.png",
            caption="../../report/best.rst",
            category="Morphology",
            labels={"figure": "best morphologies: {condition}"},
        ),
        pdf="results/figures/best_{condition}.pdf",
    log:
        "logs/draw_best_bodies/{condition}.log",
    benchmark:
        "benchmarks/draw_best_bodies/{condition}.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        best=best_args,
        number=STUDY.analysis.best_per_condition,
        la=condition_la_args,
    shell:
        "evomorph figures best {params.best} --count {params.number} {params.la}"
        " --out {output.png:q} {output.pdf:q} > {log:q} 2>&1"


rule plot_environments:
    """The study's terrains, hill-shaded, side by side."""
    input:
        terrains=[terrain_npz(t) for t in STUDY.terrains],
    output:
        png=report(
            "results/figures/environments.png",
            caption="../../report/environments.rst",
            category="Setup",
            labels={"figure": "environments"},
        ),
        pdf="results/figures/environments.pdf",
    log:
        "logs/plot_environments/environments.log",
    benchmark:
        "benchmarks/plot_environments/environments.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        terrains=" ".join(f"--terrain {t} {terrain_npz(t)}" for t in STUDY.terrains),
    shell:
        "evomorph figures environments {params.terrains}"
        " --out {output.png:q} {output.pdf:q} > {log:q} 2>&1"


rule draw_modules:
    """The module set: core, brick, hinge at 0° and 90°, linear actuator."""
    output:
        png=report(
            "results/figures/modules.png",
            caption="../../report/modules.rst",
            category="Setup",
            labels={"figure": "module set"},
        ),
        pdf="results/figures/modules.pdf",
    log:
        "logs/draw_modules/modules.log",
    benchmark:
        "benchmarks/draw_modules/modules.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        la=la_args(modules_condition()),
    shell:
        "evomorph figures modules {params.la} --out {output.png:q} {output.pdf:q}"
        " > {log:q} 2>&1"


rule tabulate_ea_parameters:
    """The EA parameters (the paper's Table 1) from the config: figure, Markdown, LaTeX."""
    output:
        png=report(
            "results/figures/ea_parameters.png",
            caption="../../report/ea_parameters.rst",
            category="Setup",
            labels={"figure": "EA parameters"},
        ),
        pdf="results/figures/ea_parameters.pdf",
        md="results/tables/ea_parameters.md",
        tex="results/tables/ea_parameters.tex",
    log:
        "logs/tabulate_ea_parameters/ea_parameters.log",
    benchmark:
        "benchmarks/tabulate_ea_parameters/ea_parameters.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        mu=STUDY.evolution.population_size,
        lam=STUDY.evolution.offspring_size,
        generations=STUDY.evolution.generations,
        seconds=STUDY.simulation.seconds,
        runs=len(STUDY.seeds),
        angle=config["simulation"]["target_angle_deg"],
        crossover="--crossover" if STUDY.evolution.crossover else "--no-crossover",
    shell:
        "evomorph figures parameters --population-size {params.mu}"
        " --offspring-size {params.lam} --generations {params.generations}"
        " --seconds {params.seconds} --runs {params.runs} --target-angle-deg {params.angle}"
        " {params.crossover} --out-md {output.md:q} --out-tex {output.tex:q}"
        " --out {output.png:q} {output.pdf:q} > {log:q} 2>&1"
