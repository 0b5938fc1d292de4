"""Penultimate features H (N x D, or N x (D + 1) with the bias column) of a model."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from torch import nn

from genie_inr.distributed import ProcessGroup
from genie_inr.errors import GenieInputError
from genie_inr.model import EditableModel, last_layer, model_device
from genie_inr.threads import intra_op_threads

DEFAULT_CHUNK = 65536

HOST_CHUNK = 2048
"""Points per network call of :func:`host_features`: each layer's (chunk, width) activations stay in a core's
cache, where chunks of 65,536 points (32 MiB an activation at width 128) stream every layer through memory; the
cost of a node either way is in docs/benchmarks.md ("What a node costs")."""


NONFINITE_FEATURES = (
    "the model's features are not finite at some sample points: its weights are so large that the network "
    "overflows float32, so no Gram (float64 sums of their products), mode or edit can be formed from them"
)


def check_finite_features(h: torch.Tensor) -> torch.Tensor:
    """Return the features ``h`` (n, D) of a chunk of points, or raise GenieInputError if one is NaN or infinite.

    A checkpoint's weights are finite when loaded, but weights scaled up far enough (1e38 on the bundled
    SIREN, 1e30 on a ReLU network) overflow float32 inside the network, and the Gram's eigenvalues, the
    modes and every number written from them would be NaN.
    """
    if not bool(torch.isfinite(h).all()):
        raise GenieInputError(NONFINITE_FEATURES)
    return h


def feature_matrix_bytes(num_points: int, dim: int) -> int:
    """Return the memory (bytes) that the features of ``num_points`` samples take, ``dim`` = :func:`feature_dim` wide.

    Counted: the float64 H of :func:`feature_matrix` and the float32 network output it is copied from, each
    N x (D + 1) (one column of slack over ``dim``), and the float64 points (N, 3). The CLI refuses an
    ``--n`` whose features would not fit before it allocates them.

    Examples
    --------
    >>> feature_matrix_bytes(1000, 128)  # 1000 * (128 + 1) * (8 + 4) + 1000 * 3 * 8
    1572000
    """
    return int(num_points) * (int(dim) + 1) * (8 + 4) + int(num_points) * 3 * 8


def feature_dim(model: nn.Module | EditableModel, bias: bool = True) -> int:
    """Return the number of columns of H: the feature width D, plus one with the bias column."""
    return last_layer(model).in_features + (1 if bias else 0)


@torch.no_grad()
def feature_tensor(
    model: EditableModel, X: ArrayLike, bias: bool = True, chunk_size: int = DEFAULT_CHUNK
) -> torch.Tensor:
    """Return the features H (N, D[+1]) at points X (N, 3) as a float64 tensor on the model's device.

    This is the device-resident form of :func:`feature_matrix`: on CUDA nothing is copied to the host.
    """
    P = np.asarray(X, dtype=np.float32)
    device = model_device(model)
    D = feature_dim(model, bias)
    H = torch.empty((len(P), D), dtype=torch.float64, device=device)
    for start in range(0, len(P), chunk_size):
        xb = torch.from_numpy(np.ascontiguousarray(P[start : start + chunk_size])).to(device)
        h = check_finite_features(model.features(xb))
        H[start : start + len(h), : h.shape[1]] = h.double()
    if bias:
        H[:, -1] = 1.0
    return H


@torch.no_grad()
def feature_matrix(
    model: EditableModel,
    X: ArrayLike,
    bias: bool = True,
    chunk_size: int = DEFAULT_CHUNK,
    order: str = "C",
    group: ProcessGroup | None = None,
) -> NDArray[np.float64]:
    """Return the features H (N, D) of ``model`` at points X (N, 3), as float64.

    With ``bias=True`` a constant column of ones is appended (N, D + 1), because the last
    layer's bias is a parameter of the edit too: then f(x) = [h(x); 1] . [w; b] exactly.
    ``order="F"`` stores H column-major, which makes H^T y about twice as fast.

    On the host the network runs as :func:`host_features` does (cache-sized chunks on a pool of one-thread
    workers; the same values); ``chunk_size`` sets the rows of a network call on a device and the chunks the
    ranks share.

    With a distributed ``group`` (every rank passing the same X), rank r evaluates the chunks
    r, r + W, ... of ``chunk_size`` rows and the rows are summed over the ranks: each row is
    computed on one rank only and the others add exact zeros, so H is bit-identical to a single
    process's and every rank holds all of it.
    """
    P = np.asarray(X, dtype=np.float32)
    device = model_device(model)
    D = feature_dim(model, bias)
    distributed = group is not None and group.distributed
    allocate = np.zeros if distributed else np.empty
    H = allocate((len(P), D), dtype=np.float64, order=order)  # type: ignore[call-overload]
    if device.type == "cpu" and not distributed:
        _host_rows(model, P, H, None, HOST_CHUNK)
    else:
        starts = range(0, len(P), chunk_size)
        mine = group.owned_chunks(len(starts)) if distributed and group is not None else range(len(starts))
        for i in mine:
            start = starts[i]
            xb = torch.from_numpy(np.ascontiguousarray(P[start : start + chunk_size])).to(device)
            h = check_finite_features(model.features(xb)).double().cpu().numpy()
            H[start : start + len(h), : h.shape[1]] = h
    if distributed and group is not None:
        H = np.asarray(group.sum(H), order="F" if order == "F" else "C")
    if bias:
        H[:, -1] = 1.0
    return H


def host_features(
    model: EditableModel, X: ArrayLike, bias: bool = True, workers: int | None = None, chunk_size: int = HOST_CHUNK
) -> NDArray[np.float32]:
    """Return the features H (N, D[+1]) at points X (N, 3) as float32, for a model on the host (CPU).

    The same values as ``feature_matrix(model, X, bias).astype(np.float32)``, computed in chunks of
    ``chunk_size`` points by ``workers`` threads (default: torch's intra-op thread count) that each run
    whole chunks on one intra-op thread. Torch's own threads would split every layer of a small chunk and
    wait for each other at every layer, which is slow on cores shared with other jobs (docs/benchmarks.md, "What a
    node costs"); the chunks here are independent, so a descheduled worker holds nobody up.

    Examples
    --------
    >>> from genie_inr.model import Siren, SirenConfig
    >>> model = Siren(SirenConfig(hidden_dim=8, hidden_layers=3, skip_in=(2,)))
    >>> X = np.random.default_rng(0).uniform(-1, 1, (5000, 3))
    >>> H = host_features(model, X, workers=2, chunk_size=512)
    >>> H.dtype, H.shape, bool(np.array_equal(H, feature_matrix(model, X).astype(np.float32)))
    (dtype('float32'), (5000, 9), True)
    """
    P = np.asarray(X, dtype=np.float32)
    if P.ndim != 2:
        raise GenieInputError(f"points must be an (n, d) array, got shape {P.shape}")
    if model_device(model).type != "cpu":
        raise ValueError("host_features evaluates a model on the CPU; use feature_tensor on other devices")
    H = np.empty((len(P), feature_dim(model, bias)), dtype=np.float32)
    _host_rows(model, P, H, workers, chunk_size)
    if bias:
        H[:, -1] = 1.0
    return H


def _host_rows(model: EditableModel, P: NDArray[np.float32], H: NDArray, workers: int | None, chunk_size: int) -> None:
    """Write the features of points P (N, 3) into the first columns of H (N, D[+1]) of any float dtype and order.

    Chunks of ``chunk_size`` points go to ``workers`` threads (default: torch's intra-op thread count), each on
    one intra-op thread, also when there is one chunk or one worker: torch's own team would split each small
    layer, wait for its slowest thread at every layer and then spin, holding cores the caller needs next.
    """
    width = last_layer(model).in_features

    def run(start: int) -> None:
        with torch.no_grad():  # grad mode is per thread: the pool's threads do not inherit the caller's
            h = model.features(torch.from_numpy(np.ascontiguousarray(P[start : start + chunk_size])))
            H[start : start + len(h), :width] = check_finite_features(h).numpy()

    starts = range(0, len(P), chunk_size)
    n = max(1, min(torch.get_num_threads() if workers is None else workers, len(starts)))
    with intra_op_threads(1):
        if n == 1:
            for start in starts:
                run(start)
        else:
            with ThreadPoolExecutor(n) as pool:
                list(pool.map(run, starts))
