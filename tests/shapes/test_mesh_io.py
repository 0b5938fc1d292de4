import numpy as np
import pytest
import trimesh

from genie_inr.errors import GenieInputError
from genie_inr.shapes import load_mesh, make_shape, save_mesh


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".stl", ".off"])
def test_mesh_formats_round_trip(tmp_path, suffix):
    m = trimesh.creation.icosphere(subdivisions=2)
    path = tmp_path / f"s{suffix}"
    m.export(path)
    V, F = load_mesh(path)
    assert F.shape == m.faces.shape
    # STL stores triangle soups; compare the surfaces, not the vertex lists.
    np.testing.assert_allclose(
        np.sort(V[F].reshape(-1, 3), axis=0), np.sort(m.vertices[m.faces].reshape(-1, 3), axis=0), atol=1e-6
    )


def test_save_mesh_writes_ply_and_obj(tmp_path):
    m = trimesh.creation.box()
    for name in ("b.ply", "b.obj"):
        save_mesh(tmp_path / name, m.vertices, m.faces)
        V, F = load_mesh(tmp_path / name)
        assert len(F) == 12
        np.testing.assert_allclose(V[F], m.vertices[m.faces], atol=1e-6)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.obj", "b.ply"]  # no temporary files left


def test_bad_mesh_inputs_raise_clear_errors(tmp_path):
    with pytest.raises(GenieInputError, match="not found"):
        load_mesh(tmp_path / "missing.obj")
    empty = tmp_path / "empty.obj"
    empty.write_text("# nothing\n")
    with pytest.raises(GenieInputError, match="empty|no triangles"):
        load_mesh(empty)
    nan = tmp_path / "nan.obj"
    nan.write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
    with pytest.raises(GenieInputError, match="NaN or Inf"):
        load_mesh(nan)
    inf = tmp_path / "inf.obj"
    inf.write_text("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n")
    with pytest.raises(GenieInputError, match="NaN or Inf"):
        load_mesh(inf)
    txt = tmp_path / "mesh.txt"
    txt.write_text("hello")
    with pytest.raises(GenieInputError, match="unsupported mesh type"):
        load_mesh(txt)
    with pytest.raises(GenieInputError, match="unknown shape 'teapot'"):
        make_shape("teapot")
