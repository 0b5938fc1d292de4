"""Every command's help comes from its config: each argument names the config field it was declared from, its help
is that field's docstring (and default), and its default is the field's.

``genie_inr.cli.arguments`` notes the field on each argparse action it adds (``action.config_field``); an argument
written by hand has none, and an edited help or default no longer matches its field.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import pytest
from subcommand_parsers import subcommand_parsers

from genie_inr.cli.arguments import (
    add_config_argument,
    add_config_option,
    field_default,
    field_doc,
    field_has_default,
    field_help,
)
from genie_inr.cli.main import build_parser

#: Actions argparse writes itself: --help, --version and the subcommand groups.
EXEMPT = (argparse._HelpAction, argparse._VersionAction, argparse._SubParsersAction)

ROOT = build_parser()
PARSERS = {"genie-inr": ROOT, **{f"genie-inr {name}": p for name, p in subcommand_parsers(ROOT).items()}}


def declared(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if not isinstance(a, EXEMPT)]


def name(action: argparse.Action) -> str:
    return "/".join(action.option_strings) or action.dest


def hand_written(parser: argparse.ArgumentParser) -> list[str]:
    """Return the arguments of ``parser`` declared without a config field."""
    return [name(a) for a in declared(parser) if not hasattr(a, "config_field")]


def expected_help(action: argparse.Action) -> str:
    """Return the help the action's config field makes, with the notes of its deprecated spellings."""
    cls, field = action.config_field
    text = field_help(cls, field, action.config_default_text)
    if getattr(action, "old_spellings", ()):
        text += f"; formerly {', '.join(action.old_spellings)} (deprecated)"
    for old, new in getattr(action, "renamed_choices", {}).items():
        text += f"; {old} is the deprecated name of {new}"
    return text


def help_mismatches(parser: argparse.ArgumentParser) -> dict[str, tuple[str | None, str]]:
    """Return {argument: (its help, its field's)} where the two differ."""
    found = {}
    for action in declared(parser):
        if hasattr(action, "config_field") and action.help != expected_help(action):
            found[name(action)] = (action.help, expected_help(action))
    return found


def default_mismatches(parser: argparse.ArgumentParser) -> dict[str, tuple[object, object]]:
    """Return {argument: (its default, its field's)} where the two differ; an argument declared with a
    ``default_text`` defers to the library and is not compared, one whose field has no default must be given."""
    found: dict[str, tuple[object, object]] = {}
    for action in declared(parser):
        if not hasattr(action, "config_field") or action.config_default_text is not None:
            continue
        cls, field = action.config_field
        if not field_has_default(cls, field):
            if action.option_strings and not action.required:
                found[name(action)] = (action.default, "a required option")
        elif action.default != field_default(cls, field):
            found[name(action)] = (action.default, field_default(cls, field))
    return found


@pytest.mark.parametrize("command", PARSERS)
def test_every_argument_of_every_command_is_declared_from_a_config_field(command):
    assert hand_written(PARSERS[command]) == []


@pytest.mark.parametrize("command", PARSERS)
def test_an_arguments_help_is_its_config_fields_docstring_and_default(command):
    assert help_mismatches(PARSERS[command]) == {}


@pytest.mark.parametrize("command", PARSERS)
def test_an_arguments_default_is_its_config_fields_default(command):
    assert default_mismatches(PARSERS[command]) == {}


def test_every_command_is_checked():
    assert len(PARSERS) >= 24 and "genie-inr study lifted" in PARSERS
    assert sum(len(declared(p)) for p in PARSERS.values()) > 250


@dataclass(frozen=True, kw_only=True)
class _Shared:
    count: int = 3
    """How many {mesh.HALVINGS} halvings."""
    label: str = "base"
    """The shared label; 100% of it."""


@dataclass(frozen=True, kw_only=True)
class _Command(_Shared):
    count: int = _Shared.count
    label: str = "command"
    """The command's own label."""
    path: str
    """A file to read."""


def test_a_field_docstring_is_inherited_unless_the_config_declares_its_own():
    from genie_inr.mesh.defaults import HALVINGS

    assert field_doc(_Command, "count") == field_doc(_Shared, "count") == f"How many {HALVINGS} halvings"
    assert field_doc(_Command, "label") == "The command's own label"
    assert field_help(_Shared, "label") == "The shared label; 100%% of it (default base)"  # argparse's % escaped
    assert field_help(_Command, "path") == "A file to read" and not field_has_default(_Command, "path")
    assert field_help(_Command, "count", "the library's") == f"How many {HALVINGS} halvings (default the library's)"


def test_hand_written_edited_and_misdefaulted_arguments_are_found():
    parser = argparse.ArgumentParser()
    add_config_argument(parser, _Command, "path")
    add_config_option(parser, "--count", _Command, "count", type=int)
    edited = add_config_option(parser, "--label", _Command, "label")
    edited.help = "edited by hand"
    add_config_option(parser, "--other-count", _Shared, "count", type=int, default=7)
    parser.add_argument("--written", default=1, help="written by hand")
    assert hand_written(parser) == ["--written"]
    assert help_mismatches(parser) == {"--label": ("edited by hand", "The command's own label (default command)")}
    assert default_mismatches(parser) == {"--other-count": (7, 3)}
