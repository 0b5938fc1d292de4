"""Folder outputs (study, explore, demo, deform): every input checked first, --out written whole or not at all."""

from __future__ import annotations

from pathlib import Path

import pytest
from interrupt_at import interrupt_at

from genie_inr.checkpoint import bundled_bunny_checkpoint
from genie_inr.cli import main

#: The cheapest in-span study of the bundled bunny (one edit, a coarse grid).
IN_SPAN = ["study", "in-span", "--edits", "1", "--n", "500", "--resolution", "16", "--max-mode", "5"]
#: Seconds after which a command that never reaches its pause point, or never ends, is killed (a hang guard only).


def _tree(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (hidden ones included), by relative path."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_a_bad_second_model_is_refused_before_any_output(tmp_path, capsys):
    (tmp_path / "broken.safetensors").write_bytes(b"\x08\x00\x00\x00\x00\x00\x00\x00not json")
    before = _tree(tmp_path)
    assert main([*IN_SPAN, "bunny", str(tmp_path / "broken.safetensors"), "--out", str(tmp_path / "out")]) == 2
    assert "broken.safetensors" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.safetensors"]  # no --out, no staged folder
    assert _tree(tmp_path) == before


def test_an_input_at_a_name_the_study_writes_is_refused_and_nothing_lands_in_out(tmp_path, capsys):
    # The model is OUT/report.md: the study writes its figure and results.json, then finds report.md is its input.
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.md").write_bytes(bundled_bunny_checkpoint().read_bytes())
    before = _tree(tmp_path)
    argv = ["study", "modes", str(out / "report.md"), "--modes", "0", "--n", "500", "--resolution", "16"]
    assert main([*argv, "--out", str(out)]) == 2
    assert "refusing to overwrite the input file" in capsys.readouterr().err
    assert _tree(tmp_path) == before and sorted(p.name for p in out.iterdir()) == ["report.md"]


def _interrupted(argv: list[str], point: str, cwd: Path) -> tuple[int, str]:
    """Run ``genie-inr argv`` to its pause point ``point``, send SIGTERM there; return the exit code and stderr."""
    code, err, _ = interrupt_at(argv, point, cwd)
    return code, err


def test_sigterm_before_the_folder_is_moved_leaves_no_folder_and_an_existing_one_untouched(tmp_path):
    # Paused with every file of the study written into the staged folder and none moved onto --out.
    code, err = _interrupted([*IN_SPAN, "bunny", "--out", "new"], "output-folder", tmp_path)
    assert code == 130, err
    assert list(tmp_path.iterdir()) == []  # no --out, no staged folder
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "report.md").write_text("the previous report")
    (tmp_path / "old" / "notes.txt").write_text("mine")
    code, err = _interrupted([*IN_SPAN, "bunny", "--out", "old"], "output-folder", tmp_path)
    assert code == 130, err
    assert _tree(tmp_path) == {"old/notes.txt": b"mine", "old/report.md": b"the previous report"}


def test_sigterm_during_the_demo_leaves_no_partial_folder(tmp_path):
    # The demo writes its checkpoint, mesh and metrics.json, then stops at its picture's pause point: before, those
    # three files were left in a new --out.
    code, err = _interrupted(["demo", "--out", "demo", "--resolution", "16", "--no-edits"], "render", tmp_path)
    assert code == 130, err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("existing", [False, True])
def test_deform_writes_its_meshes_and_json_together(tmp_path, existing, capsys):
    out = tmp_path / "out"
    if existing:
        out.mkdir()
        (out / "step-0.ply").write_text("old")
    argv = ["deform", "sphere", "--brush", "grab", "--center=0,0,0", "--radius", "1", "--move", "0.1,0,0"]
    assert main([*argv, "--steps", "2", "--out", str(out)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staged folder left
    assert sorted(p.name for p in out.iterdir()) == ["deformation.json", "step-0.ply", "step-1.ply"]
    assert (out / "step-0.ply").read_bytes().startswith(b"ply")
    assert f"wrote {out}/step-0.ply" in capsys.readouterr().out
