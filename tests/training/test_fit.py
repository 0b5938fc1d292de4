from dataclasses import replace

import numpy as np
import pytest
import torch

from genie_inr.model import evaluate_sdf
from genie_inr.shapes import make_shape
from genie_inr.training import FitConfig, fit_sdf, resolve_fit_config, training_samples


@pytest.fixture()
def sphere_fit(sphere_test_fit):
    return sphere_test_fit


def test_test_preset_fits_a_sphere(sphere_fit):
    assert sphere_fit.losses[-1] < 0.1 * sphere_fit.losses[0]
    X = np.random.default_rng(0).uniform(-1, 1, size=(4000, 3))
    err = evaluate_sdf(sphere_fit.model, X)[:, 0] - (np.linalg.norm(X, axis=1) - 0.9)
    assert np.sqrt(np.mean(err**2)) < 0.03


def test_seeded_fits_are_bit_identical():
    cfg = replace(resolve_fit_config("test"), steps=60)  # the test preset's network, samples and batches; fewer steps
    first = fit_sdf([make_shape("sphere")], cfg, progress=False)
    again = fit_sdf([make_shape("sphere")], cfg, progress=False)
    assert again.losses == first.losses
    for a, b in zip(again.model.state_dict().values(), first.model.state_dict().values(), strict=True):
        assert torch.equal(a, b)
    other = fit_sdf([make_shape("sphere")], replace(cfg, seed=1, steps=5), progress=False)
    assert other.losses[0] != first.losses[0]


def test_fit_leaves_global_random_state_alone():
    torch.manual_seed(123)
    expected = torch.rand(3)
    torch.manual_seed(123)
    fit_sdf([make_shape("sphere")], replace(resolve_fit_config("test"), steps=3), progress=False)
    torch.testing.assert_close(torch.rand(3), expected, rtol=0, atol=0)


def test_multi_head_fit_gives_each_head_its_own_shape():
    shapes = [make_shape("sphere"), make_shape("torus")]
    result = fit_sdf(shapes, resolve_fit_config("test"), progress=False)
    assert result.model.num_heads == 2
    X = np.random.default_rng(0).uniform(-1, 1, size=(4000, 3))
    pred = evaluate_sdf(result.model, X)
    for k, s in enumerate(shapes):
        own = np.mean((pred[:, k] - s.signed_distance(X)) ** 2)
        other = np.mean((pred[:, k] - shapes[1 - k].signed_distance(X)) ** 2)
        assert own < 0.1 * other


def test_training_samples_cover_every_shape_and_supervise_every_head():
    shapes = [make_shape("sphere"), make_shape("torus")]
    cfg = FitConfig(num_points=1001, sampling="surface")
    X, Y = training_samples(shapes, cfg)
    assert X.shape == (1001, 3) and Y.shape == (1001, 2)
    np.testing.assert_allclose(Y[:501, 0], 0.0, atol=3e-4)  # first share on the sphere
    np.testing.assert_allclose(Y[501:, 1], 0.0, atol=2e-3)  # second share on the torus


def test_eikonal_term_is_added_when_asked():
    cfg = replace(resolve_fit_config("test"), steps=1)
    plain = fit_sdf([make_shape("sphere")], cfg, progress=False)
    eik = fit_sdf([make_shape("sphere")], replace(cfg, eikonal_weight=0.5), progress=False)
    assert eik.losses[0] > plain.losses[0]


def test_learning_rate_schedule():
    cfg = FitConfig(steps=101, lr=1e-3, lr_final_factor=0.1)
    assert cfg.learning_rate(0) == pytest.approx(1e-3)
    assert cfg.learning_rate(100) == pytest.approx(1e-4)
    assert cfg.learning_rate(50) == pytest.approx(5.5e-4)
    assert replace(cfg, lr_schedule="constant").learning_rate(70) == 1e-3
