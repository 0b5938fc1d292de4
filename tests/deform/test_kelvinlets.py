"""Regularized Kelvinlets: incompressibility, the exact grab, decay, twist and scale near the centre."""

from __future__ import annotations

import numpy as np
import pytest

from genie_inr.deform import (
    grab_displacement,
    grab_displacement_envelope,
    rotated_points,
    scale_displacement,
    twist_angles,
)
from genie_inr.errors import GenieInputError

CENTER = np.array([0.1, -0.2, 0.3])


def _divergence(field, X: np.ndarray, h: float = 1e-5) -> np.ndarray:
    div = np.zeros(len(X))
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        div += (field(X + e)[:, i] - field(X - e)[:, i]) / (2 * h)
    return div


@pytest.mark.parametrize("biscale", [False, True])
def test_grab_is_divergence_free_for_an_incompressible_material(biscale):
    X = np.random.default_rng(0).uniform(-1, 1, (200, 3))
    move = np.array([0.2, -0.1, 0.05])

    def field(P):
        return grab_displacement(P, CENTER, 0.3, move, poisson_ratio=0.5, biscale=biscale)

    div = _divergence(field, X)
    gradient_scale = np.abs(_divergence(lambda P: grab_displacement(P, CENTER, 0.3, move, 0.2, biscale), X)).max()
    assert gradient_scale > 1e-2  # a compressible material does change volume: the check can fail
    assert np.abs(div).max() < 1e-6


@pytest.mark.parametrize("biscale", [False, True])
@pytest.mark.parametrize("nu", [-0.5, 0.0, 0.4, 0.5])
def test_grab_moves_its_centre_by_exactly_the_requested_vector(biscale, nu):
    move = np.array([0.03, -0.2, 0.11])
    u = grab_displacement(CENTER[None], CENTER, 0.25, move, nu, biscale)
    np.testing.assert_allclose(u[0], move, rtol=0, atol=1e-15)


@pytest.mark.parametrize("biscale", [False, True])
def test_grab_displacement_decays_with_distance(biscale):
    direction = np.array([0.6, 0.0, 0.8])
    d = np.linspace(0.0, 20.0, 400)
    X = CENTER + d[:, None] * direction
    norms = np.linalg.norm(grab_displacement(X, CENTER, 0.2, [0.0, 0.1, 0.0], biscale=biscale), axis=1)
    if biscale:  # K_eps - K_2eps changes sign once near r ~ 2.5 eps, then decays monotonically
        assert np.all(norms[1:] < norms[0]) and np.all(np.diff(norms[d > 1.0]) < 0)
    else:
        assert np.all(np.diff(norms) < 0)
    # Far field: 1/r for one Kelvinlet, 1/r^3 for the bi-scale one.
    expected_power = 3 if biscale else 1
    slope = np.log(norms[-1] / norms[-50]) / np.log(d[-1] / d[-50])
    assert slope == pytest.approx(-expected_power, abs=0.05)


def test_twist_turns_the_centre_by_the_angle_and_decays():
    angle = 0.7
    r = np.array([0.0, 0.0, 0.1, 0.5, 2.0, 10.0])
    theta = twist_angles(CENTER + r[:, None] * np.array([1.0, 0.0, 0.0]), CENTER, 0.3, angle)
    assert theta[0] == pytest.approx(angle, rel=1e-14)
    assert np.all(np.diff(theta[1:]) < 0) and theta[-1] < 1e-3 * angle


def test_twist_keeps_distances_to_the_axis_and_centre():
    X = np.random.default_rng(1).uniform(-1, 1, (100, 3))
    axis = np.array([0.0, 0.0, 1.0])
    Y = rotated_points(X, CENTER, axis, twist_angles(X, CENTER, 0.4, 1.2))
    np.testing.assert_allclose(np.linalg.norm(Y - CENTER, axis=1), np.linalg.norm(X - CENTER, axis=1), atol=1e-14)
    np.testing.assert_allclose(Y[:, 2], X[:, 2], atol=1e-14)


def test_scale_scales_the_centre_neighbourhood_by_the_factor():
    offsets = 1e-4 * np.random.default_rng(2).normal(size=(20, 3))
    u = scale_displacement(CENTER + offsets, CENTER, 0.3, 1.5)
    np.testing.assert_allclose(offsets + u, 1.5 * offsets, rtol=1e-6)


def test_bad_brush_inputs_are_refused():
    with pytest.raises(GenieInputError, match="radius"):
        grab_displacement(CENTER[None], CENTER, 0.0, [1, 0, 0])
    with pytest.raises(GenieInputError, match="Poisson"):
        grab_displacement(CENTER[None], CENTER, 0.1, [1, 0, 0], poisson_ratio=0.7)
    with pytest.raises(GenieInputError, match="incompressible"):
        scale_displacement(CENTER[None], CENTER, 0.1, 1.2, poisson_ratio=0.5)
    with pytest.raises(GenieInputError, match="move"):
        grab_displacement(CENTER[None], CENTER, 0.1, [1, 0])


@pytest.mark.parametrize("biscale", [False, True])
@pytest.mark.parametrize("nu", [0.0, 0.4, 0.5])
def test_grab_envelope_is_the_largest_displacement_over_the_directions_at_each_distance(biscale, nu):
    move = np.array([0.1, -0.2, 0.05])
    m = move / np.linalg.norm(move)
    across = np.cross(m, [1.0, 0.0, 0.0])
    across /= np.linalg.norm(across)
    rho = np.array([0.0, 0.05, 0.2, 0.5, 0.9, 2.0, 7.0])
    envelope = grab_displacement_envelope(rho, 0.25, move, nu, biscale)
    directions = np.random.default_rng(2).normal(size=(2000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    for r, e in zip(rho, envelope, strict=True):
        sampled = np.linalg.norm(grab_displacement(CENTER + r * directions, CENTER, 0.25, move, nu, biscale), axis=1)
        assert sampled.max() <= e * (1 + 1e-12)  # no direction moves more
        ends = grab_displacement(CENTER + r * np.stack([m, across]), CENTER, 0.25, move, nu, biscale)
        assert np.linalg.norm(ends, axis=1).max() == pytest.approx(e, rel=1e-12)  # along or across the move
    assert envelope[0] == pytest.approx(np.linalg.norm(move), rel=1e-15)


@pytest.mark.parametrize(
    "distances, radius, move",
    [
        ([0.1, np.nan], 0.25, [0.1, 0.0, 0.0]),
        ([-0.1], 0.25, [0.1, 0.0, 0.0]),
        ([0.1], 0.0, [0.1, 0.0, 0.0]),
        ([0.1], 0.25, [np.nan, 0.0, 0.0]),
        ([0.1], 0.25, [0.1, 0.0]),
    ],
)
def test_grab_envelope_refuses_bad_distances_radii_and_moves(distances, radius, move):
    with pytest.raises(GenieInputError):
        grab_displacement_envelope(distances, radius, move)
