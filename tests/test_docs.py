"""The docs stand on their own: every link in the user docs leads to a file of the checkout, and
every "docs/method.md §N" citation names a section that docs/method.md has."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
METHOD = ROOT / "docs" / "method.md"
#: Where the project's own text lives (code, workflow, configs, docs, tests, benchmarks, report).
CHECKED = (
    "src",
    "workflow",
    "config",
    "docs",
    "tests",
    "bench",
    "report",
    "profiles",
    ".ci",
    "README.md",
    "Snakefile",
    "pyproject.toml",
)
#: A Markdown link or image: [text](target) or ![alt](target).
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
#: A citation: "method.md" followed by one or more section numbers, e.g. "§3", "§4, §5", "§13.3".
CITATION = re.compile(r"method\.md\)?((?:[\s,–-]*(?:and\s+)?§\d+(?:\.\d+)?)+)")
SECTION = re.compile(r"§(\d+(?:\.\d+)?)")


def _text_files() -> list[Path]:
    """The checked files that are text (binary data such as the compressed mesh is skipped)."""
    out = []
    for name in CHECKED:
        top = ROOT / name
        paths = [top] if top.is_file() else sorted(p for p in top.rglob("*") if p.is_file())
        for path in paths:
            if "__pycache__" in path.parts or any(p.endswith(".egg-info") for p in path.parts):
                continue
            data = path.read_bytes()
            if b"\0" in data:
                continue
            try:
                data.decode("utf-8")
            except UnicodeDecodeError:
                continue
            out.append(path)
    return out


def method_sections(text: str) -> set[str]:
    """Section numbers of docs/method.md: "## 3. Title" gives "3", "### 3.1 Title" "3.1"."""
    found = re.findall(r"^## (\d+)\. ", text, flags=re.M)
    found += re.findall(r"^### (\d+\.\d+) ", text, flags=re.M)
    return set(found)


def cited_sections(text: str) -> list[str]:
    """Every section number cited as "method.md §N" (and "§N, §M" lists after it)."""
    return [s for group in CITATION.findall(text) for s in SECTION.findall(group)]


def test_citation_parser_reads_lists_and_subsections() -> None:
    text = "see docs/method.md §3, §4 and §13.3; docs/method.md §2. Not: § Controller, §7 alone."
    assert cited_sections(text) == ["3", "4", "13.3", "2"]
    assert method_sections("## 2. Grid\n### 2.1 Cells\n## 10. EA\n#### 9.9.9 deep\n") == {
        "2",
        "2.1",
        "10",
    }


def local_links(text: str) -> list[str]:
    """The link targets of Markdown ``text`` that are files of the checkout (no URL, no
    in-page anchor), without their ``#anchor``."""
    targets = [t.split("#", 1)[0] for t in LINK.findall(text)]
    return [t for t in targets if t and not re.match(r"^[a-z][a-z0-9+.-]*:", t)]


def test_the_link_parser_keeps_files_only() -> None:
    text = "[a](docs/x.md#s) ![p](fig.png) [w](https://e.org/y) [here](#top) [m](mailto:a@b)"
    assert local_links(text) == ["docs/x.md", "fig.png"]


def test_every_link_in_the_user_docs_leads_to_a_file() -> None:
    # what a user reads: the README, config/README.md and docs/ (with docs/results/)
    docs = [ROOT / "README.md", ROOT / "config" / "README.md"]
    docs += sorted((ROOT / "docs").rglob("*.md"))
    broken = [
        f"{path.relative_to(ROOT)}: {target}"
        for path in docs
        for target in local_links(path.read_text(encoding="utf-8"))
        if not (path.parent / target).exists()
    ]
    assert not broken, f"links to no file: {broken}"


def test_method_sections_are_numbered_once() -> None:
    text = METHOD.read_text(encoding="utf-8")
    numbers = re.findall(r"^## (\d+)\. ", text, flags=re.M)
    assert numbers == [str(n) for n in range(1, len(numbers) + 1)]
    subsections = re.findall(r"^### (\d+\.\d+) ", text, flags=re.M)
    assert len(subsections) == len(set(subsections))
    assert all(s.split(".")[0] in numbers for s in subsections)


def test_every_method_citation_names_a_section() -> None:
    sections = method_sections(METHOD.read_text(encoding="utf-8"))
    missing = []
    for path in _text_files():
        text = path.read_text(encoding="utf-8")
        cited = SECTION.findall(text) if path == METHOD else cited_sections(text)
        missing += [f"{path.relative_to(ROOT)}: §{s}" for s in cited if s not in sections]
    assert not missing, f"docs/method.md has no such section: {missing}"


def test_the_readme_is_short_with_one_picture() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 110
    images = re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", text)
    assert len(images) == 1 and (ROOT / images[0]).is_file()
