import numpy as np
import pytest

from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator
from genie_inr.modes import deformation_modes, explained_fraction, subspace_similarity


def gram_of(H: np.ndarray) -> GramOperator:
    return GramOperator(G=H.T @ H, num_points=len(H), bias=False, normalized=False)


def test_modes_are_descending_eigenpairs():
    H = np.random.default_rng(0).normal(size=(400, 12)) * np.linspace(3, 0.1, 12)
    gram = gram_of(H)
    modes = deformation_modes(gram)
    assert np.all(np.diff(modes.eigenvalues) <= 0)
    np.testing.assert_allclose(gram.G @ modes.vectors, modes.vectors * modes.eigenvalues, atol=1e-9)
    np.testing.assert_allclose(modes.vectors.T @ modes.vectors, np.eye(12), atol=1e-12)
    # ||H v_k||^2 = lambda_k, so the rms of a mode's field is sqrt(lambda_k / N).
    for k in (0, 5, 11):
        assert np.sqrt(np.mean((H @ modes.vectors[:, k]) ** 2)) == pytest.approx(modes.mode_rms(k), rel=1e-10)


def test_explained_fraction():
    H = np.random.default_rng(1).normal(size=(300, 6)) * np.array([6, 5, 4, 3, 2, 1.0])
    modes = deformation_modes(gram_of(H))
    V = modes.vectors
    assert explained_fraction(modes, 2.0 * V[:, 0] - V[:, 1], 2) == pytest.approx(1.0, abs=1e-12)
    w = 3.0 * V[:, 0] + 4.0 * V[:, 4]  # 9 / 25 of ||w||^2 in the top mode
    assert explained_fraction(modes, w, 1) == pytest.approx(9.0 / 25.0, abs=1e-12)
    assert explained_fraction(modes, w, 6) == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(GenieInputError, match="k = 7"):
        explained_fraction(modes, w, 7)


def test_subspace_similarity_known_cases():
    Q, _ = np.linalg.qr(np.random.default_rng(2).normal(size=(10, 10)))
    A = Q[:, :3]
    same = subspace_similarity(A, A)
    assert same.similarity == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(same.principal_angles, 0.0, atol=1e-6)
    # A rotation inside the subspace, with sign flips, changes nothing but the matched correlations.
    R, _ = np.linalg.qr(np.random.default_rng(3).normal(size=(3, 3)))
    assert subspace_similarity(A, -A @ R).similarity == pytest.approx(1.0, abs=1e-12)
    assert subspace_similarity(A, Q[:, 3:6]).similarity == pytest.approx(0.0, abs=1e-12)
    # Tilt one direction by 60 degrees: similarity (1 + 1 + cos^2 60) / 3, one principal angle of 60.
    t = np.pi / 3
    B = A.copy()
    B[:, 2] = np.cos(t) * A[:, 2] + np.sin(t) * Q[:, 7]
    c = subspace_similarity(A, B)
    assert c.similarity == pytest.approx((2 + np.cos(t) ** 2) / 3, abs=1e-12)
    np.testing.assert_allclose(c.principal_angles, [0, 0, t], atol=1e-7)
    np.testing.assert_allclose(c.mode_correlations, [1, 1, np.cos(t)], atol=1e-12)


def test_mode_field_is_the_feature_combination():
    import torch

    from genie_inr.gram import feature_matrix, gram_operator
    from genie_inr.model import Siren, SirenConfig
    from genie_inr.modes import mode_field

    torch.manual_seed(0)
    model = Siren(SirenConfig(hidden_dim=16, hidden_layers=3, skip_in=(2,)))
    X = np.random.default_rng(5).uniform(-1, 1, size=(800, 3))
    modes = deformation_modes(gram_operator(model, X))
    field = mode_field(model, modes, 2, X)
    np.testing.assert_allclose(field, feature_matrix(model, X) @ modes.vectors[:, 2], rtol=0, atol=0)
    assert float(field @ field) == pytest.approx(modes.eigenvalues[2], rel=1e-9)  # ||H v_k||^2 = lambda_k
    with pytest.raises(GenieInputError, match="mode index 17"):
        mode_field(model, modes, 17, X)
