"""Each command's settings as a dataclass: its fields' docstrings are the command's ``--help``, their defaults its
defaults.

The options several commands share are dataclasses of their own (``shared_options.py``, ``sampling_options.py``,
``brush_options.py``) that a command's config derives from. Torch-free: these modules import only the library's
``defaults`` modules, its plain configs (``training.config``, ``model.architecture_configs``,
``studies.scales``) and the bundled models' names, so ``genie-inr COMMAND --help`` stays fast.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.configs.brush_options import BrushOptions
    from genie_inr.configs.deform_config import DeformConfig
    from genie_inr.configs.demo_config import DemoConfig
    from genie_inr.configs.edit_config import EditConfig
    from genie_inr.configs.explore_config import ExploreConfig
    from genie_inr.configs.fit_config import FitCommandConfig
    from genie_inr.configs.import_config import ImportConfig
    from genie_inr.configs.lift_config import LiftConfig
    from genie_inr.configs.mesh_config import MeshConfig
    from genie_inr.configs.metrics_config import MetricsConfig
    from genie_inr.configs.modes_config import ModesConfig
    from genie_inr.configs.render_config import RenderConfig
    from genie_inr.configs.sampling_options import SamplingOptions
    from genie_inr.configs.shared_options import (
        DeviceOption,
        GlobalOptions,
        HeadOption,
        JsonOption,
        LiftOptions,
        MemoryBudgetOption,
        ModelOption,
        OutFolderOption,
        OutputOption,
        ScaleOption,
        SeedOption,
        UpOption,
    )
    from genie_inr.configs.space_config import (
        DesignSpaceHead,
        SpaceConfig,
    )
    from genie_inr.configs.study_architectures_config import StudyArchitecturesConfig
    from genie_inr.configs.study_compare_config import StudyCompareConfig
    from genie_inr.configs.study_constrained_config import StudyConstrainedConfig
    from genie_inr.configs.study_enrichment_config import StudyEnrichmentConfig
    from genie_inr.configs.study_external_config import StudyExternalConfig
    from genie_inr.configs.study_in_span_config import StudyInSpanConfig
    from genie_inr.configs.study_lifted_config import StudyLiftedConfig
    from genie_inr.configs.study_modes_config import StudyModesConfig
    from genie_inr.configs.study_stability_config import StudyStabilityConfig
    from genie_inr.configs.view_config import ViewConfig
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "BrushOptions",
    "DeformConfig",
    "DemoConfig",
    "DesignSpaceHead",
    "DeviceOption",
    "EditConfig",
    "ExploreConfig",
    "FitCommandConfig",
    "GlobalOptions",
    "HeadOption",
    "ImportConfig",
    "JsonOption",
    "LiftConfig",
    "LiftOptions",
    "MemoryBudgetOption",
    "MeshConfig",
    "MetricsConfig",
    "ModelOption",
    "ModesConfig",
    "OutFolderOption",
    "OutputOption",
    "RenderConfig",
    "SamplingOptions",
    "ScaleOption",
    "SeedOption",
    "SpaceConfig",
    "StudyArchitecturesConfig",
    "StudyCompareConfig",
    "StudyConstrainedConfig",
    "StudyEnrichmentConfig",
    "StudyExternalConfig",
    "StudyInSpanConfig",
    "StudyLiftedConfig",
    "StudyModesConfig",
    "StudyStabilityConfig",
    "UpOption",
    "ViewConfig",
]
