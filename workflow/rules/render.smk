# Videos and contact sheets of the best evolved robots (docs/rendering.md): part of the default
# target where the config's `videos.enabled` is true, and always with `snakemake videos`.
# They need a headless GL backend (EGL or OSMesa; check_gl) and the render extra (imageio,
# imageio-ffmpeg).


rule check_gl:
    """The headless GL backend that renders (its name, the render rules' input); fails with
    one line saying what to install where none works."""
    output:
        GL_SENTINEL,
    log:
        "logs/check_gl/check_gl.log",
    benchmark:
        "benchmarks/check_gl/check_gl.tsv"
    conda:
        "../envs/evomorph.yaml"
    shell:
        "evomorph render --check-gl > {output:q} 2> {log:q}"
        " || {{ cat {log:q} >&2; exit 1; }}"


rule render_video:
    """A video of the rank-th best run's best robot of a condition (ranked by the fitness of
    each run's best), with the camera following its core."""
    input:
        gl=rules.check_gl.output,
        populations=condition_populations,
        terrain=condition_terrain,
    output:
        report(
            f"results/videos/{{condition}}/rank_{{rank}}.{STUDY.videos.format}",
            caption="../../report/videos.rst",
            category="Videos",
            subcategory="{condition}",
            labels={"condition": "{condition}", "rank": "{rank}"},
        ),
    log:
        "logs/render_video/{condition}/rank_{rank}.log",
    benchmark:
        "benchmarks/render_video/{condition}/rank_{rank}.tsv"
    wildcard_constraints:
        rank="[1-9][0-9]*",
    conda:
        "../envs/evomorph.yaml"
    params:
        settings=evolve_settings,
        seconds=STUDY.videos.seconds,
        fps=STUDY.videos.fps,
        size=pixels(STUDY.videos.size),
    shell:
        "evomorph render {input.populations:q} --rank {wildcards.rank}"
        " --settings {params.settings:q} --condition {wildcards.condition}"
        " --terrain {input.terrain:q} --seconds {params.seconds} --fps {params.fps}"
        " --size {params.size} {output:q} > {log:q} 2>&1"


rule render_contact_sheet:
    """Stills of the best robots of a condition's best runs over their run, one row each."""
    input:
        gl=rules.check_gl.output,
        populations=condition_populations,
        terrain=condition_terrain,
    output:
        report(
            "results/videos/{condition}/contact_sheet.png",
            caption="../../report/contact_sheet.rst",
            category="Videos",
            subcategory="{condition}",
            labels={"condition": "{condition}", "rank": "contact sheet"},
        ),
    log:
        "logs/render_contact_sheet/{condition}.log",
    benchmark:
        "benchmarks/render_contact_sheet/{condition}.tsv"
    conda:
        "../envs/evomorph.yaml"
    params:
        settings=evolve_settings,
        seconds=STUDY.videos.seconds,
        stills=STUDY.videos.sheet_stills,
        top=len(video_ranks()),
        size=pixels(STUDY.videos.sheet_size),
    shell:
        "evomorph render {input.populations:q} --sheet {params.stills} --top {params.top}"
        " --settings {params.settings:q} --condition {wildcards.condition}"
        " --terrain {input.terrain:q} --seconds {params.seconds}"
        " --size {params.size} {output:q} > {log:q} 2>&1"


rule videos:
    """Videos of the best robot of each condition's best runs, and contact sheets."""
    input:
        video_outputs(),
