rule evolve_population:
    """One evolutionary run (condition, seed): per-generation records, final population and
    best individual, from exactly the settings it depends on (params.settings). The state
    file (params.state) is not an output: Snakemake deletes a failed job's outputs, and a
    killed run resumes from its state."""
    input:
        terrain=condition_terrain,
    output:
        history=str(run_files("{condition}", "{seed}").history),
        evaluations=str(run_files("{condition}", "{seed}").evaluations),
        population=str(run_files("{condition}", "{seed}").final_population),
        best=str(run_files("{condition}", "{seed}").best),
    log:
        "logs/evolve_population/{condition}/seed_{seed}.log",
    benchmark:
        "benchmarks/evolve_population/{condition}/seed_{seed}.tsv"
    conda:
        "../envs/evomorph.yaml"
    threads: STUDY.threads
    resources:
        runtime=60,
        mem_mb=2000,
    params:
        settings=evolve_settings,
        out=run_dir,
        state=run_state,
    shell:
        "(if [ -e {params.state:q} ]; then echo resuming from {params.state:q}; fi;"
        " evomorph evolve --settings {params.settings:q} --condition {wildcards.condition}"
        " --seed {wildcards.seed} --out {params.out:q} --threads {threads}"
        " --terrain {input.terrain:q}) > {log:q} 2>&1"
