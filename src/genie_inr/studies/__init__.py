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
from genie_inr.studies.in_span import InSpanEdit, random_mode_combination, run_in_span_study
from genie_inr.studies.mode_gallery import DEFAULT_AMPLITUDE, GalleryEntry, run_mode_gallery
from genie_inr.studies.report_files import markdown_table, prepare_output_folder, write_report
from genie_inr.studies.stability import SCALES, StabilityResults, StabilityScale, run_stability_study
from genie_inr.studies.stability_report import plot_band_sweep, plot_n_sweep, stability_markdown

__all__ = [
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
