import numpy as np
import pytest
import trimesh
from PIL import Image

from genie_inr.errors import GenieInputError
from genie_inr.render import render_meshes

BACKGROUND = np.array([0xF4, 0xF4, 0xF2])


def mesh(radius=0.9):
    m = trimesh.creation.icosphere(subdivisions=3, radius=radius)
    return np.asarray(m.vertices), np.asarray(m.faces)


def coverage(img: np.ndarray) -> float:
    return float(np.mean(np.any(np.abs(img[..., :3].astype(int) - BACKGROUND) > 8, axis=-1)))


@pytest.mark.parametrize("backend", ["pyvista", "matplotlib"])
def test_render_side_by_side(tmp_path, backend):
    out = render_meshes([mesh(), mesh()], tmp_path / "pair.png", titles=["a", "b"], panel_size=200, backend=backend)
    img = np.asarray(Image.open(out))
    assert img.shape[:2] == (200, 400)
    # The shape fills a good part of each panel, and the corners are background.
    for panel in (img[:, :200], img[:, 200:]):
        assert 0.2 < coverage(panel) < 0.8
        assert coverage(panel[:10, :10]) == 0.0
    assert [p.name for p in tmp_path.iterdir()] == ["pair.png"]


def test_render_refuses_bad_input(tmp_path):
    with pytest.raises(GenieInputError, match="nothing to render"):
        render_meshes([], tmp_path / "x.png")
    with pytest.raises(GenieInputError, match=".png"):
        render_meshes([mesh()], tmp_path / "x.jpg")
    with pytest.raises(GenieInputError, match="folder does not exist"):
        render_meshes([mesh()], tmp_path / "nope" / "x.png")


def test_shared_view_keeps_relative_sizes(tmp_path):
    pair = [mesh(0.9), mesh(0.45)]
    shared = np.asarray(Image.open(render_meshes(pair, tmp_path / "s.png", panel_size=200)))
    big, small = coverage(shared[:, :200]), coverage(shared[:, 200:])
    assert small == pytest.approx(big / 4, rel=0.15)  # half the radius, a quarter of the area
    own = np.asarray(Image.open(render_meshes(pair, tmp_path / "o.png", panel_size=200, shared_view=False)))
    assert coverage(own[:, 200:]) == pytest.approx(coverage(own[:, :200]), rel=0.05)
