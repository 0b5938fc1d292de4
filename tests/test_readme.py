"""The Python examples of the README and of the pages it sends a reader to run as written."""

import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def page_example(name: str, page: Path = README) -> str:
    match = re.search(rf"<!-- readme-example: {name} -->\n```python\n(.*?)```", page.read_text(), re.S)
    assert match, f"{page.name} has no example '{name}'"
    return match.group(1)


def test_quickstart_example_runs(capsys):
    exec(compile(page_example("quickstart"), "README.md", "exec"), {})
    eta, vertices = re.match(r"eta (\S+) \((\d+), 3\)", capsys.readouterr().out.strip()).groups()
    assert float(eta) == pytest.approx(1.0, abs=1e-6)  # in span by construction
    assert int(vertices) > 100  # the edited torus meshes


def test_the_home_page_shows_the_readme_example():
    home = (ROOT / "docs" / "index.md").read_text()
    assert f"```python\n{page_example('quickstart')}```" in home


def test_bring_your_own_model_example_runs(capsys):
    page = ROOT / "docs" / "how-to" / "wrap-your-own-model.md"
    exec(compile(page_example("bring-your-own-model", page), str(page), "exec"), {})
    eta_line, error_line = capsys.readouterr().out.strip().splitlines()
    eta, radius = re.match(r"eta (\S+), mean radius (\S+)", eta_line).groups()
    assert float(eta) == pytest.approx(1.0, abs=1e-6)
    assert float(radius) == pytest.approx(0.95, abs=0.01)
    assert error_line.startswith("the model's output is not a linear function of the input of its last layer '0.4'")


def test_edit_session_example_runs(tmp_path, monkeypatch, capsys):
    from genie_inr.checkpoint import model_path

    page = ROOT / "docs" / "getting-started" / "first-fit-and-edit.md"
    shutil.copy(model_path("bunny"), tmp_path / "bunny.safetensors")  # the page fits it first
    monkeypatch.chdir(tmp_path)
    exec(compile(page_example("edit-session", page), str(page), "exec"), {})
    eta, residual = re.match(r"eta (\S+), residual (\S+)", capsys.readouterr().out.strip()).groups()
    assert float(eta) == pytest.approx(1.0, abs=1e-6)  # in span by construction
    assert float(residual) < 1e-6
    assert (tmp_path / "bunny-edited.safetensors").is_file()


def test_readme_python_examples_import_only_the_root_package():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert blocks
    for block in blocks:
        imports = re.findall(r"^\s*(?:from|import) (genie_inr\S*)", block, re.M)
        assert set(imports) <= {"genie_inr"}, imports
