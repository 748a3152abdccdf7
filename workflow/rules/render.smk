# Videos and contact sheets of the best evolved robots (docs/rendering.md): `snakemake videos`.
# Needs a headless GL backend (EGL or OSMesa) and the render extra (imageio, imageio-ffmpeg).

import sys

#: Length (s) and frame rate (Hz) of each video; how many of a condition's best runs get one.
VIDEO_SECONDS = 30.0
VIDEO_FPS = 30
VIDEO_SIZE = "640x480"
VIDEO_RUNS = 3
SHEET_STILLS = 6
SHEET_SIZE = "320x240"


def video_ranks():
    return list(range(1, min(VIDEO_RUNS, len(STUDY.seeds)) + 1))


def video_outputs():
    """Every video and contact sheet of the `videos` target."""
    out = []
    for condition in STUDY.conditions:
        out += [f"{RESULTS}/videos/{condition}/rank_{k}.mp4" for k in video_ranks()]
        out.append(f"{RESULTS}/videos/{condition}/contact_sheet.png")
    return out


def condition_populations(wildcards):
    return [run_file(wildcards.condition, s, "final_population.json") for s in seeds()]


def _videos_requested():
    """Whether `videos` or a video file is a target (the DAG settings are not set while the
    Snakefile is parsed, so the command line is read too)."""
    settings = getattr(workflow, "dag_settings", None)
    targets = set(getattr(settings, "targets", None) or ()) | set(sys.argv[1:])
    return any(
        t == "videos" or str(t).startswith(f"{RESULTS}/videos/") for t in targets
    )


# Fail at once, before any job runs, when the videos are asked for and nothing can render.
if _videos_requested():
    from evomorph.sim.gl import unavailable_reason

    _why = unavailable_reason()
    if _why:
        print(f"videos: {_why}", file=sys.stderr)
        sys.exit(1)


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
