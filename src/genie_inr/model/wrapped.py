"""Bring your own model: wrap any ``nn.Module`` whose output is a linear layer of its penultimate features.

:func:`wrap` finds the output layer (given or detected), reads the features as that layer's
input with a forward hook, and checks on random points that the module's output really is
f(x) = W h(x) + b, so Gram, modes, edits, meshes and metrics can rely on it. A module that
does anything after that layer (``tanh``, a clamp, a residual ``+ x``, a second use of the
layer) fails the check and is refused.
"""

from __future__ import annotations

import threading

import numpy as np
import torch
from torch import nn

from genie_inr.errors import GenieInputError
from genie_inr.model.evaluation import model_device
from genie_inr.model.last_layer_model import LastLayerModel

#: Points drawn to check the linearity claim.
CHECK_POINTS = 512
#: Allowed max |f - (W h + b)| relative to max(1, max |f|): float32 round-off is ~1e-7.
CHECK_TOLERANCE = 1e-5


class WrappedModel(LastLayerModel):
    """A user module seen as f(x) = final(features(x)); made by :func:`wrap`.

    ``forward`` is ``final(features(x))``, which :func:`wrap` has checked equals the module's own
    output; edits to ``final`` (a copy of the model with a new last layer) act through it.
    """

    def __init__(self, model: nn.Module, last_layer_name: str) -> None:
        super().__init__()
        self.model = model
        self.last_layer_name = last_layer_name

    @property
    def final(self) -> nn.Linear:  # type: ignore[override]
        """The wrapped module's output layer."""
        layer = self.model.get_submodule(self.last_layer_name)
        assert isinstance(layer, nn.Linear)
        return layer

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Return the input of the output layer when the module runs on x, shape (n, D)."""
        return _run_capturing_features(self.model, self.final, x)[1]


def _run_capturing_features(model: nn.Module, layer: nn.Linear, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Run the module on x; return its output and the input its output layer saw (called exactly once)."""
    seen: list[torch.Tensor] = []
    caller = threading.get_ident()

    def hook(_module: nn.Module, inputs: tuple[torch.Tensor, ...]) -> None:
        # Feature chunks run on several threads at once (genie_inr.gram.host_features), each with its own hook on
        # the same layer: each hook records only its own thread's call.
        if threading.get_ident() == caller:
            seen.append(inputs[0])

    # The hook lives only for this call, so copies of the model (edits) never share it.
    handle = layer.register_forward_pre_hook(hook)
    try:
        out = model(x)
    finally:
        handle.remove()
    if len(seen) != 1:
        raise GenieInputError(
            f"the output layer ran {len(seen)} times in one forward pass; it must run exactly once, last"
        )
    return out, seen[0]


def _find_last_layer(model: nn.Module, last_layer: nn.Linear | str | None) -> str:
    """Return the dotted name of the output layer inside ``model``."""
    names = {id(m): name for name, m in model.named_modules() if name}
    if last_layer is None:
        linear = [name for name, m in model.named_modules() if name and isinstance(m, nn.Linear)]
        if not linear:
            raise GenieInputError("the model has no nn.Linear layer: name its linear output layer with last_layer=")
        return linear[-1]
    if isinstance(last_layer, str):
        try:
            layer = model.get_submodule(last_layer)
        except AttributeError:
            raise GenieInputError(f"the model has no submodule '{last_layer}'") from None
        if not isinstance(layer, nn.Linear):
            raise GenieInputError(
                f"'{last_layer}' is a {type(layer).__name__}, not an nn.Linear: only a linear last layer can be edited"
            )
        return last_layer
    if not isinstance(last_layer, nn.Linear):
        raise GenieInputError(
            f"last_layer is a {type(last_layer).__name__}, not an nn.Linear: only a linear last layer can be edited"
        )
    if id(last_layer) not in names:
        raise GenieInputError("last_layer is not a submodule of the model")
    return names[id(last_layer)]


@torch.no_grad()
def wrap(
    model: nn.Module,
    last_layer: nn.Linear | str | None = None,
    in_dim: int = 3,
    seed: int = 0,
) -> WrappedModel:
    """Return ``model`` as a :class:`WrappedModel` whose features are the input of its linear output layer.

    The claim f(x) = W h(x) + b is checked on 512 points drawn uniformly from [-1, 1]^in_dim: the
    module's output must have shape (n, K) (or (n,) for K = 1) and match the last layer applied to
    its features to within 1e-5 of max(1, max |f|).

    Parameters
    ----------
    model : the user's module, mapping points (n, in_dim) to SDF values (n, K) or (n,).
    last_layer : its output layer, as the module itself or its dotted name (``"head"``,
        ``"net.4"``); None takes the last ``nn.Linear`` in registration order.
    in_dim : input dimension of the points.
    seed : seed of the check's random points.

    Returns
    -------
    WrappedModel
        Shares the user's module (no copy); ``features``, ``final`` and ``num_heads`` as for the
        built-in architectures.

    Raises
    ------
    GenieInputError
        If the layer is missing or not an ``nn.Linear``, runs other than once, or the output is not
        that layer's output (a nonlinearity or anything else after it).

    Examples
    --------
    >>> net = nn.Sequential(nn.Linear(3, 32), nn.Softplus(), nn.Linear(32, 1))
    >>> wrap(net).features(torch.zeros(4, 3)).shape
    torch.Size([4, 32])
    >>> wrap(nn.Sequential(net, nn.Tanh()))
    Traceback (most recent call last):
    ...
    genie_inr.errors.GenieInputError: the model's output is not a linear function of the input of its last layer ...
    """
    if not isinstance(model, nn.Module):
        raise GenieInputError(f"wrap expects a torch.nn.Module, got {type(model).__name__}")
    name = _find_last_layer(model, last_layer)
    layer = model.get_submodule(name)
    assert isinstance(layer, nn.Linear)
    generator = np.random.default_rng(seed)
    X = torch.from_numpy(generator.uniform(-1.0, 1.0, size=(CHECK_POINTS, in_dim)).astype(np.float32))
    param = next(model.parameters())
    X = X.to(device=model_device(model), dtype=param.dtype)
    out, h = _run_capturing_features(model, layer, X)
    K = layer.out_features
    if not isinstance(out, torch.Tensor) or out.shape not in ((CHECK_POINTS, K),) + (
        ((CHECK_POINTS,),) if K == 1 else ()
    ):
        shape = tuple(out.shape) if isinstance(out, torch.Tensor) else type(out).__name__
        raise GenieInputError(
            f"the model maps ({CHECK_POINTS}, {in_dim}) points to {shape}; expected ({CHECK_POINTS}, {K})"
        )
    if h.ndim != 2 or h.shape != (CHECK_POINTS, layer.in_features):
        raise GenieInputError(
            f"the last layer '{name}' sees input of shape {tuple(h.shape)}; "
            f"expected ({CHECK_POINTS}, {layer.in_features})"
        )
    f = out.reshape(CHECK_POINTS, K).double()
    linear = h.double() @ layer.weight.double().T
    if layer.bias is not None:
        linear = linear + layer.bias.double()
    error = float((f - linear).abs().max())
    scale = max(1.0, float(f.abs().max()))
    if not np.isfinite(error) or error > CHECK_TOLERANCE * scale:
        raise GenieInputError(
            f"the model's output is not a linear function of the input of its last layer '{name}' "
            f"(max |f - (W h + b)| = {error:.3g} on {CHECK_POINTS} random points): remove any nonlinearity "
            "or other operation after that layer, or name the right layer with last_layer="
        )
    if layer.bias is None:
        raise GenieInputError(
            f"the last layer '{name}' has no bias: genie-inr edits [w; b]; build it with bias=True (zero-initialized)"
        )
    return WrappedModel(model, name)
