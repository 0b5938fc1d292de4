"""Is a mesh a valid solid surface? One piece, closed, and free of self-intersections.

- pieces: face-connected components (:func:`~genie_inr.mesh.connected_pieces`);
- closed: every edge is shared by exactly two faces (no boundary, nothing non-manifold), which
  also fails when the surface runs into the meshing box;
- self-intersections: pairs of faces that share no vertex and where an edge of one crosses the
  other's interior (:func:`~genie_inr.mesh.ray_triangle.ray_triangle_hits`, away from its edges).
  Candidate pairs come from a k-d tree of face centroids within 4/3 of the longest edge, the
  farthest apart two crossing faces can be.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from genie_inr.mesh.pieces import connected_pieces
from genie_inr.mesh.ray_triangle import ray_triangle_hits

#: Relative margin that keeps touching (not crossing) faces from counting as intersections.
TOUCH_MARGIN = 1e-9
#: Candidate pairs tested per batch (memory).
PAIR_BATCH = 200_000


@dataclass(frozen=True)
class MeshValidity:
    """What :func:`mesh_validity` found."""

    pieces: int
    closed: bool
    boundary_edges: int
    """Edges used by one face only (0 for a closed surface); non-manifold edges count here too."""
    self_intersections: int
    """Pairs of faces that cross each other."""

    @property
    def valid(self) -> bool:
        """One piece, closed, no self-intersection."""
        return self.pieces == 1 and self.closed and self.self_intersections == 0

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict with ``valid``."""
        return {**asdict(self), "valid": self.valid}


def _segments_cross(
    p0: NDArray[np.float64],
    p1: NDArray[np.float64],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    c: NDArray[np.float64],
) -> NDArray[np.bool_]:
    """Return, per row, whether segment p0-p1 crosses the interior of triangle abc (all (n, 3))."""
    hits = ray_triangle_hits(p0, p1 - p0, a, b, c)
    m = TOUCH_MARGIN
    return hits.inside(m) & (hits.t > m) & (hits.t < 1 - m)


def count_self_intersections(V: NDArray[np.float64], F: NDArray[np.int64]) -> int:
    """Return the number of face pairs (sharing no vertex) that cross each other."""
    if len(F) < 2:
        return 0
    tri = V[F]
    edges = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2)
    # A point of a triangle lies within 2/3 of its longest edge of its centroid, so crossing faces are closer than 4/3.
    pairs = cKDTree(tri.mean(axis=1)).query_pairs(4.0 / 3.0 * float(edges.max()), output_type="ndarray")
    if len(pairs) == 0:
        return 0
    Fi, Fj = F[pairs[:, 0]], F[pairs[:, 1]]
    shared = (Fi[:, :, None] == Fj[:, None, :]).any(axis=(1, 2))
    pairs = pairs[~shared]
    count = 0
    for start in range(0, len(pairs), PAIR_BATCH):
        i, j = pairs[start : start + PAIR_BATCH].T
        A, B = tri[i], tri[j]
        hit = np.zeros(len(i), dtype=bool)
        for X, Y in ((A, B), (B, A)):
            for e in range(3):
                hit |= _segments_cross(X[:, e], X[:, (e + 1) % 3], Y[:, 0], Y[:, 1], Y[:, 2])
        count += int(hit.sum())
    return count


def edge_face_counts(F: NDArray[np.int64]) -> NDArray[np.int64]:
    """Return, for each distinct edge of faces F (m, 3), how many faces use it (2 for a closed manifold)."""
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, uses = np.unique(e, axis=0, return_counts=True)
    return uses


def mesh_validity(V: NDArray[np.float64], F: NDArray[np.int64]) -> MeshValidity:
    """Return the mesh's pieces, closedness and self-intersections (see the module docstring)."""
    boundary = int(np.sum(edge_face_counts(F) != 2))
    return MeshValidity(connected_pieces(V, F), boundary == 0, boundary, count_self_intersections(V, F))
