"""Device tests: CUDA paths agree with the CPU. Marked ``gpu``; they skip where no CUDA device is present.

Run them on a GPU machine with ``python -m pytest -m gpu tests/gpu``.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

from genie_inr.edit import EditSession, mode_target
from genie_inr.gram import gram_operator, sampled_gram
from genie_inr.model import Siren, SirenConfig
from genie_inr.sampling import parse_distribution
from genie_inr.shapes import make_shape
from genie_inr.training import fit_sdf, resolve_fit_config

pytestmark = [
    pytest.mark.gpu,
    pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device"),
]


@pytest.fixture(scope="module")
def models() -> tuple[Siren, Siren]:
    torch.manual_seed(0)
    cpu = Siren(SirenConfig(hidden_dim=64, hidden_layers=4, skip_in=(2,))).eval()
    return cpu, copy.deepcopy(cpu).to("cuda")


def test_gram_on_the_device_equals_the_cpu(models):
    cpu, gpu = models
    shape, dist = make_shape("sphere"), parse_distribution("volumetric")
    G_cpu = sampled_gram(cpu, shape, dist, 50_000, seed=1, chunk_size=8192, progress=False).G
    G_gpu = sampled_gram(gpu, shape, dist, 50_000, seed=1, chunk_size=8192, progress=False).G
    # The float32 features differ between devices by round-off (~1e-7); the float64 sums add nothing to it.
    np.testing.assert_allclose(G_gpu, G_cpu, rtol=1e-5, atol=1e-5 * np.abs(G_cpu).max())
    X = np.random.default_rng(2).uniform(-1, 1, size=(20_000, 3))
    G = gram_operator(cpu, X).G
    np.testing.assert_allclose(gram_operator(gpu, X).G, G, rtol=1e-5, atol=1e-5 * np.abs(G).max())


def test_gram_of_the_same_features_is_float64_exact_on_the_device(models):
    _, gpu = models
    X = np.random.default_rng(3).uniform(-1, 1, size=(30_000, 3))
    from genie_inr.gram import feature_matrix

    H = feature_matrix(gpu, X, chunk_size=4096)  # the same chunks, copied to the host
    G = H.T @ H
    np.testing.assert_allclose(gram_operator(gpu, X, chunk_size=4096).G, G, rtol=1e-10, atol=1e-10 * np.abs(G).max())


def test_an_edit_on_the_device_equals_the_cpu(models):
    cpu, gpu = models
    X = np.random.default_rng(4).uniform(-1, 1, size=(20_000, 3))
    s_cpu, s_gpu = EditSession(cpu, X), EditSession(gpu, X)
    y = mode_target(s_cpu.H, s_cpu.modes, {0: 0.01, 3: -0.005})
    d_cpu, d_gpu = s_cpu.solve(y, 0), s_gpu.solve(y, 0)
    np.testing.assert_allclose(s_gpu.H @ d_gpu.delta, s_cpu.H @ d_cpu.delta, atol=1e-5)
    assert d_gpu.diagnostics.eta == pytest.approx(d_cpu.diagnostics.eta, abs=1e-4)


def test_a_fit_runs_a_few_steps_on_the_device():
    config = resolve_fit_config("test", overrides={"steps": 20})
    result = fit_sdf([make_shape("sphere")], config, device="cuda", progress=False)
    assert next(result.model.parameters()).device.type == "cuda"
    assert len(result.losses) == 20 and np.isfinite(result.losses).all() and result.losses[-1] < result.losses[0]


def test_the_narrow_band_mesher_on_the_device_equals_the_cpu(models):
    from genie_inr.mesh import NarrowBandMesher
    from genie_inr.model import head_parameters

    cpu, gpu = models
    theta = head_parameters(cpu, 0)
    theta[-1] -= 0.05  # a surface inside the box whatever the random network does
    on_cpu, on_gpu = NarrowBandMesher(cpu, 64), NarrowBandMesher(gpu, 64)
    assert on_gpu.cache_device.type == "cuda" and on_cpu.cache_device.type == "cpu"
    for edit in (np.zeros_like(theta), np.eye(len(theta))[-1] * 0.01):
        (Vc, Fc), (Vg, Fg) = on_cpu.mesh(theta + edit), on_gpu.mesh(theta + edit)
        assert Vc.shape == Vg.shape and np.array_equal(Fc, Fg)
        np.testing.assert_allclose(Vg, Vc, atol=1e-4)
