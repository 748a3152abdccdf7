"""Checks of .ci/slurm: cancel an evolve job mid-run, account for every job, compare runs.

    python .ci/slurm_checks.py cancel --project P --condition C --seed N --generation G
    python .ci/slurm_checks.py jobs --dry-run DRYRUN.log --profile profiles/slurm/config.yaml
    python .ci/slurm_checks.py resumed --project P --condition C --seed N --generation G
    python .ci/slurm_checks.py same A/results B/results

Each prints what it found and exits 1 with a message when the check fails.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import yaml

POLL_S = 0.02
EVOLVE = "evolve_population"
ACTIVE = ("PENDING", "RUNNING", "REQUEUED", "SUSPENDED", "COMPLETING")


def fail(message: str) -> None:
    print(f"ci: slurm: {message}", file=sys.stderr)
    sys.exit(1)


def slurm(*args: str) -> str:
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


def run_dir(project: Path, condition: str, seed: int) -> Path:
    return project / "results" / "runs" / condition / f"seed_{seed}"


def state_generation(path: Path) -> int | None:
    """The last finished generation in a run's state file (written atomically), or None."""
    try:
        return int(json.loads(path.read_text())["generation"])
    except (OSError, ValueError, KeyError):
        return None


def evolve_comment(condition: str, seed: int) -> str:
    """The --comment the SLURM plugin gives the job of one run."""
    return f"rule_{EVOLVE}_wildcards_{condition}_{seed}"


def queued_jobs() -> dict[str, tuple[str, str]]:
    """Job id -> (comment, state) of every job squeue knows (finished ones for MinJobAge)."""
    out = slurm("squeue", "--noheader", "--states=all", "--format=%i|%k|%T")
    jobs = {}
    for line in out.splitlines():
        job, comment, state = line.split("|")
        jobs[job] = (comment, state)
    return jobs


def alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie has ended)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rpartition(")")[2].split()[0] != "Z"


def wait_for(what: str, timeout_s: float, probe, while_pid: int | None = None):
    """Poll ``probe`` until it returns something, for at most ``timeout_s`` s (and only while
    the process ``while_pid`` lives)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        found = probe()
        if found is not None:
            return found
        if while_pid is not None and not alive(while_pid):
            fail(f"process {while_pid} ended while waiting for {what}")
        time.sleep(POLL_S)
    fail(f"gave up after {timeout_s:.0f} s waiting for {what}")
    return None


def cancel(args: argparse.Namespace) -> None:
    """scancel the evolve job of one run once its state holds `generation`, and check that it
    was cancelled mid-run: state written, outputs not, generations left."""
    comment = evolve_comment(args.condition, args.seed)
    run = run_dir(args.project, args.condition, args.seed)
    state = run / "state" / "state.json"
    total = yaml.safe_load(args.config.read_text())["evolution"]["generations"]

    def running():
        for job, (c, s) in queued_jobs().items():
            if c == comment and s == "RUNNING":
                return job
        return None

    job = wait_for(f"a RUNNING job {comment}", args.timeout, running, args.while_pid)

    def reached():
        g = state_generation(state)
        return g if g is not None and g >= args.generation else None

    wait_for(f"generation {args.generation} in {state}", args.timeout, reached, args.while_pid)
    subprocess.run(["scancel", job], check=True)

    def ended():
        s = queued_jobs().get(job, ("", "gone"))[1]
        return s if s not in ACTIVE else None

    ended_as = wait_for(f"job {job} to end", 120, ended)
    at = state_generation(state)
    outputs = [p.name for p in run.glob("*") if p.is_file() and p.name != RUN_LOCK]
    if ended_as != "CANCELLED" or outputs or at is None or at >= total:
        fail(
            f"job {job} was not cancelled mid-run (state {ended_as}, generation {at} of "
            f"{total}, outputs {outputs}): give the evolve jobs of {args.config} more generations"
        )
    print(f"cancelled job {job} ({comment}) after generation {at} of {total}")
    args.record.write_text(json.dumps({"job": job, "generation": at}))


def resumed(args: argparse.Namespace) -> None:
    """The rerun of the cancelled job resumed from the generation it was cancelled after."""
    cancelled = json.loads(args.record.read_text())
    log = args.project / "logs" / EVOLVE / args.condition / f"seed_{args.seed}.log"
    text = log.read_text()
    match = re.search(r"resuming \S+ after generation (\d+)", text)
    if "resuming from" not in text or not match:
        fail(f"{log} does not say that the run resumed:\n{text[:2000]}")
    if int(match.group(1)) != cancelled["generation"]:
        fail(f"{log}: resumed after generation {match.group(1)}, cancelled after {cancelled}")
    print(f"{args.condition}/seed_{args.seed} resumed after generation {match.group(1)}")


def dry_run_counts(log: Path) -> Counter:
    """Jobs per rule from the 'Job stats' table of `snakemake -n`."""
    counts: Counter = Counter()
    lines = log.read_text().splitlines()
    start = lines.index("Job stats:") + 3  # the header and the dashes
    for line in lines[start:]:
        name, _, count = line.strip().rpartition(" ")
        if not line.strip() or name.strip() == "total":
            break
        counts[name.strip()] = int(count)
    return counts


def accounted_jobs() -> list[tuple[str, str, str, int]]:
    """(job id, rule, state, CPUs) of every job in SLURM's accounting, once all have ended."""

    def ended():
        out = slurm(
            "sacct",
            "--allusers",
            "--allocations",
            "--noheader",
            "--parsable2",
            "--starttime=2000-01-01",
            "--format=JobIDRaw,Comment,State,AllocCPUS",
        )
        rows = [line.split("|") for line in out.splitlines()]
        if any(state.split()[0] in ACTIVE for _, _, state, _ in rows):
            return None
        rule = re.compile(r"rule_(.+?)(?:_wildcards_.*)?$")
        jobs = []
        for job, comment, state, cpus in rows:
            m = rule.match(comment)
            jobs.append((job, m.group(1) if m else comment, state, int(cpus)))
        return jobs

    return wait_for("SLURM accounting of the jobs", 60, ended)


def jobs(args: argparse.Namespace) -> None:
    """Every rule of the dry run but `all` ran as a SLURM job: as many completed jobs as the
    dry run has, none failed, only the cancelled job cancelled, evolve jobs on their CPUs."""
    expected = dry_run_counts(args.dry_run)
    expected.pop("all", None)
    profile = yaml.safe_load(args.profile.read_text())
    cpus = profile["set-resources"][EVOLVE]["cpus_per_task"]
    cancelled = json.loads(args.record.read_text())["job"]
    accounted = accounted_jobs()
    completed = Counter(rule for _, rule, state, _ in accounted if state == "COMPLETED")
    problems = []
    if completed != expected:
        problems.append(f"completed jobs per rule {dict(completed)}, dry run {dict(expected)}")
    for job, rule, state, n in accounted:
        if state != "COMPLETED" and not (job == cancelled and state.startswith("CANCELLED")):
            problems.append(f"job {job} ({rule}) ended {state}")
        if rule == EVOLVE and n != cpus:
            problems.append(f"job {job} ({rule}) ran on {n} CPUs, the profile asks for {cpus}")
    if problems:
        fail("; ".join(problems))
    print(
        f"{len(accounted)} SLURM jobs: {sum(completed.values())} completed "
        f"({len(completed)} rules, {EVOLVE} on {cpus} CPUs), job {cancelled} cancelled"
    )


#: The lock a running `evomorph evolve` holds on its run directory (it holds the PID): not a
#: result, and not an output of the job.
RUN_LOCK = ".evolve.lock"


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def same(args: argparse.Namespace) -> None:
    """Two result trees hold the same files with the same bytes."""
    trees = []
    for root in (args.a, args.b):
        files = (p for p in root.rglob("*") if p.is_file() and p.name != RUN_LOCK)
        trees.append({str(p.relative_to(root)): digest(p) for p in files})
    a, b = trees
    differ = sorted(k for k in a.keys() & b.keys() if a[k] != b[k])
    only = sorted(a.keys() ^ b.keys())
    if differ or only or not a:
        fail(f"{args.a} and {args.b} differ: bytes {differ}, only in one {only}")
    tables = sum(k.startswith("tables/") for k in a)
    figures = sum(k.startswith("figures/") for k in a)
    print(f"{len(a)} files identical ({tables} tables, {figures} figures)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = argparse.ArgumentParser(add_help=False)
    run.add_argument("--project", type=Path, required=True)
    run.add_argument("--condition", required=True)
    run.add_argument("--seed", type=int, required=True)
    run.add_argument("--record", type=Path, required=True, help="the cancelled job, as JSON")
    p = sub.add_parser("cancel", parents=[run])
    p.add_argument("--config", type=Path, required=True)
    p.add_argument("--generation", type=int, required=True)
    p.add_argument("--timeout", type=float, default=600.0)
    p.add_argument("--while-pid", type=int, help="give up when this process ends")
    p.set_defaults(func=cancel)
    p = sub.add_parser("resumed", parents=[run])
    p.set_defaults(func=resumed)
    p = sub.add_parser("jobs")
    p.add_argument("--dry-run", type=Path, required=True)
    p.add_argument("--profile", type=Path, required=True)
    p.add_argument("--record", type=Path, required=True)
    p.set_defaults(func=jobs)
    p = sub.add_parser("same")
    p.add_argument("a", type=Path)
    p.add_argument("b", type=Path)
    p.set_defaults(func=same)
    args = parser.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
