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
        kind=lambda w: terrain_params(w)["kind"],
        size=lambda w: terrain_params(w)["size"],
        roughness=lambda w: terrain_params(w)["roughness"],
        seed=lambda w: terrain_params(w)["seed"],
        spacing=lambda w: terrain_params(w)["spacing"],
    shell:
        "evomorph terrain --kind {params.kind} --size {params.size}"
        " --roughness {params.roughness} --seed {params.seed} --spacing {params.spacing}"
        " {output.npz:q} > {log:q} 2>&1"
