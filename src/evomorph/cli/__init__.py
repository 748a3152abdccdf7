"""The ``evomorph`` command: parses arguments and calls the package; nothing else.

Each module registers its commands' parsers next to their handlers: `body` (describe, draw),
`terrain`, `simulate`, `evolve`, `check_config`, `analysis` (aggregate, stats,
compare-paper, ablation), `figures` (figures KIND), `render` (render, view); `parser` holds the
parser class and the bounded number types, `options` the flags several commands share.

Every subcommand exits with status 2 and one line on stderr for bad input (a bad flag too:
every number a flag takes is held to the bounds of `evomorph.limits`, as the config key it
stands for) and for a file that cannot be written (docs/failure_modes.md); with 130 on Ctrl-C
(SIGINT) and 143 on SIGTERM, each with one line.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from types import FrameType

from evomorph.cli import analysis, body, check_config, evolve, figures, render, simulate, terrain
from evomorph.cli.parser import Parser, one_line
from evomorph.errors import InputError
from evomorph.files import check_output_file

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The parser of every ``evomorph`` command, in the order of ``evomorph --help``."""
    parser = Parser(
        prog="evomorph",
        description="Evolve modular robots (CPPN-NEAT), simulate them in MuJoCo, compare bodies.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in (body, terrain, simulate, evolve, check_config, analysis, figures, render):
        module.add_parsers(sub)
    return parser


#: The arguments that name output files (``evolve --out`` is a folder).
_OUTPUT_ARGS = ("out", "out_runs", "out_progression", "out_csv", "out_md", "out_tex", "out_figure")


def _check_outputs(args: argparse.Namespace) -> None:
    """Before any work: no output file may be an existing folder."""
    if args.command == "evolve":
        return
    outputs = [getattr(args, name, None) for name in _OUTPUT_ARGS]
    if args.command == "render" and len(args.paths) >= 2:
        outputs.append(args.paths[-1])
    for out in outputs:
        for path in out if isinstance(out, list) else [out]:
            if path is not None:
                check_output_file(path)


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill``, SLURM at the end of a job's time), raised in the main thread where
    Ctrl-C raises `KeyboardInterrupt`: the same clean-up runs (workers stopped, temporaries
    removed)."""


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated


@contextmanager
def _sigterm_raises() -> Iterator[None]:
    """SIGTERM raises `Terminated` during the block (in the main thread only: elsewhere a
    handler cannot be set)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _resume(args: argparse.Namespace) -> str:
    """What ends the line of an interrupted command: how to go on (an evolution run resumes)."""
    return "; resume with the same command" if args.command == "evolve" else ""


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand. Bad input, and a file that cannot be read or written (disk full,
    read-only folder), end with exit status 2 and one line on stderr naming the file; an
    interrupt (Ctrl-C) with status 130, SIGTERM with status 143 (128 + 15, what a shell
    reports for a process that the signal killed)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0), or a bad flag (2, its one line already printed)
        return exc.code if isinstance(exc.code, int) else 2
    func: Callable[[argparse.Namespace], int | None] = args.func
    prefix = f"evomorph {args.command}: error:"
    try:
        with _sigterm_raises():
            _check_outputs(args)
            return int(func(args) or 0)
    except Terminated:
        print(f"evomorph {args.command}: terminated{_resume(args)}", file=sys.stderr)
        return 128 + signal.SIGTERM
    except InputError as exc:
        print(f"{prefix} {one_line(str(exc))}", file=sys.stderr)
        return 2
    except OSError as exc:  # one not mapped where it arose: still one line naming the file
        where = f"{exc.filename}: " if exc.filename is not None else ""
        reason = exc.strerror or str(exc)
        print(f"{prefix} {one_line(where + reason)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"evomorph {args.command}: interrupted{_resume(args)}", file=sys.stderr)
        return 128 + signal.SIGINT
