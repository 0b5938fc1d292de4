"""What the CLI prints when it refuses: one line per error, bounded in length."""

from __future__ import annotations

import argparse
import re
import sys
from typing import Any, NoReturn

#: Longest error line printed; a longer message (a crafted file's value, say) is cut with "...".
MAX_MESSAGE_LENGTH = 400
#: A command-line word that starts like a negative number is a value, not an option: a point such as
#: "-0.1,0.8,0" or a drag "-0.1,0.8,0:-0.1,0.9,0" (argparse itself takes only "-1" and "-0.5" for numbers).
NEGATIVE_VALUE = re.compile(r"^-\.?\d")


def one_line(text: str, limit: int = MAX_MESSAGE_LENGTH) -> str:
    """Return ``text`` on one line (newlines and tabs become spaces), cut to ``limit`` characters."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


class OneLineErrorParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line (the error, and where to find help), exit 2.

    Every word that starts like a negative number (:data:`NEGATIVE_VALUE`) is read as a value, so
    ``--drag "-0.1,0.8,0:-0.1,0.9,0"`` and ``--center -0.2,0,0`` work as written; its subcommands'
    parsers are of this class too.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_VALUE

    def _get_values(self, action: argparse.Action, arg_strings: list[str]) -> object:
        # argparse drops a lone "--" given as an option's value (--lr=--) and stores [] unchecked.
        if action.option_strings and action.nargs is None and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings)}: expected a value, got '--'")
        return super()._get_values(action, arg_strings)

    def error(self, message: str) -> NoReturn:
        print(f"genie-inr: error: {one_line(message)} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)
