"""Reading and writing triangle meshes (OBJ, PLY, STL, OFF) through trimesh, with checks."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.io import atomic_output_path, open_regular_file, require_regular_file

MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off")


def load_mesh(path: str | os.PathLike[str]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Load a triangle mesh and return its vertices and faces (geometry only).

    Only the file itself is read: a material library (OBJ ``mtllib``) or a texture (PLY
    ``comment TextureFile``) it names is never opened (see :func:`read_geometry`).

    Parameters
    ----------
    path : path to an OBJ, PLY, STL or OFF file.

    Returns
    -------
    V : (n, 3) float64 array of vertex positions.
    F : (m, 3) int64 array of triangle indices.

    Raises
    ------
    GenieInputError
        If the file is missing, unreadable or not a regular file (a FIFO, a device, a folder), of an
        unknown type, holds no triangles, or has NaN/Inf vertices.
    """
    p = require_regular_file(path, "mesh file")
    if p.suffix.lower() not in MESH_SUFFIXES:
        raise GenieInputError(f"unsupported mesh type '{p.suffix}' for {p}; use one of {', '.join(MESH_SUFFIXES)}")
    loaded = read_geometry(p, "mesh file", mesh=True)
    if not isinstance(loaded, trimesh.Trimesh):
        raise GenieInputError(f"mesh file holds no triangles: {p}")
    V = np.asarray(loaded.vertices, dtype=np.float64)
    F = np.asarray(loaded.faces, dtype=np.int64)
    check_mesh(V, F, what=str(p))
    return V, F


class _NoReferences(trimesh.resolvers.Resolver):
    """A trimesh resolver that hands out no file: what a mesh refers to (materials, textures) is never read."""

    file_name = None

    def __init__(self) -> None:
        pass

    def get(self, key: str) -> bytes:
        raise OSError(f"genie-inr reads geometry only, not {key[:60]}")

    def write(self, name: str, data: object) -> None:
        raise OSError("genie-inr writes no file through a mesh reader")

    def namespaced(self, namespace: str) -> _NoReferences:
        return self

    def keys(self) -> list[str]:
        return []


def read_geometry(path: Path, what: str, mesh: bool = False) -> object:
    """Return what trimesh parses from the regular file at ``path`` (a mesh, or a point cloud), geometry only.

    The file is opened here (:func:`genie_inr.io.open_regular_file`) and handed to trimesh as an open
    stream with its type, ``skip_materials=True`` and a resolver that returns no file, so trimesh never
    opens another path: not the OBJ's ``mtllib`` (whose reading trimesh would do in full, and behind a
    ``except BaseException`` that swallows Ctrl-C), not the PLY's ``TextureFile``. With ``mesh`` a scene
    is merged into one mesh (``trimesh.load_mesh``).

    Raises
    ------
    GenieInputError
        If the path is not a readable regular file, or trimesh cannot parse it; the message names it.
    """
    file_type = path.suffix.lower().lstrip(".")
    with open_regular_file(path, what) as handle:
        load = trimesh.load_mesh if mesh else trimesh.load
        try:
            return load(handle, file_type=file_type, resolver=_NoReferences(), skip_materials=True, process=False)
        except Exception as exc:  # trimesh raises many types for malformed files
            raise GenieInputError(f"could not read {what} {path}: {exc}") from exc


#: Least total area, relative to the square of the longest bounding-box side, of a usable surface.
MIN_RELATIVE_AREA = 1e-12


def check_mesh(V: ArrayLike, F: ArrayLike, what: str = "mesh") -> None:
    """Raise GenieInputError unless (V, F) is a usable triangle mesh; the message names ``what``.

    The one judgement of a mesh that every command uses (fit, metrics, render, deform, edit targets):
    non-empty, 3D triangles, finite coordinates whose bounding box can be normalized, valid face
    indices, and a total area of at least ``MIN_RELATIVE_AREA`` times the longest side squared. The
    area test is scale-free, so a mesh 1e-30 across is judged like the same mesh 1 across.
    """
    V = np.asarray(V)
    F = np.asarray(F)
    if F.ndim != 2 or F.shape[0] == 0 or V.ndim != 2 or V.shape[0] == 0:
        raise GenieInputError(f"{what} is empty (no triangles)")
    if V.shape[1] != 3 or F.shape[1] != 3:
        raise GenieInputError(f"{what} is not a 3D triangle mesh")
    if not np.all(np.isfinite(V)):
        raise GenieInputError(f"{what} has NaN or Inf vertex coordinates")
    if F.min() < 0 or F.max() >= V.shape[0]:
        raise GenieInputError(f"{what} has face indices outside its vertex list")
    V = np.asarray(V, dtype=np.float64)
    lo, hi = V.min(axis=0), V.max(axis=0)
    with np.errstate(over="ignore", invalid="ignore"):
        longest = float(np.max(hi - lo))
    if not np.isfinite(longest):
        raise GenieInputError(f"{what} has coordinates too large to measure (bounding box overflows)")
    if longest <= 0.0 or not np.isfinite(1.0 / longest):
        raise GenieInputError(f"{what} is degenerate: all its vertices coincide")
    tri = (V[F] - lo) / longest
    area = 0.5 * float(np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum())
    if not area >= MIN_RELATIVE_AREA:
        raise GenieInputError(f"{what} has zero surface area (degenerate triangles only)")


def save_mesh(path: str | os.PathLike[str], V: ArrayLike, F: ArrayLike) -> Path:
    """Write a mesh as PLY or OBJ (chosen by suffix), atomically, without losing precision. Return the path.

    PLY is binary with float64 (``double``) vertices and int32 faces; OBJ writes 17 significant digits.
    Either reads back bit for bit.

    Raises
    ------
    GenieInputError
        If the suffix is not .ply or .obj, a vertex is NaN or infinite, or a face index is invalid
        (nothing is written then).
    """
    out = Path(path)
    if out.suffix.lower() not in (".ply", ".obj"):
        raise GenieInputError(f"mesh output must end in .ply or .obj, got {out.name}")
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    if V.ndim != 2 or V.shape[1] != 3 or F.ndim != 2 or F.shape[1] != 3:
        raise GenieInputError(f"mesh to write to {out} is not a 3D triangle mesh")
    if not np.all(np.isfinite(V)):
        raise GenieInputError(f"mesh to write to {out} has {int(np.sum(~np.isfinite(V)))} NaN or infinite coordinates")
    if len(F) and (F.min() < 0 or F.max() >= len(V) or len(V) > np.iinfo(np.int32).max):
        raise GenieInputError(f"mesh to write to {out} has face indices outside its vertex list")
    with atomic_output_path(out) as tmp:
        if out.suffix.lower() == ".ply":
            _write_binary_ply(tmp, V, F)
        else:
            _write_obj(tmp, V, F)
    return out


def _write_binary_ply(path: Path, V: NDArray[np.float64], F: NDArray[np.int64]) -> None:
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment genie-inr\n"
        f"element vertex {len(V)}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    faces = np.zeros(len(F), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    faces["n"] = 3
    faces["v"] = F
    with open(path, "wb") as handle:
        handle.write(header.encode("ascii"))
        handle.write(np.ascontiguousarray(V, dtype="<f8").tobytes())
        handle.write(faces.tobytes())


def _write_obj(path: Path, V: NDArray[np.float64], F: NDArray[np.int64]) -> None:
    with open(path, "w", encoding="ascii") as handle:
        np.savetxt(handle, V, fmt="v %.17g %.17g %.17g")
        np.savetxt(handle, F + 1, fmt="f %d %d %d")
