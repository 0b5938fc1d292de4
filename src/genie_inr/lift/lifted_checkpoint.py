"""What a checkpoint of a lifted model holds beyond a plain one, and how a file's claims about it are checked.

A lifted checkpoint is an ordinary genie-inr checkpoint (:mod:`genie_inr.checkpoint`) whose
``architecture`` is the base model's and whose metadata has one more key, ``lift``
(:data:`LIFT_METADATA_KEY`): ``{"functions_per_axis": m, "degree": d}``. Its tensors are the
:class:`~genie_inr.lift.LiftedModel`'s state dict: the base model's under ``base.``, the lifted last layer
``final.weight`` (heads, K (D + 1)) and ``final.bias`` (heads,), and ``partition_knots``, the knot vector
of one axis, which must equal the one the metadata's partition has.

Loading checks the record (:func:`partition_from_record`) and the tensors' shapes against it
(:func:`expected_lifted_state_shapes`, built on torch's ``meta`` device, so nothing is allocated) before
any network is built, so a crafted file is refused as for any other checkpoint.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import nn

from genie_inr.errors import GenieInputError
from genie_inr.lift.defaults import DEGREES
from genie_inr.lift.lifted_model import LiftedModel
from genie_inr.lift.partition import BSplinePartition
from genie_inr.model import ArchitectureConfig, build_model, expected_state_shapes

LIFT_METADATA_KEY = "lift"
"""The checkpoint metadata key of a lifted model's partition."""

_RECORD_KEYS = ("functions_per_axis", "degree")

KNOT_TOLERANCE = 1e-6
"""Largest difference between a file's knots and the partition's: a model cast to float32 rounds them."""


def lift_record(model: object) -> dict[str, int] | None:
    """Return the ``lift`` metadata of a lifted model ({functions_per_axis, degree}), or None for any other model."""
    if not isinstance(model, LiftedModel):
        return None
    return {"functions_per_axis": int(model.partition.functions_per_axis), "degree": int(model.partition.degree)}


def recorded_architecture_model(model: nn.Module) -> nn.Module:
    """Return the model whose architecture a checkpoint records: a lifted model's base, any other model itself."""
    if isinstance(model, LiftedModel):
        base = model.base
        assert isinstance(base, nn.Module)  # LiftedModel refuses any other base
        return base
    return model


def partition_from_record(record: Any) -> BSplinePartition:
    """Return the partition a ``lift`` record describes, or raise GenieInputError naming what is wrong with it."""
    if not isinstance(record, dict) or sorted(record) != sorted(_RECORD_KEYS):
        keys = sorted(record)[:4] if isinstance(record, dict) else type(record).__name__
        raise GenieInputError(f"the lift record must have exactly the keys {list(_RECORD_KEYS)}, got {keys}")
    for key in _RECORD_KEYS:
        value = record[key]
        if not isinstance(value, int) or isinstance(value, bool):
            raise GenieInputError(f"the lift record's {key} must be an integer, got {value!r:.40}")
    if record["degree"] not in DEGREES:
        raise GenieInputError(f"the lift record's degree must be one of {list(DEGREES)}, got {record['degree']}")
    return BSplinePartition(record["functions_per_axis"], record["degree"])


def expected_lifted_state_shapes(
    config: ArchitectureConfig, partition: BSplinePartition, size_bound: int
) -> dict[str, tuple[int, ...]]:
    """Return the state dict's tensor shapes of the base ``config`` lifted onto ``partition``, allocating no weights.

    As :func:`~genie_inr.model.expected_state_shapes`: every integer of the config, and the partition's
    functions per axis, must be at most ``size_bound`` (the largest of the number of tensors and the
    largest tensor dimension the file holds).
    """
    expected_state_shapes(config, size_bound)  # the base config's own bounds
    if partition.functions_per_axis > size_bound:
        raise GenieInputError(
            f"the lift record says {partition.functions_per_axis} functions per axis, more than the tensors present "
            f"can hold (at most {size_bound})"
        )
    with torch.device("meta"):
        shell = lifted_model_shell(config, partition)
    return {k: tuple(v.shape) for k, v in shell.state_dict().items()}


def lifted_model_shell(config: ArchitectureConfig, partition: BSplinePartition) -> LiftedModel:
    """Return a lifted model of the base ``config`` on ``partition``, with fresh weights (to load a state dict into)."""
    return LiftedModel(build_model(config), partition, config.out_dim)


def check_partition_knots(model: nn.Module, where: str) -> None:
    """Raise GenieInputError unless a lifted model's ``partition_knots`` (from a file) are its partition's knots.

    Any other model passes.
    """
    if not isinstance(model, LiftedModel):
        return
    knots = model.partition_knots
    assert isinstance(knots, torch.Tensor)
    stored = knots.detach().cpu().double().numpy()
    if stored.shape != model.partition.knots.shape or np.abs(stored - model.partition.knots).max() > KNOT_TOLERANCE:
        raise GenieInputError(
            f"{where}: tensor 'partition_knots' does not hold the knots of the partition in the lift record "
            f"({model.partition.functions_per_axis} functions per axis, degree {model.partition.degree})"
        )
