"""The Gram operator G = H^T H, accumulated in float64 over chunks of points.

Memory is bounded by the chunk size, never by N: features are computed for ``chunk_size``
points at a time and only the D x D sum is kept. ``normalize=True`` divides by N, giving the
empirical covariance E[h h^T] of Eq. (4).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypedDict

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from tqdm.auto import tqdm

from genie_inr.distributed import ProcessGroup, current_group
from genie_inr.errors import GenieInputError
from genie_inr.gram.features import DEFAULT_CHUNK, feature_dim, feature_matrix, feature_tensor
from genie_inr.model import EditableModel, model_device


@dataclass(frozen=True, kw_only=True)
class GramOperator:
    """G = H^T H (or H^T H / N) for one model, sampling and bias choice; every field is passed by name.

    Examples
    --------
    >>> H = np.array([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]])
    >>> GramOperator(G=H.T @ H, num_points=3, bias=False, normalized=False).unnormalized.tolist()
    [[1.0, 0.0], [0.0, 4.0]]
    """

    G: NDArray[np.float64]
    """(D, D) symmetric positive semi-definite matrix, float64."""
    num_points: int
    """N, the number of sample points summed over."""
    bias: bool
    """Whether H had the constant bias column."""
    normalized: bool
    """Whether G was divided by N."""
    seconds_features: float = 0.0
    """Wall time spent evaluating features."""
    seconds_gram: float = 0.0
    """Wall time spent accumulating H^T H."""

    @property
    def dim(self) -> int:
        """D, the number of feature columns."""
        return int(self.G.shape[0])

    @property
    def unnormalized(self) -> NDArray[np.float64]:
        """Return H^T H whatever the normalization."""
        return self.G * self.num_points if self.normalized else self.G


def gram_operator(
    model: EditableModel,
    X: ArrayLike,
    bias: bool = True,
    normalize: bool = False,
    chunk_size: int = DEFAULT_CHUNK,
    group: ProcessGroup | None = None,
) -> GramOperator:
    """Return the Gram operator of ``model``'s features at points X (N, 3), chunk by chunk.

    Under ``torchrun`` the chunks are shared out over the ranks (see :func:`accumulate_gram`);
    every rank must pass the same X.

    Examples
    --------
    >>> import torch
    >>> from genie_inr.model import Siren, SirenConfig
    >>> m = Siren(SirenConfig(hidden_dim=8, hidden_layers=2, skip_in=()))
    >>> gram_operator(m, np.zeros((10, 3))).G.shape
    (9, 9)
    """
    P = np.asarray(X, dtype=np.float64)
    return accumulate_gram(
        model,
        lambda i: P[i * chunk_size : (i + 1) * chunk_size],
        len(P),
        bias,
        normalize,
        chunk_size,
        progress=False,
        group=group,
    )


class GramAccumulation(TypedDict, total=False):
    """The keywords of :func:`accumulate_gram` after ``bias``, for the functions that pass them on."""

    normalize: bool
    chunk_size: int
    progress: bool
    group: ProcessGroup | None


def accumulate_gram(
    model: EditableModel,
    chunk_points: Callable[[int], NDArray[np.float64]],
    num_points: int,
    bias: bool = True,
    normalize: bool = False,
    chunk_size: int = DEFAULT_CHUNK,
    progress: bool = True,
    group: ProcessGroup | None = None,
) -> GramOperator:
    """Accumulate G over ``ceil(num_points / chunk_size)`` chunks; chunk i's points are ``chunk_points(i)``.

    This is how very large N (10^7 and more) stays within memory: the caller draws each chunk's
    points on demand (see :func:`genie_inr.gram.sampled_gram`).

    Under ``torchrun`` (``group`` defaults to :func:`genie_inr.distributed.current_group`), rank r
    takes chunks r, r + W, r + 2W, ... of W ranks, sums its own H^T H in float64, and one
    ``all_reduce`` adds the W partial sums (D x D: 130 KB at D = 129). Only the order of the
    summation depends on W, so G agrees with a single process to round-off. On CUDA the features
    stay on the device and H^T H accumulates there in float64; only G comes back to the host.
    """
    group = current_group() if group is None else group
    D = feature_dim(model, bias)
    device = model_device(model)
    on_device = device.type == "cuda"
    G_device = torch.zeros((D, D), dtype=torch.float64, device=device) if on_device else None
    G = np.zeros((D, D), dtype=np.float64)
    t_features = t_gram = 0.0
    chunks = -(-num_points // chunk_size)
    mine = group.owned_chunks(chunks)
    show = progress and group.is_main and len(mine) >= 8
    for i in tqdm(mine, desc="gram", disable=not show, dynamic_ncols=True):
        t0 = time.perf_counter()
        if G_device is not None:
            Ht = feature_tensor(model, chunk_points(i), bias, chunk_size)
            torch.cuda.synchronize(device)
            t1 = time.perf_counter()
            G_device += Ht.T @ Ht
            torch.cuda.synchronize(device)
        else:
            H = feature_matrix(model, chunk_points(i), bias, chunk_size)
            t1 = time.perf_counter()
            G += H.T @ H
        t_features += t1 - t0
        t_gram += time.perf_counter() - t1
    t0 = time.perf_counter()
    G = group.sum(G if G_device is None else G_device.cpu().numpy())
    t_gram += time.perf_counter() - t0
    G = (G + G.T) / 2.0  # exact symmetry for the eigensolver
    if normalize:
        G /= num_points
    if not np.all(np.isfinite(G)):  # features are checked chunk by chunk; this catches a sum that overflowed
        raise GenieInputError(
            "the Gram matrix of the model's features is not finite (its float64 sums overflow): the features are "
            "too large"
        )
    return GramOperator(
        G=G, num_points=num_points, bias=bias, normalized=normalize, seconds_features=t_features, seconds_gram=t_gram
    )


def gram_matrix(
    model: EditableModel, X: ArrayLike, bias: bool = True, normalize: bool = False, chunk_size: int = DEFAULT_CHUNK
) -> GramOperator:
    """Deprecated name of :func:`gram_operator` (it returns a :class:`GramOperator`, not a matrix)."""
    warnings.warn(
        "gram_matrix is deprecated and will be removed in 0.3: use genie_inr.gram_operator", DeprecationWarning, 2
    )
    return gram_operator(model, X, bias, normalize, chunk_size)
