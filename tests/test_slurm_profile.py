"""profiles/slurm: what it sets must reach the jobs. (.ci/slurm runs it on a real cluster.)"""

from __future__ import annotations

import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest
import yaml
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]
PROFILE = yaml.safe_load((ROOT / "profiles" / "slurm" / "config.yaml").read_text())


@pytest.mark.skipif(shutil.which("snakemake") is None, reason="needs snakemake")
def test_every_rule_the_profile_names_exists() -> None:
    """Resources of a renamed rule would be dropped without a word."""
    out = subprocess.run(
        ["snakemake", "--list-rules", "--cores", "1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    rules = {line.split()[0] for line in out.splitlines() if line and not line[0].isspace()}
    named = set(PROFILE["set-resources"]) | set(PROFILE["set-threads"])
    assert named <= rules, named - rules


def test_evolve_jobs_get_as_many_cpus_as_threads() -> None:
    threads = PROFILE["set-threads"]["evolve_population"]
    assert PROFILE["set-resources"]["evolve_population"]["cpus_per_task"] == threads


def test_job_status_by_squeue() -> None:
    """sacct hangs without accounting and on jobs cancelled by hand (plugin 2.8.0)."""
    assert PROFILE["slurm-status-command"] == "squeue"


def test_slurm_plugin_only_in_the_slurm_extra_that_the_readme_installs() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    plugin = "snakemake-executor-plugin-slurm"
    assert not any(dep.startswith(plugin) for dep in project["dependencies"])
    (req,) = (Requirement(d) for d in project["optional-dependencies"]["slurm"])
    assert req.name == plugin
    assert "2.8.0" in req.specifier  # the version .ci/slurm and the profile's comments are for
    assert any(s.operator in ("<", "<=", "==", "~=") for s in req.specifier)  # bounded above
    assert 'pip install -e ".[slurm]"' in (ROOT / "README.md").read_text().splitlines()
