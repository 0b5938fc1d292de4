"""The settings of ``genie-inr lift``: a checkpoint lifted onto a B-spline partition of unity."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import DeviceOption, JsonOption, ModelOption, OutputOption
from genie_inr.lift.defaults import DEFAULT_DEGREE


@dataclass(frozen=True, kw_only=True)
class LiftConfig(ModelOption, OutputOption, DeviceOption, JsonOption):
    """How many B-splines, of which degree."""

    cells: int
    """B-splines per axis, M^3 functions (degree + 1 <= M <= {lift.MAX_FUNCTIONS_PER_AXIS}; 4 is interactive on a
    CPU)."""
    degree: int = DEFAULT_DEGREE
    """B-spline degree: 2 (C^1 across knot planes) or 3 (C^2)."""
    output: str
    """Lifted checkpoint to write."""
