"""``genie-inr study NAME``: the paper-reproduction studies, one sub-subcommand per study."""

from __future__ import annotations

import argparse
from types import ModuleType

from genie_inr.cli import study_compare, study_external

#: Each study module exposes ``add_arguments(parser)`` and ``run(args)``; its docstring is the help.
STUDIES: dict[str, ModuleType] = {"external": study_external, "compare": study_compare}


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("study", help="run a paper-reproduction study", description="Run a study; write its report.")
    studies = p.add_subparsers(dest="study", metavar="STUDY", required=True)
    for name, module in STUDIES.items():
        summary = (module.__doc__ or name).strip().splitlines()[0]
        q = studies.add_parser(name, help=summary, description=summary)
        module.add_arguments(q)
        q.set_defaults(run=module.run)
