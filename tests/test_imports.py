"""The package's import graph: no cycle anywhere, and the contracts of pyproject.toml (the
layers of docs/architecture.md) hold. Skipped without import-linter (the test extra)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

grimp = pytest.importorskip("grimp", reason="import-linter (the test extra) is not installed")

ROOT = Path(__file__).resolve().parents[1]


def _cycle(graph) -> list[str] | None:
    """One import cycle (its modules in order, the first repeated at the end), or None."""
    on_path: list[str] = []
    done: set[str] = set()

    def visit(module: str) -> list[str] | None:
        on_path.append(module)
        for imported in sorted(graph.find_modules_directly_imported_by(module)):
            if imported in on_path:
                return [*on_path[on_path.index(imported) :], imported]
            if imported not in done:
                found = visit(imported)
                if found:
                    return found
        on_path.pop()
        done.add(module)
        return None

    for module in sorted(graph.modules):
        if module not in done:
            found = visit(module)
            if found:
                return found
    return None


def test_the_cycle_finder_finds_a_hand_made_cycle() -> None:
    graph = grimp.ImportGraph()
    graph.add_import(importer="p.a", imported="p.b")
    graph.add_import(importer="p.b", imported="p.c")
    graph.add_import(importer="p.c", imported="p.b")
    assert _cycle(graph) == ["p.b", "p.c", "p.b"]
    graph.remove_import(importer="p.c", imported="p.b")
    assert _cycle(graph) is None


def test_the_package_has_no_import_cycle() -> None:
    # Function-level and TYPE_CHECKING imports count too (grimp reads every import statement).
    assert _cycle(grimp.build_graph("evomorph", cache_dir=None)) is None


def test_the_import_contracts_hold() -> None:
    exe = shutil.which("lint-imports", path=str(Path(sys.executable).parent))
    exe = exe or shutil.which("lint-imports")
    if exe is None:
        pytest.skip("lint-imports (import-linter, the test extra) is not on the PATH")
    done = subprocess.run(
        [exe, "--no-cache", "--no-logo"], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "4 kept, 0 broken" in done.stdout


def test_ci_runs_the_contracts_and_mypy_on_the_package() -> None:
    import tomllib

    ci = [line.split("#", 1)[0].strip() for line in (ROOT / ".ci/run").read_text().splitlines()]
    assert ci.index("lint-imports --no-cache") < ci.index("mypy") < ci.index("bash .ci/slurm")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert project["tool"]["mypy"]["files"] == ["src"]
    assert project["tool"]["mypy"]["strict"] is True
    assert any(r.startswith("mypy") for r in project["project"]["optional-dependencies"]["test"])
    assert (ROOT / "src/evomorph/py.typed").is_file()
