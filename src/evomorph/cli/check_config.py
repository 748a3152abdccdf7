"""``evomorph check-config``: a study file read and checked as the workflow reads it."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from evomorph.files import dumps_json

if TYPE_CHECKING:
    from evomorph.cli.parser import Subparsers


def add_parsers(sub: Subparsers) -> None:
    """Register ``check-config``."""
    p = sub.add_parser(
        "check-config",
        help="check a study config as the workflow does (strict YAML, every check a job would "
        "make) and print a summary",
    )
    p.add_argument("config", metavar="CONFIG.yaml")
    p.set_defaults(func=_check_config)


def _check_config(args: argparse.Namespace) -> None:
    from evomorph.config import load_study_config

    study = load_study_config(args.config)
    summary = {
        "config": args.config,
        "conditions": list(study.conditions),
        "seeds": list(study.seeds),
        "runs": len(study.conditions) * len(study.seeds),
        "experiments": list(study.experiments),
    }
    print(dumps_json(summary))
