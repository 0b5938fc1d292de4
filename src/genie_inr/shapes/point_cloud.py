"""Reading point clouds (scans): PLY, XYZ text and NumPy files, with optional per-point normals.

- ``.npy``: an (n, 3) array of points, or (n, 6) with normals in the last three columns.
- ``.xyz`` (or ``.txt``): whitespace-separated rows ``x y z`` or ``x y z nx ny nz``.
- ``.ply``: the vertices of the file (faces, if any, are ignored); normals from ``nx ny nz``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError

POINT_CLOUD_SUFFIXES = (".ply", ".xyz", ".txt", ".npy")


def _read_columns(p: Path) -> NDArray[np.float64]:
    suffix = p.suffix.lower()
    if suffix == ".npy":
        return np.asarray(np.load(p, allow_pickle=False), dtype=np.float64)
    if suffix in (".xyz", ".txt"):
        return np.atleast_2d(np.loadtxt(p, dtype=np.float64, ndmin=2))
    loaded = trimesh.load(p, process=False)
    V = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=np.float64)
    raw = (getattr(loaded, "metadata", {}) or {}).get("_ply_raw", {}).get("vertex", {}).get("data")
    if raw is not None and all(name in raw.dtype.names for name in ("nx", "ny", "nz")):
        N = np.stack([np.asarray(raw[name], dtype=np.float64).reshape(-1) for name in ("nx", "ny", "nz")], axis=1)
        return np.concatenate([V, N], axis=1)
    return V


def load_point_cloud(
    path: str | os.PathLike[str], normals: bool = False
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """Return the points (n, 3) of a scan file and, with ``normals``, its unit normals (n, 3).

    Raises
    ------
    GenieInputError
        If the file is missing, unreadable or of an unknown type; holds no points, NaN or Inf;
        or lacks normals when they are asked for.
    """
    p = Path(path)
    if not p.is_file():
        raise GenieInputError(f"point file not found: {p}")
    if p.suffix.lower() not in POINT_CLOUD_SUFFIXES:
        raise GenieInputError(
            f"unsupported point file type '{p.suffix}' for {p}; use {', '.join(POINT_CLOUD_SUFFIXES)}"
        )
    try:
        data = _read_columns(p)
    except Exception as exc:  # numpy and trimesh raise many types for malformed files
        raise GenieInputError(f"could not read points from {p}: {exc}") from exc
    if data.ndim != 2 or data.shape[1] not in (3, 6):
        raise GenieInputError(f"{p} must hold (n, 3) points or (n, 6) points with normals, got shape {data.shape}")
    if len(data) == 0:
        raise GenieInputError(f"{p} holds no points")
    if not np.all(np.isfinite(data)):
        raise GenieInputError(f"{p} holds {int(np.sum(~np.all(np.isfinite(data), axis=1)))} points with NaN or Inf")
    points = np.ascontiguousarray(data[:, :3])
    if not normals:
        return points, None
    if data.shape[1] != 6:
        raise GenieInputError(f"--normals given, but {p} has no normals (expected 6 columns: x y z nx ny nz)")
    N = data[:, 3:]
    length = np.linalg.norm(N, axis=1)
    if np.any(length < 1e-12):
        raise GenieInputError(f"{p} has {int(np.sum(length < 1e-12))} zero-length normals")
    return points, N / length[:, None]
