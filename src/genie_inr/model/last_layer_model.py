"""The contract every editable network meets: a linear last layer ``final`` over features ``h(x)``.

Everything downstream of the model (features H, the Gram G = H^T H, its modes, the closed-form
edit, meshes and metrics) needs only this::

    f(x) = final(features(x)) = W h(x) + b        # W (K, D), b (K,): K linear heads

Built-in architectures (:class:`~genie_inr.model.Siren`, :class:`~genie_inr.model.ReluPE`,
:class:`~genie_inr.model.DeepSDF`) subclass :class:`LastLayerModel`; any other PyTorch module with
a linear output layer becomes one with :func:`genie_inr.model.wrap`.
"""

from __future__ import annotations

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
