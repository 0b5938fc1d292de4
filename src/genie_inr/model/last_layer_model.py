"""The contract every editable network meets: a linear last layer ``final`` over features ``h(x)``.

Everything downstream of the model (features H, the Gram G = H^T H, its modes, the closed-form
edit, meshes and metrics) needs only this::

    f(x) = final(features(x)) = W h(x) + b        # W (K, D), b (K,): K linear heads

Built-in architectures (:class:`~genie_inr.model.Siren`, :class:`~genie_inr.model.ReluPE`,
:class:`~genie_inr.model.DeepSDF`) subclass :class:`LastLayerModel`; any other PyTorch module with
a linear output layer becomes one with :func:`genie_inr.model.wrap`.
"""

from __future__ import annotations

from typing import Protocol

import torch
from torch import nn


class LastLayerModel(nn.Module):
    """A network f(x) = final(features(x)) whose output layer ``final`` is an ``nn.Linear`` with K heads.

    Subclasses set ``self.final`` and implement :meth:`features`; ``forward`` is fixed so the
    output is the last layer of the features by construction.
    """

    final: nn.Linear

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Return the penultimate features h(x), shape (n, D)."""
        raise NotImplementedError

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Return the SDF of every head at x (n, in_dim), shape (n, K)."""
        return self.final(self.features(x))

    @property
    def num_heads(self) -> int:
        """Number of linear heads K."""
        return int(self.final.out_features)


class MlpConfig(Protocol):
    """The fields :func:`check_mlp_config` reads and fills (of :class:`ReluPEConfig` and :class:`DeepSDFConfig`)."""

    @property
    def name(self) -> str: ...

    @property
    def in_dim(self) -> int: ...

    @property
    def hidden_dim(self) -> int: ...

    @property
    def hidden_layers(self) -> int: ...

    @property
    def out_dim(self) -> int: ...

    @property
    def skip_in(self) -> tuple[int, ...] | None: ...


def check_mlp_config(config: MlpConfig) -> None:
    """Fill a ReLU MLP config's default skip (the middle layer) and check its dimensions and skips.

    Shared by :class:`ReluPEConfig` and :class:`DeepSDFConfig`, frozen dataclasses with ``name``,
    ``in_dim``, ``hidden_dim``, ``hidden_layers``, ``out_dim`` and ``skip_in`` (None: the middle layer).
    """
    c = config
    layers = c.hidden_layers
    if c.skip_in is None:
        object.__setattr__(c, "skip_in", (layers // 2,) if layers > 1 else ())
    if min(layers, c.hidden_dim, c.out_dim, c.in_dim) < 1:
        raise ValueError(f"{c.name} dimensions must be positive")
    skips = tuple(c.skip_in or ())
    if any(i <= 0 or i >= layers for i in skips):
        raise ValueError(f"skip indices must lie in 1..{layers - 1}, got {skips}")
