"""Every parser of the ``genie-inr`` command line, by its words, for the CLI tests that read the parsers."""

from __future__ import annotations

import argparse


def subcommand_parsers(parser: argparse.ArgumentParser, prefix: str = "") -> dict[str, argparse.ArgumentParser]:
    """Return {"fit": its parser, ..., "study": ..., "study modes": ...}: every subcommand under ``parser``."""
    found = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found[f"{prefix}{name}"] = sub
                found.update(subcommand_parsers(sub, f"{prefix}{name} "))
    return found
