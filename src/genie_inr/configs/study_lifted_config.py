"""The settings of ``genie-inr study lifted``: the plain last layer against lifted ones."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import DeviceOption, ModelOption, OutFolderOption, ScaleOption
from genie_inr.studies.scales import LIFTED_SCALES

#: Each scale's functions per axis, which ``--scale`` names.
CELLS = {name: ", ".join(str(m) for m in scale.cells) for name, scale in LIFTED_SCALES.items()}


@dataclass(frozen=True, kw_only=True)
class StudyLiftedConfig(ModelOption, OutFolderOption, ScaleOption, DeviceOption):
    """The model and targets, the lifts compared, and the study's size."""

    out: str = "study-lifted"
    scale: str = ScaleOption.scale
    """Sizes: test (seconds), quick (minutes on 2 CPU cores; m = {CELLS[quick]}) or paper (m = {CELLS[paper]})."""
    cells: list[int] | None = None
    """Functions per axis of each lifted model."""
    degree: int | None = None
    """B-spline degree of every lift: 2 (C^1) or 3 (C^2)."""
    target: str | None = None
    """The squeeze's shape (mesh file or name, original frame)."""
    reference: str | None = None
    """The mesh CD and HD of the squeeze are measured against, squeezed the same way (a closed version of a scan,
    say)."""
