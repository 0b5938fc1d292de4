"""Start-up: help, the version and every refusal of bad arguments or paths come before the heavy imports.

Each case runs ``python -m genie_inr ...`` in a fresh interpreter and reads which heavy modules it
had imported when the command ended. No timings: what is checked is that torch, trimesh, SciPy,
scikit-image, matplotlib, VTK and viser were never imported.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest

from genie_inr.cli.main import build_parser

HEAVY = ("torch", "trimesh", "scipy", "skimage", "matplotlib", "viser", "pyvista", "vtk")

#: Runs the CLI as ``python -m genie_inr`` does, then writes its exit code and the heavy modules it imported.
PROBE = """
import json, runpy, sys
argv, report, heavy = json.loads(sys.argv[1]), sys.argv[2], json.loads(sys.argv[3])
sys.argv = ["genie-inr", *argv]
code = None
try:
    runpy.run_module("genie_inr", run_name="__main__")
except SystemExit as exc:
    code = exc.code
with open(report, "w") as f:
    json.dump({"code": code, "imported": sorted(m for m in heavy if m in sys.modules)}, f)
"""


def run_cli(argv: list[str], tmp_path: Path) -> tuple[int, list[str], str]:
    """Return the exit code, the heavy modules imported and the standard error of ``genie-inr ARGV``."""
    report = tmp_path / "report.json"
    done = subprocess.run(
        [sys.executable, "-c", PROBE, json.dumps(argv), str(report), json.dumps(HEAVY)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert report.exists(), done.stderr
    result = json.loads(report.read_text())
    return result["code"], result["imported"], done.stderr


def subcommands() -> list[list[str]]:
    """Return every subcommand's words: ``fit``, ..., ``study modes``, ..."""

    def choices(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
        nested = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        return dict(nested[0].choices) if nested else {}

    return [
        [name, *([study] if study else [])]
        for name, parser in choices(build_parser()).items()
        for study in (choices(parser) or [None])
    ]


@pytest.mark.parametrize("argv", [["--help"], ["--version"], *[[*words, "--help"] for words in subcommands()]])
def test_help_and_version_import_nothing_heavy(argv: list[str], tmp_path: Path) -> None:
    code, imported, stderr = run_cli(argv, tmp_path)
    assert (code, imported) == (0, []), stderr


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["fit", "sphere", "-o", "m.safetensors", "--lr", "nan"], "argument --lr: must be a finite number, got nan"),
        (["mesh", "bunny"], "the following arguments are required: -o/--output"),
        (["edit", "bunny", "--ridge", "-1", "-o", "e.safetensors"], "argument --ridge: must be in [0, 1e+06], got -1"),
        (["nosuchcommand"], "invalid choice: 'nosuchcommand'"),
        (["deform", "sphere", "--brush", "grab", "--center", "0,0,nan", "--out", "d"], "expected finite numbers"),
    ],
)
def test_argument_errors_import_nothing_heavy(argv: list[str], message: str, tmp_path: Path) -> None:
    code, imported, stderr = run_cli(argv, tmp_path)
    assert (code, imported) == (2, []), stderr
    assert message in stderr


@pytest.mark.parametrize(
    "argv",
    [
        ["mesh", "missing.safetensors", "-o", "out.ply"],
        ["modes", "missing.safetensors"],
        ["edit", "missing.safetensors", "--amplitudes", "0=0.01", "-o", "e.safetensors"],
        ["view", "missing.safetensors"],
        ["study", "modes", "missing.safetensors"],
        ["study", "in-span", "bunny", "missing.safetensors"],
    ],
)
def test_missing_checkpoints_are_refused_before_torch(argv: list[str], tmp_path: Path) -> None:
    code, imported, stderr = run_cli(argv, tmp_path)
    assert (code, imported) == (2, []), stderr
    assert stderr.strip() == "genie-inr: error: checkpoint file not found: missing.safetensors"


def test_an_output_over_its_input_is_refused_before_torch(tmp_path: Path) -> None:
    (tmp_path / "in.ply").write_text("ply\n")
    code, imported, stderr = run_cli(["metrics", "in.ply", "sphere", "--json", "in.ply"], tmp_path)
    assert (code, imported) == (2, []), stderr
    assert "genie-inr: error:" in stderr


def test_a_command_that_runs_imports_what_it_needs(tmp_path: Path) -> None:
    """The probe sees the imports of a command that gets to work (so the cases above can fail)."""
    code, imported, stderr = run_cli(["mesh", "bunny", "-o", "bunny.ply", "--resolution", "8"], tmp_path)
    assert code == 0, stderr
    assert {"torch", "skimage"} <= set(imported)
    assert (tmp_path / "bunny.ply").is_file()


def test_import_genie_inr_loads_no_viewer_rendering_or_studies() -> None:
    probe = (
        "import sys, genie_inr; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('matplotlib', 'viser', 'vtk', 'pyvista', 'torch', 'trimesh') "
        "or m.startswith(('genie_inr.view', 'genie_inr.render', 'genie_inr.studies'))))"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, timeout=600)
    assert done.stdout.strip() == "[]"
