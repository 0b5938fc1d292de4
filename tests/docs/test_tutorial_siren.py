"""docs/tutorials/edit-your-own-siren.ipynb runs from start to end and shows its three pictures of meshes."""

from __future__ import annotations

from PIL import Image
from tutorial_notebooks import printed_text, run_tutorial, shown_pictures


def test_the_siren_tutorial_runs_and_shows_modes_an_in_span_edit_and_a_drag(tmp_path, monkeypatch, assert_mesh_picture):
    nb = run_tutorial("edit-your-own-siren.ipynb", tmp_path, monkeypatch)
    pictures = shown_pictures(nb, tmp_path)
    sizes = [Image.open(p).size for p in pictures]
    assert [width // height for width, height in sizes] == [4, 3, 2]  # modes, in-span edit, drag: one row each
    for path, (width, height) in zip(pictures, sizes, strict=True):
        assert_mesh_picture(path, panels=width // height, panel_size=height)
    text = printed_text(nb)
    assert "output layer: head" in text
    assert "eta 1.0000000000" in text or "eta 0.9999999999" in text
