"""One flag per meaning: shared definitions, --device on every compute command, and the deprecated spellings."""

from __future__ import annotations

import argparse
import inspect

import pytest
import torch
from subcommand_parsers import subcommand_parsers

from genie_inr.cli import build_parser, main
from genie_inr.cli.arguments import field_default, field_help
from genie_inr.design import DesignSpace
from genie_inr.edit import DEFAULT_DRAG_RADIUS
from genie_inr.sampling import DEFAULT_GRAM_SAMPLES
from genie_inr.studies import ComparisonConfig, ConstrainedStudyConfig
from genie_inr.training import PRESETS, FitConfig
from genie_inr.view.strokes import StrokeSettings

#: Every command that trains or evaluates a network, with the fewest arguments it parses with.
COMPUTE_COMMANDS = {
    "fit": ["fit", "sphere", "-o", "{out}/m.safetensors"],
    "mesh": ["mesh", "{out}/m.safetensors", "-o", "{out}/m.ply"],
    "lift": ["lift", "{out}/m.safetensors", "--cells", "3", "-o", "{out}/l.safetensors"],
    "modes": ["modes", "{out}/m.safetensors"],
    "edit": ["edit", "{out}/m.safetensors", "--amplitudes", "1=0.01", "-o", "{out}/e.safetensors"],
    "view": ["view", "{out}/m.safetensors"],
    "demo": ["demo", "--out", "{out}/demo"],
    "study stability": ["study", "stability", "bunny", "--out", "{out}/s"],
    "study modes": ["study", "modes", "bunny", "--out", "{out}/s"],
    "study in-span": ["study", "in-span", "--out", "{out}/s"],
    "study enrichment": ["study", "enrichment", "--out", "{out}/s"],
    "study external": ["study", "external", "--out", "{out}/s"],
    "study architectures": ["study", "architectures", "--out", "{out}/s"],
    "study compare": ["study", "compare", "bunny", "--targets", "ear-edits", "--out", "{out}/s"],
    "study constrained": ["study", "constrained", "--out", "{out}/s"],
    "study lifted": ["study", "lifted", "bunny", "--out", "{out}/s"],
}


def _option(parser: argparse.ArgumentParser, flag: str) -> argparse.Action | None:
    return next((a for a in parser._actions if flag in a.option_strings), None)


def test_every_compute_command_and_only_those_take_device_with_default_auto():
    commands = subcommand_parsers(build_parser())
    with_device = {name for name, p in commands.items() if _option(p, "--device") is not None}
    assert with_device == set(COMPUTE_COMMANDS)
    assert {_option(commands[name], "--device").default for name in with_device} == {"auto"}


@pytest.mark.parametrize("flag", ["--head", "--seed", "--memory-budget", "--json"])
def test_shared_options_have_one_default_everywhere(flag):
    defaults = {
        name: _option(p, flag).default
        for name, p in subcommand_parsers(build_parser()).items()
        if _option(p, flag) is not None
    }
    assert len(defaults) >= 2
    expected = {"--head": {0}, "--seed": {0}, "--memory-budget": {2.0}, "--json": {None}}[flag]
    assert set(defaults.values()) == expected


@pytest.mark.skipif(torch.cuda.is_available(), reason="needs a machine without CUDA")
@pytest.mark.parametrize("command", sorted(COMPUTE_COMMANDS))
def test_device_cuda_without_a_gpu_is_one_line_and_exit_2_with_nothing_written(command, tmp_path, capsys):
    argv = [a.format(out=tmp_path) for a in COMPUTE_COMMANDS[command]] + ["--device", "cuda"]
    assert main(argv) == 2
    captured = capsys.readouterr()
    expected = "genie-inr: error: --device: device 'cuda' asked for, but no CUDA device is available"
    assert captured.err.startswith(expected)
    assert len(captured.err.splitlines()) == 1
    assert captured.out == ""
    assert list(tmp_path.iterdir()) == []


#: (old command line, new command line): each pair must parse to the same values.
RENAMED = [
    (["modes", "m", "--k", "7"], ["modes", "m", "--num-modes", "7"]),
    (["modes", "m", "--render-modes", "4,5"], ["modes", "m", "--modes", "4,5"]),
    (["study", "stability", "m", "--scale", "cpu"], ["study", "stability", "m", "--scale", "quick"]),
    (["study", "enrichment", "--scale", "cpu"], ["study", "enrichment", "--scale", "quick"]),
    (["study", "architectures", "--scale", "cpu"], ["study", "architectures", "--scale", "quick"]),
]


def test_every_flag_has_one_meaning_across_commands():
    """A flag (or an old spelling of one) stores into the same destination in every command that takes it."""
    meanings: dict[str, set[str]] = {}
    for parser in subcommand_parsers(build_parser()).values():
        for action in parser._actions:
            for flag in [*action.option_strings, *getattr(action, "old_spellings", ())]:
                meanings.setdefault(flag, set()).add(action.dest)
    assert {flag: dests for flag, dests in meanings.items() if len(dests) > 1} == {}
    assert meanings["--solver"] == {"solver"} and "--method" in meanings and "--samples" in meanings


def _parsed(argv: list[str]) -> dict[str, object]:
    return {k: v for k, v in vars(build_parser().parse_args(argv)).items() if k != "run"}


@pytest.mark.parametrize(("old", "new"), RENAMED, ids=[" ".join(o[:3]) for o, _ in RENAMED])
def test_old_spellings_parse_as_the_new_ones_with_one_deprecation_line(old, new, capsys):
    assert _parsed(new) == _parsed(old)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("genie-inr: warning: ") and "deprecated" in err[0]
    old_flag = next(a for a in old if a not in new)
    assert old_flag in err[0] or f"--scale {old_flag}" in err[0]


def test_old_spellings_are_left_out_of_help_but_named_in_it(capsys):
    assert main(["modes", "--help"]) == 0  # --help: main returns the exit code
    out = " ".join(capsys.readouterr().out.split())
    assert "--num-modes K" in out and "--k K" not in out and "formerly --k (deprecated)" in out


def test_deprecated_spelling_works_end_to_end(capsys):
    assert main(["modes", "bunny", "--k", "3", "--n", "2000"]) == 0
    captured = capsys.readouterr()
    assert "top-3 modes explain" in captured.out
    assert "--k is deprecated" in captured.err and "use --num-modes" in captured.err


def test_config_help_comes_from_the_dataclass_docstrings_and_defaults(capsys):
    assert main(["study", "compare", "--help"]) == 0  # --help: main returns the exit code
    out = " ".join(capsys.readouterr().out.split())
    assert (
        field_help(ComparisonConfig, "surface_points")
        == "M, surface points of the boundary-sensitivity methods (default 4000)"
    )
    assert "M, surface points of the boundary-sensitivity methods (default 4000)" in out
    assert (
        field_default(ComparisonConfig, "edit_samples") == 50_000
        and "N, the shared sample points (default 50000)" in out
    )
    assert main(["fit", "--help"]) == 0  # --help: main returns the exit code
    out = " ".join(capsys.readouterr().out.split())
    steps = ", ".join(f"{name} {preset.config.steps}" for name, preset in PRESETS.items())
    assert f"Number of Adam steps (one batch each) (default the preset's: {steps})" in out
    eikonal = "Weight of the eikonal term mean (|grad f| - 1)^2 per head; 0 turns it off"
    assert f"{eikonal} (default {FitConfig.eikonal_weight})" in out


def test_point_values_may_start_with_a_minus_sign(capsys):
    parser = build_parser()
    edit = parser.parse_args(["edit", "m.safetensors", "--drag", "-0.1,0.8,0:-.1,0.9,0", "-o", "e.safetensors"])
    assert edit.drag == ["-0.1,0.8,0:-.1,0.9,0"]
    deform = ["deform", "m.safetensors", "--brush", "grab", "--center", "-.2,0,0", "--move", "-0.05,0,0"]
    brush = parser.parse_args([*deform, "--out", "d.ply"])
    assert brush.center == (-0.2, 0.0, 0.0) and brush.move == (-0.05, 0.0, 0.0)
    assert main(["edit", "m.safetensors", "--drag", "--radius", "0.1", "-o", "e.safetensors"]) == 2  # still a flag
    assert "argument --drag: expected one argument" in capsys.readouterr().err


def test_the_gram_sample_count_and_the_drag_radius_have_one_default():
    parser = build_parser()
    assert parser.parse_args(["modes", "m.safetensors"]).n == DEFAULT_GRAM_SAMPLES
    # edit resolves None to the same N for a plain model (modes and edit build the same Gram), half for a lifted one
    assert parser.parse_args(["edit", "m.safetensors", "-o", "e.safetensors"]).n is None
    assert parser.parse_args(["space", "m.safetensors", "-o", "s.safetensors"]).n == DEFAULT_GRAM_SAMPLES
    assert inspect.signature(DesignSpace).parameters["n"].default == DEFAULT_GRAM_SAMPLES
    assert StrokeSettings().radius == ConstrainedStudyConfig().radius == DEFAULT_DRAG_RADIUS
    constrained = parser.parse_args(["study", "constrained", "--out", "s"])
    assert constrained.resolution == ConstrainedStudyConfig().resolution
