"""Output folders written whole: files appear in --out only when the run ends, and never after a failure."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from genie_inr.errors import GenieInputError
from genie_inr.io import protect_inputs, staged_output_folder, write_json


def _tree(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (hidden ones included), by relative path."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_a_new_folder_appears_complete_at_the_end(tmp_path):
    out = tmp_path / "out"
    with staged_output_folder(out) as folder:
        (folder.path / "a.txt").write_text("A")
        write_json(folder.path / "results.json", {"x": 1})
        assert not out.exists()
        assert folder.final(folder.path / "a.txt") == out / "a.txt"
    assert _tree(tmp_path) == {"out/a.txt": b"A", "out/results.json": b'{\n  "x": 1\n}\n'}
    mask = os.umask(0)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o777 & ~mask  # not mkdtemp's owner-only mode


def test_an_existing_folder_gets_the_new_files_at_the_end_and_keeps_the_others(tmp_path):
    out = tmp_path / "out"
    (out / "sub").mkdir(parents=True)
    (out / "keep.txt").write_text("kept")
    (out / "report.md").write_text("old report")
    (out / "sub" / "old.txt").write_text("old")
    with staged_output_folder(out) as folder:
        (folder.path / "report.md").write_text("new report")
        (folder.path / "sub").mkdir()
        (folder.path / "sub" / "new.txt").write_text("new")
        assert (out / "report.md").read_text() == "old report"
    assert _tree(tmp_path) == {
        "out/keep.txt": b"kept",
        "out/report.md": b"new report",
        "out/sub/new.txt": b"new",
        "out/sub/old.txt": b"old",
    }


@pytest.mark.parametrize("error", [KeyboardInterrupt, GenieInputError])
def test_a_failed_run_leaves_no_folder_and_an_existing_one_untouched(tmp_path, error):
    with pytest.raises(error):
        with staged_output_folder(tmp_path / "new") as folder:
            (folder.path / "figure.png").write_bytes(b"png")
            raise error("stopped")
    assert _tree(tmp_path) == {} and list(tmp_path.iterdir()) == []
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "report.md").write_text("old")
    with pytest.raises(error):
        with staged_output_folder(tmp_path / "old") as folder:
            (folder.path / "report.md").write_text("new")
            (folder.path / "figure.png").write_bytes(b"png")
            raise error("stopped")
    assert _tree(tmp_path) == {"old/report.md": b"old"}


def test_an_input_at_a_name_the_run_writes_is_refused_before_anything_moves(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.json").write_text('"the input"')
    with protect_inputs([out / "results.json"]):
        with pytest.raises(GenieInputError, match="refusing to overwrite the input file"):
            with staged_output_folder(out) as folder:
                (folder.path / "gallery.png").write_bytes(b"png")  # sorted before results.json: not moved either
                (folder.path / "results.json").write_text("{}")
    assert _tree(tmp_path) == {"out/results.json": b'"the input"'}


def test_a_file_never_replaces_a_folder(tmp_path):
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    with pytest.raises(GenieInputError, match="a folder of that name is there"):
        with staged_output_folder(out) as folder:
            (folder.path / "a.txt").write_text("A")
            (folder.path / "figures").write_text("not a folder")
    assert _tree(tmp_path) == {} and [p.name for p in out.iterdir()] == ["figures"]


def test_published_files_stay_when_a_later_step_fails(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(RuntimeError):
        with staged_output_folder(out) as folder:
            (folder.path / "report.md").write_text("1 of 2 done")
            folder.publish()
            assert _tree(out) == {"report.md": b"1 of 2 done"}
            (folder.path / "second.png").write_bytes(b"png")
            raise RuntimeError("the second step failed")
    assert _tree(tmp_path) == {"out/report.md": b"1 of 2 done"}


def test_bad_targets_are_refused_before_the_block_runs(tmp_path):
    (tmp_path / "file").write_text("x")
    for target, message in [(tmp_path / "file", "not a folder"), (tmp_path / "no" / "out", "parent does not exist")]:
        with pytest.raises(GenieInputError, match=message):
            with staged_output_folder(target):
                raise AssertionError("the block ran")
    assert _tree(tmp_path) == {"file": b"x"}
