"""The ``evomorph`` command as a package: each module registers its commands' parsers next to
their handlers, the console script and ``python -m evomorph.cli`` run `evomorph.cli.main`,
and ``render`` reads positionals after options through the parser class itself."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from evomorph.cli import build_parser
from evomorph.cli.parser import Parser

ROOT = Path(__file__).resolve().parents[1]

#: One command line per subcommand (and figure kind), and the module that handles it.
COMMANDS = {
    "evomorph.cli.body": ["describe b.json", "draw b.json o.png"],
    "evomorph.cli.terrain": ['terrain --spec {"kind":"plain"} t.npz'],
    "evomorph.cli.simulate": ["simulate r.json", "mjcf r.json"],
    "evomorph.cli.evolve": ["evolve --config c --condition a --seed 1 --out d"],
    "evomorph.cli.check_config": ["check-config c.yaml"],
    "evomorph.cli.analysis": [
        "aggregate --run a 1 0 h --out-runs r --out-progression p",
        "stats --runs r --conditions a b --out-csv c --out-md m --out-tex t",
        "compare-paper --stats s --conditions a b --out-csv c --out-md m",
        "ablation --arm x r --conditions a b --out-csv c --out-md m --out-figure o.png",
        "qualitative --run a 1 f b --out-csv c --out-md m",
        "validity --flagged f --out-csv c --out-md m",
    ],
    "evomorph.cli.figures": [
        "figures progression --progression p --conditions a --out o.png",
        "figures descriptor-progression --progression p --conditions a --out o.png",
        "figures descriptors --runs r --conditions a --out o.png",
        "figures best --best 1 f.json --out o.png",
        "figures environments --terrain plain t.npz --out o.png",
        "figures modules --out o.png",
        "figures parameters --out o.png --out-md m --out-tex t --population-size 2"
        " --offspring-size 1 --generations 1 --seconds 1 --runs 1 --target-angle-deg 60",
    ],
    "evomorph.cli.render": ["render r.json o.mp4", "view r.json"],
}


@pytest.mark.parametrize(
    ("module", "argv"), [(m, a) for m, argvs in COMMANDS.items() for a in argvs]
)
def test_each_command_is_handled_by_the_module_that_registers_it(module, argv) -> None:
    args = build_parser().parse_args(argv.split())
    assert args.func.__module__ == module


def test_every_command_is_listed() -> None:
    parser = build_parser()
    (sub,) = [a for a in parser._actions if a.dest == "command"]
    assert list(sub.choices) == [
        "describe", "draw", "terrain", "simulate", "mjcf", "evolve", "check-config", "aggregate",
        "stats", "compare-paper", "ablation", "qualitative", "validity", "figures", "render",
        "view",
    ]  # fmt: skip
    assert {argv.split()[0] for argvs in COMMANDS.values() for argv in argvs} == set(sub.choices)


def test_render_reads_positionals_after_options_and_no_parser_changes_class() -> None:
    args = build_parser().parse_args(["render", "a.json", "--size", "8x6", "b.json", "out.png"])
    assert args.paths == ["a.json", "b.json", "out.png"] and args.size == "8x6"
    # a parser that is not intermixed keeps argparse's order: a positional after the options
    parser = Parser(prog="x")
    parser.add_argument("paths", nargs="*")
    parser.add_argument("--size")
    with pytest.raises(SystemExit):
        parser.parse_args(["a", "--size", "1", "b"])
    mixed = Parser(prog="x", intermixed=True)
    mixed.add_argument("paths", nargs="*")
    mixed.add_argument("--size")
    assert mixed.parse_args(["a", "--size", "1", "b"]).paths == ["a", "b"]
    source = "\n".join(p.read_text() for p in (ROOT / "src" / "evomorph" / "cli").glob("*.py"))
    assert "__class__ =" not in source


def test_console_script_and_python_m_run_main() -> None:
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts == {"evomorph": "evomorph.cli:main"}
    done = subprocess.run(
        [sys.executable, "-m", "evomorph.cli", "--help"], capture_output=True, text=True
    )
    assert done.returncode == 0 and "check-config" in done.stdout
