rule aggregate_runs:
    """The last generation of every run -> one row per run; the per-generation progression."""
    input:
        histories=all_histories,
    output:
        runs=report(
            "results/aggregate/runs.csv",
            caption="../../report/runs.rst",
            category="Tables",
            labels={"table": "runs (last generation)"},
        ),
        progression="results/aggregate/progression.csv",
    log:
        "logs/aggregate_runs/aggregate_runs.log",
    benchmark:
        "benchmarks/aggregate_runs/aggregate_runs.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        runs=run_args,
    shell:
        "evomorph aggregate {params.runs} --out-runs {output.runs:q}"
        " --out-progression {output.progression:q} > {log:q} 2>&1"


rule compute_stats:
    """One experiment's Wilcoxon table (signed-rank and rank-sum, effect sizes, Holm) as CSV,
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
    conda:
        "../envs/evomorph.yaml"
    params:
        a=lambda w: experiment(w).conditions[0],
        b=lambda w: experiment(w).conditions[1],
        title=lambda w: experiment(w).title,
        headline=lambda w: experiment(w).headline,
        alpha=STUDY.analysis.alpha,
    shell:
        "evomorph stats --runs {input.runs:q} --conditions {params.a} {params.b}"
        " --title {params.title:q} --headline {params.headline} --alpha {params.alpha}"
        " --out-csv {output.csv:q} --out-md {output.md:q} --out-tex {output.tex:q}"
        " > {log:q} 2>&1"
