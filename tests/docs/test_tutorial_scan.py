"""docs/tutorials/scan-to-design-space.ipynb runs from start to end and shows its three pictures of meshes."""

from __future__ import annotations

from PIL import Image
from tutorial_notebooks import printed_text, run_tutorial, shown_pictures


def test_the_scan_tutorial_runs_and_shows_the_fit_the_point_edit_and_the_design(
    tmp_path, monkeypatch, assert_mesh_picture
):
    nb = run_tutorial("scan-to-design-space.ipynb", tmp_path, monkeypatch)
    pictures = shown_pictures(nb, tmp_path)
    sizes = [Image.open(p).size for p in pictures]
    assert [width // height for width, height in sizes] == [2, 3, 2]  # fit, point edit, design: one row each
    for path, (width, height) in zip(pictures, sizes, strict=True):
        assert_mesh_picture(path, panels=width // height, panel_size=height)
    assert "volume ratio 1.1000" in printed_text(nb)
