"""Outputs commit together: when one write of a command fails, none of its files appears or changes."""

from __future__ import annotations

from pathlib import Path

import pytest

import genie_inr.io.json_file as json_file
from genie_inr.cli import main
from genie_inr.errors import GenieInputError
from genie_inr.io import atomic_output_path, output_transaction, write_json


def _write(path: Path, text: str) -> None:
    with atomic_output_path(path) as tmp:
        tmp.write_text(text)


def _listing(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_every_file_is_renamed_when_the_block_ends(tmp_path):
    with output_transaction():
        _write(tmp_path / "a.txt", "A")
        write_json(tmp_path / "a.json", {"x": 1})
        assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith(".")) == []  # staged only
    assert _listing(tmp_path) == {"a.json": b'{\n  "x": 1\n}\n', "a.txt": b"A"}


def test_a_failed_write_leaves_no_file_and_keeps_existing_ones(tmp_path):
    (tmp_path / "a.txt").write_text("old")
    with pytest.raises(GenieInputError, match="output folder does not exist"):
        with output_transaction():
            _write(tmp_path / "a.txt", "new")
            _write(tmp_path / "b.txt", "new")
            write_json(tmp_path / "not-a-folder" / "x.json", {})  # its parent is missing: the third write fails
    assert _listing(tmp_path) == {"a.txt": b"old"}  # no temporary file either


def test_an_interruption_leaves_no_file(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with output_transaction():
            _write(tmp_path / "a.txt", "A")
            raise KeyboardInterrupt
    assert _listing(tmp_path) == {}


def test_the_last_write_of_a_target_wins_and_nested_blocks_join_the_outer_one(tmp_path):
    with output_transaction():
        _write(tmp_path / "a.txt", "first")
        with output_transaction():
            _write(tmp_path / "a.txt", "second")
        assert not (tmp_path / "a.txt").exists()  # the inner block renamed nothing
        assert len(list(tmp_path.iterdir())) == 1  # the second temporary file only: the first one is gone
    assert _listing(tmp_path) == {"a.txt": b"second"}


def test_without_a_transaction_each_write_is_renamed_at_once(tmp_path):
    _write(tmp_path / "a.txt", "A")
    assert _listing(tmp_path) == {"a.txt": b"A"}


# The CLI: a --json that cannot be written leaves the command's other output as it was. -------------------------

#: Each command that writes a main output and --json, at its cheapest; OUT and JSON are replaced by paths.
COMMANDS = {
    "fit": ["fit", "sphere", "-o", "OUT.safetensors", "--preset", "test", "--steps", "5", "--no-progress"],
    "edit": ["edit", "bunny", "--n", "300", "--amplitudes", "1=0.01", "-o", "OUT.safetensors"],
    "mesh": ["mesh", "bunny", "--resolution", "16", "-o", "OUT.ply"],
    "space": ["space", "bunny", "--n", "500", "--num-modes", "2", "-o", "OUT.safetensors"],
    "modes --render": ["modes", "bunny", "--n", "300", "--num-modes", "3", "--resolution", "16", "--render", "OUT.png"],
}


def _failing_json_write(*args, **kwargs):
    # The --json write fails after every check passed, as on a full disk: the main output was written before it.
    raise GenieInputError("cannot write the --json file: No space left on device")


#: (command, whether its main output exists before): every command once with a new output, the cheap ones twice.
CASES = [(command, False) for command in COMMANDS] + [(command, True) for command in COMMANDS if command != "fit"]


@pytest.mark.parametrize(("command", "existing"), CASES, ids=[f"{c}-{'existing' if e else 'new'}" for c, e in CASES])
def test_a_failed_json_write_leaves_the_main_output_as_it_was(command, existing, tmp_path, monkeypatch, capsys):
    argv = list(COMMANDS[command])
    out = tmp_path / next(a for a in argv if a.startswith("OUT.")).replace("OUT", "output")
    argv = [str(out) if a.startswith("OUT.") else a for a in argv] + ["--json", str(tmp_path / "numbers.json")]
    if existing:
        out.write_bytes(b"the previous output")
    before = _listing(tmp_path)
    monkeypatch.setattr(json_file, "json_text", _failing_json_write)
    assert main(argv) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert _listing(tmp_path) == before  # no output, no --json, no temporary file; an existing output unchanged


def test_a_json_path_under_a_file_is_refused_before_any_work(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    argv = [
        "mesh",
        "bunny",
        "--resolution",
        "16",
        "-o",
        str(tmp_path / "b.ply"),
        "--json",
        str(tmp_path / "file/m.json"),
    ]
    assert main(argv) == 2
    assert "output folder does not exist" in capsys.readouterr().err
    assert _listing(tmp_path) == {"file": b"x"}
