"""The argument parser of every ``evomorph`` command (one-line errors, exit status 2) and the
argparse types of its numbers (each held to the bounds of the config key it stands for)."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, NoReturn

from evomorph import limits

if TYPE_CHECKING:
    #: What ``add_subparsers`` returns: each command module registers its parsers on it.
    Subparsers = argparse._SubParsersAction[argparse.ArgumentParser]


def one_line(text: str) -> str:
    """``text`` on one line: every line break (also \\r, \\u2028, ...) becomes a space."""
    return " ".join(text.splitlines())


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (``evomorph CMD: error: ...``), exit 2.

    ``intermixed=True`` (``sub.add_parser(..., intermixed=True)``): positionals may come after
    options (``ROBOT --size WxH OUT``), as `argparse.ArgumentParser.parse_intermixed_args`
    reads them."""

    def __init__(self, *args: Any, intermixed: bool = False, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._intermixed = intermixed
        self._mixing = False

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n")

    def parse_known_args(  # type: ignore[override]  # typeshed's overloads; one signature here
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> tuple[argparse.Namespace, list[str]]:
        # parse_known_intermixed_args calls parse_known_args itself: the plain one, then.
        if not self._intermixed or self._mixing:
            return super().parse_known_args(args, namespace)
        self._mixing = True
        try:
            return self.parse_known_intermixed_args(args, namespace)
        finally:
            self._mixing = False


def _bound(bound: str | limits.Bound) -> limits.Bound:
    return limits.BOUNDS[bound] if isinstance(bound, str) else bound


def number(bound: str | limits.Bound) -> Callable[[str], float]:
    """An argparse type: a number within ``bound`` (an `evomorph.limits.BOUNDS` key, so a flag
    obeys the bounds of the config key it stands for, or a `evomorph.limits.Bound`)."""
    b = _bound(bound)
    assert not b.integer, f"{b.key} bounds an integer: use integer()"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        _check_allowed(b, text, value)
        return value

    parse.__name__ = "number"
    return parse


def integer(bound: str | limits.Bound) -> Callable[[str], int]:
    """An argparse type: an integer within ``bound`` (an integer bound, see `number`)."""
    b = _bound(bound)
    assert b.integer, f"{b.key} bounds a real number: use number()"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        _check_allowed(b, text, value)
        return value

    parse.__name__ = "integer"
    return parse


def _check_allowed(b: limits.Bound, text: str, value: float) -> None:
    if not b.allows(value):
        raise argparse.ArgumentTypeError(f"{text} is not allowed; allowed: {b.describe()}")


#: Flags that take a count or an index: integers >= 1.
COUNT = integer(limits.Bound(key="count", integer=True, low=1))
#: Random seeds: integers >= 0.
SEED = integer("seeds[*]")
