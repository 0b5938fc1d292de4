"""Paper-reproduction studies, built only on the public API."""

from genie_inr.studies.comparison_report import PAPER_TABLE4, ordering_sentences, write_comparison_report
from genie_inr.studies.ear_sequences import EAR_LIFT, EAR_PULL, ear_lift_sequence, ear_pull_sequence
from genie_inr.studies.external_edits import (
    ExternalStudyConfig,
    ExternalStudyResult,
    run_external_study,
)
from genie_inr.studies.external_report import PAPER_TABLE3_EXTERNAL, write_external_report
from genie_inr.studies.method_comparison import (
    ComparisonConfig,
    ComparisonResult,
    ComparisonRow,
    compare_methods,
    ear_edit_targets,
)

__all__ = [
    "PAPER_TABLE4",
    "ComparisonConfig",
    "ComparisonResult",
    "ComparisonRow",
    "compare_methods",
    "ear_edit_targets",
    "ordering_sentences",
    "write_comparison_report",
    "EAR_LIFT",
    "EAR_PULL",
    "PAPER_TABLE3_EXTERNAL",
    "ExternalStudyConfig",
    "ExternalStudyResult",
    "ear_lift_sequence",
    "ear_pull_sequence",
    "run_external_study",
    "write_external_report",
]
