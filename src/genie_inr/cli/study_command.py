"""``genie-inr study NAME``: paper-style studies, one sub-subcommand each.

Each study is a module with ``add_arguments(parser)`` and ``run(args)``; adding one is one entry
in :data:`STUDIES`.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

from genie_inr.cli import study_architectures

#: study name -> (help, add_arguments, run)
STUDIES: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], None]]] = {
    "architectures": (
        "fit and edit each architecture at a matched budget: which is most editable",
        study_architectures.add_arguments,
        study_architectures.run,
    ),
}


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("study", help="run a study and write its report", description="Run a study; see NAME --help.")
    studies = p.add_subparsers(dest="study", metavar="NAME", required=True)
    for name, (help_text, add_arguments, run) in STUDIES.items():
        q = studies.add_parser(name, help=help_text, description=help_text[0].upper() + help_text[1:] + ".")
        add_arguments(q)
        q.set_defaults(run=run)
