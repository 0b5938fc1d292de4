"""What the CLI prints when it refuses: one line per error, bounded in length."""

from __future__ import annotations

import argparse
import sys
from typing import NoReturn

#: Longest error line printed; a longer message (a crafted file's value, say) is cut with "...".
MAX_MESSAGE_LENGTH = 400


def one_line(text: str, limit: int = MAX_MESSAGE_LENGTH) -> str:
    """Return ``text`` on one line (newlines and tabs become spaces), cut to ``limit`` characters."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


class OneLineErrorParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line (the error, and where to find help), exit 2."""

    def _get_values(self, action: argparse.Action, arg_strings: list[str]) -> object:
        # argparse drops a lone "--" given as an option's value (--lr=--) and stores [] unchecked.
        if action.option_strings and action.nargs is None and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings)}: expected a value, got '--'")
        return super()._get_values(action, arg_strings)

    def error(self, message: str) -> NoReturn:
        print(f"genie-inr: error: {one_line(message)} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)
