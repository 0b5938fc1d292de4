"""A NeRF-style network: a ReLU MLP on Fourier positional encodings, with K linear heads.

Forward pass::

    e = [x, sin(2^0 pi x), cos(2^0 pi x), ..., sin(2^(L-1) pi x), cos(2^(L-1) pi x)]   # L = num_frequencies
    h = e
    for i, layer in enumerate(layers):          # hidden_layers ReLU layers of width hidden_dim
        if i in skip_in:                        # NeRF re-injects the encoding mid-way (default: middle layer)
            h = cat([h, e])
        h = relu(W_i h + b_i)
    f = final.weight @ h + final.bias           # linear in the features h

The encoding has in_dim * (1 + 2 L) entries (3 * 13 = 39 for the default L = 6); ``features(x)``
returns the last ReLU layer's output h (D = hidden_dim).
"""

from __future__ import annotations

import math

import torch
from torch import nn

from genie_inr.model.architecture_configs import ReluPEConfig
from genie_inr.model.last_layer_model import LastLayerModel


def positional_encoding(x: torch.Tensor, num_frequencies: int) -> torch.Tensor:
    """Return [x, sin(2^k pi x), cos(2^k pi x) for k < L], shape (n, in_dim * (1 + 2 L))."""
    parts = [x]
    for k in range(num_frequencies):
        arg = (2.0**k * math.pi) * x
        parts += [torch.sin(arg), torch.cos(arg)]
    return torch.cat(parts, dim=-1)


class ReluPE(LastLayerModel):
    """Multi-head NeRF-style SDF: ReLU MLP on a Fourier positional encoding.

    Parameters
    ----------
    config : ReluPEConfig
        The architecture; PyTorch's default (Kaiming-uniform) initialization.

    Examples
    --------
    >>> model = ReluPE(ReluPEConfig(hidden_dim=32, hidden_layers=3, skip_in=(2,), out_dim=2))
    >>> model(torch.zeros(5, 3)).shape, model.features(torch.zeros(5, 3)).shape
    (torch.Size([5, 2]), torch.Size([5, 32]))
    """

    def __init__(self, config: ReluPEConfig | None = None) -> None:
        super().__init__()
        self.config = config or ReluPEConfig()
        c = self.config
        layers = []
        for i in range(c.hidden_layers):
            fan_in = c.encoding_dim if i == 0 else c.hidden_dim + (c.encoding_dim if i in c.skips else 0)
            layers.append(nn.Linear(fan_in, c.hidden_dim))
        self.layers = nn.ModuleList(layers)
        self.final = nn.Linear(c.hidden_dim, c.out_dim)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Return the penultimate features h(x), shape (n, D)."""
        e = positional_encoding(x, self.config.num_frequencies)
        h = e
        skips = self.config.skips
        for i, layer in enumerate(self.layers):
            if i in skips:
                h = torch.cat([h, e], dim=-1)
            h = torch.relu(layer(h))
        return h
