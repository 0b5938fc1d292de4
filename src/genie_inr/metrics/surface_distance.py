"""Chamfer and Hausdorff distances between two meshes, from point-to-surface distances.

Definitions (the only ones used anywhere in genie-inr; tested in
``tests/metrics/test_surface_distance.py``):

- Sample ``n`` points uniformly by area on each surface: a_i on A, b_j on B (seeded).
- d(p, M) is the distance from p to the closest point on M's *triangles* (libigl
  ``point_mesh_squared_distance``), not to M's sample points: point-to-point has a sampling
  floor (a bunny against itself gives about 0.009 at 100k points) that would swamp the
  differences being measured.
- CD   = mean_i d(a_i, B) + mean_j d(b_j, A)            (unsquared, symmetric sum)
- CD^2 = mean_i d(a_i, B)^2 + mean_j d(b_j, A)^2        (the squared variant)
- HD   = max(max_i d(a_i, B), max_j d(b_j, A))

:func:`compare_meshes` measures in the reference A's normalized frame (see
:mod:`genie_inr.shapes.normalization`), applying A's normalization to both meshes; the
functions below measure in whatever frame they are given.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.metrics.defaults import DEFAULT_SAMPLES
from genie_inr.sampling import surface_points_with_normals
from genie_inr.shapes import Normalization, check_mesh, mesh_unsigned_distance


@dataclass(frozen=True)
class SurfaceDistances:
    """Chamfer and Hausdorff distances between two surfaces (definitions in the module)."""

    chamfer: float
    chamfer_squared: float
    hausdorff: float
    a_to_b_mean: float
    b_to_a_mean: float
    num_samples: int

    def to_dict(self) -> dict[str, float | int]:
        """Return a JSON-ready dict."""
        return asdict(self)


def one_sided_distances(
    VA: ArrayLike, FA: ArrayLike, VB: ArrayLike, FB: ArrayLike, n: int = DEFAULT_SAMPLES, seed: int = 0
) -> NDArray[np.float64]:
    """Return d(a_i, B) (n,) for n points a_i sampled uniformly on A."""
    P, _ = surface_points_with_normals(np.asarray(VA, np.float64), np.asarray(FA, np.int64), n, seed)
    return mesh_unsigned_distance(VB, FB, P)


def surface_distances(
    VA: ArrayLike, FA: ArrayLike, VB: ArrayLike, FB: ArrayLike, n: int = DEFAULT_SAMPLES, seed: int = 0
) -> SurfaceDistances:
    """Return Chamfer (plain and squared) and Hausdorff distances between meshes A and B.

    Examples
    --------
    >>> import trimesh
    >>> s = trimesh.creation.icosphere(subdivisions=3)
    >>> surface_distances(s.vertices, s.faces, s.vertices, s.faces, n=1000).hausdorff < 1e-9
    True
    """
    check_mesh(VA, FA, "mesh A")
    check_mesh(VB, FB, "mesh B")
    seeds = np.random.SeedSequence(seed).spawn(2)
    a_seed = int(seeds[0].generate_state(1)[0])
    b_seed = int(seeds[1].generate_state(1)[0])
    d_ab = one_sided_distances(VA, FA, VB, FB, n, a_seed)
    d_ba = one_sided_distances(VB, FB, VA, FA, n, b_seed)
    return SurfaceDistances(
        chamfer=float(d_ab.mean() + d_ba.mean()),
        chamfer_squared=float((d_ab**2).mean() + (d_ba**2).mean()),
        hausdorff=float(max(d_ab.max(), d_ba.max())),
        a_to_b_mean=float(d_ab.mean()),
        b_to_a_mean=float(d_ba.mean()),
        num_samples=int(n),
    )


def chamfer_distance(
    VA: ArrayLike, FA: ArrayLike, VB: ArrayLike, FB: ArrayLike, n: int = DEFAULT_SAMPLES, seed: int = 0
) -> float:
    """Return the symmetric point-to-surface Chamfer distance (unsquared sum of means)."""
    return surface_distances(VA, FA, VB, FB, n, seed).chamfer


def hausdorff_distance(
    VA: ArrayLike, FA: ArrayLike, VB: ArrayLike, FB: ArrayLike, n: int = DEFAULT_SAMPLES, seed: int = 0
) -> float:
    """Return the symmetric point-to-surface Hausdorff distance."""
    return surface_distances(VA, FA, VB, FB, n, seed).hausdorff


def compare_meshes(
    VA: ArrayLike, FA: ArrayLike, VB: ArrayLike, FB: ArrayLike, n: int = DEFAULT_SAMPLES, seed: int = 0
) -> SurfaceDistances:
    """Measure B against the reference A in A's normalized frame.

    Both meshes are given in one (original) frame; A's bounding box defines the
    normalization applied to both, as in fitting. A mesh that is already centred with
    longest side 1.8 is measured as it is.
    """
    check_mesh(VA, FA, "reference mesh")
    norm = Normalization.from_vertices(VA)
    return surface_distances(norm.to_normalized(VA), FA, norm.to_normalized(VB), FB, n, seed)
