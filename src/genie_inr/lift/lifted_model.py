"""The lifted model: the last layer spread over a partition of unity, f(x) = sum_k psi_k(x) w_k^T [h(x); 1].

:func:`lift` returns a :class:`LiftedModel` with every w_k equal to the trained head [w; b], which is
the trained model exactly (sum_k psi_k = 1). Its features are the row-wise Kronecker product
kron(psi(x), [h(x); 1]) of width K (D + 1), and its last layer ``final`` holds, per head, the K
blocks w_k (D + 1,) one after the other: ``final.weight[head].view(K, D + 1)[k] = w_k``, the bias
of function k last. So the edits of :mod:`genie_inr.edit` apply to it unchanged, as to any
:class:`~genie_inr.model.LastLayerModel`.

Bias convention. The features already hold each function's constant psi_k(x), so the lifted edit
has no separate bias: pass ``bias=False`` to the sessions, editors and :func:`~genie_inr.edit.edited_copy`
(:data:`LIFTED_EDIT_BIAS`). ``final.bias`` is zero after lifting and stays in the forward pass, so
with ``bias=True`` the model is still exactly ``final(features(x))``; but the appended column of
ones then duplicates sum_k psi_k, the Gram gains a null direction, and the ridge moves part of a
local offset into that global bias, which shifts the field everywhere, far from the samples too.

Cost. :meth:`LiftedModel.forward` evaluates the trunk once and never forms the K (D + 1) features:
g_k = w_k^T [h; 1] for every k is one (n, D + 1) x (D + 1, K) product per head, and the output is
the psi-weighted sum of the P = (degree + 1)^3 values g_k of the nonzero functions, gathered per point.
"""

from __future__ import annotations

import copy

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from genie_inr.errors import GenieInputError
from genie_inr.lift.partition import BSplinePartition
from genie_inr.model import EditableModel, LastLayerModel, head_parameters, last_layer
from genie_inr.model.last_layer import AnyModel

LIFTED_EDIT_BIAS = False
"""The ``bias`` argument that edits of a lifted model take: its features carry the constants psi_k themselves."""


class LiftedModel(LastLayerModel):
    """f(x) = sum_k psi_k(x) w_k^T [h(x); 1] + b_final, on a base model's features h(x); made by :func:`lift`.

    Parameters
    ----------
    base : the model whose features h(x) (n, D) are lifted; kept as the submodule ``base`` (its own
        ``final`` stays, unused by the lifted output).
    partition : the partition of unity psi_k, k = 0..K-1.
    heads : number of heads of the lifted last layer.

    Attributes
    ----------
    final : nn.Linear(K (D + 1), heads); weight row j holds head j's blocks w_k, bias zero after :func:`lift`.
    """

    base: EditableModel

    def __init__(self, base: EditableModel, partition: BSplinePartition, heads: int) -> None:
        super().__init__()
        if isinstance(base, LiftedModel):
            raise GenieInputError("the model is already lifted: lift the original model onto the new partition")
        if not isinstance(base, nn.Module):
            raise GenieInputError(f"a lifted model's base must be a torch.nn.Module, got {type(base).__name__}")
        self.base = base
        self.partition = partition
        base_final = last_layer(base)
        width = partition.num_functions * (base_final.in_features + 1)
        self.final = nn.Linear(
            width, heads, device=base_final.weight.device, dtype=base_final.weight.dtype
        ).requires_grad_(base_final.weight.requires_grad)
        # The knots travel in the state dict: features depend on them, so trunk_fingerprint must see them.
        self.register_buffer("partition_knots", torch.from_numpy(partition.knots))

    def extra_repr(self) -> str:
        """Return the partition's size and degree, for ``repr``."""
        return f"functions_per_axis={self.partition.functions_per_axis}, degree={self.partition.degree}"

    @property
    def function_dim(self) -> int:
        """D + 1: parameters per function and head (the base features and a constant)."""
        return int(last_layer(self.base).in_features) + 1

    @property
    def num_functions(self) -> int:
        """K, the number of partition functions."""
        return self.partition.num_functions

    def augmented_features(self, x: torch.Tensor) -> torch.Tensor:
        """Return the base features with a column of ones, [h(x); 1], shape (n, D + 1)."""
        h = self.base.features(x)
        return torch.cat([h, torch.ones_like(h[:, :1])], dim=1)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Return the lifted features kron(psi(x), [h(x); 1]), dense, shape (n, K (D + 1)); column k (D + 1) + j."""
        a = self.augmented_features(x)
        indices, values = self.partition.partition_values(x.to(a.dtype))
        psi = torch.zeros((len(a), self.num_functions), dtype=a.dtype, device=a.device)
        psi.scatter_(1, indices, values)
        return (psi[:, :, None] * a[:, None, :]).reshape(len(a), -1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Return every head's lifted SDF at x (n, 3), shape (n, heads); equal to ``final(features(x))``."""
        a = self.augmented_features(x)
        indices, values = self.partition.partition_values(x.to(a.dtype))
        heads, K, d = self.final.out_features, self.num_functions, self.function_dim
        g = (a @ self.final.weight.reshape(heads * K, d).T).reshape(len(a), heads, K)  # g[i, j, k] = w_jk . a_i
        picked = torch.gather(g, 2, indices[:, None, :].expand(-1, heads, -1))
        return (picked * values[:, None, :]).sum(dim=2) + self.final.bias

    def function_weights(self, head: int) -> NDArray[np.float64]:
        """Return head ``head``'s per-function parameters as float64 (K, D + 1): row k is w_k, its bias last."""
        return head_parameters(self, head, bias=False).reshape(self.num_functions, self.function_dim)


def lift(model: AnyModel, cells: int, degree: int = 2) -> LiftedModel:
    """Return ``model`` lifted onto a B-spline partition of unity with ``cells`` functions per axis: the same field.

    Parameters
    ----------
    model : an editable model (a :class:`~genie_inr.model.LastLayerModel`); copied, not shared.
    cells : m, the B-splines per axis of the partition (the CLI's ``--cells``): K = m^3 functions on
        (m - degree)^3 knot cells, each point in the support of (degree + 1)^3 of them; m >= degree + 1.
    degree : 2 (C^1) or 3 (C^2).

    Returns
    -------
    LiftedModel
        Every head's w_k is the model's [w; b] (rounded once to the layer's dtype), ``final.bias`` zero, and the
        base a deep copy of ``model``. It equals ``model`` everywhere up to round-off.

    Examples
    --------
    >>> from genie_inr.model import Siren, SirenConfig
    >>> model = Siren(SirenConfig(hidden_dim=8, hidden_layers=2, skip_in=(), out_dim=2))
    >>> lifted = lift(model, cells=3)
    >>> x = torch.rand(100, 3) * 2 - 1
    >>> lifted.final.in_features, bool(torch.allclose(lifted(x), model(x), atol=1e-6))
    (243, True)
    """
    if not isinstance(model, nn.Module) or not isinstance(model, EditableModel):
        raise GenieInputError(
            f"lift expects a torch.nn.Module with features(x) and a linear 'final', got {type(model).__name__}: "
            "wrap it with genie_inr.wrap"
        )
    partition = BSplinePartition(cells, degree)
    heads = last_layer(model).out_features
    lifted = LiftedModel(copy.deepcopy(model), partition, heads)
    theta = np.stack([head_parameters(model, j) for j in range(heads)])  # (heads, D + 1)
    tiled = np.tile(theta, (1, partition.num_functions))
    with torch.no_grad():
        w = lifted.final.weight
        w.copy_(torch.from_numpy(tiled).to(dtype=w.dtype, device=w.device))
        lifted.final.bias.zero_()
    return lifted.train(model.training)
