"""Loading geometry only: a mesh's material library (OBJ ``mtllib``) or texture (PLY ``TextureFile``) is never opened.

trimesh follows both by default, reads them whole (a 3 GB sparse MTL is read in full, a FIFO blocks) and does it
inside ``except BaseException`` (Ctrl-C is swallowed there). ``load_mesh`` and ``load_point_cloud`` hand trimesh
an open stream with ``skip_materials=True`` and a resolver that returns no file, so no other path is opened: the
tests record every ``open`` and ``os.open`` and refuse any of the referenced files.
"""

from __future__ import annotations

import builtins
import logging
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import trimesh

from genie_inr.shapes import load_mesh, load_point_cloud

TRIANGLES = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"


@contextmanager
def opened_paths(monkeypatch: pytest.MonkeyPatch, forbidden: Path) -> Iterator[list[str]]:
    """Record every path opened while the block runs; opening ``forbidden`` raises PermissionError (never read)."""
    seen: list[str] = []
    real_open, real_os_open = builtins.open, os.open

    def check(path: object) -> None:
        if isinstance(path, str | os.PathLike):
            seen.append(os.path.abspath(path))
            if seen[-1] == str(forbidden):
                raise PermissionError(f"the test forbids opening {path}")

    def recording_open(file, *args, **kwargs):
        check(file)
        return real_open(file, *args, **kwargs)

    def recording_os_open(path, *args, **kwargs):
        check(path)
        return real_os_open(path, *args, **kwargs)

    monkeypatch.setattr(builtins, "open", recording_open)
    monkeypatch.setattr(os, "open", recording_os_open)
    yield seen
    monkeypatch.undo()


def referenced_file(path: Path, kind: str) -> Path:
    """Make a file of ``kind`` at ``path`` for a mesh to refer to: a FIFO, a 3 GB sparse file or a link to /dev/zero.

    A reader that opened it would block, read 3 GB or never stop; :func:`opened_paths` refuses it, so a
    regression fails at once instead.
    """
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "sparse":
        with open(path, "wb") as handle:
            handle.truncate(3 << 30)  # 3 GB that occupy no disk
    else:
        path.symlink_to("/dev/zero")
    return path


@pytest.mark.parametrize("kind", ["fifo", "sparse", "dev-zero"])
def test_an_obj_loads_without_opening_its_material_library(tmp_path, monkeypatch, kind):
    referenced = referenced_file(tmp_path / "a.mtl", kind)
    mesh = tmp_path / "a.obj"
    mesh.write_text(f"mtllib {referenced.name}\nusemtl skin\n{TRIANGLES}")
    with opened_paths(monkeypatch, forbidden=referenced) as seen:
        V, F = load_mesh(mesh)
    assert seen == [str(mesh)]
    assert V.shape == (4, 3) and F.shape == (4, 3)
    np.testing.assert_array_equal(V, [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])


@pytest.mark.parametrize("kind", ["fifo", "sparse", "dev-zero"])
def test_a_ply_loads_without_opening_its_texture(tmp_path, monkeypatch, caplog, kind):
    tetra = trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], faces=[[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
    )
    referenced = referenced_file(tmp_path / "skin.png", kind)
    comment = f"comment TextureFile {referenced.name}\nend_header".encode()
    for encoding in ("ascii", "binary"):
        mesh = tmp_path / f"{encoding}.ply"
        mesh.write_bytes(trimesh.exchange.ply.export_ply(tetra, encoding=encoding).replace(b"end_header", comment, 1))
        with caplog.at_level(logging.DEBUG), opened_paths(monkeypatch, forbidden=referenced) as seen:
            V, F = load_mesh(mesh)
            points, _ = load_point_cloud(mesh)
        assert seen == [str(mesh), str(mesh)]
        np.testing.assert_array_equal(V, tetra.vertices)
        np.testing.assert_array_equal(points, tetra.vertices)
    assert "unable to load image" not in caplog.text


def test_a_point_cloud_ply_keeps_its_normals_in_ascii_and_binary(tmp_path):
    """Normals come from trimesh's raw vertex data: a record array (binary) or a dict of columns (ASCII)."""
    P = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    N = np.array([[0.0, 0.0, 2.0], [0.0, 3.0, 0.0], [4.0, 0.0, 0.0]])
    rows = "\n".join(" ".join(f"{c:g}" for c in (*p, *n)) for p, n in zip(P, N, strict=True))
    properties = "".join(f"property float {name}\n" for name in ("x", "y", "z", "nx", "ny", "nz"))
    (tmp_path / "ascii.ply").write_text(f"ply\nformat ascii 1.0\nelement vertex 3\n{properties}end_header\n{rows}\n")
    record = np.zeros(3, dtype=[(name, "<f4") for name in ("x", "y", "z", "nx", "ny", "nz")])
    for i, name in enumerate(("x", "y", "z")):
        record[name], record["n" + name] = P[:, i], N[:, i]
    header = f"ply\nformat binary_little_endian 1.0\nelement vertex 3\n{properties}end_header\n"
    (tmp_path / "binary.ply").write_bytes(header.encode() + record.tobytes())
    for name in ("ascii.ply", "binary.ply"):
        points, normals = load_point_cloud(tmp_path / name, normals=True)
        np.testing.assert_array_equal(points, P)
        np.testing.assert_array_equal(normals, N / np.linalg.norm(N, axis=1, keepdims=True))
