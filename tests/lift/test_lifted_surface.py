"""The lifted base surface is the plain base surface of the lifted model, with its features held factored."""

import numpy as np

from genie_inr.edit import base_surface
from genie_inr.lift import LIFTED_EDIT_BIAS, lift, lifted_surface


def test_the_lifted_surface_equals_the_dense_base_surface_of_the_lifted_model(small_sphere_model):
    lifted = lift(small_sphere_model, 3)
    ours = lifted_surface(lifted, resolution=24)
    dense = base_surface(lifted, 0, bias=LIFTED_EDIT_BIAS, resolution=24)
    assert np.array_equal(ours.points, dense.points) and ours.volume == dense.volume
    assert np.abs(ours.volume_row - dense.volume_row).max() <= 1e-6 * np.abs(dense.volume_row).max()
    delta = np.random.default_rng(0).normal(scale=1e-3, size=lifted.final.in_features)
    motion, expected = ours.normal_motion(delta), dense.normal_motion(delta)
    assert np.abs(motion - expected).max() <= 1e-5 * np.abs(expected).max()
    far = ours.farther_than([[0.0, 0.6, 0.0]], 0.5)
    assert np.array_equal(far, dense.farther_than([[0.0, 0.6, 0.0]], 0.5)) and 0 < far.sum() < len(far)


def test_a_constant_change_moves_the_volume_by_the_area_over_the_gradient(small_sphere_model):
    """Raising the field by c everywhere (every w_k's constant by c) shrinks the volume by c int 1 / |grad f| dA."""
    lifted = lift(small_sphere_model, 4)
    surface = lifted_surface(lifted, resolution=24)
    delta = np.zeros(lifted.final.in_features)
    delta[lifted.function_dim - 1 :: lifted.function_dim] = 0.01
    expected = -0.01 * np.sum(surface.areas / surface.gradient_norms)
    assert abs(surface.volume_row @ delta - expected) <= 1e-9 * abs(expected)
    assert np.allclose(surface.normal_motion(delta), -0.01 / surface.gradient_norms, rtol=1e-9, atol=0)
