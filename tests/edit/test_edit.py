import logging

import numpy as np
import pytest
import torch

from genie_inr.edit import (
    EditSession,
    RidgeSolver,
    apply_last_layer_update,
    blend_parameters,
    blend_target,
    check_nonzero_target,
    edited_copy,
    head_blend_target,
    mode_parameters,
    mode_target,
    parse_blend,
    parse_mode_coefficients,
    shape_target,
)
from genie_inr.errors import GenieInputError
from genie_inr.gram import GramOperator
from genie_inr.model import Siren, SirenConfig, evaluate_sdf, head_parameters
from genie_inr.modes import deformation_modes


@pytest.fixture(scope="module")
def model():
    torch.manual_seed(0)
    return Siren(SirenConfig(hidden_dim=32, hidden_layers=4, skip_in=(2,), out_dim=3))


@pytest.fixture(scope="module")
def session(model):
    X = np.random.default_rng(0).uniform(-1, 1, size=(4000, 3))
    return EditSession(model, X)


def test_in_span_target_is_recovered(session):
    y = mode_target(session.H, session.modes, {0: 0.02, 3: -0.01, 9: 0.015})
    d = session.solve(y, head=0).diagnostics
    assert d.relative_residual <= 1e-6
    assert d.eta >= 1 - 1e-9
    assert d.num_points == 4000 and d.dim == 33


def test_mode_amplitudes_are_in_sdf_units(session):
    y = mode_target(session.H, session.modes, {4: 0.03})
    assert np.sqrt(np.mean(y**2)) == pytest.approx(0.03, rel=1e-9)


def test_eta_equals_the_known_in_span_fraction():
    rng = np.random.default_rng(1)
    H = rng.normal(size=(2000, 10))
    Q, _ = np.linalg.qr(H)
    r = rng.normal(size=2000)
    r -= Q @ (Q.T @ r)  # orthogonal to range(H)
    s = H @ rng.normal(size=10)
    y = s / np.linalg.norm(s) * np.sqrt(0.3) + r / np.linalg.norm(r) * np.sqrt(0.7)  # 30% in span
    G = H.T @ H
    solver = RidgeSolver(G, deformation_modes(GramOperator(G=G, num_points=2000, bias=False, normalized=False)))
    y_hat = H @ solver.solve(H.T @ y)
    assert float(y_hat @ y_hat / (y @ y)) == pytest.approx(0.3, abs=1e-9)


def test_solvers_agree_and_never_fail_on_a_singular_gram():
    rng = np.random.default_rng(2)
    H = rng.normal(size=(500, 6))
    H = np.concatenate([H, H[:, :2]], axis=1)  # duplicate columns: G is singular
    G = H.T @ H
    modes = deformation_modes(GramOperator(G=G, num_points=500, bias=False, normalized=False))
    assert modes.eigenvalues[-1] < 1e-9 * modes.eigenvalues[0]
    y = H @ rng.normal(size=8)
    fits = {}
    for method in ("cholesky", "eigh", "pinv"):
        solver = RidgeSolver(G, modes, method=method)
        fits[method] = H @ solver.solve(H.T @ y)
        assert np.linalg.norm(fits[method] - y) <= 1e-6 * np.linalg.norm(y)
    assert RidgeSolver(G, modes).condition_number <= (1 + 1e-12) / 1e-12  # bounded by the ridge
    assert RidgeSolver(G, modes).gram_condition_number > 1e12
    with pytest.raises(GenieInputError, match="singular"):
        RidgeSolver(G, modes, ridge=0.0)


def test_ridge_scales():
    G = np.diag([4.0, 2.0, 0.0])
    modes = deformation_modes(GramOperator(G=G, num_points=10, bias=False, normalized=False))
    assert RidgeSolver(G, modes, ridge=0.1).gamma == pytest.approx(0.4)
    assert RidgeSolver(G, modes, ridge=0.1, ridge_scale="trace").gamma == pytest.approx(0.2)
    x = RidgeSolver(G, modes, ridge=0.1, ridge_scale="trace").solve(np.array([1.0, 1.0, 1.0]))
    np.testing.assert_allclose(x, [1 / 4.2, 1 / 2.2, 1 / 0.2])


def test_blend_reproduces_another_head_and_leaves_others_untouched(model, session):
    params = np.stack([head_parameters(model, h) for h in range(3)])
    y = session.H @ (blend_parameters(params, parse_blend("1:1")) - params[0])
    result = session.solve(y, head=0)
    assert result.diagnostics.eta == pytest.approx(1.0, abs=1e-9)
    edited = edited_copy(model, 0, result.delta)
    w, b = edited.final.weight, edited.final.bias
    torch.testing.assert_close(w[0], model.final.weight[1], rtol=0, atol=1e-6)
    torch.testing.assert_close(b[0], model.final.bias[1], rtol=0, atol=1e-6)
    x = torch.rand(200, 3) * 2 - 1
    torch.testing.assert_close(edited(x)[:, 0], model(x)[:, 1], rtol=0, atol=1e-5)
    # Other heads and the whole trunk are bit-identical; the original model is not modified.
    assert torch.equal(w[1:], model.final.weight[1:]) and torch.equal(b[1:], model.final.bias[1:])
    for (name, p), q in zip(edited.named_parameters(), model.parameters(), strict=True):
        if not name.startswith("final."):
            assert torch.equal(p, q), name
    assert not torch.equal(w[0], model.final.weight[0])


def test_blend_interpolation_and_extrapolation(model, session):
    params = np.stack([head_parameters(model, h) for h in range(3)])
    target = blend_parameters(params, {0: -0.5, 1: 1.5})
    y = session.H @ (target - params[2])
    d = session.solve(y, head=2)
    np.testing.assert_allclose(params[2] + d.delta, target, atol=1e-7)
    with pytest.raises(GenieInputError, match="names head 5"):
        blend_parameters(params, {5: 1.0})


def test_rank_deficient_samples_warn_and_use_the_ridge(model, caplog):
    X = np.random.default_rng(3).uniform(-1, 1, size=(20, 3))  # N = 20 < D = 33
    with caplog.at_level(logging.WARNING):
        s = EditSession(model, X)
    assert "rank-deficient" in caplog.text
    y = np.random.default_rng(4).normal(size=20)
    assert s.solve(y, 0).diagnostics.eta == pytest.approx(1.0, abs=1e-6)  # 20 equations, 33 unknowns
    with pytest.raises(GenieInputError, match="rank-deficient"):
        EditSession(model, X, ridge=0.0)


def test_bad_targets_are_refused(session):
    with pytest.raises(GenieInputError, match="shape"):
        session.solve(np.ones(10), 0)
    y = np.ones(4000)
    y[7] = np.nan
    with pytest.raises(GenieInputError, match="NaN"):
        session.solve(y, 0)
    with pytest.raises(GenieInputError, match="mode index 40"):
        mode_target(session.H, session.modes, {40: 0.1})
    for bad in ("3", "a=1", "1=x", "1=inf", "1=2,1=3"):
        with pytest.raises(GenieInputError):
            parse_mode_coefficients(bad)
    assert parse_blend("0:0.3, 1:0.7") == {0: 0.3, 1: 0.7}


def test_zero_target_is_a_zero_update(session):
    r = session.solve(np.zeros(4000), 0)
    assert not np.any(r.delta) and r.diagnostics.eta == 1.0 and r.diagnostics.relative_residual == 0.0


def test_blend_target_moves_one_head_onto_the_blend(model, session):
    params = np.stack([head_parameters(model, h) for h in range(3)])
    weights = {0: 0.25, 2: 0.75}
    y = blend_target(session.H, params, weights, head=1)
    np.testing.assert_allclose(y + session.head_output(1), session.H @ (0.25 * params[0] + 0.75 * params[2]))
    result = session.solve(y, head=1)
    np.testing.assert_allclose(params[1] + result.delta, 0.25 * params[0] + 0.75 * params[2], atol=1e-7)


def test_head_blend_target_is_the_blend_of_the_heads_outputs_with_or_without_the_bias_column(model, session):
    X = session.X[:500]
    out = evaluate_sdf(model, X)  # (n, 3), the network itself
    wanted = 0.25 * out[:, 0] + 0.75 * out[:, 2] - out[:, 1]
    weights = {0: 0.25, 2: 0.75}
    with_bias = head_blend_target(model, session.H[:500], weights, head=1)
    without_bias = head_blend_target(model, session.H[:500, :-1], weights, head=1)  # a --no-bias session's H
    np.testing.assert_allclose(with_bias, wanted, atol=1e-5)  # float32 network against float64 features
    np.testing.assert_array_equal(without_bias, with_bias)
    with pytest.raises(GenieInputError, match="names head 5"):
        head_blend_target(model, session.H, {5: 1.0}, head=0)
    with pytest.raises(GenieInputError, match="features have shape"):
        head_blend_target(model, session.H[:, :4], weights, head=0)


def test_a_target_that_asks_for_no_change_leaves_eta_undefined():
    with pytest.raises(GenieInputError, match=r"the target \(blend 0:1\) asks for no change at any sample.*undefined"):
        check_nonzero_target(np.zeros(4), "blend 0:1")
    np.testing.assert_array_equal(check_nonzero_target([0.0, 1e-300, 0.0], "raw y"), [0.0, 1e-300, 0.0])


def test_mode_parameters_are_the_mode_target_and_refuse_a_null_mode(session):
    amplitudes = {0: 0.02, 5: -0.01}
    np.testing.assert_array_equal(
        mode_target(session.H, session.modes, amplitudes), session.H @ mode_parameters(session.modes, amplitudes)
    )
    null = deformation_modes(GramOperator(G=np.diag([4.0, 0.0]), num_points=10, bias=False, normalized=False))
    with pytest.raises(GenieInputError, match="mode 1 has eigenvalue 0"):
        mode_parameters(null, {1: 0.1})
    with pytest.raises(GenieInputError, match="no mode coefficients"):
        mode_parameters(null, {})


def test_shape_target_is_the_sdf_difference_and_refuses_nan():
    from genie_inr.shapes import make_shape, sphere_sdf

    X = np.random.default_rng(5).uniform(-1, 1, size=(300, 3))
    current = sphere_sdf(X, 0.5)
    y = shape_target(make_shape("sphere"), X, current)  # the named sphere has radius 0.9 (normalized frame)
    np.testing.assert_allclose(y, sphere_sdf(X, 0.9) - current, atol=1e-3)
    np.testing.assert_array_equal(shape_target(sphere_sdf(X, 0.7), X, current), sphere_sdf(X, 0.7) - current)
    bad = current.copy()
    bad[3] = np.nan
    with pytest.raises(GenieInputError, match="NaN"):
        shape_target(sphere_sdf(X, 0.7), X, bad)


def test_edited_copy_equals_the_old_name_which_warns(model):
    delta = np.random.default_rng(6).normal(size=33) * 1e-2
    edited = edited_copy(model, 2, delta)
    np.testing.assert_allclose(head_parameters(edited, 2), head_parameters(model, 2) + delta, atol=1e-7)
    with pytest.warns(DeprecationWarning, match="edited_copy"):
        old = apply_last_layer_update(model, 2, delta)
    assert torch.equal(old.final.weight, edited.final.weight) and torch.equal(old.final.bias, edited.final.bias)
    with pytest.raises(GenieInputError, match="update has 5 entries, expected 33"):
        edited_copy(model, 0, np.zeros(5))
