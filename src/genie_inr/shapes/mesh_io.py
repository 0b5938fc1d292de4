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


def check_mesh(V: ArrayLike, F: ArrayLike, what: str = "mesh") -> None:
    """Raise GenieInputError unless (V, F) is a non-empty triangle mesh with finite vertices."""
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


def save_mesh(path: str | os.PathLike[str], V: ArrayLike, F: ArrayLike) -> Path:
    """Write a mesh as PLY or OBJ (chosen by suffix), atomically. Return the path."""
    out = Path(path)
    if out.suffix.lower() not in (".ply", ".obj"):
        raise GenieInputError(f"mesh output must end in .ply or .obj, got {out.name}")
    mesh = trimesh.Trimesh(np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64), process=False)
    with atomic_output_path(out) as tmp:
        mesh.export(tmp, file_type=out.suffix.lower().lstrip("."))
    return out
