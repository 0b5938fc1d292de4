import numpy as np
import pytest
import torch
from torch import nn

from genie_inr.gram import GramOperator, feature_dim, feature_matrix, feature_matrix_bytes, gram_operator, sampled_gram
from genie_inr.model import Siren, SirenConfig, head_parameters, trunk_fingerprint
from genie_inr.sampling import VolumetricSampling, sample_points
from genie_inr.shapes import make_shape


class IdentityFeatures(nn.Module):
    """h(x) = x: a model whose features are its inputs."""

    def __init__(self) -> None:
        super().__init__()
        self.final = nn.Linear(3, 1)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        return x

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.final(x)


@pytest.fixture(scope="module")
def siren():
    torch.manual_seed(0)
    return Siren(SirenConfig(hidden_dim=32, hidden_layers=4, skip_in=(2,), out_dim=2))


def test_gram_of_orthonormal_features_is_the_identity():
    Q, _ = np.linalg.qr(np.random.default_rng(0).normal(size=(500, 3)))
    gram = gram_operator(IdentityFeatures(), Q, bias=False, chunk_size=64)
    np.testing.assert_allclose(gram.G, np.eye(3), atol=1e-7)  # float32 features
    assert gram.num_points == 500 and not gram.bias


def test_chunked_gram_equals_the_one_shot_gram(siren):
    X = np.random.default_rng(1).uniform(-1, 1, size=(5000, 3))
    H = feature_matrix(siren, X)
    one_shot = H.T @ H
    chunked = gram_operator(siren, X, chunk_size=97).G
    assert np.max(np.abs(chunked - one_shot)) <= 1e-12 * np.max(np.abs(one_shot))
    assert np.array_equal(chunked, chunked.T)
    normalized = gram_operator(siren, X, normalize=True, chunk_size=1000)
    np.testing.assert_allclose(normalized.G * 5000, one_shot, rtol=1e-12)
    np.testing.assert_allclose(normalized.unnormalized, one_shot, rtol=1e-12)


def test_bias_column_makes_the_output_linear_in_the_features(siren):
    X = np.random.default_rng(2).uniform(-1, 1, size=(300, 3))
    H = feature_matrix(siren, X, bias=True)
    assert H.shape == (300, 33) and H.dtype == np.float64
    assert np.all(H[:, -1] == 1.0)
    out = siren(torch.from_numpy(X.astype(np.float32))).detach().double().numpy()
    for head in range(2):
        np.testing.assert_allclose(H @ head_parameters(siren, head), out[:, head], atol=1e-5)
    assert feature_matrix(siren, X, bias=False).shape == (300, 32)


def test_sampled_gram_is_the_gram_of_its_chunked_points(siren):
    shape = make_shape("sphere")
    gram = sampled_gram(siren, shape, VolumetricSampling(), 2500, seed=4, chunk_size=1000, progress=False)
    seeds = np.random.SeedSequence(4).spawn(3)
    X = np.concatenate(
        [VolumetricSampling().sample(shape, n, s) for n, s in zip((1000, 1000, 500), seeds, strict=True)]
    )
    np.testing.assert_allclose(gram.G, gram_operator(siren, X).G, rtol=1e-12, atol=1e-12)
    again = sampled_gram(siren, shape, VolumetricSampling(), 2500, seed=4, chunk_size=1000, progress=False)
    assert np.array_equal(gram.G, again.G)
    assert gram.seconds_features > 0 and gram.num_points == 2500


def test_trunk_fingerprint_ignores_the_last_layer(siren):
    a = trunk_fingerprint(siren)
    with torch.no_grad():
        siren.final.weight.add_(1.0)
        assert trunk_fingerprint(siren) == a
        siren.layers[1].linear.bias.add_(1e-3)
        assert trunk_fingerprint(siren) != a
        siren.layers[1].linear.bias.sub_(1e-3)
        siren.final.weight.sub_(1.0)


def test_volumetric_points_reach_every_feature(siren):
    # With N >= D generic points, the Gram is positive definite.
    X = sample_points(make_shape("sphere"), VolumetricSampling(), 2000, seed=0)
    assert np.linalg.eigvalsh(gram_operator(siren, X).G).min() > 0


def test_feature_matrix_bytes_bounds_what_the_features_take(siren):
    assert feature_matrix_bytes(1000, 128) == 1000 * 129 * 12 + 1000 * 24
    X = np.random.default_rng(0).uniform(-1, 1, size=(700, 3))
    H = feature_matrix(siren, X)
    assert H.nbytes + X.nbytes <= feature_matrix_bytes(len(X), feature_dim(siren)) <= 2 * (H.nbytes + X.nbytes)


def test_gram_operator_fields_are_passed_by_name():
    G = np.eye(2)
    with pytest.raises(TypeError):
        GramOperator(G, 10, False, False)
    gram = GramOperator(G=G, num_points=10, bias=False, normalized=True)
    assert gram.seconds_features == gram.seconds_gram == 0.0
    assert gram.unnormalized.tolist() == [[10.0, 0.0], [0.0, 10.0]]
