"""The point-cloud edit: the head's surface moved through a scan's points, in the full last layer or in k modes.

Rows come from :func:`~genie_inr.edit.point_cloud_rows` (f(p_j) + h(p_j)^T dtheta = 0, and the
normal rows when normals are given). The unknowns are the head's whole [w; b] (``basis=None``)
or c in dtheta = B c for the first k modes in SDF units (:func:`~genie_inr.edit.mode_basis`, a design
space's coordinates). The solve is a regularized least squares whose penalty is the field's
mean-square change over the domain (see :func:`edit_to_points`), or with ``robust`` the Huber IRLS
of :mod:`genie_inr.edit.robust_weights` on the same problem.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from genie_inr.edit.defaults import POINT_TOLERANCE, SMOOTHNESS
from genie_inr.edit.robust_weights import huber_ridge
from genie_inr.edit.targets import NORMAL_OFFSET, mode_basis, point_cloud_rows, shape_target
from genie_inr.edit.weighted import penalized_least_squares
from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator, feature_matrix
from genie_inr.model import EditableModel, head_parameters, sdf_and_gradient
from genie_inr.modes import deformation_modes


@dataclass(frozen=True)
class PointEditResult:
    """The update and what it achieved on the rows."""

    delta: NDArray[np.float64]
    """(D,) the head's update dtheta (= B c in a basis)."""
    coordinates: NDArray[np.float64] | None
    """(k,) c when solved in a basis, else None."""
    eta: float
    """||H dtheta||^2 / ||y||^2 on the rows: the share of the wanted change the span realizes."""
    eta_weighted: float
    """The same with the final robust weights (equal to eta without ``robust``)."""
    fraction_within: float
    """Share of the scan's points with |f_edited(p)| <= tolerance."""
    fraction_within_inliers: float
    """That share among the points the robust weights keep (weight >= 0.5); all points without ``robust``."""
    rms_at_points: float
    """rms of f_edited over the scan's points."""
    rms_change: float
    """rms of the SDF change over the Gram's samples, sqrt(dtheta^T G dtheta / N)."""
    tolerance: float
    num_points: int
    num_rows: int
    robust_iterations: int
    inlier_fraction: float
    """Share of the points with final weight >= 0.5 (1 without ``robust``)."""
    seconds: float
    weights: NDArray[np.float64] | None = None
    """(num_rows,) the final robust weights, or None."""

    def to_dict(self) -> dict[str, object]:
        """Return the JSON-ready figures (without the arrays' bulk: delta and weights are left out)."""
        d = asdict(self)
        for key in ("delta", "weights"):
            d.pop(key)
        if self.coordinates is not None:
            d["coordinates"] = self.coordinates.tolist()
        return d


def edit_to_points(
    model: EditableModel,
    points: ArrayLike,
    gram: GramOperator,
    head: int = 0,
    normals: ArrayLike | None = None,
    model_normals: bool = False,
    k: int | None = None,
    smoothness: float = SMOOTHNESS,
    robust: bool = False,
    tolerance: float = POINT_TOLERANCE,
    offset: float = NORMAL_OFFSET,
) -> PointEditResult:
    """Return the last-layer update that puts head ``head``'s zero level set through the points (n, 3).

    Minimizes (1/M) sum_i w_i (f(x_i) + h(x_i)^T dtheta - z_i)^2 + smoothness * rms^2, over the M rows
    of :func:`point_cloud_rows`, where rms is the rms change of the SDF over the Gram's samples,
    rms^2 = dtheta^T G dtheta / N. Zero rows alone are also met by flattening the field (a noisy scan
    is fitted best by |grad f| -> 0), so normal rows pin the slope: f(p +- t n) = +-t with the scan's
    normals; without them (``model_normals``), n is the base model's unit gradient at p (one autograd
    pass) and the rows keep the base's profile across the surface, shifted to pass through p:
    f(p +- t n) = f0(p +- t n) - f0(p), the first-order normal motion of the surface to p.
    The smoothness term keeps the field away from the scan as it was. In the first k modes (dtheta = B c,
    :func:`~genie_inr.edit.mode_basis`) rms = ||c||, so it is a plain ridge on c.

    Parameters
    ----------
    model : the editable model; points (and normals) in its normalized frame.
    gram : the Gram G = H^T H over the domain's samples (its bias choice is the edit's).
    normals, model_normals : the scan's unit outward normals (n, 3); without them, normal rows
        along the model's gradient (``model_normals=True``; it helps on noisy scans and costs
        accuracy on clean ones, docs/design-space.md) or none (the default).
    k : None (edit every entry of [w; b]) or the number of modes to edit in.
    smoothness : the weight of the field's mean-square change (see :data:`SMOOTHNESS`).
    robust : Huber IRLS weights against outliers.
    tolerance, offset : see :data:`POINT_TOLERANCE` and :func:`point_cloud_rows`.
    """
    if not (np.isfinite(smoothness) and smoothness >= 0):
        raise GenieInputError(f"smoothness must be a non-negative number, got {smoothness}")
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise GenieInputError(f"the tolerance must be positive, got {tolerance}")
    t0 = time.perf_counter()
    P = np.asarray(points, dtype=np.float64)
    own_normals = normals is None and model_normals
    if own_normals and P.ndim == 2 and P.shape[1:] == (3,) and np.all(np.isfinite(P)):
        _, g = sdf_and_gradient(model, P, head)
        normals = g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-12)
    X, z = point_cloud_rows(P, normals, offset)
    n = len(X) // (1 if normals is None else 3)
    H = feature_matrix(model, X, gram.bias)
    if H.shape[1] != gram.dim:
        raise GenieInputError(f"the Gram has {gram.dim} columns, the model's features {H.shape[1]}")
    theta = head_parameters(model, head, gram.bias)
    f = H @ theta
    if own_normals:
        # Along the model's own normal, keep its profile and shift it: f(p +- t n) = f0(p +- t n) - f0(p).
        z = f - np.tile(f[:n], 3)
    y = shape_target(z, X, f)
    if k is None:
        B, A, metric = None, H, gram.unnormalized / gram.num_points
    else:
        B = mode_basis(deformation_modes(gram), k)
        A, metric = H @ B, None  # B^T (G / N) B = I
    penalty = smoothness * len(X)  # the objective is a mean over the rows: times M for the sum of squares
    if robust:
        fit = huber_ridge(A, y, penalty, metric)
        x, w, iterations = fit.delta, fit.weights, fit.iterations
    else:
        x, w, iterations = penalized_least_squares(A, y, None, penalty, metric), None, 0
    y_hat = A @ x
    yy = float(y @ y)
    eta = float(y_hat @ y_hat) / yy if yy > 0 else 1.0
    if w is None:
        eta_weighted = eta
    else:
        wyy = float(y @ (w * y))
        eta_weighted = float(y_hat @ (w * y_hat)) / wyy if wyy > 0 else 1.0
    f_points = (H @ theta + y_hat)[:n]
    on = np.abs(f_points) <= tolerance
    keep = np.ones(n, dtype=bool) if w is None else w[:n] >= 0.5
    delta = x if B is None else B @ x
    rms = float(np.sqrt(max(float(delta @ (gram.unnormalized @ delta)) / gram.num_points, 0.0)))
    return PointEditResult(
        delta=delta,
        coordinates=None if B is None else x,
        eta=eta,
        eta_weighted=eta_weighted,
        fraction_within=float(on.mean()),
        fraction_within_inliers=float(on[keep].mean()) if keep.any() else 0.0,
        rms_at_points=float(np.sqrt(np.mean(f_points**2))),
        rms_change=rms,
        tolerance=float(tolerance),
        num_points=n,
        num_rows=len(X),
        robust_iterations=iterations,
        inlier_fraction=float(keep.mean()),
        seconds=time.perf_counter() - t0,
        weights=w,
    )
