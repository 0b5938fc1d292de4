"""One version, written once (genie_inr/version.py): the CLI, the package metadata, checkpoints and the citation
file all report it; and every file of the package is declared as package data, so the wheel holds it."""

from __future__ import annotations

import fnmatch
import importlib.metadata
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from genie_inr import __version__
from genie_inr.checkpoint import Checkpoint, load_checkpoint, save_checkpoint
from genie_inr.checkpoint.safetensors_header import read_safetensors_header

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "genie_inr"


def test_the_cli_the_metadata_and_a_checkpoint_report_the_one_version(tmp_path, tiny_model):
    printed = subprocess.run(
        [sys.executable, "-m", "genie_inr", "--version"], capture_output=True, text=True, timeout=120, check=True
    ).stdout
    assert printed == f"genie-inr {__version__}\n"
    installed = importlib.metadata.version("genie-inr")
    assert installed == __version__, (
        f"the installed metadata says {installed}, genie_inr/version.py {__version__}: reinstall "
        '(pip install -e ".[dev]" -c constraints.txt)'
    )
    path = save_checkpoint(tmp_path / "m.safetensors", Checkpoint(tiny_model))
    assert read_safetensors_header(path).metadata["package_version"] == __version__
    assert load_checkpoint(path).package_version == __version__


def test_a_checkpoint_saved_again_records_the_version_that_wrote_it(tmp_path, tiny_model):
    old = save_checkpoint(tmp_path / "old.safetensors", Checkpoint(tiny_model, package_version="0.0.1"))
    assert read_safetensors_header(old).metadata["package_version"] == __version__
    loaded = load_checkpoint(old)
    loaded.package_version = "0.0.1"  # as read from a file an older release wrote
    again = save_checkpoint(tmp_path / "again.safetensors", loaded)
    assert read_safetensors_header(again).metadata["package_version"] == __version__


def test_the_version_is_written_in_version_py_only():
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert 'dynamic = ["version"]' in pyproject
    assert 'version = { attr = "genie_inr.version.__version__" }' in pyproject
    assert "\nversion =" not in pyproject.split("[tool.setuptools.dynamic]")[0]


def test_the_citation_file_cites_this_version_and_the_paper():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert cff["cff-version"] == "1.2.0"
    assert cff["version"] == __version__
    assert {"message", "title", "authors", "type", "license", "repository-code"} <= cff.keys()
    paper = cff["preferred-citation"]
    assert paper["type"] == "article"
    assert paper["title"] == "GENIE: Gram-Eigenmode INR Editing with Closed-Form Geometry Updates"
    assert [a["family-names"] for a in paper["authors"]] == ["Karki", "Krishnamurthy", "Ganapathysubramanian"]


def test_the_changelog_has_a_section_for_this_version():
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert "## [Unreleased]" in changelog
    assert f"## [{__version__}] - " in changelog


def test_every_data_file_of_the_package_is_declared_package_data():
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    globs = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]["package-data"]
    data = [
        p.relative_to(PACKAGE).as_posix()
        for p in PACKAGE.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".py", ".pyc")
    ]
    assert data, "the package has no data files: the bundled models and the bunny scan are missing"
    undeclared = [name for name in data if not any(fnmatch.fnmatch(name, g) for g in globs["genie_inr"])]
    assert undeclared == [], f"not in pyproject's package-data, so not in the wheel: {json.dumps(undeclared)}"
