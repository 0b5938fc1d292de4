import numpy as np
import pytest

from genie_inr.shapes import NORMALIZED_EXTENT, Normalization, make_shape


def test_normalization_centres_the_box_and_scales_the_longest_side_to_1_8():
    V = np.random.default_rng(0).uniform([2.0, -5.0, 10.0], [6.0, -4.0, 11.0], size=(500, 3))
    n = Normalization.from_vertices(V)
    W = n.to_normalized(V)
    lo, hi = W.min(axis=0), W.max(axis=0)
    np.testing.assert_allclose((lo + hi) / 2, 0.0, atol=1e-12)
    assert np.max(hi - lo) == pytest.approx(NORMALIZED_EXTENT, abs=1e-12)
    assert np.all(np.abs(W) <= 0.9 + 1e-12)
    np.testing.assert_allclose(n.to_original(W), V, atol=1e-12)
    assert Normalization.from_dict(n.to_dict()) == n


def test_bunny_shapes_share_the_scan_normalization():
    scan, closed = make_shape("bunny"), make_shape("bunny-closed")
    assert scan.normalization == closed.normalization
    assert np.max(scan.V.max(axis=0) - scan.V.min(axis=0)) == pytest.approx(1.8)
