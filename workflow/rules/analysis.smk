rule aggregate_runs:
    """The last generation of every run -> one row per run; the per-generation progression;
    the software of every run (a warning, shown and logged, when the runs of an experiment
    differ in it); per condition the records that the validity rule flags."""
    input:
        histories=all_histories,
        populations=all_populations,
        evaluations=all_evaluations,
    output:
        runs=report(
            "results/aggregate/runs.csv",
            caption="../../report/runs.rst",
            category="Tables",
            labels={"table": "runs (last generation)"},
        ),
        progression="results/aggregate/progression.csv",
        software=report(
            "results/aggregate/software.csv",
            caption="../../report/software.rst",
            category="Software",
            labels={"table": "software of every run"},
        ),
        flagged="results/aggregate/flagged.csv",
    log:
        "logs/aggregate_runs/aggregate_runs.log",
    benchmark:
        "benchmarks/aggregate_runs/aggregate_runs.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        runs=run_args,
        populations=population_args,
        evaluations=evaluation_args,
        experiments=experiment_args(),
    shell:
        "evomorph aggregate {params.runs} {params.populations} {params.evaluations}"
        " {params.experiments}"
        " --out-runs {output.runs:q} --out-progression {output.progression:q}"
        " --out-software {output.software:q} --out-flagged {output.flagged:q} > {log:q} 2>&1"
        " && {{ grep -F ': warning: ' {log:q} >&2 || true; }}"


rule compute_stats:
    """One experiment's Wilcoxon table (rank-sum and signed-rank, effect sizes, Holm) as CSV,
    Markdown and LaTeX."""
    input:
        runs=rules.aggregate_runs.output.runs,
    output:
        csv=report(
            "results/tables/{experiment}.csv",
            caption="../../report/stats.rst",
            category="Tables",
            labels={"table": "Wilcoxon tests: {experiment}"},
        ),
        md="results/tables/{experiment}.md",
        tex="results/tables/{experiment}.tex",
    log:
        "logs/compute_stats/{experiment}.log",
    benchmark:
        "benchmarks/compute_stats/{experiment}.tsv"
    wildcard_constraints:
        experiment=experiment_pattern(),
    conda:
        "../envs/evomorph.yaml"
    params:
        a=experiment_a,
        b=experiment_b,
        title=experiment_title,
        headline=experiment_headline,
        alpha=STUDY.analysis.alpha,
        streams=STUDY.evolution.random_streams,
    shell:
        "evomorph stats --runs {input.runs:q} --conditions {params.a} {params.b}"
        " --title {params.title:q} --headline {params.headline} --alpha {params.alpha}"
        " --random-streams {params.streams}"
        " --out-csv {output.csv:q} --out-md {output.md:q} --out-tex {output.tex:q}"
        " > {log:q} 2>&1"


rule compare_with_paper:
    """One experiment's statistics beside the paper's reported p-values: verdicts, agreement,
    effect sizes, the effect the paper's p implies and the authors' six tests; empty, and saying
    so, for an experiment the paper did not run."""
    input:
        stats=rules.compute_stats.output.csv,
        runs=rules.aggregate_runs.output.runs,
    output:
        csv=report(
            "results/tables/{experiment}_vs_paper.csv",
            caption="../../report/paper_comparison.rst",
            category="Tables",
            labels={"table": "vs. the paper: {experiment}"},
        ),
        md="results/tables/{experiment}_vs_paper.md",
    log:
        "logs/compare_with_paper/{experiment}.log",
    benchmark:
        "benchmarks/compare_with_paper/{experiment}.tsv"
    wildcard_constraints:
        experiment=experiment_pattern(),
    conda:
        "../envs/evomorph.yaml"
    params:
        paper=paper_arg,
        a=experiment_a,
        b=experiment_b,
        title=experiment_title,
        alpha=STUDY.analysis.alpha,
    shell:
        "evomorph compare-paper --stats {input.stats:q} --runs {input.runs:q} {params.paper}"
        " --conditions {params.a} {params.b} --title {params.title:q} --alpha {params.alpha}"
        " --out-csv {output.csv:q} --out-md {output.md:q} > {log:q} 2>&1"


rule compare_arms:
    """The model study's ablation: one experiment's rank-sum p and Cliff's delta (95 % CI) in
    each arm (its committed runs table) beside the paper's p and the |delta| it implies, as a
    table and a forest plot."""
    input:
        unpack(ablation_runs),
    output:
        csv=report(
            "results/tables/ablation.csv",
            caption="../../report/ablation.rst",
            category="Tables",
            labels={"table": "ablation: the experiment in each arm"},
        ),
        md="results/tables/ablation.md",
        png="results/figures/ablation.png",
        pdf="results/figures/ablation.pdf",
    log:
        "logs/compare_arms/compare_arms.log",
    benchmark:
        "benchmarks/compare_arms/compare_arms.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        arms=ablation_arm_args,
        a=ablation_a,
        b=ablation_b,
        paper=ablation_paper_arg,
        title=ablation_title,
        alpha=STUDY.analysis.alpha,
    shell:
        "evomorph ablation {params.arms} --conditions {params.a} {params.b} {params.paper}"
        " --title {params.title:q} --alpha {params.alpha}"
        " --out-csv {output.csv:q} --out-md {output.md:q}"
        " --out-figure {output.png:q} {output.pdf:q} > {log:q} 2>&1"


rule ablation:
    """The ablation's table and forest plot alone (reads the arms' committed runs tables; no
    evolution)."""
    input:
        ablation_outputs(),


rule tabulate_qualitative:
    """The bodies per condition, final populations and best robots: the share of chain-like
    bodies, diversity and complexity with bootstrap CIs over runs, and each experiment's
    differences (docs/method.md §13.4)."""
    input:
        populations=all_populations,
        bests=all_bests,
    output:
        csv=report(
            "results/tables/qualitative.csv",
            caption="../../report/qualitative.rst",
            category="Tables",
            labels={"table": "bodies: chains, diversity, complexity"},
        ),
        md="results/tables/qualitative.md",
    log:
        "logs/tabulate_qualitative/tabulate_qualitative.log",
    benchmark:
        "benchmarks/tabulate_qualitative/tabulate_qualitative.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        runs=qualitative_args,
        experiments=experiment_args(),
    shell:
        "evomorph qualitative {params.runs} {params.experiments}"
        " --out-csv {output.csv:q} --out-md {output.md:q} > {log:q} 2>&1"


rule tabulate_validity:
    """Per condition the share of evaluations, final individuals and best robots that the
    validity rule flags, with the commonest reasons (docs/method.md §13.5)."""
    input:
        flagged=rules.aggregate_runs.output.flagged,
    output:
        csv=report(
            "results/tables/validity.csv",
            caption="../../report/validity.rst",
            category="Tables",
            labels={"table": "flagged by the validity rule"},
        ),
        md="results/tables/validity.md",
    log:
        "logs/tabulate_validity/tabulate_validity.log",
    benchmark:
        "benchmarks/tabulate_validity/tabulate_validity.tsv"
    conda:
        "../envs/evomorph.yaml"
    shell:
        "evomorph validity --flagged {input.flagged:q}"
        " --out-csv {output.csv:q} --out-md {output.md:q} > {log:q} 2>&1"
