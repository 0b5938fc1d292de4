"""How far a lifted model is from the model it lifts: the check that the lift changed nothing."""

from __future__ import annotations

import numpy as np
from torch import nn

from genie_inr.lift.lifted_model import LiftedModel
from genie_inr.model import evaluate_sdf

#: Points the lift's exactness is measured at by default (uniform in the normalized cube).
LIFT_ERROR_POINTS = 100_000


def lift_error(lifted: LiftedModel, original: nn.Module, points: int = LIFT_ERROR_POINTS, seed: int = 0) -> float:
    """Return max |lifted(x) - original(x)| over every head at ``points`` uniform points of [-1, 1]^3.

    The lift is exact, so this is round-off: about 1e-7 for a float32 model.

    Examples
    --------
    >>> from genie_inr.lift import lift
    >>> from genie_inr.model import Siren, SirenConfig
    >>> model = Siren(SirenConfig(hidden_dim=16, hidden_layers=2, skip_in=(), out_dim=2))
    >>> bool(lift_error(lift(model, cells=3), model, points=5000) < 1e-6)
    True
    """
    X = np.random.default_rng(seed).uniform(-1.0, 1.0, (points, 3))
    return float(np.abs(evaluate_sdf(lifted, X) - evaluate_sdf(original, X)).max())
