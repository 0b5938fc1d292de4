"""mkdocs hook: the command-line reference, written from ``genie_inr.cli``'s own argparse parsers at build time.

``docs/reference/cli.md`` holds the marker ``<!-- cli-reference -->``; this hook replaces it with one section per
command (``genie-inr fit``, ``genie-inr study stability``, ...): its description, its usage line and a table of
its arguments, read from :func:`genie_inr.cli.main.build_parser`. The page cannot drift from the parser, because
it is the parser.
"""

from __future__ import annotations

import argparse
import html
import os
import re
import sys
from pathlib import Path

MARKER = "<!-- cli-reference -->"
PAGE = "reference/cli.md"
SRC = Path(__file__).resolve().parents[2] / "src"


def _cell(text: str) -> str:
    """Return ``text`` safe inside a Markdown table cell: one line, pipes and angle brackets escaped."""
    text = html.escape(" ".join(text.split()), quote=False)
    return text.replace("|", "\\|").replace("*", "\\*").replace("_", "\\_")


def _code(text: str) -> str:
    """Return ``text`` as inline code inside a table cell (pipes escaped; nothing else is interpreted there)."""
    return "`" + text.replace("|", "\\|") + "`"


def _sub_actions(parser: argparse.ArgumentParser) -> list[argparse._SubParsersAction]:
    return [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]


def _argument_rows(parser: argparse.ArgumentParser) -> list[str]:
    formatter = parser._get_formatter()
    rows = []
    for action in parser._actions:
        if isinstance(action, (argparse._SubParsersAction, argparse._HelpAction)) or action.help == argparse.SUPPRESS:
            continue
        if action.option_strings:
            names = ", ".join(action.option_strings)
            if action.nargs != 0:
                names += " " + formatter._format_args(action, formatter._get_default_metavar_for_optional(action))
        else:
            names = formatter._format_args(action, formatter._get_default_metavar_for_positional(action))
        meaning = formatter._expand_help(action) if action.help else ""
        if action.required and action.option_strings:
            meaning = "required; " + meaning
        rows.append(f"| {_code(names)} | {_cell(meaning)} |")
    return rows


def _section(parser: argparse.ArgumentParser, name: str, summary: str, level: int) -> list[str]:
    lines = [f"{'#' * level} `{name}`", ""]
    description = parser.description or summary
    if description:
        lines += [html.escape(" ".join(description.split()), quote=False), ""]
    usage = parser.format_usage().strip()
    usage = re.sub(r"^usage: ", "", usage)
    lines += ["```text", usage, "```", ""]
    rows = _argument_rows(parser)
    if rows:
        lines += ["| argument | meaning |", "| --- | --- |", *rows, ""]
    for action in _sub_actions(parser):
        summaries = {choice.dest: choice.help or "" for choice in action._choices_actions}
        seen: set[int] = set()
        for sub_name, sub_parser in action.choices.items():
            if id(sub_parser) in seen:  # an alias of a command already shown
                continue
            seen.add(id(sub_parser))
            lines += _section(sub_parser, f"{name} {sub_name}", summaries.get(sub_name, ""), min(level + 1, 4))
    return lines


def cli_reference_markdown() -> str:
    """Return the Markdown of every ``genie-inr`` command, from the parser the CLI itself builds."""
    if str(SRC) not in sys.path:
        sys.path.insert(0, str(SRC))
    from genie_inr.cli.main import build_parser

    columns = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "110"  # argparse wraps usage lines at the terminal's width: make the page one width
    try:
        parser = build_parser()
        parser.prog = "genie-inr"
        top = _section(parser, "genie-inr", parser.description or "", 2)
    finally:
        if columns is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = columns
    return "\n".join(top) + "\n"


def on_page_markdown(markdown: str, page, config, files) -> str:
    if page.file.src_uri != PAGE:
        return markdown
    if MARKER not in markdown:
        raise ValueError(f"{PAGE} has lost its marker {MARKER}")
    return markdown.replace(MARKER, cli_reference_markdown())
