"""Points on a model's zero level set, by Newton projection with autograd gradients.

Boundary sensitivity needs points x_i with f(x_i) = 0 and the spatial gradients there. Starting
from sample points near the surface (|f| below a band), each Newton step moves a point along
the gradient onto the linearized zero level set, x <- x - f(x) grad f(x) / |grad f(x)|^2. Points
that have not converged to |f| < ``tolerance`` after the steps are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.model import EditableModel, newton_projection, sdf_and_gradient


@dataclass(frozen=True)
class SurfacePoints:
    """Points on the zero level set of one head, with the SDF and its gradient there."""

    points: NDArray[np.float64]
    """(M, 3) points in the model's normalized frame."""
    values: NDArray[np.float64]
    """(M,) f at the points (|f| < the projection's tolerance)."""
    gradients: NDArray[np.float64]
    """(M, 3) grad_x f at the points."""

    @property
    def gradient_norms(self) -> NDArray[np.float64]:
        """(M,) |grad_x f|."""
        return np.asarray(np.linalg.norm(self.gradients, axis=1))


def zero_level_set_points(
    model: EditableModel,
    X: ArrayLike,
    num_points: int,
    head: int = 0,
    band: float = 0.05,
    newton_steps: int = 5,
    tolerance: float = 1e-3,
    seed: int = 0,
) -> SurfacePoints:
    """Return up to ``num_points`` points of head ``head``'s zero level set, projected from samples X.

    Parameters
    ----------
    model : a SIREN (any module mapping (n, 3) to (n, K)).
    X : (n, 3) starting candidates, e.g. the edit's sample points; those with |f| < ``band`` are used.
    num_points : M, the most points returned (a seeded random subset of the converged ones).
    head, band, newton_steps, tolerance : which head, the starting band, Newton iterations, and
        the |f| below which a projected point counts as on the surface.
    seed : seed of the subset.

    Returns
    -------
    SurfacePoints with M' <= num_points points; raises GenieInputError when none converge.
    """
    if num_points < 1:
        raise GenieInputError(f"need at least one surface point, got num_points = {num_points}")
    P = np.asarray(X, dtype=np.float64)
    f, g = sdf_and_gradient(model, P, head)
    keep = np.flatnonzero(np.abs(f) < band)
    rng = np.random.default_rng(seed)
    # Twice the requested number of candidates leaves room for the ones that do not converge.
    keep = rng.permutation(keep)[: 2 * num_points]
    P, f, g = newton_projection(model, P[keep], head, newton_steps, start=(f[keep], g[keep]))
    ok = np.flatnonzero((np.abs(f) < tolerance) & np.all(np.abs(P) <= 1.0, axis=1))[:num_points]
    if len(ok) == 0:
        raise GenieInputError(f"no sample point within |f| < {band} converged onto the zero level set of head {head}")
    return SurfacePoints(P[ok], f[ok], g[ok])
