"""Outputs never overwrite inputs or each other: resolved paths, symlinks and hard links all count."""

from __future__ import annotations

import os

import pytest

from genie_inr.errors import GenieInputError
from genie_inr.io import atomic_output_path, check_outputs_apart, file_sha256, protect_inputs, write_json


def test_same_file_by_path_symlink_and_hard_link(tmp_path):
    a = tmp_path / "a.json"
    a.write_text("{}")
    os.link(a, tmp_path / "hard.json")
    (tmp_path / "soft.json").symlink_to(a)
    for name in ("a.json", "./a.json", "hard.json", "soft.json"):
        with pytest.raises(GenieInputError, match="is the input file"):
            check_outputs_apart([a], [("--json", tmp_path / name, (".json",))])
    check_outputs_apart([a], [("--json", tmp_path / "b.json", (".json",))])


def test_two_outputs_naming_one_file_and_wrong_suffixes(tmp_path):
    with pytest.raises(GenieInputError, match="--json and -o name the same file"):
        check_outputs_apart([], [("-o", tmp_path / "x.json", ()), ("--json", tmp_path / "x.json", (".json",))])
    with pytest.raises(GenieInputError, match="--json must end in .json"):
        check_outputs_apart([], [("--json", tmp_path / "x.obj", (".json",))])
    with pytest.raises(GenieInputError, match="under /proc"):
        check_outputs_apart([], [("-o", "/proc/self/x.ply", ())])
    (tmp_path / "in.txt").write_text("x")
    with pytest.raises(GenieInputError, match="is the input file"):
        check_outputs_apart([tmp_path / "in.txt"], [], [("--out", tmp_path / "in.txt")])


def test_a_protected_input_is_never_replaced_and_no_temporary_file_stays(tmp_path):
    victim = tmp_path / "results.json"
    victim.write_text('"input"')
    with protect_inputs([victim]):
        with pytest.raises(GenieInputError, match="refusing to overwrite the input file"):
            write_json(victim, {"x": 1})
    assert victim.read_text() == '"input"'
    write_json(victim, {"x": 1})  # outside the command, an ordinary replace
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.json"]


def test_os_errors_while_writing_are_bad_input_and_leave_nothing(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    with pytest.raises(GenieInputError, match="cannot write"):
        with atomic_output_path(folder / "x.bin") as tmp:
            tmp.write_bytes(b"data")
            tmp.unlink()  # the rename then fails: reported as bad input, nothing left behind
    assert list(folder.iterdir()) == []


def test_file_sha256(tmp_path):
    (tmp_path / "f").write_bytes(b"abc")
    assert file_sha256(tmp_path / "f") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
