"""``genie-inr study NAME``: the paper's studies, each writing report.md, figures and results.json.

Each study's CLI lives in its own ``study_*`` module exposing ``HELP``, ``add_arguments(parser)``
and ``run(args)``; this module only registers them.
"""

from __future__ import annotations

import argparse

from genie_inr.cli import (
    study_architectures,
    study_compare,
    study_constrained,
    study_enrichment,
    study_external,
    study_in_span,
    study_lifted,
    study_modes,
    study_stability,
)
from genie_inr.cli.command_table import COMMAND_HELP

STUDIES = {
    "stability": study_stability,
    "modes": study_modes,
    "in-span": study_in_span,
    "enrichment": study_enrichment,
    "external": study_external,
    "architectures": study_architectures,
    "compare": study_compare,
    "constrained": study_constrained,
    "lifted": study_lifted,
}


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "study",
        help=COMMAND_HELP["study"],
        description="Reproduce a study of the paper; each writes report.md, PNG figures and results.json to --out.",
    )
    studies = p.add_subparsers(dest="study", metavar="STUDY", required=True)
    for name, module in STUDIES.items():
        q = studies.add_parser(name, help=module.HELP, description=module.__doc__)
        module.add_arguments(q)
        q.set_defaults(run=module.run)
