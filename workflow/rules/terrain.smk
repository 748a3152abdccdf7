rule make_terrain:
    """A terrain's height field (.npz, with its statistics) and hill-shade (.png)."""
    output:
        npz="results/terrains/{terrain}.npz",
        png="results/terrains/{terrain}.png",
    log:
        "logs/make_terrain/{terrain}.log",
    benchmark:
        "benchmarks/make_terrain/{terrain}.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        spec=terrain_spec,
    shell:
        "evomorph terrain --spec {params.spec:q} {output.npz:q} > {log:q} 2>&1"
