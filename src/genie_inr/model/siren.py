"""The authors' SIREN: sine layers with a skip connection and K linear heads.

Forward pass, exactly as in the GENIE release::

    h = x
    for i, layer in enumerate(layers):          # 8 sine layers by default
        if i in skip_in:                        # skip_in = (4,) by default
            h = cat([h, x]) / sqrt(2)
        h = sin(w0_i * (W_i h + b_i))           # w0_i = 30 for every layer by default
    f = final.weight @ h + final.bias           # K heads, linear in the features h

``features(x)`` returns the penultimate h (D = hidden_dim columns); everything downstream
(Gram, modes, edits) relies on the output being linear in it.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from genie_inr.model.architecture_configs import SirenConfig
from genie_inr.model.last_layer_model import LastLayerModel


class SineLayer(nn.Module):
    """``sin(w0 * (W x + b))`` with the SIREN initialization."""

    def __init__(self, in_features: int, out_features: int, w0: float, is_first: bool) -> None:
        super().__init__()
        self.w0 = w0
        self.linear = nn.Linear(in_features, out_features)
        with torch.no_grad():
            bound = 1.0 / in_features if is_first else math.sqrt(6.0 / in_features) / w0
            self.linear.weight.uniform_(-bound, bound)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if torch.is_grad_enabled():
            return torch.sin(self.w0 * self.linear(x))
        # Without autograd the same operations run in place on the linear layer's output: the same values
        # bit for bit, with one (n, out) temporary instead of three (a third less memory traffic per layer).
        return self.linear(x).mul_(self.w0).sin_()


class Siren(LastLayerModel):
    """Multi-head SIREN signed distance field.

    Parameters
    ----------
    config : SirenConfig
        The architecture; defaults are the authors' 8 x 128, w0 = 30, skip before layer 4.

    Examples
    --------
    >>> model = Siren(SirenConfig(out_dim=2))
    >>> model(torch.zeros(5, 3)).shape, model.features(torch.zeros(5, 3)).shape
    (torch.Size([5, 2]), torch.Size([5, 128]))
    """

    def __init__(self, config: SirenConfig | None = None) -> None:
        super().__init__()
        self.config = config or SirenConfig()
        c = self.config
        layers = []
        for i in range(c.hidden_layers):
            if i == 0:
                fan_in = c.in_dim
            else:
                fan_in = c.hidden_dim + (c.in_dim if i in c.skip_in else 0)
            layers.append(SineLayer(fan_in, c.hidden_dim, c.w0 if i == 0 else c.w0_hidden, is_first=i == 0))
        self.layers = nn.ModuleList(layers)
        self.final = nn.Linear(c.hidden_dim, c.out_dim)
        with torch.no_grad():
            bound = math.sqrt(6.0 / c.hidden_dim) / c.w0_hidden
            self.final.weight.uniform_(-bound, bound)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Return the penultimate features h(x), shape (n, D)."""
        h = x
        for i, layer in enumerate(self.layers):
            if i in self.config.skip_in:
                h = torch.cat([h, x], dim=-1) / math.sqrt(2.0)
            h = layer(h)
        return h
