"""The held-out surface error of a fit: mean |f_k| at points on shape k that training never sees.

At a point p on the surface the true SDF is 0, and |f(p)| / |grad f(p)| is the distance from p to the
network's zero level set to first order, so for a network with |grad f| ~ 1 near its surface the mean of
|f_k| over points sampled uniformly on shape k estimates the one-sided mean distance from the shape to
head k's surface: half of a Chamfer distance (:mod:`genie_inr.metrics`) whose other half is the distance
back, without meshing. It misses a spurious sheet far from the shape (the other direction), which the fit
report's meshes catch. One forward pass over ``n * K`` points measures it.

The points are drawn from their own seed (``SeedSequence([seed, HELD_OUT_STREAM])``), apart from the
training set's, so they are held out whatever the training distribution.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from genie_inr.sampling import SurfaceSampling, sample_points
from genie_inr.shapes import Shape

#: The seed-sequence entry that keeps the held-out points' stream apart from the training set's.
HELD_OUT_STREAM = 30


def held_out_surface_points(shapes: Sequence[Shape], n: int, seed: int = 0) -> NDArray[np.float32]:
    """Return n points on each shape, stacked shape after shape: (K * n, 3) float32, shape k's in rows k*n...(k+1)*n.

    Examples
    --------
    >>> from genie_inr.shapes import make_shape
    >>> P = held_out_surface_points([make_shape("sphere"), make_shape("torus")], 100)
    >>> P.shape, bool(np.allclose(np.linalg.norm(P[:100], axis=1), 0.9, atol=1e-3))
    ((200, 3), True)
    """
    seeds = np.random.SeedSequence([seed, HELD_OUT_STREAM]).spawn(len(shapes))
    return np.concatenate(
        [sample_points(s, SurfaceSampling(), n, sq) for s, sq in zip(shapes, seeds, strict=True)]
    ).astype(np.float32)


@torch.no_grad()
def held_out_surface_errors(model: nn.Module, points: torch.Tensor, num_heads: int) -> NDArray[np.float64]:
    """Return the mean |f_k| (K,) of each head k at its own shape's held-out points (rows of ``points``).

    ``points`` is :func:`held_out_surface_points`' array (K * n, 3) as a tensor on the model's device.
    """
    n = len(points) // num_heads
    values = model(points).double()
    return np.array([float(values[k * n : (k + 1) * n, k].abs().mean()) for k in range(num_heads)])
