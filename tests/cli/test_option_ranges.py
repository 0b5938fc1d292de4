"""Every numeric option of every subcommand has a range from the one table, and the range types hold."""

from __future__ import annotations

import argparse
import importlib
import math

import pytest

from genie_inr.cli.command_table import COMMANDS
from genie_inr.cli.main import build_parser
from genie_inr.cli.validation import (
    OPTION_RANGES,
    float_in_range,
    int_in_range,
    missing_option_ranges,
    numeric_actions,
    option_range,
    parse_index_list,
    positive_float,
    probability,
)
from genie_inr.errors import GenieInputError


def test_no_numeric_option_is_left_without_a_range():
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    # Build the raw parsers (before apply_option_ranges) to see the plain int/float types.
    for module, _ in COMMANDS.values():
        importlib.import_module(module).add_parser(sub)
    assert missing_option_ranges(parser) == []


def test_every_numeric_option_ends_up_ranged():
    for command, action in numeric_actions(build_parser()):
        assert action.type not in (int, float), f"{command} --{action.dest}"
        assert option_range(command, action.dest) is action.type


def test_table_entries_name_real_options():
    real = {(c, a.dest) for c, a in numeric_actions(build_parser())}
    commands = {c for c, _ in real}
    dests = {d for _, d in real}
    for command, entries in OPTION_RANGES.items():
        if command == "*":
            continue  # shared defaults may name options some subcommand adds later
        assert command in commands, command
        for dest in entries:
            assert dest in dests, (command, dest)


@pytest.mark.parametrize("text", ["nan", "inf", "-inf", "", "abc", "1e400"])
def test_floats_must_be_finite_numbers(text):
    with pytest.raises(argparse.ArgumentTypeError):
        float_in_range()(text)


def test_range_ends():
    assert int_in_range(2, 5)("5") == 5
    for bad in ("1", "6", "2.5", "1e3"):
        with pytest.raises(argparse.ArgumentTypeError):
            int_in_range(2, 5)(bad)
    with pytest.raises(argparse.ArgumentTypeError, match="must be positive"):
        positive_float()("0")
    assert positive_float()("1e-300") == 1e-300
    assert probability("1") == 1.0
    with pytest.raises(argparse.ArgumentTypeError, match=r"in \[0, 1\]"):
        probability("1.01")
    assert math.isclose(float_in_range(-1.0, 0.5, low_open=True)("0.5"), 0.5)
    with pytest.raises(argparse.ArgumentTypeError, match=r"\(-1, 0.5\]"):
        float_in_range(-1.0, 0.5, low_open=True)("-1")


def test_index_lists():
    assert parse_index_list("0, 3,2", "--x") == [0, 3, 2]
    for bad in ("", "a", "1,,2", "-1", "1.5"):
        with pytest.raises(GenieInputError, match="--x"):
            parse_index_list(bad, "--x")
