"""Signed distances at fixed points, and the one-sided distance from a point set to the surface, as functions of c.

At a point q the design's field is f(q; c) = f0(q) + P(q) c (linear in c). Its first-order signed
distance to the zero level set is d(q; c) = f(q; c) / |grad f0(q)|: exact for an exact SDF at
c = 0, and the normal motion of the surface to first order in c. |grad f0| comes from autograd
through the network once, when the points are given.
"""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import ArrayLike

from genie_inr.design.space import DesignSpace
from genie_inr.errors import GenieInputError
from genie_inr.model import sdf_and_gradient


class PointDistances:
    """Distances from fixed points Q (n, 3), in the normalized frame, to the zero level set of f(.; c).

    Examples
    --------
    >>> import torch, genie_inr as gi
    >>> from genie_inr.demo import bundled_bunny_checkpoint
    >>> space = gi.DesignSpace(gi.load_checkpoint(bundled_bunny_checkpoint()), k=4, n=5000)
    >>> d = PointDistances(space, [[0.0, 0.0, 0.0], [0.9, 0.9, 0.9]])
    >>> d.signed_distance(torch.zeros(4)).shape
    torch.Size([2])
    """

    def __init__(self, space: DesignSpace, Q: ArrayLike) -> None:
        points = np.asarray(Q, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
            raise GenieInputError(f"points must have shape (n, 3) with n >= 1, got {points.shape}")
        if not np.all(np.isfinite(points)):
            raise GenieInputError(f"points hold {int(np.sum(~np.isfinite(points)))} NaN or Inf values")
        self.points = points
        f0, P = space.field_basis(points)
        self.f0 = torch.from_numpy(f0)
        self.P = torch.from_numpy(P)
        _, g = sdf_and_gradient(space.net, points, space.head)
        self.gradient_norm = torch.clamp(torch.from_numpy(np.linalg.norm(g, axis=1)), min=1e-6)

    def field(self, c: torch.Tensor) -> torch.Tensor:
        """Return f(Q; c): (n,) for c (k,), (m, n) for c (m, k)."""
        c = c.to(torch.float64)
        return self.f0 + (c @ self.P.T if c.ndim == 2 else self.P @ c)

    def signed_distance(self, c: torch.Tensor) -> torch.Tensor:
        """Return d(Q; c) = f(Q; c) / |grad f0(Q)| (negative inside), (n,) or (m, n)."""
        return self.field(c) / self.gradient_norm

    def one_sided_distance(self, c: torch.Tensor) -> torch.Tensor:
        """Return mean_j |d(q_j; c)|: how far the point set lies from the surface (scalar or (m,))."""
        return self.signed_distance(c).abs().mean(-1)

    def mean_squared_distance(self, c: torch.Tensor) -> torch.Tensor:
        """Return mean_j d(q_j; c)^2, the smooth version of :meth:`one_sided_distance`."""
        return (self.signed_distance(c) ** 2).mean(-1)
