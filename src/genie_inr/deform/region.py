"""Where a brush acts: per-vertex weights in [0, 1] from a ball or from a vertex selection file.

A weight of 1 means "inside the region", 0 "untouched"; between them a C1 smoothstep falloff of
width ``falloff`` keeps the deformed surface smooth at the region's border.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from genie_inr.errors import GenieInputError
from genie_inr.io import open_regular_file


def smoothstep(s: ArrayLike) -> NDArray[np.float64]:
    """Return 3 s^2 - 2 s^3 on [0, 1], clamped outside: 0 -> 0, 1 -> 1, zero slope at both ends."""
    t = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def ball_weights(X: ArrayLike, center: ArrayLike, radius: float, falloff: float) -> NDArray[np.float64]:
    """Return weights (n,): 1 within ``radius`` of ``center``, falling smoothly to 0 at radius + falloff."""
    if not (radius > 0.0 and np.isfinite(radius)):
        raise GenieInputError(f"region radius must be a positive number, got {radius}")
    if not (falloff > 0.0 and np.isfinite(falloff)):
        raise GenieInputError(f"falloff must be a positive number, got {falloff}")
    d = np.linalg.norm(np.asarray(X, dtype=np.float64) - np.asarray(center, dtype=np.float64), axis=1)
    return 1.0 - smoothstep((d - radius) / falloff)


def selection_weights(V: ArrayLike, selected: ArrayLike, falloff: float) -> NDArray[np.float64]:
    """Return weights (n,): 1 on the selected vertices, falling smoothly to 0 at distance ``falloff`` from them."""
    P = np.asarray(V, dtype=np.float64)
    idx = np.asarray(selected, dtype=np.int64)
    if len(idx) == 0:
        raise GenieInputError("the vertex selection is empty")
    return anchor_weights(P, P[idx], falloff)


def anchor_weights(X: ArrayLike, anchors: ArrayLike, falloff: float) -> NDArray[np.float64]:
    """Return weights (n,) at points X (n, 3): 1 at the anchor points (k, 3), falling smoothly to 0 at ``falloff``.

    A vertex selection's region evaluated anywhere in space (at an edit's sample points, say).
    """
    if not (falloff > 0.0 and np.isfinite(falloff)):
        raise GenieInputError(f"falloff must be a positive number, got {falloff}")
    d, _ = cKDTree(np.asarray(anchors, dtype=np.float64)).query(np.asarray(X, dtype=np.float64))
    return 1.0 - smoothstep(np.asarray(d) / falloff)


def load_vertex_selection(path: str | os.PathLike[str], num_vertices: int) -> NDArray[np.int64]:
    """Read a vertex selection file: 0-based vertex indices separated by whitespace or commas.

    Lines starting with ``#`` are comments. Returns the sorted unique indices (k,).
    """
    p = Path(path)
    try:
        with open_regular_file(p, "vertex selection file") as handle:
            text = handle.read().decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise GenieInputError(f"{p}: not a text file of vertex indices") from exc
    tokens = [
        t for line in text.splitlines() if not line.lstrip().startswith("#") for t in line.replace(",", " ").split()
    ]
    try:
        idx = np.array([int(t) for t in tokens], dtype=np.int64)
    except (ValueError, OverflowError):
        raise GenieInputError(f"{p}: a vertex selection holds integer vertex indices only") from None
    if len(idx) == 0:
        raise GenieInputError(f"{p}: the vertex selection is empty")
    bad = idx[(idx < 0) | (idx >= num_vertices)]
    if len(bad):
        raise GenieInputError(f"{p}: vertex index {int(bad[0])} out of range for a mesh of {num_vertices} vertices")
    return np.unique(idx)
