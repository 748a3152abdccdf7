"""The workflow's own errors: a study file is read strictly, every check a job would make runs
before the first job, --config overrides get YAML's types, and the refusal of run settings
from --config is reached. Dry runs only (a few seconds each)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "tiny_config.yaml"

pytestmark = pytest.mark.skipif(shutil.which("snakemake") is None, reason="needs snakemake")


@pytest.fixture
def project(tmp_path: Path) -> Path:
    dest = tmp_path / "project"
    dest.mkdir()
    for name in ("Snakefile", "workflow", "report", "profiles", "config"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, symlinks=False)
        else:
            shutil.copy2(src, dest / name)
    return dest


def _dry_run(project: Path, *args: str) -> tuple[int, str]:
    """(exit status, stdout and stderr) of a dry run; Snakemake logs errors to either."""
    cmd = ["snakemake", "-n", "--cores", "1", *args]
    result = subprocess.run(cmd, cwd=project, capture_output=True, text=True, timeout=300)
    return result.returncode, result.stdout + result.stderr


def _study(project: Path, text: str) -> str:
    path = project / "study.yaml"
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize(
    ("edit", "named"),
    [
        (("seconds: 1.0", "seconds: .nan"), "config key simulation.seconds: nan is not allowed"),
        (("size_m: 4.0", "size_m: 4.03"), "size_m (4.03) must be a multiple (>= 2) of spacing_m"),
        (("analysis:", "evolution:\n  generations: 40\nanalysis:"), "duplicate key 'evolution'"),
    ],
)
def test_the_dry_run_makes_every_check_a_job_would_make(project: Path, edit, named) -> None:
    """These passed the dry run and failed one or two jobs in (a key given twice: silently
    the last); spacing_m 0.5 too, now refused by the schema (test_strict_input.py)."""
    study = _study(project, TINY.read_text().replace(*edit))
    code, log = _dry_run(project, "--configfile", study)
    assert code != 0
    assert "invalid config: " in log and named in log, log[-2000:]
    assert not (project / "results").exists()


def test_the_documented_analysis_override_works(project: Path) -> None:
    code, log = _dry_run(
        project, "-p", "--configfile", str(TINY), "--config", "analysis={alpha: 0.01}"
    )
    assert code == 0, log[-2000:]
    assert "--alpha 0.01" in log


def test_run_settings_from_config_reach_the_evolve_jobs(project: Path) -> None:
    code, log = _dry_run(
        project, "-p", "--configfile", str(TINY), "--config", "evolution={generations: 2}"
    )
    assert code == 0, log[-2000:]
    assert "evomorph evolve --settings" in log
    assert '"generations": 2' in log and '"generations": 1,' not in log


def test_a_yaml_syntax_error_in_the_default_config_names_the_line_and_column(project) -> None:
    config = project / "config" / "config.yaml"
    text = config.read_text()
    assert "seeds: [1, 2, 3, 4, 5, 6]\n" in text
    config.write_text(text.replace("seeds: [1, 2, 3, 4, 5, 6]\n", "seeds: [1, 2, 3\n"))
    code, log = _dry_run(project)
    assert code != 0
    assert "invalid config: config/config.yaml: malformed YAML: line " in log, log[-2000:]
    assert ", column " in log
