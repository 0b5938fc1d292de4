"""Face orientation: make inside/outside independent of which way a mesh's triangles face.

The ground-truth sign (:mod:`genie_inr.shapes.mesh_sdf`) comes from the generalized winding
number, which is +1 inside a closed surface whose triangles face outward, -1 inside the same
surface with its triangles reversed, and anywhere between when the orientation is mixed. So a
mesh is oriented before its signed distance is taken:

1. **Consistent winding.** Two triangles that share an edge (an edge with exactly two triangles,
   vertices joined by position) agree when they traverse it in opposite directions. Each
   connected piece of that adjacency is made to agree with its first triangle: a 2-colouring of
   the pieces, solved at once as the connected components of the doubled face graph (face i
   kept / face i flipped). A piece that cannot agree with itself (a Moebius strip) is non-orientable and left as it is.
2. **Outward.** Each piece then faces the way its nesting asks: a piece inside an odd number of
   other pieces (the inner wall of a hollow ball) bounds a cavity, so its signed volume must be
   negative; every other piece's must be positive. A piece whose signed volume is within
   ``FLAT_RELATIVE_VOLUME`` of zero (an open sheet) keeps its orientation.

Open scans (the Stanford bunny) keep their triangles: their pieces are consistent and their
signed volume, taken about their own centroid, is positive.
"""

from __future__ import annotations

from dataclasses import dataclass

import igl
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

#: A piece whose |signed volume| is below this fraction of its bounding box's volume counts as flat.
FLAT_RELATIVE_VOLUME = 1e-3

#: Beyond this many pieces, nesting is not tested (each piece is made to face outward on its own).
MAX_NESTING_PIECES = 256


@dataclass(frozen=True)
class OrientationRepair:
    """What :func:`orient_faces` changed.

    Attributes
    ----------
    F : (m, 3) int64 array
        The triangles, each wound so that the mesh faces outward.
    flipped_faces : int
        How many triangles were reversed.
    pieces : int
        Connected pieces of the edge adjacency.
    reversed_pieces : int
        Pieces that were reversed as a whole (they faced inward).
    mixed_pieces : int
        Pieces whose triangles disagreed with each other before.
    nonorientable_pieces : int
        Pieces that cannot be wound consistently (left as they were).
    """

    F: NDArray[np.int64]
    flipped_faces: int
    pieces: int
    reversed_pieces: int
    mixed_pieces: int
    nonorientable_pieces: int

    @property
    def changed(self) -> bool:
        """True when any triangle was reversed."""
        return self.flipped_faces > 0

    def describe(self, what: str = "mesh") -> str:
        """Return one line saying what was fixed, or an empty string when nothing was."""
        parts = []
        if self.reversed_pieces:
            parts.append(
                f"{self.reversed_pieces} of {self.pieces} piece(s) faced inward (negative signed volume) "
                "and were reversed"
            )
        if self.mixed_pieces:
            parts.append(f"{self.mixed_pieces} piece(s) had mixed orientation and were made consistent")
        if self.nonorientable_pieces:
            parts.append(f"{self.nonorientable_pieces} piece(s) are non-orientable and were left as they are")
        if not parts:
            return ""
        return f"{what}: fixed the orientation: {'; '.join(parts)} ({self.flipped_faces} triangles reversed)"


def orient_faces(V: ArrayLike, F: ArrayLike) -> OrientationRepair:
    """Return the triangles of (V, F) wound consistently and facing outward (see the module docstring).

    Parameters
    ----------
    V : (n, 3) array of vertex positions.
    F : (m, 3) array of triangle indices.

    Returns
    -------
    OrientationRepair whose ``F`` is a copy of F with some rows reversed.

    Examples
    --------
    >>> import trimesh
    >>> s = trimesh.creation.icosphere(subdivisions=2)
    >>> fixed = orient_faces(s.vertices, s.faces[:, ::-1])
    >>> bool((fixed.F == s.faces).all())
    True
    >>> fixed.reversed_pieces, orient_faces(s.vertices, s.faces).changed
    (1, False)
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.array(F, dtype=np.int64, copy=True)
    m = len(F)
    # Adjacency by position: files that split vertices at texture seams (OBJ) still join there.
    _, welded = np.unique(V, axis=0, return_inverse=True)
    flip, piece, mixed, nonorientable = _consistent_flips(welded.reshape(-1)[F])
    F[flip] = F[flip][:, ::-1]
    pieces = int(piece.max()) + 1 if m else 0
    volume, extent = _piece_volumes(V, F, piece, pieces)
    flat = np.abs(volume) < FLAT_RELATIVE_VOLUME * extent
    depth = _nesting_depth(V, F, piece, pieces, volume, flat)
    want_positive = depth % 2 == 0
    reverse = ~flat & ~nonorientable & ((volume < 0) == want_positive)
    reverse_face = reverse[piece]
    F[reverse_face] = F[reverse_face][:, ::-1]
    flipped = int(np.count_nonzero(flip ^ reverse_face))
    return OrientationRepair(
        F=F,
        flipped_faces=flipped,
        pieces=pieces,
        reversed_pieces=int(np.count_nonzero(reverse & ~mixed)),
        mixed_pieces=int(np.count_nonzero(mixed & ~nonorientable)),
        nonorientable_pieces=int(np.count_nonzero(nonorientable)),
    )


def _consistent_flips(
    F: NDArray[np.int64],
) -> tuple[NDArray[np.bool_], NDArray[np.int64], NDArray[np.bool_], NDArray[np.bool_]]:
    """Return (flip per face, piece per face, mixed per piece, non-orientable per piece)."""
    m = len(F)
    directed = np.stack([F, np.roll(F, -1, axis=1)], axis=2).reshape(-1, 2)  # (3m, 2) edges a -> b
    face_of = np.repeat(np.arange(m), 3)
    key = np.sort(directed, axis=1)
    forward = directed[:, 0] == key[:, 0]
    order = np.lexsort((key[:, 1], key[:, 0]))
    k = key[order]
    new_edge = np.ones(len(k), dtype=bool)
    new_edge[1:] = np.any(k[1:] != k[:-1], axis=1)
    edge_id = np.cumsum(new_edge) - 1
    count = np.bincount(edge_id)
    manifold = count[edge_id] == 2
    first = np.flatnonzero(manifold & new_edge)  # the first of each manifold edge's two half-edges
    a, b = order[first], order[first + 1]
    fa, fb = face_of[a], face_of[b]
    agree = forward[a] != forward[b]  # consistent neighbours traverse the edge in opposite directions
    # Doubled graph: node i is face i as it is, node m + i is face i reversed.
    rows = np.concatenate([fa, fa + m])
    cols = np.concatenate([np.where(agree, fb, fb + m), np.where(agree, fb + m, fb)])
    graph = coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(2 * m, 2 * m))
    _, label = connected_components(graph, directed=False)
    kept, reversed_ = label[:m], label[m:]
    nonorientable_face = kept == reversed_
    # A piece is the pair {label(i), label(m + i)}; name it by the smaller label.
    piece_label = np.minimum(kept, reversed_)
    _, piece = np.unique(piece_label, return_inverse=True)
    piece = piece.astype(np.int64)
    pieces = int(piece.max()) + 1 if m else 0
    # Keep the orientation of each piece's first face: flip the faces whose kept node is not in its component.
    first_face = np.full(pieces, m, dtype=np.int64)
    np.minimum.at(first_face, piece, np.arange(m))
    flip = (kept != kept[first_face[piece]]) & ~nonorientable_face
    nonorientable = np.zeros(pieces, dtype=bool)
    nonorientable[piece[nonorientable_face]] = True
    mixed = np.zeros(pieces, dtype=bool)
    mixed[piece[flip]] = True
    return flip, piece, mixed, nonorientable


def _piece_volumes(
    V: NDArray[np.float64], F: NDArray[np.int64], piece: NDArray[np.int64], pieces: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return each piece's signed volume about its centroid, and its bounding box's volume."""
    T = V[F]  # (m, 3, 3)
    centroid = np.zeros((pieces, 3))
    np.add.at(centroid, piece, T.mean(axis=1))
    centroid /= np.maximum(np.bincount(piece, minlength=pieces), 1)[:, None]
    R = T - centroid[piece][:, None, :]
    tet = np.einsum("ij,ij->i", R[:, 0], np.cross(R[:, 1], R[:, 2])) / 6.0
    volume = np.bincount(piece, weights=tet, minlength=pieces)
    lo = np.full((pieces, 3), np.inf)
    hi = np.full((pieces, 3), -np.inf)
    np.minimum.at(lo, piece, T.min(axis=1))
    np.maximum.at(hi, piece, T.max(axis=1))
    return volume.astype(np.float64), np.prod(hi - lo, axis=1).astype(np.float64)


def _nesting_depth(
    V: NDArray[np.float64],
    F: NDArray[np.int64],
    piece: NDArray[np.int64],
    pieces: int,
    volume: NDArray[np.float64],
    flat: NDArray[np.bool_],
) -> NDArray[np.int64]:
    """Return, for each piece, how many closed other pieces contain its first vertex."""
    depth = np.zeros(pieces, dtype=np.int64)
    solid = np.flatnonzero(~flat)
    if len(solid) < 2 or len(solid) > MAX_NESTING_PIECES:
        return depth
    first_face = np.full(pieces, len(F), dtype=np.int64)
    np.minimum.at(first_face, piece, np.arange(len(F)))
    probe = np.ascontiguousarray(V[F[first_face, 0]])
    for p in solid:
        faces = np.ascontiguousarray(F[piece == p])
        if volume[p] < 0:
            faces = np.ascontiguousarray(faces[:, ::-1])
        w = np.asarray(igl.fast_winding_number(np.ascontiguousarray(V), faces, probe))
        inside = np.abs(w) > 0.5
        inside[p] = False
        depth += inside
    return depth
