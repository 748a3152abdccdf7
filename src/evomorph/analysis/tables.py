"""The paper's tables as CSV, Markdown and LaTeX (booktabs): one Wilcoxon table per experiment
(descriptor rows with the paper's names plus Fitness, the headline test's "p <" column first,
p < alpha in bold, Cliff's delta with its 95 % bootstrap CI; the caption says which test the
paper names and which its code ran) and the table of EA parameters.

The signed-rank test pairs runs by seed index. That pairing means something only when the two
conditions' runs of a seed share their random numbers (``random_streams: common``); with
independent streams it pairs unrelated runs, so the Markdown and LaTeX tables leave it out
(unless it is the headline). The CSV always holds both tests.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from evomorph.analysis.io import write_csv_atomic
from evomorph.analysis.stats import (
    CI_LEVEL,
    CI_RESAMPLES,
    CI_SEED,
    STATS_COLUMNS,
    TESTS,
    is_significant,
)
from evomorph.errors import InputError
from evomorph.files import write_text_atomic

TEST_NAMES: dict[str, str] = {
    "signed_rank": "Wilcoxon signed-rank (paired by seed index; the test the paper's text names)",
    "rank_sum": "Wilcoxon rank-sum / Mann–Whitney U (unpaired; the test the authors' code ran)",
}
#: Which test the paper's numbers come from, for the captions.
PROVENANCE = (
    "The paper's text names the signed-rank test; its p-values come from its code, which ran "
    "R's unpaired wilcox.test (rank-sum) through ggsignif's geom_signif in plots.R. Both tests "
    "as R computes them: exact without ties and with fewer than 50 values, else the normal "
    "approximation with continuity correction."
)
#: How the CIs on delta were computed, for the captions.
CI_TEXT = (
    f"{CI_LEVEL:.0%} bootstrap CI (scipy.stats.bootstrap, BCa, {CI_RESAMPLES} resamples, seed "
    f"{CI_SEED}; the percentile interval where BCa is undefined, e.g. at δ = ±1)"
)
EFFECT_NAMES: dict[str, tuple[str, str]] = {
    # (Markdown, LaTeX) symbol of each test's effect size.
    "signed_rank": ("r", "$r$"),
    "rank_sum": ("δ", r"$\delta$"),
}
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_LATEX_ESCAPES = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
}


def latex_escape(text: str) -> str:
    """``text`` with LaTeX's special characters escaped."""
    return "".join(_LATEX_ESCAPES.get(c, c) for c in text)


def _mantissa_exponent(p: float) -> tuple[str, int | None]:
    text = f"{p:.2g}"
    if "e" not in text:
        return text, None
    mantissa, exponent = text.split("e")
    return mantissa, int(exponent)


def format_p_markdown(p: float) -> str:
    """Two significant digits as in the paper: 0.063, 0.0066, 1.3·10⁻⁶; NaN → n/a."""
    if math.isnan(p):
        return "n/a"
    mantissa, exponent = _mantissa_exponent(p)
    if exponent is None:
        return mantissa
    return f"{mantissa}·10{str(exponent).translate(_SUPERSCRIPT)}"


def format_p_latex(p: float) -> str:
    """The LaTeX math form of `format_p_markdown` (without the dollars); NaN → n/a."""
    if math.isnan(p):
        return r"\text{n/a}"
    mantissa, exponent = _mantissa_exponent(p)
    if exponent is None:
        return mantissa
    return f"{mantissa} \\cdot 10^{{{exponent}}}"


def _number(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:.3g}"


def _effect_cells(r: Mapping[Hashable, Any], test: str, latex: bool = False) -> list[str]:
    """The effect size and, for the rank-sum test, its CI "[low, high]"."""
    na = r"\text{n/a}" if latex else "n/a"
    effect = _number(r[f"{test}_effect"]).replace("n/a", na)
    if test != "rank_sum":
        return [effect]
    low, high = r["rank_sum_effect_ci_low"], r["rank_sum_effect_ci_high"]
    if math.isnan(low):
        return [effect, na]
    return [effect, f"[{low:.2f}, {high:.2f}]"]


def _effect_header(test: str, latex: bool = False) -> list[str]:
    symbol = EFFECT_NAMES[test][1 if latex else 0]
    return [symbol, "95 % CI" if not latex else r"95\,\% CI"] if test == "rank_sum" else [symbol]


@dataclass(frozen=True, kw_only=True)
class TableSpec:
    """How to lay out one experiment's table."""

    title: str
    condition_a: str
    condition_b: str
    headline: str
    alpha: float
    #: Whether runs of one seed share their random streams (``random_streams: common``).
    paired: bool = False

    def __post_init__(self) -> None:
        if self.headline not in TESTS:
            raise InputError(f"unknown headline test {self.headline!r}; use one of {TESTS}")

    @property
    def tests(self) -> tuple[str, ...]:
        """The tests shown: the headline first, then the signed-rank test only where the pairing
        by seed means something (`paired`)."""
        other = next(t for t in TESTS if t != self.headline)
        if other == "signed_rank" and not self.paired:
            return (self.headline,)
        return self.headline, other

    def pairing_note(self) -> str:
        """Why the signed-rank test is or is not shown."""
        if self.paired:
            return (
                "Signed-rank: runs paired by seed index, which share their random streams "
                "(random_streams: common)."
            )
        if "signed_rank" in self.tests:
            return (
                "Signed-rank: runs paired by seed index although their random streams are "
                "independent, so the pairs are unrelated; shown because it is the headline."
            )
        return (
            "The paired signed-rank test is left out: with independent random streams per "
            "condition, runs of one seed are unrelated (it is in the CSV)."
        )


def _check(table: pd.DataFrame) -> None:
    missing = [c for c in STATS_COLUMNS if c not in table.columns]
    if missing:
        raise InputError(f"the statistics table lacks column(s) {', '.join(missing)}")


def _notes(table: pd.DataFrame) -> list[tuple[str, str]]:
    return [
        (str(r.label), str(r.note))
        for r in table.itertuples()
        if isinstance(r.note, str) and r.note
    ]


def to_markdown(table: pd.DataFrame, spec: TableSpec) -> str:
    """A GitHub-flavoured Markdown table, p < alpha in bold, notes below."""
    _check(table)
    tests = spec.tests
    first = tests[0]
    header = ["Descriptor", f"mean {spec.condition_a}", f"mean {spec.condition_b}"]
    header += ["p <", "Holm p", *_effect_header(first)]
    for test in tests[1:]:
        header += [f"p ({test.replace('_', '-')})", "Holm p", *_effect_header(test)]
    also = "".join(f"; also {TEST_NAMES[t]}" for t in tests[1:])
    lines = [
        f"**{spec.title}** — {spec.condition_a} vs. {spec.condition_b}. "
        f"Headline test (p <): {TEST_NAMES[first]}{also}. "
        f"{PROVENANCE} {spec.pairing_note()} "
        f"Effect sizes A − B: δ = Cliff's delta, with its {CI_TEXT}"
        + ("; r = matched-pairs rank-biserial" if "signed_rank" in tests else "")
        + f". Holm-adjusted over the {len(table)} rows. Bold: p < {spec.alpha:g}.",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "|".join([":---"] + ["---:"] * (len(header) - 1)) + "|",
    ]

    def p_cell(p: float) -> str:
        text = format_p_markdown(p)
        return f"**{text}**" if is_significant(p, spec.alpha) else text

    for r in table.to_dict("records"):
        cells = [str(r["label"]), _number(r["mean_a"]), _number(r["mean_b"])]
        for test in tests:
            cells += [p_cell(r[f"{test}_p"]), p_cell(r[f"{test}_p_holm"])]
            cells += _effect_cells(r, test)
        lines.append("| " + " | ".join(cells) + " |")
    notes = _notes(table)
    if notes:
        lines.append("")
        lines += [f"- {label}: {note}" for label, note in notes]
    return "\n".join(lines) + "\n"


def to_latex(table: pd.DataFrame, spec: TableSpec) -> str:
    """A booktabs ``tabular`` (needs ``\\usepackage{booktabs}``), p < alpha in bold."""
    _check(table)
    tests = spec.tests
    a, b = latex_escape(spec.condition_a), latex_escape(spec.condition_b)

    def p_cell(p: float) -> str:
        text = format_p_latex(p)
        return f"$\\mathbf{{{text}}}$" if is_significant(p, spec.alpha) else f"${text}$"

    header = [
        f"Descriptor & {a} & {b} & $p <$ & Holm & " + " & ".join(_effect_header(tests[0], True))
    ]
    for test in tests[1:]:
        header.append(
            f"$p$ ({latex_escape(test.replace('_', '-'))}) & Holm & "
            + " & ".join(_effect_header(test, True))
        )
    columns = 1 + 2 + sum(2 + len(_effect_header(t)) for t in tests)
    lines = [
        f"% {latex_escape(spec.title)}: " + " and ".join(TEST_NAMES[t] for t in tests) + ";",
        f"% {PROVENANCE}",
        f"% {spec.pairing_note()}",
        f"% delta: Cliff's delta, with its {CI_TEXT}.",
        f"% Holm-adjusted over the rows; bold: p < {spec.alpha:g}.",
        r"\begin{tabular}{l" + "r" * (columns - 1) + "}",
        r"\toprule",
        f" & \\multicolumn{{{columns - 1}}}{{c}}{{{latex_escape(spec.title)}}} \\\\",
        f"\\cmidrule(lr){{2-{columns}}}",
        " & ".join(header) + r" \\",
        r"\midrule",
    ]
    for r in table.to_dict("records"):
        cells = [latex_escape(str(r["label"])), _number(r["mean_a"]), _number(r["mean_b"])]
        for test in tests:
            cells += [p_cell(r[f"{test}_p"]), p_cell(r[f"{test}_p_holm"])]
            cells += _effect_cells(r, test, latex=True)
        lines.append(" & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    for label, note in _notes(table):
        lines.append(f"% {latex_escape(label)}: {latex_escape(note)}")
    return "\n".join(lines) + "\n"


def write_stats_tables(
    table: pd.DataFrame, spec: TableSpec, *, csv: Path, markdown: Path, latex: Path
) -> None:
    """The full statistics table as CSV, and the paper's layout as Markdown and LaTeX."""
    _check(table)
    write_csv_atomic(table, csv)
    write_text_atomic(markdown, to_markdown(table, spec))
    write_text_atomic(latex, to_latex(table, spec))


def ea_parameter_rows(
    *,
    population_size: int,
    offspring_size: int,
    generations: int,
    seconds: float,
    runs: int,
    target_angle_deg: float,
    crossover: bool,
) -> list[tuple[str, str]]:
    """The paper's Table 1 (EA parameters) from the study's values."""
    east = 90.0 - target_angle_deg
    side = "east" if east >= 0 else "west"
    return [
        ("Representation", "CPPN (NEAT), body and brain"),
        ("Fitness function", f"Directed locomotion ({abs(east):g}° to {side})"),
        ("Parent selection", "Binary tournament selection"),
        ("Variation", "NEAT crossover + mutation" if crossover else "NEAT mutation (no crossover)"),
        ("Survival selection", "Steady state (μ + λ), binary tournaments"),
        ("Population size", str(population_size)),
        ("Number of offspring", str(offspring_size)),
        ("Initialization", "Random"),
        ("Termination condition", f"{generations} generations"),
        ("Evaluation time", f"{seconds:g} seconds"),
        ("Runs", str(runs)),
    ]


def parameters_markdown(rows: Sequence[tuple[str, str]]) -> str:
    lines = ["| Parameter | Value |", "|:---|:---|"]
    lines += [f"| {k} | {v} |" for k, v in rows]
    return "\n".join(lines) + "\n"


def parameters_latex(rows: Sequence[tuple[str, str]]) -> str:
    def tex(text: str) -> str:
        return (
            latex_escape(text)
            .replace("°", r"$^\circ$")
            .replace("μ", r"$\mu$")
            .replace("λ", r"$\lambda$")
        )

    lines = [r"\begin{tabular}{ll}", r"\toprule", r"Parameter & Value \\", r"\midrule"]
    lines += [f"{tex(k)} & {tex(v)} \\\\" for k, v in rows]
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"
