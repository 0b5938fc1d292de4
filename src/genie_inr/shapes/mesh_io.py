"""Reading and writing triangle meshes (OBJ, PLY, STL, OFF) through trimesh, with checks."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.io import atomic_output_path

MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off")


def load_mesh(path: str | os.PathLike[str]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Load a triangle mesh and return its vertices and faces.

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
        If the file is missing or unreadable, of an unknown type, holds no triangles,
        or has NaN/Inf vertices.
    """
    p = Path(path)
    if not p.exists():
        raise GenieInputError(f"mesh file not found: {p}")
    if not p.is_file() or not os.access(p, os.R_OK):
        raise GenieInputError(f"mesh file is not a readable file: {p}")
    if p.suffix.lower() not in MESH_SUFFIXES:
        raise GenieInputError(f"unsupported mesh type '{p.suffix}' for {p}; use one of {', '.join(MESH_SUFFIXES)}")
    try:
        loaded = trimesh.load(p, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for malformed files
        raise GenieInputError(f"could not read mesh {p}: {exc}") from exc
    if not isinstance(loaded, trimesh.Trimesh):
        raise GenieInputError(f"mesh file holds no triangles: {p}")
    V = np.asarray(loaded.vertices, dtype=np.float64)
    F = np.asarray(loaded.faces, dtype=np.int64)
    check_mesh(V, F, what=str(p))
    return V, F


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
