"""requirements.lock, pyproject.toml, the conda environment and the README's Quickstart agree:
every dependency is pinned exactly, the pins satisfy the ranges, the SLURM plugin is an extra,
and the Quickstart lines install from the lock into a virtual environment, each alone."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import yaml
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"


def _pins() -> dict[str, str]:
    pins = {}
    for line in LOCK.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        name, sep, version = line.partition("==")
        assert sep and version and ";" not in line, f"not an exact pin: {line!r}"
        pins[canonicalize_name(name)] = version
    return pins


def _project() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def test_every_dependency_of_the_study_and_the_tests_is_pinned_within_its_range() -> None:
    project, pins = _project(), _pins()
    wanted = [*project["dependencies"]]
    for extra in ("render", "test"):
        wanted += project["optional-dependencies"][extra]
    for text in wanted:
        req = Requirement(text)
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} is not in requirements.lock"
        assert req.specifier.contains(pins[name]), f"{name}=={pins[name]} is outside {req}"
    # the versions the README's timings were measured with
    assert pins["mujoco"] == "4.1.0" and pins["neat-python"] == "2.0.0"


def test_mujoco_and_neat_python_have_an_upper_bound_and_slurm_is_an_extra() -> None:
    project = _project()
    core = {canonicalize_name(Requirement(r).name): Requirement(r) for r in project["dependencies"]}
    for name in ("mujoco", "neat-python"):
        assert any(s.operator == "<" for s in core[name].specifier), name
    assert "snakemake-executor-plugin-slurm" not in core
    slurm = [Requirement(r) for r in project["optional-dependencies"]["slurm"]]
    assert [canonicalize_name(r.name) for r in slurm] == ["snakemake-executor-plugin-slurm"]
    assert "snakemake-executor-plugin-slurm" not in _pins()


def test_the_study_install_can_build_the_report() -> None:
    """Quickstart line 1 installs the base and the render extra only (no pytest, which brings
    pygments to the test environment): `snakemake --report` needs Snakemake's reports extra."""
    project, pins = _project(), _pins()
    core = {canonicalize_name(Requirement(r).name): Requirement(r) for r in project["dependencies"]}
    assert "reports" in core["snakemake"].extras
    assert "pygments" in pins


def test_the_conda_environment_installs_the_lock() -> None:
    env = yaml.safe_load((ROOT / "workflow/envs/evomorph.yaml").read_text())
    deps = env["dependencies"]
    assert any(str(d).startswith("python=3.11") for d in deps)
    pip = next(d["pip"] for d in deps if isinstance(d, dict))
    assert "-c ../../requirements.lock" in pip and "-e ../.." in pip
    lock = (ROOT / "workflow/envs" / "../../requirements.lock").resolve()
    assert lock == LOCK


def test_quickstart_lines_make_a_venv_and_install_from_the_lock() -> None:
    readme = (ROOT / "README.md").read_text()
    block = readme.split("## Quickstart", 1)[1].split("```bash\n", 1)[1].split("```", 1)[0]
    lines = block.strip().splitlines()
    assert len(lines) == 2
    for line, last in zip(lines, ("snakemake -c2", "pytest"), strict=True):
        assert line.startswith("python3 -m venv .venv && . .venv/bin/activate && "), line
        assert " pip install -c requirements.lock -e " in line and line.endswith(f"&& {last}")
    ci = (ROOT / ".ci/run").read_text()
    pattern = re.search(r"grep -m1 -E '([^']+)' README.md", ci).group(1)
    matches = [line for line in readme.splitlines() if re.search(pattern, line)]
    assert matches[0] == lines[1], "CI runs the README's test line"
