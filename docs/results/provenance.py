"""Commit one finished study (an arm of the model study, config/README.md § Arms) to the docs:
copy its aggregate tables and write its provenance, from the run's own files.

    python docs/results/provenance.py --study CLONE --config config/arms/ARM.yaml \
        --command "snakemake -c2 --configfile config/arms/ARM.yaml" --time-log LOG \
        --start ISO --finish ISO --out docs/results/arms/ARM [--tables] [--then TEXT]

CLONE is the checkout the study ran in. From it: ``results/aggregate/`` (runs.csv,
progression.csv, software.csv, and flagged.csv where the workflow wrote it), the evolve jobs'
Snakemake benchmark files (``benchmarks/evolve_population/``, collected into
evolve_benchmarks.csv) and their logs, whose last line says how many of the run's evaluations
the evaluation cache knew (cache.csv). LOG is the output of ``/usr/bin/time -v`` around the
command (wall and CPU time). ``--tables`` also copies ``results/tables/`` (Markdown and
CSV) and the PNG figures. provenance.md names the command, the commits and whether their
trees were clean, the versions (software.csv), the reference switches and validity rule of
the config, the machine (this host's CPU model and core count: run it where the study ran),
and the times.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
from pathlib import Path

import pandas as pd
from evidence import collect_benchmarks

from evomorph.config import load_study_config

CACHE_LINE = re.compile(r"evaluation cache \((on|off)\): (\d+) of the run's (\d+) evaluations")
TIME_FIELDS = {
    "wall": "Elapsed (wall clock) time (h:mm:ss or m:ss)",
    "user": "User time (seconds)",
    "system": "System time (seconds)",
}


def cache_table(logs: Path) -> pd.DataFrame:
    """Per evolve job: the evaluations the cache knew and the run's evaluations."""
    rows = []
    for path in sorted(logs.glob("*/seed_*.log")):
        found = CACHE_LINE.findall(path.read_text())
        if found:
            _, known, total = found[-1]
            seed = int(path.stem.removeprefix("seed_"))
            rows.append(
                {
                    "condition": path.parent.name,
                    "seed": seed,
                    "known": int(known),
                    "total": int(total),
                }
            )
    return pd.DataFrame(rows, columns=["condition", "seed", "known", "total"])


def time_log(path: Path) -> dict[str, str]:
    """The wall, user and system times of a ``/usr/bin/time -v`` output."""
    found: dict[str, str] = {}
    for line in path.read_text().splitlines():
        for key, label in TIME_FIELDS.items():
            if line.strip().startswith(label):
                found[key] = (
                    line.split(": ", 1)[1].strip() if key != "wall" else line.rsplit(" ", 1)[1]
                )
    return found


def _cpu_model() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown"


def _row(what: str, value: str) -> str:
    return f"| {what} | {value} |"


def provenance_md(args: argparse.Namespace, software: pd.DataFrame, cache: pd.DataFrame) -> str:
    study = load_study_config(args.config)
    settings = study.simulation_settings(sorted(study.conditions)[0])
    reference, validity = settings.reference, settings.validity
    times = time_log(args.time_log)
    commits = ", ".join(f"`{c}`" for c in sorted(set(software["git_commit"])))
    dirty = ", ".join(sorted(set(software["git_dirty"].astype(str))))
    counts = software["condition"].value_counts().sort_index()
    runs = ", ".join(f"{c} {n}" for c, n in counts.items())
    cores = os.cpu_count()
    host = f"{platform.system()} {platform.release()} {platform.machine()}"
    user, system = times.get("user", "nan"), times.get("system", "nan")
    rule = "on" if validity.enabled else "off (flagged evaluations keep their fitness)"
    lines = [
        f"# Provenance of {args.out.name}",
        "",
        "Written by `docs/results/provenance.py` from the study's own files.",
        "",
        "| what | value |",
        "|---|---|",
        _row("command", f"`{args.command}`, in a clone of its own, under `/usr/bin/time -v`"),
        _row("config", f"`{args.config}`"),
        _row("reference physics", ", ".join(sorted(reference.physics)) or "none"),
        _row("reference bugs", ", ".join(sorted(reference.bugs)) or "none"),
        _row("validity rule", f"{rule}; max penetration {validity.max_penetration_m} m"),
        _row("git commit of every run", f"{commits} (git_dirty: {dirty})"),
        _row("runs", f"{len(software)} ({runs})"),
        _row("machine", f"{_cpu_model()}, {cores} logical CPUs, {host}"),
        _row("started, finished", f"{args.start}, {args.finish}"),
        _row("wall time", times.get("wall", "not recorded")),
        _row(
            "CPU time", f"{user} s user + {system} s system = {float(user) + float(system):,.0f} s"
        ),
    ]
    if not cache.empty:
        known, total = int(cache["known"].sum()), int(cache["total"].sum())
        per = cache.groupby("condition")[["known", "total"]].sum()
        shares = ", ".join(f"{c} {100 * r.known / r.total:.1f} %" for c, r in per.iterrows())
        share = f"{100 * known / total:.1f} %"
        lines.append(_row("evaluation cache", f"{known:,} of {total:,} known ({share}; {shares})"))
    lines += ["", "Versions (every run's, from software.csv):", "", "| package | version |"]
    lines.append("|---|---|")
    for column in software.columns:
        if column not in ("condition", "seed", "git_commit", "git_dirty", "other_software"):
            lines.append(_row(column, ", ".join(sorted(set(software[column].astype(str))))))
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", type=Path, required=True)
    parser.add_argument("--config", type=Path, required=True)
    parser.add_argument("--command", required=True)
    parser.add_argument("--time-log", type=Path, required=True)
    parser.add_argument("--start", required=True)
    parser.add_argument("--finish", required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--tables", action="store_true")
    parser.add_argument(
        "--then", default="", help="how the tables were written, if by a later command"
    )
    args = parser.parse_args()
    aggregate = args.study / "results" / "aggregate"
    args.out.mkdir(parents=True, exist_ok=True)
    for name in ("runs.csv", "progression.csv", "software.csv", "flagged.csv"):
        if (aggregate / name).exists():
            shutil.copyfile(aggregate / name, args.out / name)
    collect_benchmarks(args.study / "benchmarks" / "evolve_population").to_csv(
        args.out / "evolve_benchmarks.csv", index=False
    )
    cache = cache_table(args.study / "logs" / "evolve_population")
    cache.to_csv(args.out / "cache.csv", index=False)
    if args.tables:
        for sub, patterns in (("tables", ("*.md", "*.csv")), ("figures", ("*.png",))):
            (args.out / sub).mkdir(exist_ok=True)
            for pattern in patterns:
                for path in sorted((args.study / "results" / sub).glob(pattern)):
                    shutil.copyfile(path, args.out / sub / path.name)
    software = pd.read_csv(args.out / "software.csv")
    (args.out / "provenance.md").write_text(provenance_md(args, software, cache))


if __name__ == "__main__":
    main()
