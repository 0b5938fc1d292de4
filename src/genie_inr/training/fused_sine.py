"""A SIREN training forward whose sine layers are one autograd node each: the same gradients, less memory traffic.

Autograd runs a sine layer ``sin(w0 * (W x + b))`` as three nodes: the affine map, the scaling by w0
(a new tensor) and the sine, and its backward as the cosine, a product with the incoming gradient and a
second product with w0, each writing a new (batch, width) tensor. :class:`FusedSine` does the same
arithmetic in the same order, with the scaling and both products in place, and keeps one saved tensor
(the scaled pre-activation) instead of two. Its gradients are bit-identical to autograd's (tested).

Its backward is not itself differentiable (the saved pre-activation carries no graph), so it serves first
derivatives only: a fit with the eikonal term, which differentiates the gradient, uses the model's own
forward.
"""

from __future__ import annotations

import math
from typing import Any

import torch

from genie_inr.model import SineLayer, Siren


class FusedSine(torch.autograd.Function):
    """``sin(w0 * (x W^T + b))`` for x (n, in), W (out, in), b (out,): one node forward and backward."""

    @staticmethod
    def forward(ctx: Any, x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor, w0: float) -> torch.Tensor:
        u = torch.addmm(bias, x, weight.t()).mul_(w0)
        ctx.save_for_backward(x, weight, u)
        ctx.w0 = w0
        return torch.sin(u)

    @staticmethod
    def backward(ctx: Any, grad: torch.Tensor) -> tuple[torch.Tensor | None, ...]:
        x, weight, u = ctx.saved_tensors
        g = torch.cos(u).mul_(grad).mul_(ctx.w0)
        grad_x = g @ weight if ctx.needs_input_grad[0] else None
        return grad_x, g.t() @ x, g.sum(0), None


def fused_siren_features(model: Siren, x: torch.Tensor) -> torch.Tensor:
    """Return ``model.features(x)`` (n, D) computed with :class:`FusedSine` layers (first derivatives only)."""
    h = x
    skip = model.config.skip_in
    for i, layer in enumerate(model.layers):
        assert isinstance(layer, SineLayer)
        if i in skip:
            h = torch.cat([h, x], dim=-1) / math.sqrt(2.0)
        h = FusedSine.apply(h, layer.linear.weight, layer.linear.bias, layer.w0)
    return h
