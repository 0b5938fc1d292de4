"""The settings of ``genie-inr study compare`` beyond the comparison's own
(:class:`~genie_inr.studies.ComparisonConfig`)."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.baselines.defaults import EDIT_METHODS
from genie_inr.configs.shared_options import DeviceOption, HeadOption, OutFolderOption, SeedOption

#: ``--targets ear-edits``: the six bunny shapes of Table 4 (needs a model of the closed bunny).
EAR_EDITS = "ear-edits"
#: MODEL ``ear-models``: the span-enriched ear-lift and ear-pull models, each edited toward its own targets.
EAR_MODELS = "ear-models"


@dataclass(frozen=True, kw_only=True)
class StudyCompareConfig(HeadOption, OutFolderOption, DeviceOption, SeedOption):
    """The model and targets, the methods compared, and the ear models' fits."""

    model: str
    """Checkpoint to edit, 'bunny' for the bundled quick bunny fit, or '{EAR_MODELS}': the ear-lift and ear-pull
    multi-head models of the external-edit study, fitted once into --models-dir, each edited toward its own three
    Table 4 targets."""
    targets: list[str] | None = None
    """Target meshes, folders of meshes, or '{EAR_EDITS}' (the six bunny ear edits of Table 4); implied by
    {EAR_MODELS}."""
    models_dir: str | None = None
    """Where {EAR_MODELS} keeps its checkpoints (reused when there)."""
    fit_steps: int = 1500
    """Adam steps of each {EAR_MODELS} fit."""
    methods: str = ",".join(EDIT_METHODS)
    """Comma-separated subset of the edit methods, run in this order."""
    out: str = "genie-study-compare"
    head: int = HeadOption.head
    """Head to edit."""
