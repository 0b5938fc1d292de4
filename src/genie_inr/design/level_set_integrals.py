"""Enclosed volume, surface area and centroid of {f(.; c) < 0} as differentiable functions of c.

No marching cubes is involved: the integrals are sums over the nodes of a regular grid over
[-1, 1]^3 (spacing h, each node weighing h^3), with a smoothed Heaviside H_eps and delta
delta_eps of the field (Osher and Fedkiw's cosine kernel, support |s| < eps, eps = ``smoothing`` x h):

- V(c) = h^3 sum_i H*(-f_i(c)) with H* = (4 H_eps - H_2eps) / 3, the Richardson combination of two
  smoothings, which cancels the smoothing's leading bias (see below),
- A(c) = h^3 sum_i delta_eps(f_i(c)) |grad f_i(c)|, with grad f from central differences of the
  grid values (the co-area formula),
- x_c(c) = h^3 sum_i x_i H*(-f_i(c)) / V(c).

Because f(x; c) = f0(x) + P(x) c is linear in c, only the nodes of a band |f0| < reach + eps + 2h
around the base surface need their values (reach + 2 eps + 2h); the nodes inside the base shape and outside the band
count as a constant. The band is found coarse to fine: the field on every 4th node first, then
the fine nodes of the coarse cells that can reach the band (a Lipschitz bound on f0).
:meth:`LevelSetIntegrals.max_change` says how far a design moves the field on the band; beyond
``reach`` the smoothed surface can leave it, and the numbers are no longer right.

Accuracy. A single smoothing H_eps biases the volume by (sigma^2 / 2) times the integral of twice
the mean curvature over the surface, sigma^2 = (1/3 - 2/pi^2) eps^2 the kernel's variance. The bias is
proportional to eps^2, so (4 V_eps - V_2eps) / 3 removes it; what is left is the grid's quadrature error.
The agreement with meshed quantities is tested in ``tests/design``; its size is in docs/design-space.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import torch
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.mesh import GRID_HIGH, GRID_LOW, MIN_RESOLUTION

#: f(X; c) = f0 + P c at points X: (f0 (n,), P (n, k)); :meth:`DesignSpace.field_basis` is one.
FieldBasis = Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.float64]]]

#: Default kernel half-width in grid steps.
DEFAULT_SMOOTHING = 1.5
#: Default largest |f(c) - f0| on the band for which the integrals hold (SDF units).
DEFAULT_REACH = 0.05
#: Fine nodes per coarse cell edge of the band search.
COARSE_STEP = 4


def smoothed_heaviside(s: torch.Tensor, eps: float) -> torch.Tensor:
    """Return H_eps(s): 0 below -eps, 1 above eps, 1/2 (1 + s/eps + sin(pi s/eps)/pi) between (C^1)."""
    t = torch.clamp(s / eps, -1.0, 1.0)
    return 0.5 * (1.0 + t + torch.sin(math.pi * t) / math.pi)


def smoothed_delta(s: torch.Tensor, eps: float) -> torch.Tensor:
    """Return delta_eps(s) = H_eps'(s) = (1 + cos(pi s/eps)) / (2 eps) inside |s| < eps, 0 outside."""
    t = torch.clamp(s / eps, -1.0, 1.0)
    return (1.0 + torch.cos(math.pi * t)) / (2.0 * eps)


class LevelSetIntegrals:
    """Volume, area and centroid of the design c's interior, by a smoothed level set on a grid band.

    Parameters
    ----------
    field_basis : X (n, 3) -> (f0 (n,), P (n, k)) with f(X; c) = f0 + P c.
    resolution : grid nodes per axis over [-1, 1]^3.
    smoothing : eps in grid steps.
    reach : the largest field change |P c| on the band the integrals are meant for.
    lipschitz : bound of |grad f0| used to skip coarse cells far from the band.

    Examples
    --------
    >>> import numpy as np, torch
    >>> sphere = lambda X: (np.linalg.norm(X, axis=1) - 0.5, np.ones((len(X), 1)))  # f = |x| - 0.5 + c
    >>> q = LevelSetIntegrals(sphere, resolution=64)
    >>> v = float(q.volume(torch.zeros(1, dtype=torch.float64)))
    >>> abs(v / (4 / 3 * np.pi * 0.5**3) - 1) < 0.01
    True
    """

    def __init__(
        self,
        field_basis: FieldBasis,
        resolution: int = 96,
        smoothing: float = DEFAULT_SMOOTHING,
        reach: float = DEFAULT_REACH,
        lipschitz: float = 2.0,
    ) -> None:
        if resolution < MIN_RESOLUTION:
            raise GenieInputError(f"resolution must be at least {MIN_RESOLUTION}, got {resolution}")
        if not (smoothing >= 0.5 and np.isfinite(smoothing)):
            raise GenieInputError(f"smoothing must be at least half a grid step, got {smoothing}")
        if not (reach >= 0 and np.isfinite(reach)):
            raise GenieInputError(f"reach must be a non-negative number, got {reach}")
        R = self.resolution = int(resolution)
        self.h = h = (GRID_HIGH - GRID_LOW) / (R - 1)
        self.eps = smoothing * h
        self.reach = float(reach)
        self.band = self.reach + 2.0 * self.eps + 2.0 * h
        axis = np.linspace(GRID_LOW, GRID_HIGH, R)
        fine = self._band_candidates(field_basis, axis, lipschitz)
        X = np.stack([axis[fine[0]], axis[fine[1]], axis[fine[2]]], axis=-1)
        f0, P = field_basis(X)
        in_band = np.abs(f0) < self.band
        deep = self._deep_inside & ~self._candidate
        inside = ~in_band & (f0 < 0)
        flat_deep = np.flatnonzero(deep.reshape(-1))
        xi, yi, zi = np.unravel_index(flat_deep, (R, R, R))
        Xi = X[inside]
        self.inside_count = int(len(flat_deep) + len(Xi))
        self.inside_moment = np.array([axis[xi].sum(), axis[yi].sum(), axis[zi].sum()]) + Xi.sum(axis=0)
        keep = np.flatnonzero(in_band)
        self.points = X[keep]
        self.f0 = torch.from_numpy(f0[keep].copy())
        self.P = torch.from_numpy(np.ascontiguousarray(P[keep]))
        self._neighbours(tuple(a[keep] for a in fine))

    def _band_candidates(
        self, field_basis: FieldBasis, axis: NDArray[np.float64], lipschitz: float
    ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
        """Return the fine node indices (i, j, k) whose coarse cell can reach the band; record the deep interior."""
        R, s = self.resolution, COARSE_STEP
        nc = -(-(R - 1) // s) + 1
        corners = np.minimum(np.arange(nc) * s, R - 1)
        C = np.stack(np.meshgrid(*(axis[corners],) * 3, indexing="ij"), axis=-1).reshape(-1, 3)
        fc, _ = field_basis(C)
        fc = fc.reshape(nc, nc, nc)
        cube = [fc[a : a + nc - 1, b : b + nc - 1, d : d + nc - 1] for a in (0, 1) for b in (0, 1) for d in (0, 1)]
        lo, hi = np.minimum.reduce(cube), np.maximum.reduce(cube)
        margin = self.band + lipschitz * s * self.h * np.sqrt(3.0) / 2.0
        active = ~((lo > margin) | (hi < -margin))
        owner = np.minimum(np.arange(R) // s, nc - 2)
        self._candidate = active[np.ix_(owner, owner, owner)]
        self._deep_inside = (hi < -margin)[np.ix_(owner, owner, owner)]
        i, j, k = np.nonzero(self._candidate)
        return i, j, k

    def _neighbours(self, ijk: tuple[NDArray[np.int64], ...]) -> None:
        """Index the band's axis neighbours: central differences where both are in the band, one-sided otherwise."""
        R = self.resolution
        lookup = np.full(R**3, -1, dtype=np.int64)
        flat = (ijk[0] * R + ijk[1]) * R + ijk[2]
        lookup[flat] = np.arange(len(flat))
        own = np.arange(len(flat))
        plus, minus, step = [], [], []
        for a in range(3):
            nb = []
            for delta in (1, -1):
                moved = ijk[a] + delta
                ok = (moved >= 0) & (moved < R)
                idx = np.full(len(flat), -1, dtype=np.int64)
                shifted = list(ijk)
                shifted[a] = np.clip(moved, 0, R - 1)
                idx[ok] = lookup[((shifted[0] * R + shifted[1]) * R + shifted[2])[ok]]
                nb.append(idx)
            p, m = nb
            count = (p >= 0).astype(np.float64) + (m >= 0)
            plus.append(np.where(p >= 0, p, own))
            minus.append(np.where(m >= 0, m, own))
            step.append(np.where(count > 0, count * self.h, np.inf))
        self._plus = torch.from_numpy(np.stack(plus))
        self._minus = torch.from_numpy(np.stack(minus))
        self._step = torch.from_numpy(np.stack(step))

    @property
    def num_band_nodes(self) -> int:
        """The number of grid nodes whose values depend on c."""
        return int(len(self.f0))

    def field(self, c: torch.Tensor) -> torch.Tensor:
        """Return f at the band nodes: (n,) for c (k,), (m, n) for c (m, k)."""
        c = c.to(torch.float64)
        return self.f0 + (c @ self.P.T if c.ndim == 2 else self.P @ c)

    def max_change(self, c: torch.Tensor) -> float:
        """Return max |f(c) - f0| over the band nodes (compare with ``reach``)."""
        c = c.detach().to(torch.float64)
        return float((c @ self.P.T if c.ndim == 2 else self.P @ c).abs().max())

    def _inside_weight(self, f: torch.Tensor) -> torch.Tensor:
        """Return H*(-f) = (4 H_eps(-f) - H_2eps(-f)) / 3 at the band nodes."""
        return (4.0 * smoothed_heaviside(-f, self.eps) - smoothed_heaviside(-f, 2.0 * self.eps)) / 3.0

    def volume(self, c: torch.Tensor) -> torch.Tensor:
        """Return the enclosed volume V(c): a scalar for c (k,), (m,) for c (m, k)."""
        return self.h**3 * (self.inside_count + self._inside_weight(self.field(c)).sum(-1))

    def area(self, c: torch.Tensor) -> torch.Tensor:
        """Return the surface area A(c) (scalar or (m,))."""
        f = self.field(c)
        grad_sq = torch.zeros_like(f)
        for a in range(3):
            grad_sq = grad_sq + ((f[..., self._plus[a]] - f[..., self._minus[a]]) / self._step[a]) ** 2
        norm = torch.sqrt(grad_sq + 1e-24)
        return self.h**3 * (smoothed_delta(f, self.eps) * norm).sum(-1)

    def centroid(self, c: torch.Tensor) -> torch.Tensor:
        """Return the interior's centroid (3,) for c (k,), (m, 3) for c (m, k)."""
        weight = self._inside_weight(self.field(c))
        X = torch.from_numpy(self.points)
        moment = torch.from_numpy(self.inside_moment) + weight @ X
        count = self.inside_count + weight.sum(-1)
        return moment / count.unsqueeze(-1)
