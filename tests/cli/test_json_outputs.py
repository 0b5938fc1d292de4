"""Every JSON the CLI writes is RFC 8259 JSON: a strict parser (no NaN, no Infinity) reads it back.

Two checks: each command that writes ``--json`` (and the JSON a checkpoint holds in its metadata) is run at
its cheapest and parsed strictly; and no module of the package writes JSON except through
:mod:`genie_inr.io.json_file`, whose writer turns a non-finite number into ``null`` and a companion field
(tests/io/test_strict_json.py), so the reports of the studies, the demo and the editor are strict too.
"""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest
from safetensors import safe_open

import genie_inr
from genie_inr.cli.main import main


def _refuse_constant(name: str) -> object:
    raise ValueError(f"not JSON: {name}")


def strict_loads(text: str) -> object:
    """Parse ``text`` as RFC 8259 JSON; NaN, Infinity and -Infinity raise ValueError."""
    return json.loads(text, parse_constant=_refuse_constant)


#: Each command that writes --json, at its cheapest; OUT is replaced by a path in the test's folder.
COMMANDS = {
    "fit": ["fit", "sphere", "-o", "OUT.safetensors", "--preset", "test", "--steps", "5", "--no-progress"],
    "edit": ["edit", "bunny", "--n", "300", "--amplitudes", "1=0.01", "-o", "OUT.safetensors"],
    "edit --drag": [
        *("edit", "bunny", "--n", "2000", "--frame", "normalized", "--drag=-0.021,0.881,-0.191:0.03,0.881,-0.191"),
        *("--radius", "0.15", "--keep-beyond", "0.45", "-o", "OUT.safetensors"),
    ],
    "mesh": ["mesh", "bunny", "--resolution", "16", "-o", "OUT.ply"],
    "space": ["space", "bunny", "--n", "500", "--num-modes", "2", "-o", "OUT.safetensors"],
    "modes": ["modes", "bunny", "--n", "300", "--num-modes", "3"],
    "metrics": ["metrics", "sphere", "torus", "--metric-samples", "300"],
}
#: Commands that write their JSON into their --out folder, and its name there.
FOLDER_COMMANDS = {
    "deform": (
        ["deform", "sphere", "--brush", "grab", "--center", "0.9,0,0", "--radius", "0.5", "--move", "0.05,0,0"],
        "deformation.json",
    ),
}


@pytest.mark.parametrize("command", sorted(COMMANDS) + sorted(FOLDER_COMMANDS))
def test_the_json_a_command_writes_is_strict_json(command, tmp_path, capsys):
    if command in COMMANDS:
        argv = [str(tmp_path / a.replace("OUT", "output")) if a.startswith("OUT") else a for a in COMMANDS[command]]
        report = tmp_path / "report.json"
        argv += ["--json", str(report)]
    else:
        argv, name = FOLDER_COMMANDS[command]
        argv = [*argv, "--out", str(tmp_path / "out")]
        report = tmp_path / "out" / name
    assert main(argv) in (0, 3), capsys.readouterr().err  # 0, or 3 for a fit whose few steps missed the shape
    capsys.readouterr()
    data = strict_loads(report.read_text())
    assert isinstance(data, dict) and data
    for checkpoint in tmp_path.glob("*.safetensors"):
        with safe_open(str(checkpoint), framework="pt") as handle:
            metadata = handle.metadata()
        for key in ("architecture", "normalization", "training", "edits"):
            if key in metadata:
                strict_loads(metadata[key])


def _json_writers(tree: ast.AST) -> list[str]:
    """The calls ``json.dump(...)`` and ``json.dumps(...)`` in a module's syntax tree, as 'line N'."""
    return [
        f"line {node.lineno}"
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute)
        and node.func.attr in ("dump", "dumps")
        and isinstance(node.func.value, ast.Name)
        and node.func.value.id == "json"
    ]


#: Modules allowed to call the json module's writers: the strict writer itself, and a page script's constant.
JSON_WRITER_MODULES = {"io/json_file.py", "view/headless.py"}


def test_only_the_strict_writer_writes_json():
    package = Path(genie_inr.__file__).parent
    found = {}
    for path in sorted(package.rglob("*.py")):
        name = path.relative_to(package).as_posix()
        calls = _json_writers(ast.parse(path.read_text(encoding="utf-8")))
        if calls and name not in JSON_WRITER_MODULES:
            found[name] = calls
    assert found == {}
