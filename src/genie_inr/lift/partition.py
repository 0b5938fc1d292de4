"""A smooth partition of unity on [-1, 1]^3: clamped tensor-product B-splines of degree 2 (C^1) or 3 (C^2).

Convention. ``functions_per_axis`` = m is the number of B-splines per axis, so there are K = m^3
functions psi_k(x) = B_a(x_1) B_b(x_2) B_c(x_3), indexed k = (a m + b) m + c. Each axis has the
clamped uniform knot vector on [-1, 1] with m - degree knot spans (``spans_per_axis``), so the
domain is split into (m - degree)^3 knot cells; m >= degree + 1 (one span, where the functions
are the Bernstein polynomials). Inside a cell exactly (degree + 1)^3 functions are nonzero (27 for
degree 2, 64 for degree 3), the same ones for every point of the cell.

Properties (tested): psi_k >= 0 and sum_k psi_k(x) = 1 everywhere. Points outside [-1, 1]^3 are
clamped onto the cube first, so the functions extend as constants outward and still sum to 1.

Evaluation runs in torch (any device, float32 or float64, differentiable in x inside the cube), so
the lifted model's forward pass and its gradients use it directly; :meth:`BSplinePartition.sparse_values`
and :meth:`BSplinePartition.dense_values` are the float64 NumPy forms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray

from genie_inr.errors import GenieInputError
from genie_inr.lift.defaults import DEGREES

DOMAIN_LOW = -1.0
DOMAIN_HIGH = 1.0


@dataclass(frozen=True)
class SparsePartition:
    """The nonzero partition values at n points: point i's functions ``indices[i]`` have values ``values[i]``."""

    indices: NDArray[np.int64]
    """(n, P) function indices k in 0..K-1, P = (degree + 1)^3, in the same order for every point of a cell."""
    values: NDArray[np.float64]
    """(n, P) psi_k(x_i) >= 0; each row sums to 1."""
    cells: NDArray[np.int64]
    """(n,) knot cell of each point, (s_1 S + s_2) S + s_3 for span s_j of coordinate j (S spans per axis)."""
    axis_values: NDArray[np.float64]
    """(n, 3, degree + 1) the factors: values[i, (j_1 (d + 1) + j_2) (d + 1) + j_3] = prod_a axis_values[i, a, j_a]."""
    local: NDArray[np.float64]
    """(n, 3) each point's position inside its knot cell, in [0, 1] per axis (after clamping to the cube)."""


@dataclass(frozen=True)
class BSplinePartition:
    """Clamped uniform tensor-product B-splines on [-1, 1]^3: K = m^3 functions that sum to 1.

    Parameters
    ----------
    functions_per_axis : m, the B-splines per axis; at least ``degree + 1``.
    degree : 2 or 3.

    Examples
    --------
    >>> p = BSplinePartition(functions_per_axis=4, degree=2)
    >>> p.num_functions, p.spans_per_axis, p.support_size
    (64, 2, 27)
    >>> s = p.sparse_values(np.array([[0.1, -0.5, 0.9], [2.0, -3.0, 1.0]]))
    >>> s.indices.shape, bool(np.allclose(s.values.sum(axis=1), 1.0))
    ((2, 27), True)
    """

    functions_per_axis: int
    degree: int = 2

    def __post_init__(self) -> None:
        if self.degree not in DEGREES:
            raise GenieInputError(f"B-spline degree must be one of {', '.join(map(str, DEGREES))}, got {self.degree}")
        m = self.functions_per_axis
        if not isinstance(m, int | np.integer) or isinstance(m, bool) or m < self.degree + 1:
            raise GenieInputError(
                f"a degree-{self.degree} partition needs at least {self.degree + 1} functions per axis, got {m}"
            )

    @property
    def spans_per_axis(self) -> int:
        """S = m - degree, the knot spans per axis; the domain has S^3 knot cells."""
        return self.functions_per_axis - self.degree

    @property
    def num_functions(self) -> int:
        """K = m^3."""
        return self.functions_per_axis**3

    @property
    def support_size(self) -> int:
        """P = (degree + 1)^3, the functions that are nonzero at a point."""
        return (self.degree + 1) ** 3

    @property
    def knots(self) -> NDArray[np.float64]:
        """Return the clamped knot vector of one axis, (m + degree + 1,): -1 and 1 repeated degree + 1 times."""
        d, S = self.degree, self.spans_per_axis
        inner = np.linspace(DOMAIN_LOW, DOMAIN_HIGH, S + 1)
        return np.concatenate([np.full(d, DOMAIN_LOW), inner, np.full(d, DOMAIN_HIGH)])

    def function_boxes(self) -> NDArray[np.float64]:
        """Return each function's support as a box, (K, 3, 2): [low, high] per coordinate, in [-1, 1]."""
        t, d, m = self.knots, self.degree, self.functions_per_axis
        axis = np.stack([t[np.arange(m)], t[np.arange(m) + d + 1]], axis=1)  # (m, 2): B_a lives on [t_a, t_{a+d+1}]
        a, b, c = np.meshgrid(np.arange(m), np.arange(m), np.arange(m), indexing="ij")
        return np.stack([axis[a.ravel()], axis[b.ravel()], axis[c.ravel()]], axis=1)

    def axis_values(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Return the first nonzero function and the degree + 1 nonzero values along one axis.

        Parameters
        ----------
        x : (...) coordinates; clamped to [-1, 1].

        Returns
        -------
        first : (...) int64 span s in 0..S-1; the nonzero B-splines are s, s + 1, ..., s + degree.
        values : (..., degree + 1) their values B_{s+j}(x), in x's dtype, summing to 1.
        """
        d, S = self.degree, self.spans_per_axis
        u = x.clamp(DOMAIN_LOW, DOMAIN_HIGH)
        first = ((u.detach() - DOMAIN_LOW) * (S / (DOMAIN_HIGH - DOMAIN_LOW))).floor().long().clamp_(0, S - 1)
        t = torch.as_tensor(self.knots, dtype=x.dtype, device=x.device)
        mu = first + d  # t[mu] <= u < t[mu + 1]
        # Cox-de Boor, triangular form (Piegl & Tiller, algorithm A2.2), vectorized over the points.
        left = [u - t[mu + 1 - j] for j in range(1, d + 1)]
        right = [t[mu + j] - u for j in range(1, d + 1)]
        N = [torch.ones_like(u)]
        for j in range(1, d + 1):
            saved = torch.zeros_like(u)
            nxt = []
            for r in range(j):
                temp = N[r] / (right[r] + left[j - r - 1])
                nxt.append(saved + right[r] * temp)
                saved = left[j - r - 1] * temp
            nxt.append(saved)
            N = nxt
        return first, torch.stack(N, dim=-1)

    def partition_values(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Return the nonzero functions at points x (n, 3): indices (n, P) int64 and values (n, P) in x's dtype.

        The j-th column is the same tensor-product offset (j_1, j_2, j_3) from the cell's first function for
        every point; values are differentiable in x inside the cube.
        """
        _check_points(x)
        return self._tensor_product([self.axis_values(x[:, j]) for j in range(3)])

    def _tensor_product(self, per_axis: list[tuple[torch.Tensor, torch.Tensor]]) -> tuple[torch.Tensor, torch.Tensor]:
        """Return the indices and values (n, P) of the products of the three axes' nonzero B-splines."""
        m = self.functions_per_axis
        (a, va), (b, vb), (c, vc) = per_axis
        n = len(a)
        offsets = torch.arange(self.degree + 1, device=a.device)
        # Outer products in C order: column (j_1 (d + 1) + j_2) (d + 1) + j_3 is the offset (j_1, j_2, j_3).
        ia = (a[:, None] + offsets) * (m * m)
        ib = (b[:, None] + offsets) * m
        ic = c[:, None] + offsets
        indices = (ia[:, :, None, None] + ib[:, None, :, None] + ic[:, None, None, :]).reshape(n, -1)
        psi = (va[:, :, None, None] * vb[:, None, :, None] * vc[:, None, None, :]).reshape(n, -1)
        return indices, psi

    def sparse_values(self, X: ArrayLike) -> SparsePartition:
        """Return the nonzero partition values at points X (n, 3), in float64, with each point's knot cell."""
        x = torch.from_numpy(np.ascontiguousarray(np.asarray(X, dtype=np.float64)))
        _check_points(x)
        with torch.no_grad():
            per_axis = [self.axis_values(x[:, j]) for j in range(3)]
            indices, psi = self._tensor_product(per_axis)
        S = self.spans_per_axis
        spans = torch.stack([first for first, _ in per_axis], dim=1)  # (n, 3)
        cells = (spans[:, 0] * S + spans[:, 1]) * S + spans[:, 2]
        scaled = (x.clamp(DOMAIN_LOW, DOMAIN_HIGH) - DOMAIN_LOW) * (S / (DOMAIN_HIGH - DOMAIN_LOW))
        local = (scaled - spans.double()).clamp(0.0, 1.0)
        factors = torch.stack([values for _, values in per_axis], dim=1)
        return SparsePartition(indices.numpy(), psi.numpy(), cells.numpy(), factors.numpy(), local.numpy())

    def product_bernstein_coefficients(self) -> NDArray[np.float64]:
        """Return the Bernstein coefficients of products of two B-splines on each knot span, (S, Q, 2 degree + 1).

        On span s, with local coordinate u in [0, 1], B_{s+i}(x) B_{s+j}(x) = sum_t c[s, pair, t] b_t(u) for the
        Bernstein polynomials of degree 2 degree, b_t(u) = C(2 degree, t) u^t (1 - u)^(2 degree - t); the pairs
        (i, j), i <= j, are in ``numpy.triu_indices(degree + 1)`` order (Q = (degree + 1)(degree + 2) / 2).
        Found by collocation at 2 degree + 1 points inside each span.
        """
        d, S = self.degree, self.spans_per_axis
        n = 2 * d + 1
        u = (np.arange(n) + 0.5) / n
        t = np.arange(n)
        binomial = np.array([math.comb(n - 1, k) for k in t], dtype=np.float64)
        bernstein = binomial * u[:, None] ** t * (1 - u[:, None]) ** (n - 1 - t)  # (n points, n polynomials)
        iu, ju = np.triu_indices(d + 1)
        width = (DOMAIN_HIGH - DOMAIN_LOW) / S
        out = np.empty((S, len(iu), n))
        for s in range(S):
            x = torch.from_numpy(DOMAIN_LOW + (s + u) * width)
            with torch.no_grad():
                first, values = self.axis_values(x)
            assert bool((first == s).all()), "collocation points inside span s must evaluate on span s"
            products = values.numpy()[:, iu] * values.numpy()[:, ju]  # (n points, Q)
            out[s] = np.linalg.solve(bernstein, products).T
        return out

    def dense_values(self, X: ArrayLike) -> NDArray[np.float64]:
        """Return every psi_k at points X (n, 3) as a dense float64 (n, K) matrix (for tests and small n)."""
        s = self.sparse_values(X)
        out = np.zeros((len(s.values), self.num_functions))
        np.put_along_axis(out, s.indices, s.values, axis=1)
        return out


def _check_points(x: torch.Tensor) -> None:
    """Raise GenieInputError unless the points have shape (n, 3)."""
    if x.ndim != 2 or x.shape[1] != 3:
        raise GenieInputError(f"points must have shape (n, 3), got {tuple(x.shape)}")
