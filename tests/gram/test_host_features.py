import numpy as np
import pytest
import torch

from genie_inr.gram import feature_matrix, host_features
from genie_inr.model import Siren, SirenConfig
from genie_inr.threads import intra_op_threads


@pytest.fixture(scope="module")
def siren():
    torch.manual_seed(0)
    return Siren(SirenConfig(hidden_dim=32, hidden_layers=4, skip_in=(2,), out_dim=2))


@pytest.mark.parametrize("workers, chunk", [(1, 1000), (2, 333), (3, 4096)])
def test_host_features_are_feature_matrix_in_float32_bit_for_bit(siren, workers, chunk):
    X = np.random.default_rng(0).uniform(-1, 1, (2500, 3))
    with torch.no_grad():  # the reference: the whole batch in one call, torch's own threads
        h = siren.features(torch.from_numpy(X.astype(np.float32))).numpy()
    expected = np.hstack([h, np.ones((len(X), 1), dtype=np.float32)])
    np.testing.assert_array_equal(feature_matrix(siren, X), expected.astype(np.float64))
    np.testing.assert_array_equal(feature_matrix(siren, X, order="F"), expected.astype(np.float64))
    H = host_features(siren, X, workers=workers, chunk_size=chunk)
    assert H.dtype == np.float32 and H.shape == (2500, 33)
    np.testing.assert_array_equal(H, expected)
    np.testing.assert_array_equal(host_features(siren, X, bias=False, workers=workers, chunk_size=chunk), H[:, :-1])
    assert host_features(siren, X[:0], workers=workers).shape == (0, 33)


def test_worker_threads_leave_torch_thread_count_and_grad_mode_alone(siren):
    before = torch.get_num_threads()
    with intra_op_threads(before + 1):
        assert torch.get_num_threads() == before + 1
    assert torch.get_num_threads() == before
    X = np.random.default_rng(1).uniform(-1, 1, (300, 3))
    host_features(siren, X, workers=2, chunk_size=64)
    assert torch.get_num_threads() == before and torch.is_grad_enabled()


def test_sine_layers_in_place_without_autograd_equal_the_autograd_path(siren):
    x = torch.from_numpy(np.random.default_rng(2).uniform(-1, 1, (200, 3)).astype(np.float32))
    with torch.no_grad():
        fast = siren.features(x)
    xg = x.clone().requires_grad_(True)
    slow = siren.features(xg)
    torch.testing.assert_close(fast, slow.detach(), rtol=0, atol=0)
    (gradient,) = torch.autograd.grad(slow.sum(), xg)  # the autograd path still differentiates
    assert torch.isfinite(gradient).all() and gradient.abs().sum() > 0
