"""The command-line interface."""

from genie_inr.cli.main import build_parser, main

__all__ = ["build_parser", "main"]
