"""What a training step runs: the network's SDF or its features, eagerly, fused or compiled, under DDP when distributed.

With the last layer trained by Adam a step needs the SDF f(x) = final(h(x)); with the closed-form last
layer it needs the features h(x) only (the last layer is solved from them, :mod:`last_layer_fit`). Either
is one :class:`TrainingNetwork`, an ``nn.Module`` so that ``DistributedDataParallel`` can wrap it and
average its gradients. ``FitConfig.forward`` picks how it runs:

- ``eager``: the model's own forward;
- ``fused``: SIREN's sine layers as single autograd nodes (:mod:`fused_sine`; bit-identical gradients),
  where the model is a SIREN and no second derivative is needed, else eager;
- ``compiled``: ``torch.compile`` of the eager network, eager wherever compiling fails (:mod:`compiled_forward`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from torch import nn
from torch.nn.parallel import DistributedDataParallel

from genie_inr.distributed import ProcessGroup
from genie_inr.model import LastLayerModel, Siren
from genie_inr.training.compiled_forward import CompiledForward
from genie_inr.training.config import FitConfig
from genie_inr.training.fused_sine import fused_siren_features


class TrainingNetwork(nn.Module):
    """``model``'s features h(x) (``features=True``) or its SDF final(h(x)), with fused sine layers if asked."""

    def __init__(self, model: LastLayerModel, features: bool, fused: bool) -> None:
        super().__init__()
        self.model = model
        self.features = features
        self.fused = fused and isinstance(model, Siren)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if not self.fused:
            return self.model.features(x) if self.features else self.model(x)
        assert isinstance(self.model, Siren)
        h = fused_siren_features(self.model, x)
        return h if self.features else self.model.final(h)


@dataclass
class StepForward:
    """The forward a fit's steps call, and what it turned out to be."""

    call: Callable[[torch.Tensor], torch.Tensor]
    """Points (n, 3) to features (n, D) or SDF values (n, K)."""
    requested: str
    """``FitConfig.forward``."""
    compiled: CompiledForward | None
    """The compiled forward, when one was asked for."""
    fused: bool
    """Whether the sine layers run fused."""

    @property
    def description(self) -> str:
        """What ran: ``eager``, ``fused``, ``compiled``, or ``eager (compiling failed: ...)``."""
        if self.compiled is not None:
            failure = self.compiled.failure
            return self.compiled.active if failure is None else f"eager (compiling failed: {failure})"
        return "fused" if self.fused else "eager"


def step_forward(model: LastLayerModel, config: FitConfig, group: ProcessGroup, device: torch.device) -> StepForward:
    """Return the forward of ``config``'s training steps (module docstring).

    With ``config.last_layer == "closed-form"`` the forward returns features, and the last layer's
    parameters are frozen (``requires_grad`` off; the fit turns it back on at the end) so that neither
    Adam nor DDP sees them: Adam trains the parameters that still require gradients.
    """
    features = config.last_layer == "closed-form"
    if features:
        model.final.requires_grad_(False)
    fused = config.forward == "fused" and config.eikonal_weight <= 0.0 and isinstance(model, Siren)
    network: nn.Module = TrainingNetwork(model, features, fused)
    if group.distributed:
        network = DistributedDataParallel(network, device_ids=[device.index] if device.type == "cuda" else None)
    if config.forward != "compiled":
        return StepForward(network, config.forward, None, fused)
    compiled = CompiledForward(network, [p for p in network.parameters() if p.requires_grad])
    return StepForward(compiled, config.forward, compiled, False)
