"""Access to a model's last layer: the layer itself, one head's parameters, and a copy with new ones.

Every edit in genie-inr changes only the last layer, f(x) = W h(x) + b (W (K, D), b (K,)). Head
``j``'s parameters as a float64 vector are theta_j = [w_j; b_j] (D + 1,), or w_j (D,) without the
bias. :func:`head_parameters` reads theta_j and :func:`with_head_parameters` is its inverse: a copy
of the model whose head j holds a given theta_j.
"""

from __future__ import annotations

import copy
import hashlib
from collections.abc import Iterator
from typing import Protocol, TypeVar, runtime_checkable

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from torch import nn

from genie_inr.errors import GenieInputError


@runtime_checkable
class EditableModel(Protocol):
    """What genie-inr needs of a network: features h(x) and a linear output layer ``final`` over them.

    Every :class:`~genie_inr.model.LastLayerModel` (the built-in architectures and :func:`~genie_inr.model.wrap`'s
    result) satisfies it.
    """

    @property
    def final(self) -> nn.Linear:
        """The linear output layer, one output per head."""
        ...

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Return the penultimate features h(x), shape (n, D)."""
        ...

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        """Return every head's SDF at x, shape (n, K)."""
        ...

    def parameters(self, recurse: bool = True) -> Iterator[nn.Parameter]:
        """Every trainable tensor (as ``nn.Module.parameters``)."""
        ...


#: A model as the functions here accept it: any module (checked at run time) or an :class:`EditableModel`.
AnyModel = nn.Module | EditableModel
ModelT = TypeVar("ModelT", bound=AnyModel)


def last_layer(model: AnyModel) -> nn.Linear:
    """Return the model's linear output layer ``model.final``; raise if it has none.

    Every :class:`~genie_inr.model.LastLayerModel` has one; wrap any other module with
    :func:`genie_inr.model.wrap`.
    """
    final = getattr(model, "final", None)
    if not isinstance(final, nn.Linear):
        raise GenieInputError(
            "the model has no linear last layer 'final': wrap it with genie_inr.wrap(model, last_layer=...)"
        )
    return final


def check_head(model: AnyModel, head: int) -> None:
    """Raise GenieInputError unless ``head`` indexes one of the model's heads."""
    heads = last_layer(model).out_features
    if not 0 <= head < heads:
        raise GenieInputError(f"head {head} out of range: the model has {heads} heads (0..{heads - 1})")


def head_parameters(model: AnyModel, head: int, bias: bool = True) -> NDArray[np.float64]:
    """Return head ``head``'s last-layer parameters as float64: [w; b] (D + 1,) or w (D,).

    Examples
    --------
    >>> from genie_inr.model import Siren, SirenConfig
    >>> model = Siren(SirenConfig(hidden_dim=8, hidden_layers=2, skip_in=(), out_dim=2))
    >>> head_parameters(model, 1).shape, head_parameters(model, 1, bias=False).shape
    ((9,), (8,))
    """
    check_head(model, head)
    final = last_layer(model)
    w = final.weight[head].detach().double().cpu().numpy()
    if not bias:
        return w
    b = final.bias[head].detach().double().cpu().numpy()
    return np.concatenate([w, [float(b)]])


def with_head_parameters(model: ModelT, head: int, theta: ArrayLike, bias: bool = True) -> ModelT:
    """Return a copy of ``model`` whose head ``head`` has parameters ``theta`` ([w; b] (D + 1,), or w (D,)).

    ``theta`` is rounded once to the layer's dtype; every other head, and the whole trunk, is
    copied bit for bit. Without ``bias`` the head keeps its bias.

    Examples
    --------
    >>> from genie_inr.model import Siren, SirenConfig
    >>> model = Siren(SirenConfig(hidden_dim=8, hidden_layers=2, skip_in=(), out_dim=2))
    >>> copy = with_head_parameters(model, 0, np.zeros(9))
    >>> float(abs(head_parameters(copy, 0)).max()), bool((head_parameters(copy, 1) == head_parameters(model, 1)).all())
    (0.0, True)
    """
    t = np.asarray(theta, dtype=np.float64)
    final = last_layer(model)
    D = final.in_features
    expected = D + (1 if bias else 0)
    if t.shape != (expected,):
        raise GenieInputError(f"head parameters have {t.size} entries, expected {expected}")
    if not np.all(np.isfinite(t)):
        raise GenieInputError("head parameters hold NaN or Inf values")
    check_head(model, head)
    edited = copy.deepcopy(model)
    edited_final = last_layer(edited)
    with torch.no_grad():
        w = edited_final.weight
        w[head] = torch.from_numpy(t[:D].copy()).to(dtype=w.dtype, device=w.device)
        if bias:
            edited_final.bias[head] = float(t[D])
    return edited


def trunk_fingerprint(model: nn.Module) -> str:
    """Return a SHA-256 of every parameter except the last layer's: features depend on nothing else.

    Two models with the same fingerprint have identical features, so a Gram or a factorization
    computed for one serves the other (an edited checkpoint keeps its trunk's fingerprint).
    """
    final = last_layer(model)
    prefix = next(name for name, module in model.named_modules() if module is final) + "."
    digest = hashlib.sha256()
    for name, tensor in sorted(model.state_dict().items()):
        if name.startswith(prefix):
            continue
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    return digest.hexdigest()
