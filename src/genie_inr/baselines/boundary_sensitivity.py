"""Boundary sensitivity (Berzins, Ibing & Kobbelt, ICLR 2023) for the last layer: the linearized surface motion.

A parameter change dtheta moves the zero level set along the normal n = grad f / |grad f| by
-(df/dtheta) dtheta / |grad f| to first order. Asking for a normal displacement delta_i at the
surface points x_i gives the linear system B dtheta = delta with rows B_i = -(df/dtheta)(x_i) / |grad f(x_i)|.
For the last layer df/dtheta = [h(x_i); 1]. As in the authors' code, it is solved with Tikhonov
regularization, as the least-squares problem of the stacked system [B; lambda I] dtheta = [delta; 0],
here in float64.

The desired displacement is delta_i = -sdf_target(x_i): the closest-point signed distance to the
target (negative inside), the first-order stand-in for the distance along the normal. A point
outside the target (sdf > 0) must move inward, against the outward normal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.baselines.surface_points import SurfacePoints, zero_level_set_points
from genie_inr.errors import GenieInputError
from genie_inr.gram import feature_matrix
from genie_inr.model import EditableModel

#: The authors' default Tikhonov weight (their ``lmbd``), multiplying the identity in the stacked system.
DEFAULT_TIKHONOV = 2.0

SDFFunction = Callable[[NDArray[np.float64]], NDArray[np.float64]]


@dataclass(frozen=True)
class BoundaryTarget:
    """Surface points of the current model, what they need to do, and the last-layer features there."""

    surface: SurfacePoints
    """The points x_i (M, 3) on the current zero level set, with f and grad f."""
    displacement: NDArray[np.float64]
    """(M,) delta_i, the desired motion along the outward normal."""
    features: NDArray[np.float64]
    """(M, D + 1) [h(x_i); 1], float64."""

    @property
    def sdf_change(self) -> NDArray[np.float64]:
        """(M,) the SDF change that realizes delta to first order: -delta_i |grad f(x_i)| - f(x_i).

        Then f_new(x_i) = -delta_i |grad f(x_i)|, so f_new vanishes at x_i + delta_i n_i.
        """
        return -self.displacement * self.surface.gradient_norms - self.surface.values

    def sensitivity_matrix(self) -> NDArray[np.float64]:
        """(M, D + 1) B with rows -[h(x_i); 1] / |grad f(x_i)|."""
        return -self.features / self.surface.gradient_norms[:, None]


def boundary_target(
    model: EditableModel,
    target_sdf: SDFFunction,
    X: ArrayLike,
    num_points: int,
    head: int = 0,
    seed: int = 0,
) -> BoundaryTarget:
    """Return the surface points of head ``head`` (projected from samples X), their displacements and features.

    Parameters
    ----------
    model : the SIREN being edited.
    target_sdf : the target's signed distance (n, 3) -> (n,), negative inside (closest-point queries).
    X : (n, 3) sample points to project onto the zero level set.
    num_points : M, the most surface points.
    head, seed : the edited head; the seed of the point subset.
    """
    surface = zero_level_set_points(model, X, num_points, head=head, seed=seed)
    displacement = -np.asarray(target_sdf(surface.points), dtype=np.float64)
    return BoundaryTarget(surface, displacement, feature_matrix(model, surface.points, bias=True))


def boundary_sensitivity_update(target: BoundaryTarget, tikhonov: float = DEFAULT_TIKHONOV) -> NDArray[np.float64]:
    """Return the last-layer update dtheta (D + 1,) solving min ||B dtheta - delta||^2 + tikhonov^2 ||dtheta||^2.

    Examples
    --------
    A displacement the last layer can realize exactly is recovered when the regularization vanishes:

    >>> from genie_inr.baselines.surface_points import SurfacePoints
    >>> rng = np.random.default_rng(0)
    >>> S = SurfacePoints(rng.normal(size=(50, 3)), np.zeros(50), np.tile([0.0, 0.0, 2.0], (50, 1)))
    >>> H = np.c_[rng.normal(size=(50, 4)), np.ones(50)]
    >>> d = np.arange(5.0)
    >>> t = BoundaryTarget(S, -H @ d / 2.0, H)
    >>> bool(np.allclose(boundary_sensitivity_update(t, tikhonov=0.0), d))
    True
    """
    if tikhonov < 0 or not np.isfinite(tikhonov):
        raise GenieInputError(f"the Tikhonov weight must be finite and >= 0, got {tikhonov}")
    B = target.sensitivity_matrix()
    D = B.shape[1]
    A = np.vstack([B, tikhonov * np.eye(D)])
    c = np.concatenate([target.displacement, np.zeros(D)])
    solution, *_ = np.linalg.lstsq(A, c, rcond=None)
    return np.asarray(solution, dtype=np.float64)
