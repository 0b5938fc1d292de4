"""Connected pieces of a mesh, and the largest step along a parameter direction that keeps their number.

``study modes`` and :meth:`genie_inr.design.DesignSpace.bounds` share one rule for "the surface
stays in one piece": step from the base parameters theta along a direction v with an amplitude,
mesh the result, and halve the amplitude (up to ``halvings`` times) while the surface breaks into
more connected pieces than the base surface had. A break is the sign that the linearization of
the edit no longer holds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from genie_inr.mesh.defaults import HALVINGS

MeshArrays = tuple[NDArray[np.float64], NDArray[np.int64]]


def connected_pieces(V: NDArray[np.float64], F: NDArray[np.int64]) -> int:
    """Return the number of face-connected pieces of the mesh (V (n, 3), F (m, 3))."""
    return len(
        trimesh.graph.connected_components(trimesh.Trimesh(V, F, process=False).face_adjacency, nodes=np.arange(len(F)))
    )


@dataclass(frozen=True)
class CleanStep:
    """The largest tried step theta + alpha v whose surface has no more pieces than the base."""

    amplitude: float
    """The amplitude used (the requested one, halved as often as needed)."""
    alpha: float
    """amplitude / scale, the coefficient on the direction v."""
    clean: bool
    """Whether that step's surface has no more pieces than the base (False: even the last halving broke it)."""
    V: NDArray[np.float64]
    """(n, 3) vertices of the last mesh tried."""
    F: NDArray[np.int64]
    """(m, 3) faces of the last mesh tried."""


def largest_clean_step(
    mesh_of: Callable[[NDArray[np.float64]], MeshArrays],
    theta: NDArray[np.float64],
    direction: NDArray[np.float64],
    scale: float,
    amplitude: float,
    base_pieces: int,
    halvings: int = HALVINGS,
) -> CleanStep:
    """Return the first of amplitude, amplitude / 2, ... (``halvings`` halvings) whose mesh stays in base_pieces pieces.

    Each try meshes theta + (a / scale) * direction with ``mesh_of`` (parameters (D,) -> (V, F)).
    """
    used = amplitude
    for _ in range(halvings + 1):
        alpha = used / scale
        V, F = mesh_of(theta + alpha * direction)
        clean = connected_pieces(V, F) <= base_pieces
        if clean:
            break
        used /= 2.0
    return CleanStep(used, alpha, clean, V, F)
