from dataclasses import replace

import numpy as np
import pytest
import torch

from genie_inr.errors import GenieInputError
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


def test_one_and_two_threads_give_the_same_fit():
    """The quick schedule (fused forward, coarse then full batches, closed-form solves) on the test preset's network,
    on 1 and on 2 torch threads: the same weights. They came out bit-identical on the x86 CPUs tried; the bound
    leaves room for a BLAS that splits a reduction by the thread count.
    """
    cfg = resolve_fit_config("quick", overrides={"steps": 40, "solve_every": 20, "check_every": 20})
    small = resolve_fit_config("test").architecture
    cfg = replace(cfg, architecture=small, num_points=20_000, solve_points=4096, stop_surface_error=0.0)
    previous = torch.get_num_threads()
    fits = []
    try:
        for threads in (1, 2):
            torch.set_num_threads(threads)
            fits.append(fit_sdf([make_shape("torus")], cfg, progress=False))
    finally:
        torch.set_num_threads(previous)
    one, two = fits
    np.testing.assert_allclose(two.losses, one.losses, rtol=1e-4)
    for a, b in zip(two.model.state_dict().values(), one.model.state_dict().values(), strict=True):
        assert float((a - b).abs().max()) <= 1e-5 * max(float(b.abs().max()), 1.0)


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


def _steps_to_chamfer(last_layer: str, bound: float) -> int | None:
    """Fit the sphere at the test preset, meshing it at every check; return the first check's steps with CD <= bound."""
    from genie_inr.mesh import extract_mesh
    from genie_inr.metrics import surface_distances

    sphere = make_shape("sphere")
    reached: list[int] = []

    def check(steps, seconds, cpu_seconds, model):
        if not reached:
            V, F = extract_mesh(model, 40)
            if surface_distances(sphere.V, sphere.F, V, F, 4000).chamfer <= bound:
                reached.append(steps)

    cfg = replace(resolve_fit_config("test"), last_layer=last_layer, check_every=20)
    fit_sdf([sphere], cfg, progress=False, on_check=check)
    return reached[0] if reached else None


def test_the_closed_form_last_layer_reaches_a_chamfer_distance_in_fewer_steps():
    closed_form = _steps_to_chamfer("closed-form", 0.004)
    adam = _steps_to_chamfer("adam", 0.004)
    assert closed_form is not None and adam is not None
    assert closed_form < adam


def test_a_closed_form_step_sets_every_head_to_the_least_squares_fit_of_its_batch():
    from genie_inr.gram import feature_matrix

    shapes = [make_shape("sphere"), make_shape("torus")]
    # lr 0: the trunk stays at its initialization, so the last layer is the solve of the first batch on it
    cfg = replace(resolve_fit_config("test"), steps=1, lr=0.0, last_layer="closed-form", last_layer_ridge=0.0)
    result = fit_sdf(shapes, cfg, progress=False)
    assert result.model.final.weight.requires_grad  # unfrozen again after training
    X, Y = training_samples(shapes, cfg)
    idx = torch.randint(len(X), (cfg.batch_size,), generator=torch.Generator().manual_seed(cfg.seed)).numpy()
    xb, yb = X[idx].astype(np.float32), Y[idx].astype(np.float32)
    theta, *_ = np.linalg.lstsq(feature_matrix(result.model, xb), yb, rcond=None)
    np.testing.assert_allclose(result.model.final.weight.detach().numpy(), theta[:-1].T, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(result.model.final.bias.detach().numpy(), theta[-1], rtol=1e-4, atol=1e-5)


def test_a_final_solve_sets_the_least_squares_last_layer_on_the_band():
    from genie_inr.gram import feature_matrix

    cfg = replace(resolve_fit_config("test"), steps=30, solve_points=3000, solve_band=0.02)
    result = fit_sdf([make_shape("sphere")], cfg, progress=False)
    X, Y = training_samples([make_shape("sphere")], cfg)
    near = np.abs(Y[:, 0]) <= 0.02
    H = feature_matrix(result.model, X[near])
    theta = np.concatenate([result.model.final.weight.detach().numpy()[0], result.model.final.bias.detach().numpy()])
    best, *_ = np.linalg.lstsq(H, Y[near, 0], rcond=None)
    residual = np.sqrt(np.mean((H @ theta - Y[near, 0]) ** 2))
    # solved on 3,000 of the band's points: within a few percent of the whole band's least-squares residual
    assert residual < 1.05 * np.sqrt(np.mean((H @ best - Y[near, 0]) ** 2))
    plain = fit_sdf([make_shape("sphere")], replace(cfg, solve_points=0), progress=False)
    H_plain = feature_matrix(plain.model, X[near])
    theta_plain = np.concatenate(
        [plain.model.final.weight.detach().numpy()[0], plain.model.final.bias.detach().numpy()]
    )
    assert residual < np.sqrt(np.mean((H_plain @ theta_plain - Y[near, 0]) ** 2))


def test_periodic_solves_keep_training_the_last_layer_with_adam_in_between():
    cfg = replace(resolve_fit_config("test"), steps=40, solve_points=2000, solve_band=0.02, solve_every=10)
    solved = fit_sdf([make_shape("sphere")], cfg, progress=False)
    final_only = fit_sdf([make_shape("sphere")], replace(cfg, solve_every=0), progress=False)
    assert solved.losses[:10] == final_only.losses[:10]  # the same fit until the first solve
    assert solved.losses[10] != final_only.losses[10]


def test_a_coarse_batch_runs_first_then_the_batch_size():
    cfg = replace(resolve_fit_config("test"), steps=10, batch_size=2048, coarse_batch_size=512, coarse_fraction=0.3)
    assert [cfg.batch_at(s) for s in range(10)] == [512] * 3 + [2048] * 7
    assert replace(cfg, coarse_batch_size=0).batch_at(0) == 2048
    result = fit_sdf([make_shape("sphere")], cfg, progress=False)
    assert result.steps_run == 10 and all(np.isfinite(result.losses))


def test_early_stopping_stops_an_easy_shape_within_its_target():
    cfg = replace(resolve_fit_config("test"), check_every=20, stop_surface_error=3e-3)
    result = fit_sdf([make_shape("sphere")], cfg, progress=False)
    assert result.steps_run < cfg.steps and result.steps_run % 20 == 0
    assert result.stop_reason == "every head is within the held-out surface error 0.003"
    assert result.final_surface_error is not None and max(result.final_surface_error) <= 3e-3
    assert [steps for steps, _ in result.surface_errors] == list(range(20, result.steps_run + 1, 20))
    assert all(max(errors) > 3e-3 for _, errors in result.surface_errors[:-1])


def test_without_a_target_every_step_runs_and_the_checks_are_recorded():
    cfg = replace(resolve_fit_config("test"), steps=50, check_every=20)
    result = fit_sdf([make_shape("sphere"), make_shape("torus")], cfg, progress=False)
    assert result.steps_run == 50 and result.stop_reason is None
    assert [steps for steps, _ in result.surface_errors] == [20, 40, 50]
    assert all(len(errors) == 2 for _, errors in result.surface_errors)


def test_the_legacy_schedule_is_the_previous_quick_preset():
    legacy = resolve_fit_config("quick", schedule="legacy")
    assert legacy == FitConfig()  # every default: Adam on all layers, batch 8,192, 2,000 steps, no checks
    current = resolve_fit_config("quick")
    assert current.batch_size < legacy.batch_size and current.solve_every > 0 and current.check_every > 0
    assert resolve_fit_config("test", schedule="legacy") == resolve_fit_config("test")
    assert resolve_fit_config("quick", "relu-pe", schedule="legacy").batch_size == legacy.batch_size
    with pytest.raises(GenieInputError, match="unknown schedule"):
        resolve_fit_config("quick", schedule="old")


def test_the_checkpoint_records_every_setting_and_how_the_fit_went(tmp_path):
    from dataclasses import fields

    from genie_inr.checkpoint import load_checkpoint
    from genie_inr.cli import main

    out = tmp_path / "m.safetensors"
    assert main(["fit", "sphere", "-o", str(out), "--preset", "test", "--steps", "40", "--no-progress"]) in (0, 3)
    training = load_checkpoint(out).training
    config = resolve_fit_config("test", overrides={"steps": 40})
    assert set(training["config"]) == {f.name for f in fields(FitConfig)}
    assert training["config"] == json_round_trip(config.to_dict())
    assert training["schedule"] == "current"
    assert training["steps_run"] == 40 and training["stop_reason"] is None
    assert training["forward"] == "eager" and training["held_out_surface_error"] is None


def json_round_trip(value):
    import json

    return json.loads(json.dumps(value))
