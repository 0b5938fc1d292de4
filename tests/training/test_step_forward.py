"""The training forward: fused sine layers give autograd's gradients, and compiling falls back when it fails."""

from __future__ import annotations

from dataclasses import replace

import pytest
import torch

from genie_inr.model import Siren, SirenConfig
from genie_inr.shapes import make_shape
from genie_inr.training import compiled_forward, fit_sdf, resolve_fit_config
from genie_inr.training.compiled_forward import CompiledForward
from genie_inr.training.fused_sine import fused_siren_features


def _gradients(model: Siren, features) -> list[torch.Tensor]:
    x = torch.rand(300, 3, generator=torch.Generator().manual_seed(1)) * 2 - 1
    model.zero_grad(set_to_none=True)
    (model.final(features(x)) ** 2).sum().backward()
    return [p.grad.clone() for p in model.parameters()]


def test_fused_sine_layers_give_bit_identical_features_and_gradients():
    torch.manual_seed(0)
    model = Siren(SirenConfig(hidden_dim=16, hidden_layers=4, skip_in=(2,), out_dim=2))
    x = torch.rand(50, 3) * 2 - 1
    assert torch.equal(fused_siren_features(model, x), model.features(x))
    plain = _gradients(model, model.features)
    fused = _gradients(model, lambda x: fused_siren_features(model, x))
    assert len(plain) == len(fused) == len(list(model.parameters()))
    for a, b in zip(plain, fused, strict=True):
        assert torch.equal(a, b)


def test_a_fused_fit_is_the_eager_fit():
    cfg = replace(resolve_fit_config("test"), steps=20)
    eager = fit_sdf([make_shape("sphere")], cfg, progress=False)
    fused = fit_sdf([make_shape("sphere")], replace(cfg, forward="fused"), progress=False)
    assert (eager.forward, fused.forward) == ("eager", "fused")
    assert fused.losses == eager.losses


def _failing_compile(forward):
    raise RuntimeError("no compiler here\nsecond line")


def test_compiling_that_raises_falls_back_to_eager_and_says_so(monkeypatch, caplog):
    monkeypatch.setattr(compiled_forward, "torch_compile", _failing_compile)
    cfg = replace(resolve_fit_config("test"), steps=20)
    fallback = fit_sdf([make_shape("sphere")], replace(cfg, forward="compiled"), progress=False)
    assert fallback.forward == "eager (compiling failed: RuntimeError: no compiler here)"
    assert "torch.compile of the training forward failed" in caplog.text
    assert fallback.losses == fit_sdf([make_shape("sphere")], cfg, progress=False).losses


def test_a_compiled_forward_that_fails_at_its_first_call_runs_eagerly_from_then_on(monkeypatch):
    calls = {"compiled": 0}

    def lazy_failure(forward):
        def compiled(x):
            calls["compiled"] += 1
            raise RuntimeError("inductor cannot lower this")

        return compiled

    monkeypatch.setattr(compiled_forward, "torch_compile", lazy_failure)
    weight = torch.nn.Parameter(torch.ones(3))
    forward = CompiledForward(lambda x: x * weight, [weight])
    x = torch.arange(3.0)
    assert torch.equal(forward(x), x) and torch.equal(forward(x), x)
    assert calls["compiled"] == 1 and forward.active == "eager" and "inductor cannot lower" in forward.failure


def test_a_compiled_forward_whose_backward_fails_falls_back_before_training_uses_it(monkeypatch):
    class BadBackward(torch.autograd.Function):
        @staticmethod
        def forward(ctx, x):
            return x.clone()

        @staticmethod
        def backward(ctx, grad):
            raise RuntimeError("backward kernel failed")

    monkeypatch.setattr(compiled_forward, "torch_compile", lambda f: lambda x: BadBackward.apply(f(x)))
    weight = torch.nn.Parameter(torch.ones(3))
    forward = CompiledForward(lambda x: x * weight, [weight])
    out = forward(torch.arange(3.0))
    out.sum().backward()
    assert forward.active == "eager" and torch.equal(weight.grad, torch.arange(3.0))


@pytest.mark.parametrize("last_layer", ["adam", "closed-form"])
def test_the_eikonal_term_trains_with_either_last_layer_and_runs_eager(last_layer):
    cfg = replace(resolve_fit_config("test"), steps=3, eikonal_weight=0.1, forward="fused", last_layer=last_layer)
    result = fit_sdf([make_shape("sphere")], cfg, progress=False)
    assert result.forward == "eager" and all(torch.isfinite(torch.tensor(result.losses)))
