"""Edit targets, each turned into y: the wanted change of one head's SDF at the sample points.

Every target kind has one builder here, and everything else (CLI, editor, studies, demo) calls it:

- modes (:func:`mode_parameters`, :func:`mode_target`): dtheta = sum_k a_k v_k / rms_k and
  y = H dtheta, so each amplitude a_k is in SDF units (the rms of that mode's change over the
  samples), not in raw eigenvector units;
- shape (:func:`shape_target`): y = sdf_target(x) - f(x), the target's SDF in the model's
  normalized frame minus the head's current SDF;
- blend (:func:`blend_parameters`, :func:`blend_target`, :func:`head_blend_target`):
  y = sum_j w_j f_j(x) - f(x), any real weights over the model's heads (interpolation, extrapolation);
- displacement: a displacement field u (a drag, a brush of :mod:`genie_inr.deform`) moves the zero
  level set with it; to first order the SDF of the moved shape at x is f(x - u(x)) ~ f(x) - grad f . u,
  so y = -grad f(x) . u(x) (:func:`displacement_target`) needs no target mesh, no mesh distance
  queries and no meshing, only the gradients at the samples (once per session);
- transported: for strokes larger than the features they move (an ear pulled by three brush radii)
  the first order breaks down; :func:`transported_target` carries the SDF along the stroke instead:
  sample j moves to x_j + u_j with its value and gradient, and the new SDF at a sample x is the
  inverse-distance blend of the first-order extrapolations f(x_j) + grad f(x_j) . (x - x_j - u_j)
  from its k nearest moved samples (a k-d tree, no network pass);
- pullback: the exact SDF-like field whose zero level set is the moved surface,
  y(x) = f(phi^-1(x)) - f(x) with phi(x) = x + u(x) (:func:`pullback_target`): the inverse map by
  fixed-point iteration (:func:`~genie_inr.edit.displacement.inverse_points`) and f at the
  pulled-back points by one forward pass of the head, no gradients and no target mesh;
- points (:func:`point_cloud_rows`): a scan the edited surface should pass through: rows at the
  points with wanted SDF 0 and, with normals, rows at p +- t n with wanted SDF +-t; then
  y = z - f(X) as for a shape (:func:`shape_target` with the values z);
- raw (:func:`check_raw_target`): y given directly.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from genie_inr.edit.defaults import NORMAL_OFFSET
from genie_inr.edit.displacement import (
    INVERSE_STEPS,
    INVERSE_TOLERANCE,
    Displacement,
    InversePoints,
    inverse_points,
    scattered_inverse,
)
from genie_inr.errors import GenieInputError
from genie_inr.model import EditableModel, head_parameters, last_layer
from genie_inr.modes import DeformationModes, check_mode_count, check_mode_index

#: Neighbours blended by :func:`transported_target`.
TRANSPORT_NEIGHBOURS = 4
#: Samples that move less than this fraction of the largest move count as unmoved (their y stays 0).
UNMOVED = 1e-6
#: The pullback target skips the forward pass at samples pulled back by less than this (normalized
#: frame, a sixteenth of a 128^3 cell): their y stays 0, off by at most |grad f| times it.
PULLBACK_MIN_MOVE = 1e-3
#: The bound of |grad f| that :func:`pullback_target` assumes when it skips samples that keep their
#: side (``settled_level``): four times an exact SDF's 1, above the largest |grad f| met at the
#: samples of the span-enriched ear models (2.4) by a factor of 1.7.
ASSUMED_LIPSCHITZ = 4.0


def parse_mode_coefficients(text: str) -> dict[int, float]:
    """Parse ``"3=0.02,10=-0.01"`` into {3: 0.02, 10: -0.01} (0-based mode indices)."""
    return _parse_pairs(text, "=", "--modes expects INDEX=AMPLITUDE[,INDEX=AMPLITUDE...], e.g. 3=0.02,10=-0.01")


def parse_blend(text: str) -> dict[int, float]:
    """Parse ``"0:0.3,1:0.7"`` into {0: 0.3, 1: 0.7} (head index: weight)."""
    return _parse_pairs(text, ":", "--blend expects HEAD:WEIGHT[,HEAD:WEIGHT...], e.g. 0:0.3,1:0.7")


def _parse_pairs(text: str, sep: str, usage: str) -> dict[int, float]:
    pairs: dict[int, float] = {}
    for item in text.split(","):
        key, found, value = item.strip().partition(sep)
        try:
            if not found:
                raise ValueError
            index, weight = int(key), float(value)
        except ValueError:
            raise GenieInputError(f"cannot read '{item.strip()}': {usage}") from None
        if not np.isfinite(weight):
            raise GenieInputError(f"'{item.strip()}' is not a finite number: {usage}")
        if index in pairs:
            raise GenieInputError(f"index {index} given twice in '{text}'")
        pairs[index] = weight
    return pairs


class SignedDistanceField(Protocol):
    """Anything with a signed distance (a :class:`~genie_inr.shapes.Shape`, say)."""

    def signed_distance(self, X: ArrayLike) -> NDArray[np.float64]:
        """Return the signed distance at points X (N, 3), negative inside."""
        ...


def mode_parameters(modes: DeformationModes, amplitudes: dict[int, float]) -> NDArray[np.float64]:
    """Return dtheta (D,) = sum_k a_k v_k / rms_k for mode amplitudes {k: a_k} in SDF units.

    rms_k = sqrt(lambda_k / N) is the rms over the samples of mode k's SDF change H v_k, so
    amplitude a_k changes the SDF by a_k in rms. A mode with eigenvalue 0 changes nothing on
    the samples and is refused.

    Examples
    --------
    >>> from genie_inr.gram import GramOperator
    >>> from genie_inr.modes import deformation_modes
    >>> gram = GramOperator(G=np.diag([400.0, 100.0]), num_points=100, bias=False, normalized=False)
    >>> modes = deformation_modes(gram)
    >>> mode_parameters(modes, {0: 0.5, 1: 1.0}).round(12).tolist()  # rms 2 and 1
    [0.25, 1.0]
    """
    if not amplitudes:
        raise GenieInputError("no mode coefficients given")
    theta = np.zeros(modes.dim)
    for k, a in amplitudes.items():
        check_mode_index(k, modes.dim)
        rms = modes.mode_rms(k)
        if rms <= 0.0:
            raise GenieInputError(f"mode {k} has eigenvalue 0: it does not change the SDF on these samples")
        theta += a / rms * modes.vectors[:, k]
    return theta


def mode_basis(modes: DeformationModes, k: int) -> NDArray[np.float64]:
    """Return B (D, k) whose column j is :func:`mode_parameters` of {j: 1}: the first k modes in SDF units.

    B^T G B = N I for the Gram G the modes came from: a coordinate vector c changes the SDF by
    ||c|| in rms over the samples, and the modes do not interfere.
    """
    check_mode_count(k, modes.dim)
    return np.stack([mode_parameters(modes, {j: 1.0}) for j in range(k)], axis=1)


def mode_target(H: NDArray[np.float64], modes: DeformationModes, amplitudes: dict[int, float]) -> NDArray[np.float64]:
    """Return y (N,) = H :func:`mode_parameters` for {k: a_k}; in span by construction."""
    return H @ mode_parameters(modes, amplitudes)


def shape_target(target: SignedDistanceField | ArrayLike, X: ArrayLike, current: ArrayLike) -> NDArray[np.float64]:
    """Return y (N,) = sdf_target(X) - current: the change that takes the head's SDF ``current`` to the target's.

    ``target`` is a shape (anything with ``signed_distance``, in the model's normalized frame) or
    its signed distance already evaluated at X (N,). ``current`` is the head's SDF at X (N,),
    for example :meth:`EditSession.head_output`.
    """
    values = target.signed_distance(X) if hasattr(target, "signed_distance") else target
    f = np.asarray(current, dtype=np.float64)
    return check_raw_target(np.asarray(values, dtype=np.float64) - f, len(f))


def point_cloud_rows(
    points: ArrayLike, normals: ArrayLike | None = None, offset: float = NORMAL_OFFSET
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the rows (X (M, 3), z (M,)) of a point-cloud target: the edited SDF should be z at X.

    Each point p_j gives the row f(p_j) = 0; with unit outward normals n_j, also f(p_j + t n_j) = t
    and f(p_j - t n_j) = -t (t = ``offset``), which fix the side and the slope of the field there.
    The edit's y is then ``shape_target(z, X, f(X))``: f(X) + h(X)^T dtheta = z, row by row.

    Examples
    --------
    >>> X, z = point_cloud_rows([[0.5, 0.0, 0.0]], [[1.0, 0.0, 0.0]], offset=0.1)
    >>> X[:, 0].tolist(), z.tolist()
    ([0.5, 0.6, 0.4], [0.0, 0.1, -0.1])
    """
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3 or len(P) == 0:
        raise GenieInputError(f"points must have shape (n, 3) with n >= 1, got {P.shape}")
    if not np.all(np.isfinite(P)):
        raise GenieInputError(f"points hold {int(np.sum(~np.isfinite(P)))} NaN or Inf values")
    if normals is None:
        return P.copy(), np.zeros(len(P))
    N = np.asarray(normals, dtype=np.float64)
    if N.shape != P.shape or not np.all(np.isfinite(N)):
        raise GenieInputError(f"normals must be a finite array shaped like the points {P.shape}, got {N.shape}")
    if not (np.isfinite(offset) and offset > 0):
        raise GenieInputError(f"the normal offset must be positive, got {offset}")
    X = np.concatenate([P, P + offset * N, P - offset * N])
    z = np.concatenate([np.zeros(len(P)), np.full(len(P), offset), np.full(len(P), -offset)])
    return X, z


def blend_parameters(head_params: NDArray[np.float64], weights: dict[int, float]) -> NDArray[np.float64]:
    """Return sum_j w_j theta_j for head parameters (K, D) and weights {head: w}."""
    K = head_params.shape[0]
    if not weights:
        raise GenieInputError("no blend weights given")
    for j in weights:
        if not 0 <= j < K:
            raise GenieInputError(f"blend names head {j}, but the model has {K} heads (0..{K - 1})")
    return sum((w * head_params[j] for j, w in weights.items()), np.zeros(head_params.shape[1]))


def blend_of_outputs(outputs: ArrayLike, weights: dict[int, float], head: int) -> NDArray[np.float64]:
    """Return y (N,) = sum_j w_j f_j - f_head from every head's output (N, K) at the samples: the blend's change.

    The same change as :func:`head_blend_target`, for any model whose heads' outputs are known (a lifted one).

    Examples
    --------
    >>> blend_of_outputs(np.array([[1.0, 3.0], [2.0, 4.0]]), {0: 0.5, 1: 0.5}, head=0).tolist()
    [1.0, 1.0]
    """
    F = np.asarray(outputs, dtype=np.float64)
    K = F.shape[1]
    return F @ (blend_parameters(np.eye(K), weights) - np.eye(K)[head])


def blend_target(
    H: NDArray[np.float64], head_params: NDArray[np.float64], weights: dict[int, float], head: int
) -> NDArray[np.float64]:
    """Return y (N,) = H (sum_j w_j theta_j - theta_head): the change that takes head ``head`` to the blend.

    ``H`` (N, P) holds the features whose columns match the head parameters ``head_params`` (K, P).
    """
    return H @ (blend_parameters(head_params, weights) - head_params[head])


def head_blend_target(
    model: EditableModel, H: NDArray[np.float64], weights: dict[int, float], head: int
) -> NDArray[np.float64]:
    """Return y (N,) that takes head ``head`` of ``model`` to the blend sum_j w_j f_j of its heads, biases included.

    ``H`` (N, D) or (N, D + 1) holds the features at the samples (an :class:`~genie_inr.edit.EditSession`'s
    ``H``, with or without its bias column); only its first D columns are read. The heads' biases always
    enter the blend: without the bias column the edit cannot change the bias, and its eta then says how
    much of the blend's constant offset the span holds.

    Examples
    --------
    >>> import torch
    >>> from genie_inr.model import Siren, SirenConfig
    >>> model = Siren(SirenConfig(hidden_dim=4, hidden_layers=1, skip_in=(), out_dim=2))
    >>> with torch.no_grad():
    ...     _ = model.final.weight.zero_(), model.final.bias.copy_(torch.tensor([0.5, -0.5]))
    >>> head_blend_target(model, np.ones((3, 4)), {1: 1.0}, head=0).tolist()  # f_1 - f_0 = -1 everywhere
    [-1.0, -1.0, -1.0]
    """
    D = last_layer(model).in_features
    if H.ndim != 2 or H.shape[1] not in (D, D + 1):
        raise GenieInputError(f"features have shape {H.shape}, expected (N, {D}) or (N, {D + 1}) for this model")
    heads = last_layer(model).out_features
    params = np.stack([head_parameters(model, j, True) for j in range(heads)])
    change = blend_parameters(params, weights) - params[head]
    return H[:, :D] @ change[:D] + change[D]


def check_nonzero_target(y: ArrayLike, described: str) -> NDArray[np.float64]:
    """Return y (N,) as float64, or raise GenieInputError if it asks for no change at any sample.

    :meth:`EditSession.solve` reports eta = 1 for y = 0 (nothing asked, all of it realized), a convention
    for programs; for a person asking for an edit, eta = ||y_hat||^2 / ||y||^2 is undefined then, and
    the target (``described``, as in the error) is a mistake.
    """
    arr = np.asarray(y, dtype=np.float64)
    if not np.any(arr):
        raise GenieInputError(
            f"the target ({described}) asks for no change at any sample: nothing to edit, and eta is undefined"
        )
    return arr


def check_raw_target(y: ArrayLike, num_points: int) -> NDArray[np.float64]:
    """Return y as a float64 (N,) vector, or raise if its length or values are wrong."""
    arr = np.asarray(y, dtype=np.float64)
    if arr.ndim != 1 or arr.shape[0] != num_points:
        raise GenieInputError(
            f"y has shape {arr.shape}, but there are {num_points} sample points: expected ({num_points},)"
        )
    if not np.all(np.isfinite(arr)):
        raise GenieInputError(f"y holds {int(np.sum(~np.isfinite(arr)))} NaN or Inf values")
    return arr


def displacement_target(gradients: ArrayLike, displacement: ArrayLike) -> NDArray[np.float64]:
    """Return y (N,) = -grad f . u for gradients (N, 3) and a displacement field u (N, 3) at the same samples."""
    g = np.asarray(gradients, dtype=np.float64)
    u = np.asarray(displacement, dtype=np.float64)
    if g.ndim != 2 or g.shape[1] != 3 or u.shape != g.shape:
        raise GenieInputError(f"gradients {g.shape} and displacements {u.shape} must both be (N, 3)")
    if not np.all(np.isfinite(u)):
        raise GenieInputError("the displacement field holds NaN or Inf values")
    return -np.einsum("ij,ij->i", g, u)


def transported_target(
    X: ArrayLike,
    values: ArrayLike,
    gradients: ArrayLike,
    displacement: ArrayLike,
    neighbours: int = TRANSPORT_NEIGHBOURS,
) -> NDArray[np.float64]:
    """Return y (N,) = f_new(x) - f(x) with f_new carried along by the displacement u (large strokes).

    Parameters
    ----------
    X : (N, 3) samples; values (N,) f and gradients (N, 3) grad f there.
    displacement : (N, 3) u at the samples; sample j moves to x_j + u_j.
    neighbours : k, moved samples blended (inverse-distance weights) per evaluated sample.

    Only the samples that can see a moved sample are evaluated: those that move themselves, and
    those inside the box around the moved samples' old and new positions; y is 0 elsewhere.
    """
    P = np.asarray(X, dtype=np.float64)
    f = np.asarray(values, dtype=np.float64)
    g = np.asarray(gradients, dtype=np.float64)
    u = np.asarray(displacement, dtype=np.float64)
    if u.shape != P.shape or g.shape != P.shape or f.shape != (len(P),):
        raise GenieInputError(f"samples {P.shape}, values {f.shape}, gradients {g.shape}, moves {u.shape} differ")
    if not np.all(np.isfinite(u)):
        raise GenieInputError("the displacement field holds NaN or Inf values")
    size = np.linalg.norm(u, axis=1)
    y = np.zeros(len(P))
    if size.max() == 0.0:
        return y
    moving = size > UNMOVED * size.max()
    moved = P + u
    ends = np.concatenate([P[moving], moved[moving]])
    lo, hi = ends.min(axis=0), ends.max(axis=0)
    evaluated = np.flatnonzero(moving | np.all((P >= lo) & (P <= hi), axis=1))
    k = min(neighbours, len(P))
    dist, idx = cKDTree(moved).query(P[evaluated], k=k)
    dist, idx = dist.reshape(len(evaluated), k), idx.reshape(len(evaluated), k)
    offset = P[evaluated][:, None, :] - moved[idx]
    guesses = f[idx] + np.einsum("ikj,ikj->ik", g[idx], offset)
    w = 1.0 / np.maximum(dist, 1e-12) ** 2
    y[evaluated] = np.sum(w * guesses, axis=1) / np.sum(w, axis=1) - f[evaluated]
    return y


@dataclass(frozen=True)
class PullbackTarget:
    """y of :func:`pullback_target` and the inverse map it came from."""

    y: NDArray[np.float64]
    """(N,) f(phi^-1(x)) - f(x); 0 where the sample does not move or its inverse did not converge."""
    inverse: InversePoints
    evaluated: int
    """Samples that went through the forward pass (those that move, with a converged inverse)."""


def pullback_skip_move(
    values: ArrayLike,
    min_move: float = PULLBACK_MIN_MOVE,
    settled_level: float | None = None,
    lipschitz: float = ASSUMED_LIPSCHITZ,
) -> NDArray[np.float64]:
    """Return, per sample, the largest pull-back |phi^-1(x) - x| at which :func:`pullback_target` keeps y = 0.

    ``min_move``, or, for a caller that needs F only below ``settled_level`` (and beyond it only its
    sign), also (|f(x)| - level) / ``lipschitz``: a sample pulled back by no more keeps F on f's side with
    |F| >= the level wherever |grad f| <= ``lipschitz``. ``values`` (N,) are f at the samples.

    Examples
    --------
    >>> pullback_skip_move([0.0, -0.5, 2.0], 1e-3, settled_level=0.1, lipschitz=4.0).tolist()
    [0.001, 0.1, 0.475]
    """
    f = np.asarray(values, dtype=np.float64)
    if settled_level is None:
        return np.full(f.shape, min_move)
    return np.maximum(min_move, (np.abs(f) - settled_level) / lipschitz)


def pullback_target(
    X: ArrayLike,
    values: ArrayLike,
    displacement: Displacement,
    sdf: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    tolerance: float = INVERSE_TOLERANCE,
    steps: int = INVERSE_STEPS,
    min_move: float = PULLBACK_MIN_MOVE,
    settled_level: float | None = None,
    lipschitz: float = ASSUMED_LIPSCHITZ,
    initial: ArrayLike | None = None,
    move_bound: ArrayLike | None = None,
) -> PullbackTarget:
    """Return y (N,) = f(phi^-1(x)) - f(x): the head's SDF pulled back through the stroke phi(x) = x + u(x).

    The zero level set of f + y is exactly phi of the head's zero level set, at any stroke size,
    wherever phi is invertible.

    Parameters
    ----------
    X : (N, 3) samples; values (N,) f there.
    displacement : u as a function of points (n, 3) -> (n, 3), evaluated at the iterates.
    sdf : f as a function of points (n, 3) -> (n,): called once, at the pulled-back points of the
        samples that move (|phi^-1(x) - x| > ``min_move``, and more than :data:`UNMOVED` of the
        largest move) and whose inverse converged.
    tolerance, steps : of :func:`~genie_inr.edit.displacement.inverse_points`.
    min_move : samples pulled back by less keep y = 0 (y there is at most |grad f| min_move):
        a Kelvinlet moves every point a little, and the forward pass is the target's cost.
    settled_level : None: every moving sample is evaluated. A level l > 0: for a caller that needs
        F = f(phi^-1(x)) only where |F| < l and otherwise only its sign (the stroked-distance target),
        the samples with |f(x)| - ``lipschitz`` |phi^-1(x) - x| >= l skip the forward pass and keep
        y = 0 (F = f): if |grad f| <= ``lipschitz`` on the segment from x to phi^-1(x), F has f's sign
        there and |F| >= l, so that caller's result is the same.
    initial : (N, 3) u(X) when the caller has it (the inverse map's first residual); None evaluates it.
    move_bound : (N,) an upper bound on |z - x| for every preimage z of each sample
        (:func:`~genie_inr.edit.displacement.inverse_move_bound`), or None. The samples it shows to be
        skipped anyway (a bound at most :func:`pullback_skip_move`'s) are not inverted at all
        (``inverse.bounded``): y there is 0 either way, and, since every preimage keeps f's side, they
        count as converged even where phi folds.

    Samples whose inverse did not converge (a fold of phi) keep y = 0; the caller sees them in
    ``inverse.converged`` and should leave them out of the fit.
    """
    P = np.asarray(X, dtype=np.float64)
    f = np.asarray(values, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3 or f.shape != (len(P),):
        raise GenieInputError(f"samples {P.shape} and values {f.shape} differ: expected (N, 3) and (N,)")
    if settled_level is not None and not (
        np.isfinite(settled_level) and settled_level > 0.0 and np.isfinite(lipschitz) and lipschitz > 0.0
    ):
        raise GenieInputError(f"the settled level {settled_level} and the Lipschitz bound {lipschitz} must be > 0")
    floor = pullback_skip_move(f, min_move, settled_level, lipschitz)
    if move_bound is None:
        inverse = inverse_points(P, displacement, tolerance, steps, initial=initial)
        if not np.all(np.isfinite(inverse.points)):
            raise GenieInputError("the displacement field holds NaN or Inf values")
        size = np.linalg.norm(inverse.points - P, axis=1)
    else:
        bound = np.asarray(move_bound, dtype=np.float64)
        if bound.shape != f.shape:
            raise GenieInputError(f"the move bound has shape {bound.shape}, expected {f.shape}")
        if not np.all(np.isfinite(bound)) or np.any(bound < 0.0):
            raise GenieInputError("the move bound must be finite and non-negative at every sample")
        needed = bound > floor
        start = None if initial is None else np.asarray(initial, dtype=np.float64)[needed]
        inverted = inverse_points(P[needed], displacement, tolerance, steps, initial=start)
        if not np.all(np.isfinite(inverted.points)):
            raise GenieInputError("the displacement field holds NaN or Inf values")
        inverse = scattered_inverse(inverted, needed, P)
        size = np.zeros(len(P))  # the others are their own preimage
        size[needed] = np.linalg.norm(inverted.points - P[needed], axis=1)
    y = np.zeros(len(P))
    if size.max() == 0.0:
        return PullbackTarget(y, inverse, 0)
    evaluated = (size > UNMOVED * size.max()) & (size > floor) & inverse.converged
    idx = np.flatnonzero(evaluated)
    y[idx] = np.asarray(sdf(inverse.points[idx]), dtype=np.float64) - f[idx]
    return PullbackTarget(y, inverse, len(idx))
