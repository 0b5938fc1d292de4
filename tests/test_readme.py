"""The README's Python examples run as written."""

import re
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
