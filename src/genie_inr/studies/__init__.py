"""The paper's studies: they call only genie-inr's public API and write reports.

Each study has a ``<Study>Scale`` dataclass of sizes, built with keywords, and a ``<STUDY>_SCALES`` dict
of named scales: ``test`` (seconds, for tests), ``quick`` (minutes on 2 CPU cores) and ``paper`` (the
paper's sizes, for a GPU). Sample counts are ``edit_samples`` (N of an edit) and ``metric_samples``
(points per surface for Chamfer / Hausdorff).
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.studies.architecture_report import write_architecture_report
    from genie_inr.studies.architecture_study import (
        ArchitectureEdit,
        ArchitectureResult,
        matched_architecture,
        run_architecture_study,
    )
    from genie_inr.studies.comparison_report import PAPER_TABLE4, ordering_sentences, write_comparison_report
    from genie_inr.studies.constrained_study import (
        ConstrainedStudyResult,
        constrained_report,
        run_constrained_study,
    )
    from genie_inr.studies.ear_models import EarEditModel, ear_edit_models, ear_edit_targets
    from genie_inr.studies.ear_sequences import EAR_LIFT, EAR_PULL, ear_lift_sequence, ear_pull_sequence
    from genie_inr.studies.enrichment import (
        EnrichmentEditRow,
        ShapeResult,
        run_enrichment_shape,
        target_combinations,
    )
    from genie_inr.studies.enrichment_report import enrichment_markdown, enrichment_settings, enrichment_verdict
    from genie_inr.studies.external_edits import (
        ExternalEditRow,
        ExternalStudyResult,
        run_external_study,
    )
    from genie_inr.studies.external_report import PAPER_TABLE3_EXTERNAL, write_external_report
    from genie_inr.studies.in_span import InSpanEdit, random_mode_combination, run_in_span_study
    from genie_inr.studies.in_span_report import PAPER_TABLE3, in_span_markdown, write_in_span_report
    from genie_inr.studies.lifted_study import (
        LiftedStudyResult,
        LiftedStudyRow,
        hessian_norms,
        lifted_change,
        plain_change,
        run_lifted_study,
        squeezed_shape,
    )
    from genie_inr.studies.lifted_study_report import lifted_study_markdown, plot_lifted_motion
    from genie_inr.studies.method_comparison import (
        ComparisonResult,
        ComparisonRow,
        ModelTargets,
        compare_methods,
    )
    from genie_inr.studies.mode_gallery import GalleryEntry, run_mode_gallery
    from genie_inr.studies.mode_gallery_report import gallery_markdown, write_gallery_report
    from genie_inr.studies.report_files import markdown_table, prepare_output_folder, write_report
    from genie_inr.studies.run_record import RunRecord, machine_description, run_record
    from genie_inr.studies.scales import (
        ARCHITECTURE_SCALES,
        DEFAULT_GALLERY_AMPLITUDE,
        ENRICHMENT_SCALES,
        EXTERNAL_SCALES,
        LIFTED_SCALES,
        STABILITY_SCALES,
        ArchitectureScale,
        ComparisonConfig,
        ConstrainedStudyConfig,
        EnrichmentScale,
        ExternalScale,
        LiftedStudyScale,
        StabilityScale,
    )
    from genie_inr.studies.stability import StabilityResults, run_stability_study
    from genie_inr.studies.stability_report import plot_band_sweep, plot_n_sweep, stability_markdown
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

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
    "EXTERNAL_SCALES",
    "ExternalEditRow",
    "ExternalScale",
    "ExternalStudyResult",
    "ear_lift_sequence",
    "ear_pull_sequence",
    "run_external_study",
    "write_external_report",
    "ARCHITECTURE_SCALES",
    "ArchitectureEdit",
    "ArchitectureResult",
    "ArchitectureScale",
    "matched_architecture",
    "run_architecture_study",
    "write_architecture_report",
    "ENRICHMENT_SCALES",
    "EnrichmentEditRow",
    "EnrichmentScale",
    "ShapeResult",
    "enrichment_markdown",
    "enrichment_settings",
    "enrichment_verdict",
    "run_enrichment_shape",
    "target_combinations",
    "DEFAULT_GALLERY_AMPLITUDE",
    "GalleryEntry",
    "gallery_markdown",
    "run_mode_gallery",
    "write_gallery_report",
    "PAPER_TABLE3",
    "InSpanEdit",
    "in_span_markdown",
    "random_mode_combination",
    "run_in_span_study",
    "write_in_span_report",
    "LIFTED_SCALES",
    "LiftedStudyResult",
    "LiftedStudyRow",
    "LiftedStudyScale",
    "hessian_norms",
    "lifted_change",
    "lifted_study_markdown",
    "plot_lifted_motion",
    "plain_change",
    "run_lifted_study",
    "squeezed_shape",
    "RunRecord",
    "machine_description",
    "run_record",
    "STABILITY_SCALES",
    "StabilityResults",
    "StabilityScale",
    "markdown_table",
    "plot_band_sweep",
    "plot_n_sweep",
    "prepare_output_folder",
    "run_stability_study",
    "stability_markdown",
    "write_report",
]
