"""Paper-style studies: experiments built only on genie-inr's public API, each writing a report."""

from genie_inr.studies.architecture_report import write_architecture_report
from genie_inr.studies.architecture_study import (
    ARCHITECTURE_SCALES,
    ArchitectureResult,
    ArchitectureScale,
    EditOutcome,
    matched_architecture,
    run_architecture_study,
)

__all__ = [
    "ARCHITECTURE_SCALES",
    "ArchitectureResult",
    "ArchitectureScale",
    "EditOutcome",
    "matched_architecture",
    "run_architecture_study",
    "write_architecture_report",
]
