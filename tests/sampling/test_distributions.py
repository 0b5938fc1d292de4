import numpy as np
import pytest

from genie_inr.errors import GenieInputError
from genie_inr.sampling import (
    BandSampling,
    MixtureSampling,
    SurfaceSampling,
    VolumetricSampling,
    parse_distribution,
    sample_points,
    sample_points_with_sdf,
)
from genie_inr.shapes import make_shape

DISTRIBUTIONS = [
    SurfaceSampling(),
    BandSampling(0.05),
    BandSampling(0.05, "uniform"),
    VolumetricSampling(),
    MixtureSampling(((1.0, SurfaceSampling()), (3.0, VolumetricSampling()))),
]


@pytest.mark.parametrize("dist", DISTRIBUTIONS, ids=lambda d: d.describe())
def test_same_seed_same_points_other_seed_other_points(dist):
    s = make_shape("sphere")
    a = sample_points(s, dist, 2000, seed=3)
    b = sample_points(s, dist, 2000, seed=3)
    c = sample_points(s, dist, 2000, seed=4)
    assert a.shape == (2000, 3)
    np.testing.assert_array_equal(a, b)
    assert not np.any(np.all(a == c, axis=1))
    assert np.all(np.abs(a) <= 1.0)


def test_surface_points_lie_on_the_surface():
    s = make_shape("sphere")
    _, d = sample_points_with_sdf(s, SurfaceSampling(), 5000, seed=0)
    # On the icosphere's triangles: inside the exact sphere by at most the chord sag.
    assert np.all(d <= 1e-12) and np.all(d > -3e-4)


def test_uniform_band_points_are_within_the_band():
    s = make_shape("bunny")
    width = 0.03
    _, d = sample_points_with_sdf(s, BandSampling(width, "uniform"), 5000, seed=0)
    assert np.all(np.abs(d) <= width + 1e-12)
    assert np.abs(d).max() > 0.9 * width  # and fill it
    assert np.mean(d < 0) == pytest.approx(0.5, abs=0.05)  # both sides of the surface


def test_gaussian_band_offsets_have_the_width_as_standard_deviation():
    s = make_shape("sheet")  # flat faces: the offset along the normal is the SDF (away from edges)
    X, d = sample_points_with_sdf(s, BandSampling(0.01), 20000, seed=0)
    interior = (np.abs(X[:, 0]) < 0.8) & (np.abs(X[:, 1]) < 0.8)
    assert np.std(d[interior]) == pytest.approx(0.01, rel=0.05)
    assert np.mean(d[interior]) == pytest.approx(0.0, abs=5e-4)


def test_volumetric_is_uniform_in_the_box():
    X = sample_points(make_shape("sphere"), VolumetricSampling(), 100000, seed=0)
    assert np.all((X >= -1) & (X <= 1))
    np.testing.assert_allclose(X.mean(axis=0), 0.0, atol=0.01)
    np.testing.assert_allclose(X.var(axis=0), 1.0 / 3.0, atol=0.01)


def test_mixture_draws_its_shares_in_order():
    s = make_shape("sphere")
    mix = MixtureSampling(((1.0, SurfaceSampling()), (3.0, VolumetricSampling())))
    assert mix.counts(1000) == [250, 750]
    assert mix.counts(7) == [2, 5]
    _, d = sample_points_with_sdf(s, mix, 1000, seed=0)
    assert np.all(np.abs(d[:250]) < 3e-4)
    assert np.mean(np.abs(d[250:]) > 0.01) > 0.9


def test_parse_distribution_round_trips():
    for text in ["surface", "volumetric", "band:0.02", "band:0.1:uniform", "0.5*surface+0.5*band:0.05"]:
        assert parse_distribution(text).describe() == text
    assert parse_distribution("thick-band") == BandSampling(0.1)
    for bad in ["cloud", "band:x", "0.5*surface+volumetric", "band:-1", "band:0.1:square"]:
        with pytest.raises(GenieInputError):
            parse_distribution(bad)
