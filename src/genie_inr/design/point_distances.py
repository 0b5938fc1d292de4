"""Signed distances at fixed points, and the one-sided distance from a point set to the surface, as functions of c.

At a point q the design's field is f(q; c) = f0(q) + P(q) c and its gradient
grad f(q; c) = grad f0(q) + J(q) c, both linear in c (J (3, k) holds the gradients of the k basis
fields). The first-order signed distance to the design's zero level set is
d(q; c) = f(q; c) / |grad f(q; c)|: exact for an exact SDF, and unchanged when the field is scaled,
so an objective built on it cannot be met by flattening the field. f0, P, grad f0 and J come from
one forward and k + 1 backward passes through the network when the points are given.
"""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import ArrayLike

from genie_inr.design.space import DesignSpace
from genie_inr.errors import GenieInputError

#: Points per autograd pass.
GRADIENT_CHUNK = 8192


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
        columns = torch.cat([space.theta0[:, None], space.B], dim=1)  # (D, k + 1): f0 and the basis fields
        grads = []
        for start in range(0, len(points), GRADIENT_CHUNK):
            x = torch.from_numpy(points[start : start + GRADIENT_CHUNK]).float().requires_grad_(True)
            h = space.net.features(x).double()
            if space.bias:
                h = torch.cat([h, torch.ones(len(h), 1, dtype=h.dtype)], dim=1)
            fields = h @ columns
            chunk = [torch.autograd.grad(fields[:, j].sum(), x, retain_graph=True)[0] for j in range(fields.shape[1])]
            grads.append(torch.stack(chunk, dim=2).double())  # (m, 3, k + 1)
        G = torch.cat(grads)
        self.gradient0 = G[:, :, 0].detach()
        self.J = G[:, :, 1:].detach()

    def field(self, c: torch.Tensor) -> torch.Tensor:
        """Return f(Q; c): (n,) for c (k,), (m, n) for c (m, k)."""
        c = c.to(torch.float64)
        return self.f0 + (c @ self.P.T if c.ndim == 2 else self.P @ c)

    def gradient(self, c: torch.Tensor) -> torch.Tensor:
        """Return grad_x f(Q; c): (n, 3) for c (k,), (m, n, 3) for c (m, k)."""
        c = c.to(torch.float64)
        if c.ndim == 2:
            return self.gradient0 + torch.einsum("naj,mj->mna", self.J, c)
        return self.gradient0 + self.J @ c

    def signed_distance(self, c: torch.Tensor) -> torch.Tensor:
        """Return d(Q; c) = f(Q; c) / |grad f(Q; c)| (negative inside), (n,) or (m, n)."""
        norm = torch.sqrt((self.gradient(c) ** 2).sum(-1) + 1e-12)
        return self.field(c) / norm

    def one_sided_distance(self, c: torch.Tensor) -> torch.Tensor:
        """Return mean_j |d(q_j; c)|: how far the point set lies from the surface (scalar or (m,))."""
        return self.signed_distance(c).abs().mean(-1)

    def mean_squared_distance(self, c: torch.Tensor) -> torch.Tensor:
        """Return mean_j d(q_j; c)^2, the smooth version of :meth:`one_sided_distance`."""
        return (self.signed_distance(c) ** 2).mean(-1)
