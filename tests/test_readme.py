"""The README's Python examples run as written."""

import re
import shutil
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def readme_example(name: str) -> str:
    match = re.search(rf"<!-- readme-example: {name} -->\n```python\n(.*?)```", README.read_text(), re.S)
    assert match, f"README has no example '{name}'"
    return match.group(1)


def test_bring_your_own_model_example_runs(capsys):
    exec(compile(readme_example("bring-your-own-model"), "README.md", "exec"), {})
    eta_line, error_line = capsys.readouterr().out.strip().splitlines()
    eta, radius = re.match(r"eta (\S+), mean radius (\S+)", eta_line).groups()
    assert float(eta) == pytest.approx(1.0, abs=1e-6)
    assert float(radius) == pytest.approx(0.95, abs=0.01)
    assert error_line.startswith("the model's output is not a linear function of the input of its last layer '0.4'")


def test_edit_session_example_runs(tmp_path, monkeypatch, capsys):
    from genie_inr.checkpoint import model_path

    shutil.copy(model_path("bunny"), tmp_path / "bunny.safetensors")
    monkeypatch.chdir(tmp_path)
    exec(compile(readme_example("edit-session"), "README.md", "exec"), {})
    eta, residual = re.match(r"eta (\S+), residual (\S+)", capsys.readouterr().out.strip()).groups()
    assert float(eta) == pytest.approx(1.0, abs=1e-6)  # in span by construction
    assert float(residual) < 1e-6


def test_readme_python_examples_import_only_the_root_package():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) >= 3
    for block in blocks:
        imports = re.findall(r"^\s*(?:from|import) (genie_inr\S*)", block, re.M)
        assert set(imports) <= {"genie_inr"}, imports
