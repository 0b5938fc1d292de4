"""The closed-form last layer: every head's least-squares weights on the current trunk's features, in float64.

The output layer is linear, f_k(x) = w_k . h(x) + b_k, so for a fixed trunk the weights that minimise the
SDF value term sum_i (f_k(x_i) - y_ik)^2 over a sample are one ridge solve on the features
H = [h(x_i); 1] (M, D + 1):

    theta_k = (H^T H + gamma I)^-1 H^T y_k,        gamma = ridge * trace(H^T H) / (D + 1)

All K heads share the Gram H^T H, so a multi-head model costs one factorization and K right-hand sides.
This is the solve of GENIE's edit (:mod:`genie_inr.edit.ridge_solver`) with the shape's own SDF as the
target; during a fit it is variable projection: Adam moves the trunk and the last layer follows in closed
form. Only the value term is solved for; the eikonal term (which needs gradients in x) stays with Adam.

``gamma`` is relative to the mean eigenvalue of the Gram, so one ``ridge`` means the same for any sample
size or network; ``ridge = 0`` is the exact least-squares solution of a full-rank H.
"""

from __future__ import annotations

import torch
from torch import nn

from genie_inr.distributed import ProcessGroup
from genie_inr.errors import GenieInputError
from genie_inr.model import EditableModel, last_layer


def last_layer_normal_equations(h: torch.Tensor, Y: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Return the Gram G = H^T H (D + 1, D + 1) and the right-hand sides H^T Y (D + 1, K) in float64.

    Parameters
    ----------
    h : (M, D) features of M points (any float dtype; the bias column of ones is appended here).
    Y : (M, K) targets, one column per head.
    """
    if h.ndim != 2 or Y.ndim != 2 or len(h) != len(Y):
        raise GenieInputError(
            f"features (M, D) and targets (M, K) must have as many rows, got {tuple(h.shape)} and {tuple(Y.shape)}"
        )
    H = torch.empty((len(h), h.shape[1] + 1), dtype=torch.float64, device=h.device)
    H[:, :-1] = h.detach()
    H[:, -1] = 1.0
    return H.T @ H, H.T @ Y.detach().to(torch.float64)


def solve_last_layer_equations(G: torch.Tensor, HtY: torch.Tensor, ridge: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Return the ridge solution (W (K, D), b (K,)), float64, of the normal equations G theta = H^T Y.

    ``gamma = ridge * trace(G) / (D + 1)`` is added to G's diagonal (module docstring). A Cholesky
    factorization is tried first; if G + gamma I is not numerically positive definite (a rank-deficient
    sample with ``ridge = 0``), the minimum-norm least-squares solution is returned instead.
    """
    if not (ridge >= 0.0 and ridge < float("inf")):
        raise GenieInputError(f"the last layer's ridge must be a non-negative number, got {ridge}")
    n = len(G)
    gamma = ridge * float(torch.trace(G)) / n
    A = G + gamma * torch.eye(n, dtype=G.dtype, device=G.device)
    L, info = torch.linalg.cholesky_ex(A)
    if int(info) == 0:
        theta = torch.cholesky_solve(HtY, L)
    else:
        theta = torch.linalg.lstsq(A.cpu(), HtY.cpu(), driver="gelsd").solution.to(G.device)
    return theta[:-1].T.contiguous(), theta[-1].clone()


def least_squares_last_layer(h: torch.Tensor, Y: torch.Tensor, ridge: float = 0.0) -> tuple[torch.Tensor, torch.Tensor]:
    """Return every head's ridge least-squares last layer (W (K, D), b (K,)), float64, on features h (M, D).

    W and b minimise sum_i ||W h_i + b - Y_i||^2 + gamma ||[W b]||^2 (module docstring for gamma).

    Examples
    --------
    >>> h = torch.randn(200, 5, dtype=torch.float64)
    >>> M = torch.arange(10.0, dtype=torch.float64).reshape(5, 2)
    >>> W, b = least_squares_last_layer(h, h @ M + 3.0)
    >>> bool(torch.allclose(W, M.T)), [round(v, 9) for v in b.tolist()]
    (True, [3.0, 3.0])
    """
    G, HtY = last_layer_normal_equations(h, Y)
    return solve_last_layer_equations(G, HtY, ridge)


@torch.no_grad()
def fit_last_layer(
    model: EditableModel,
    X: torch.Tensor,
    Y: torch.Tensor,
    ridge: float = 0.0,
    group: ProcessGroup | None = None,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Set every head of ``model`` to its least-squares last layer at points X (M, 3), targets Y (M, K).

    The features are computed without autograd; the solve is float64 and the result is rounded once to
    the layer's dtype. With a distributed ``group`` the normal equations of every rank's own X and Y are
    summed first, so every rank sets the same weights: those of all ranks' points together.

    Returns
    -------
    (W (K, D), b (K,)) : the float64 solution that was written into ``model.final``.
    """
    final = last_layer(model)
    G, HtY = last_layer_normal_equations(model.features(X), Y)
    if group is not None and group.distributed:
        G, HtY = group.sum_tensor(G), group.sum_tensor(HtY)
    W, b = solve_last_layer_equations(G, HtY, ridge)
    final.weight.copy_(W.to(final.weight.dtype))
    final.bias.copy_(b.to(final.bias.dtype))
    return W, b


class ProjectedLastLayer:
    """Variable projection in a fit: at every step, each head's last layer solved in closed form for the batch.

    :meth:`sdf` takes the batch's features h (B, D), still attached to the trunk's graph, and targets
    Y (B, K); it solves the normal equations of the batch (float64; with ``memory`` m > 0 blended with the
    earlier batches' as G_t = m G_{t-1} + H_t^T H_t, and likewise H^T Y, so the solve sees about
    1 / (1 - m) batches), writes the solution into ``final`` and returns ``final(h)`` with the solution as
    a constant. The gradient of a loss of that output with respect to the trunk is then, by the envelope
    theorem, the gradient of the loss with the last layer eliminated (for the value term it was solved for).
    With a distributed ``group`` every rank's normal equations are summed before the solve, so every rank
    solves for the global batch and holds the same last layer.

    The buffers (the float64 features with their bias column, the Gram and the right-hand sides) are
    allocated at the first step and reused.
    """

    def __init__(self, final: nn.Linear, ridge: float, memory: float = 0.0, group: ProcessGroup | None = None) -> None:
        if not 0.0 <= memory < 1.0:
            raise GenieInputError(f"the last layer's memory must lie in [0, 1), got {memory}")
        self.final = final
        self.ridge = ridge
        self.memory = memory
        self.group = group
        self._H: torch.Tensor | None = None
        self._G: torch.Tensor | None = None
        self._HtY: torch.Tensor | None = None
        self._G_sum: torch.Tensor | None = None
        self._HtY_sum: torch.Tensor | None = None

    def sdf(self, h: torch.Tensor, Y: torch.Tensor) -> torch.Tensor:
        """Return every head's SDF (B, K) at the batch of features h (B, D), after solving for targets Y (B, K)."""
        G, HtY = self._normal_equations(h, Y)
        if self.group is not None and self.group.distributed:
            G, HtY = self.group.sum_tensor(G), self.group.sum_tensor(HtY)
        if self.memory > 0.0:
            if self._G_sum is None or self._HtY_sum is None:
                self._G_sum, self._HtY_sum = G.clone(), HtY.clone()
            else:
                self._G_sum.mul_(self.memory).add_(G)
                self._HtY_sum.mul_(self.memory).add_(HtY)
            G, HtY = self._G_sum, self._HtY_sum
        W, b = solve_last_layer_equations(G, HtY, self.ridge)
        with torch.no_grad():
            self.final.weight.copy_(W)
            self.final.bias.copy_(b)
        return torch.addmm(self.final.bias.detach(), h, self.final.weight.detach().t())

    def _normal_equations(self, h: torch.Tensor, Y: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        rows, width = h.shape
        if self._H is None or self._H.shape[0] != rows:
            self._H = torch.empty((rows, width + 1), dtype=torch.float64, device=h.device)
            self._H[:, -1] = 1.0
            self._G = torch.empty((width + 1, width + 1), dtype=torch.float64, device=h.device)
            self._HtY = torch.empty((width + 1, Y.shape[1]), dtype=torch.float64, device=h.device)
        assert self._G is not None and self._HtY is not None
        H = self._H
        H[:, :-1] = h.detach()
        torch.mm(H.t(), H, out=self._G)
        torch.mm(H.t(), Y.detach().to(torch.float64), out=self._HtY)
        return self._G, self._HtY


class BandSolves:
    """A fit's periodic and final solves: each sets the last layer to the least-squares fit on fresh band points.

    Each :meth:`solve` draws ``n`` of the training points X (N, 3), Y (N, K) with ``generator``, among those
    within ``band`` of some head's surface (min_k |Y_k| <= band; all points if ``band`` is 0 or none is that
    close), and calls :func:`fit_last_layer` on them: the SDF value term where the surface is decided. With a
    distributed ``group`` each rank draws its own ``n`` points (its generator is its own) and the ranks' normal
    equations are summed, so every rank sets the same last layer.
    """

    def __init__(
        self,
        X: torch.Tensor,
        Y: torch.Tensor,
        n: int,
        band: float,
        ridge: float,
        generator: torch.Generator,
        group: ProcessGroup | None = None,
    ) -> None:
        pool = torch.arange(len(X), device=X.device)
        if band > 0.0:
            near = pool[Y.abs().min(dim=1).values <= band]
            pool = near if len(near) else pool
        self.X, self.Y, self.pool = X, Y, pool
        self.n, self.ridge, self.generator, self.group = n, ridge, generator, group

    def solve(self, model: EditableModel) -> tuple[torch.Tensor, torch.Tensor]:
        """Solve ``model``'s last layer on a fresh draw of band points; return the float64 (W, b) it was set to."""
        draw = torch.randint(len(self.pool), (self.n,), generator=self.generator).to(self.pool.device)
        idx = self.pool[draw]
        return fit_last_layer(model, self.X[idx], self.Y[idx], self.ridge, self.group)
