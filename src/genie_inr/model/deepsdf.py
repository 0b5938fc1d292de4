"""A DeepSDF-style decoder: weight-normalized ReLU MLP, input skip mid-way, optional latent code.

Forward pass (Park et al. 2019, with a linear output)::

    z = latent                                  # (latent_dim,), fixed for a given shape
    u = cat([z, x])                             # the decoder's input, latent_dim + in_dim
    h = u
    for i, layer in enumerate(layers):          # hidden_layers weight-normalized ReLU layers
        if i in skip_in:                        # default: the middle layer
            h = cat([h, u])
        h = relu(g_i * V_i h / ||V_i||_row + b_i)
    f = final.weight @ h + final.bias           # K linear heads

DeepSDF's original decoder ends in ``tanh``; that nonlinearity after the last layer would break
the closed-form edit (f is no longer linear in the last layer's parameters), so this one is
linear, and the training targets are not clamped. DeepSDF's dropout is left out too.

The latent code is a parameter of the model: fitting learns it (as DeepSDF's auto-decoder does
for one shape), and a checkpoint stores it with the weights (tensor ``latent``). Edits change
only ``final``, so the code is held fixed: an edit is a last-layer edit of the decoder *for that
code*. :meth:`DeepSDF.with_latent` returns the same decoder with another code.
"""

from __future__ import annotations

import copy

import numpy as np
import torch
from numpy.typing import ArrayLike
from torch import nn

from genie_inr.errors import GenieInputError
from genie_inr.model.architecture_configs import DeepSDFConfig
from genie_inr.model.last_layer_model import LastLayerModel

LATENT_INIT_STD = 0.01


class WeightNormLinear(nn.Module):
    """``g * (V h) / ||V||_row + b``: a linear layer with weight normalization (Salimans & Kingma 2016)."""

    def __init__(self, in_features: int, out_features: int) -> None:
        super().__init__()
        base = nn.Linear(in_features, out_features)
        self.direction = nn.Parameter(base.weight.detach().clone())
        self.scale = nn.Parameter(base.weight.detach().norm(dim=1))
        self.bias = nn.Parameter(base.bias.detach().clone())

    @property
    def weight(self) -> torch.Tensor:
        """The effective weight g V / ||V||_row, shape (out, in)."""
        return self.scale[:, None] * self.direction / self.direction.norm(dim=1, keepdim=True)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return nn.functional.linear(x, self.weight, self.bias)


class DeepSDF(LastLayerModel):
    """Multi-head DeepSDF-style decoder for one latent code.

    Parameters
    ----------
    config : DeepSDFConfig
        The architecture; with ``latent_dim > 0`` the code starts as N(0, 0.01^2), seeded by torch's
        generator like every other initial weight.

    Examples
    --------
    >>> model = DeepSDF(DeepSDFConfig(hidden_dim=32, hidden_layers=4, latent_dim=8))
    >>> model(torch.zeros(5, 3)).shape, model.features(torch.zeros(5, 3)).shape, model.latent.shape
    (torch.Size([5, 1]), torch.Size([5, 32]), torch.Size([8]))
    """

    def __init__(self, config: DeepSDFConfig | None = None) -> None:
        super().__init__()
        self.config = config or DeepSDFConfig()
        c = self.config
        layers = []
        for i in range(c.hidden_layers):
            fan_in = c.input_dim if i == 0 else c.hidden_dim + (c.input_dim if i in c.skips else 0)
            layers.append(WeightNormLinear(fan_in, c.hidden_dim))
        self.layers = nn.ModuleList(layers)
        self.latent = nn.Parameter(torch.randn(c.latent_dim) * LATENT_INIT_STD)
        self.final = nn.Linear(c.hidden_dim, c.out_dim)

    def decoder_input(self, x: torch.Tensor) -> torch.Tensor:
        """Return cat([latent, x]) for points x (n, in_dim), shape (n, latent_dim + in_dim)."""
        return torch.cat([self.latent.to(x.dtype).expand(x.shape[0], -1), x], dim=-1)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Return the penultimate features h(x) for the model's latent code, shape (n, D)."""
        u = self.decoder_input(x)
        h = u
        skips = self.config.skips
        for i, layer in enumerate(self.layers):
            if i in skips:
                h = torch.cat([h, u], dim=-1)
            h = torch.relu(layer(h))
        return h

    def with_latent(self, code: ArrayLike) -> DeepSDF:
        """Return a copy of the decoder whose latent code is ``code`` (latent_dim,)."""
        z = np.asarray(code, dtype=np.float32)
        if z.shape != (self.config.latent_dim,):
            raise GenieInputError(f"latent code has shape {z.shape}, the decoder expects ({self.config.latent_dim},)")
        if not np.all(np.isfinite(z)):
            raise GenieInputError("latent code holds NaN or Inf values")
        other = copy.deepcopy(self)
        with torch.no_grad():
            other.latent.copy_(torch.from_numpy(z))
        return other
