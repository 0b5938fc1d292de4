"""The CLI builds the parser of the command it is asked for alone: the same options, and no other command's module."""

import json
import subprocess
import sys

import pytest
from subcommand_parsers import subcommand_parsers

from genie_inr.cli.command_table import COMMANDS
from genie_inr.cli.main import build_parser, command_word


def _actions(parser):
    return [(a.dest, tuple(a.option_strings), repr(a.default), a.help) for a in parser._actions]


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_command_parsed_alone_has_the_options_of_the_whole_parser(name):
    whole, alone = subcommand_parsers(build_parser()), subcommand_parsers(build_parser(name))
    mine = sorted(k for k in whole if k == name or k.startswith(f"{name} "))
    assert sorted(k for k in alone if k == name or k.startswith(f"{name} ")) == mine
    for key in mine:
        assert _actions(alone[key]) == _actions(whole[key])


def test_the_top_level_help_lists_every_command_with_its_line(monkeypatch):
    monkeypatch.setenv("COLUMNS", "400")  # one line per command: argparse wraps to the terminal's width
    whole, bare = build_parser().format_help(), build_parser(None).format_help()
    assert bare == whole
    lines = [" ".join(line.split()) for line in bare.splitlines()]
    for name, (_, summary) in COMMANDS.items():
        assert f"{name} {summary}" in lines


@pytest.mark.parametrize(
    ("argv", "word"),
    [
        (["mesh", "bunny", "-o", "x.ply"], "mesh"),
        (["--threads", "2", "-v", "edit", "--help"], "edit"),
        (["--threads=2", "study", "lifted"], "study"),
        (["--help"], None),
        (["bogus", "mesh"], None),
        ([], None),
    ],
)
def test_the_command_word_is_the_first_word_past_the_top_level_options(argv, word):
    assert command_word(argv) == word


PROBE = """
import json, runpy, sys
sys.argv = ["genie-inr", *json.loads(sys.argv[1])]
try:
    runpy.run_module("genie_inr", run_name="__main__")
except SystemExit:
    pass
print(json.dumps(sorted(m for m in sys.modules if m.startswith("genie_inr.cli.") and m.endswith("_command"))))
"""


@pytest.mark.parametrize(("argv", "expected"), [(["--help"], []), (["mesh", "--help"], ["genie_inr.cli.mesh_command"])])
def test_a_parse_imports_only_the_module_of_its_command(argv, expected, tmp_path):
    done = subprocess.run(
        [sys.executable, "-c", PROBE, json.dumps(argv)], capture_output=True, text=True, cwd=tmp_path, timeout=300
    )
    assert json.loads(done.stdout.strip().splitlines()[-1]) == expected
