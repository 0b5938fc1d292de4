"""A checkpoint's model lifted onto a partition of unity, with the checkpoint's frame, heads, training and edits."""

from __future__ import annotations

from genie_inr.checkpoint.safetensors_file import Checkpoint
from genie_inr.lift import lift


def lifted_checkpoint(checkpoint: Checkpoint, cells: int, degree: int = 2) -> Checkpoint:
    """Return ``checkpoint`` with its model lifted (:func:`~genie_inr.lift.lift`): the same field, editable locally.

    Raises GenieInputError for a model lifted already and for a partition ``cells``/``degree`` cannot make.

    Examples
    --------
    >>> from genie_inr.model import Siren, SirenConfig
    >>> c = lifted_checkpoint(Checkpoint(Siren(SirenConfig(hidden_dim=8, hidden_layers=1, skip_in=()))), cells=3)
    >>> type(c.model).__name__, c.model.num_functions, c.head_names
    ('LiftedModel', 27, ['head0'])
    """
    c = checkpoint
    return Checkpoint(
        lift(c.model, cells, degree), c.normalization, list(c.head_names), dict(c.training), "", list(c.edits)
    )
