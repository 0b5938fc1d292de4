"""The held-out surface error: mean |f_k| at points on shape k, drawn apart from the training set."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from genie_inr.shapes import make_shape
from genie_inr.training import FitConfig, training_samples
from genie_inr.training.surface_error import held_out_surface_errors, held_out_surface_points


class _ShiftedSpheres(nn.Module):
    """Two heads: the exact SDF of the radius-0.9 sphere plus 0.01, and minus 0.03."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        r = x.norm(dim=1, keepdim=True) - 0.9
        return torch.cat([r + 0.01, r - 0.03], dim=1)


def test_the_error_of_an_sdf_off_by_a_constant_is_that_constant():
    sphere = make_shape("sphere")
    P = torch.from_numpy(held_out_surface_points([sphere, sphere], 500, seed=3))
    np.testing.assert_allclose(held_out_surface_errors(_ShiftedSpheres(), P, 2), [0.01, 0.03], atol=2e-4)


def test_held_out_points_lie_on_their_own_shape_and_apart_from_the_training_set():
    sphere, torus = make_shape("sphere"), make_shape("torus")
    P = held_out_surface_points([sphere, torus], 400, seed=0)
    assert P.shape == (800, 3) and P.dtype == np.float32
    np.testing.assert_allclose(sphere.signed_distance(P[:400]), 0.0, atol=1e-3)
    np.testing.assert_allclose(torus.signed_distance(P[400:]), 0.0, atol=3e-3)
    X, _ = training_samples([sphere, torus], FitConfig(num_points=2000, sampling="surface", seed=0))
    nearest = np.min(np.linalg.norm(X[None, :, :] - P[:50, None, :], axis=2), axis=1)
    assert nearest.min() > 1e-6  # none of the first 50 is a training point
    assert np.array_equal(P, held_out_surface_points([sphere, torus], 400, seed=0))
    assert not np.array_equal(P, held_out_surface_points([sphere, torus], 400, seed=1))
