# Videos and contact sheets of the best evolved robots (docs/rendering.md): `snakemake videos`.
# Needs a headless GL backend (EGL or OSMesa) and the render extra (imageio, imageio-ffmpeg).

# Fail at once, before any job runs, when the videos are asked for and nothing can render.
if _videos_requested():
    exit_unless_gl_available()


rule render_video:
    """A video of the rank-th best run's best robot of a condition (ranked by the fitness of
    each run's best), walking for 30 s with the camera following its core."""
    input:
        populations=condition_populations,
        terrain=condition_terrain,
    output:
        report(
            "results/videos/{condition}/rank_{rank}.mp4",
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
        config=evolve_config_file(),
        seconds=VIDEO_SECONDS,
        fps=VIDEO_FPS,
        size=VIDEO_SIZE,
    shell:
        "evomorph render {input.populations:q} --rank {wildcards.rank}"
        " --config {params.config:q} --condition {wildcards.condition}"
        " --terrain {input.terrain:q} --seconds {params.seconds} --fps {params.fps}"
        " --size {params.size} {output:q} > {log:q} 2>&1"


rule render_contact_sheet:
    """Stills of the best robots of a condition's best runs over their 30 s, one row each."""
    input:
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
        config=evolve_config_file(),
        seconds=VIDEO_SECONDS,
        stills=SHEET_STILLS,
        top=len(video_ranks()),
        size=SHEET_SIZE,
    shell:
        "evomorph render {input.populations:q} --sheet {params.stills} --top {params.top}"
        " --config {params.config:q} --condition {wildcards.condition}"
        " --terrain {input.terrain:q} --seconds {params.seconds}"
        " --size {params.size} {output:q} > {log:q} 2>&1"


rule videos:
    """Videos of the best robot of each condition's three best runs, and contact sheets."""
    input:
        video_outputs(),
