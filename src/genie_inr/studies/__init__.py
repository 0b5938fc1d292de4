"""The paper's studies: they call only genie-inr's public API and write reports."""

from genie_inr.studies.architecture_report import write_architecture_report
from genie_inr.studies.architecture_study import (
    ARCHITECTURE_SCALES,
    ArchitectureResult,
    ArchitectureScale,
    EditOutcome,
    matched_architecture,
    run_architecture_study,
)
from genie_inr.studies.comparison_report import PAPER_TABLE4, ordering_sentences, write_comparison_report
from genie_inr.studies.constrained_study import (
    ConstrainedStudyConfig,
    ConstrainedStudyResult,
    constrained_report,
    run_constrained_study,
)
from genie_inr.studies.ear_models import EarEditModel, ear_edit_models, ear_edit_targets
from genie_inr.studies.ear_sequences import EAR_LIFT, EAR_PULL, ear_lift_sequence, ear_pull_sequence
from genie_inr.studies.external_edits import ExternalStudyConfig, ExternalStudyResult, run_external_study
from genie_inr.studies.external_report import PAPER_TABLE3_EXTERNAL, write_external_report
from genie_inr.studies.in_span import InSpanEdit, random_mode_combination, run_in_span_study
from genie_inr.studies.method_comparison import (
    ComparisonConfig,
    ComparisonResult,
    ComparisonRow,
    ModelTargets,
    compare_methods,
)
from genie_inr.studies.mode_gallery import DEFAULT_AMPLITUDE, GalleryEntry, run_mode_gallery
from genie_inr.studies.report_files import markdown_table, prepare_output_folder, write_report
from genie_inr.studies.stability import SCALES, StabilityResults, StabilityScale, run_stability_study
from genie_inr.studies.stability_report import plot_band_sweep, plot_n_sweep, stability_markdown

__all__ = [
    "PAPER_TABLE4",
    "ComparisonConfig",
    "ComparisonResult",
    "ConstrainedStudyConfig",
    "ConstrainedStudyResult",
    "constrained_report",
    "run_constrained_study",
    "ComparisonRow",
    "ModelTargets",
    "compare_methods",
    "EarEditModel",
    "ear_edit_models",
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
    "ARCHITECTURE_SCALES",
    "ArchitectureResult",
    "ArchitectureScale",
    "EditOutcome",
    "matched_architecture",
    "run_architecture_study",
    "write_architecture_report",
    "DEFAULT_AMPLITUDE",
    "SCALES",
    "GalleryEntry",
    "InSpanEdit",
    "StabilityResults",
    "StabilityScale",
    "markdown_table",
    "plot_band_sweep",
    "plot_n_sweep",
    "prepare_output_folder",
    "random_mode_combination",
    "run_in_span_study",
    "run_mode_gallery",
    "run_stability_study",
    "stability_markdown",
    "write_report",
]
