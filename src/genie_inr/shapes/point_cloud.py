"""Reading point clouds (scans): PLY, XYZ text and NumPy files, with optional per-point normals.

- ``.npy``: an (n, 3) array of points, or (n, 6) with normals in the last three columns.
- ``.xyz`` (or ``.txt``): whitespace-separated rows ``x y z`` or ``x y z nx ny nz``.
- ``.ply``: the vertices of the file (faces, if any, are ignored); normals from ``nx ny nz``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.io import load_user_array, open_regular_file, require_regular_file
from genie_inr.shapes.mesh_io import read_geometry

POINT_CLOUD_SUFFIXES = (".ply", ".xyz", ".txt", ".npy")


def _read_columns(p: Path) -> NDArray[np.float64]:
    suffix = p.suffix.lower()
    if suffix == ".npy":  # the header's shape and dtype are checked before the data is read
        return load_user_array(p, "point file", ndim=2, columns=(3, 6))
    if suffix in (".xyz", ".txt"):
        with open_regular_file(p, "point file") as handle:
            return np.atleast_2d(np.loadtxt(handle, dtype=np.float64, ndmin=2))
    loaded = read_geometry(p, "point file")  # geometry only: a TextureFile it names is never opened
    V = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=np.float64)
    raw = (getattr(loaded, "metadata", {}) or {}).get("_ply_raw", {}).get("vertex", {}).get("data")
    # trimesh keeps a binary PLY's vertices as one record array, an ASCII PLY's as a dict of columns.
    names = raw.dtype.names if hasattr(raw, "dtype") else tuple(raw or ())
    if raw is not None and names and all(name in names for name in ("nx", "ny", "nz")):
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
        If the file is missing, unreadable, not a regular file (a FIFO, a device, a folder) or of an
        unknown type; a ``.npy`` declares other than real numbers of shape (n, 3) or (n, 6), or more
        than fits in memory (checked from its header, before the data is read); it holds no points,
        NaN or Inf; or lacks normals when they are asked for.
    """
    p = require_regular_file(path, "point file")
    if p.suffix.lower() not in POINT_CLOUD_SUFFIXES:
        raise GenieInputError(
            f"unsupported point file type '{p.suffix}' for {p}; use {', '.join(POINT_CLOUD_SUFFIXES)}"
        )
    try:
        data = _read_columns(p)
    except GenieInputError:
        raise
    except Exception as exc:  # numpy raises many types for malformed text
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
