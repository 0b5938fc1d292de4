"""Every study's sizes: its ``<Study>Scale`` dataclass and named scales, and the configs of compare and constrained.

Plain dataclasses, importable without torch: ``genie-inr study NAME --help`` lists the scales and shows the
configs' defaults and field docstrings without loading the studies. ``test`` runs in seconds (for tests),
``quick`` in minutes on 2 CPU cores, ``paper`` at the paper's sizes (for a GPU).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from genie_inr.baselines.defaults import DEFAULT_STEPS, EDIT_METHODS
from genie_inr.edit.defaults import DEFAULT_DRAG_RADIUS
from genie_inr.errors import GenieInputError
from genie_inr.mesh.defaults import MODE_AMPLITUDE
from genie_inr.sampling.defaults import DEFAULT_GRAM_SAMPLES, EDIT_SAMPLING
from genie_inr.training.config import FitConfig, resolve_fit_config


@dataclass(frozen=True, kw_only=True)
class ArchitectureScale:
    """How big the study is: budget, training, sampling and measurement sizes."""

    name: str
    """The scale's name in :data:`ARCHITECTURE_SCALES`."""
    parameter_budget: int
    """Target number of trainable parameters; each architecture's width is chosen to come closest."""
    hidden_layers: int
    """Depth of every architecture."""
    steps: int
    """Adam steps of every fit."""
    batch_size: int
    """Points per Adam step."""
    num_points: int
    """Size of the fixed training set."""
    edit_samples: int
    """N, the sample points of every edit (:data:`genie_inr.sampling.EDIT_SAMPLING` around the shape)."""
    resolution: int
    """Marching-cubes grid for every mesh."""
    metric_samples: int
    """Points per surface for Chamfer distances."""
    learning_rates: dict[str, float] = field(default_factory=dict)
    """Adam learning rate per architecture (ReLU networks train with a larger one than SIREN)."""
    siren_w0: float = 30.0
    """w0 of the SIREN's layers."""


_CPU_LR = {"siren": 1e-4, "relu-pe": 3e-3, "deepsdf": 3e-3}

_GPU_LR = {"siren": 1e-4, "relu-pe": 1e-3, "deepsdf": 1e-3}

ARCHITECTURE_SCALES: dict[str, ArchitectureScale] = {
    # A tiny run for smoke tests (about a minute on 2 busy cores).
    "test": ArchitectureScale(
        name="test",
        parameter_budget=4_000,
        hidden_layers=3,
        steps=200,
        batch_size=2048,
        num_points=20_000,
        edit_samples=5_000,
        resolution=40,
        metric_samples=5_000,
        learning_rates={"siren": 5e-4, "relu-pe": 3e-3, "deepsdf": 3e-3},
        siren_w0=15.0,
    ),
    # A few minutes on 2 CPU cores.
    "quick": ArchitectureScale(
        name="quick",
        parameter_budget=35_000,
        hidden_layers=4,
        steps=1500,
        batch_size=4096,
        num_points=100_000,
        edit_samples=50_000,
        resolution=96,
        metric_samples=30_000,
        learning_rates=_CPU_LR,
    ),
    # The authors' 8 x 128 SIREN budget, for a GPU.
    "paper": ArchitectureScale(
        name="paper",
        parameter_budget=133_000,
        hidden_layers=8,
        steps=20_000,
        batch_size=16_384,
        num_points=500_000,
        edit_samples=200_000,
        resolution=192,
        metric_samples=100_000,
        learning_rates=_GPU_LR,
    ),
}


@dataclass(frozen=True, kw_only=True)
class EnrichmentScale:
    """Training and measurement sizes of the enrichment study."""

    fit: FitConfig
    """Training of both models (its seed is replaced by the study's)."""
    num_heads: int = 6
    """Heads of the multi-head model: the base and its trained modes."""
    edit_samples: int = 50_000
    """N, the sample points of every edit (:data:`genie_inr.sampling.EDIT_SAMPLING` around the base)."""
    resolution: int = 96
    """Marching-cubes grid for every mesh."""
    metric_samples: int = 50_000
    """Points per surface for Chamfer / Hausdorff."""


ENRICHMENT_SCALES = {
    # Seconds: for tests of the machinery only.
    "test": EnrichmentScale(
        fit=resolve_fit_config("test", overrides={"steps": 150}),
        num_heads=3,
        edit_samples=4_000,
        resolution=32,
        metric_samples=5_000,
    ),
    # Minutes per shape on 2 CPU cores.
    "quick": EnrichmentScale(fit=resolve_fit_config("quick", overrides={"steps": 1500, "num_points": 200_000})),
    # The paper's training, for a GPU.
    "paper": EnrichmentScale(
        fit=resolve_fit_config("paper"), edit_samples=200_000, resolution=256, metric_samples=100_000
    ),
}


@dataclass(frozen=True, kw_only=True)
class ExternalScale:
    """Sizes of the external-edit study."""

    preset: str = "quick"
    """Training preset of every model (see :func:`genie_inr.training.resolve_fit_config`)."""
    fit_steps: int | None = None
    """Adam steps per fit; None keeps the preset's."""
    fit_points: int | None = None
    """Training points per shape; None keeps the preset's."""
    ear_lift_steps: int = 5
    """Meshes in the ear-lift sequence (first and last are trained)."""
    ear_pull_steps: int = 7
    """Meshes in the ear-pull sequence."""
    ear_pull_trained: tuple[int, ...] = (0, 1, 3, 5)
    """Ear-pull steps with a head; the others, the last included, are edit targets."""
    edit_samples: int = DEFAULT_GRAM_SAMPLES
    """N, sample points of each edit."""
    resolution: int = 128
    """Grid nodes per axis for every mesh of a model."""
    metric_samples: int = 100_000
    """Points per surface for Chamfer / Hausdorff."""
    reuse_bundled_bunny: bool = False
    """Edit the bundled quick bunny fit as the single-head model instead of training one."""
    panel_size: int = 400
    """Pixels per picture panel (the caption is drawn in the first panel, so it must fit in one)."""

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


#: The scales of ``genie-inr study external --scale``.
EXTERNAL_SCALES = {
    # 2 CPU cores: quick fits shortened to 1,500 steps; the single-head model is the bundled quick bunny fit.
    "quick": ExternalScale(
        preset="quick", fit_steps=1500, edit_samples=100_000, resolution=128, reuse_bundled_bunny=True
    ),
    # A GPU: the paper's training preset (single head trained too), more samples, finer meshes.
    "paper": ExternalScale(preset="paper", edit_samples=500_000, resolution=256),
}


@dataclass(frozen=True, kw_only=True)
class StabilityScale:
    """Sample counts of the stability study."""

    band_widths: tuple[float, ...] = (0.002, 0.01, 0.03, 0.1, 0.3)
    """Gaussian band standard deviations, thin to thick; volumetric is always added last."""
    draw_sizes: tuple[int, ...] = (2_000, 10_000, 50_000)
    """N of the two independent draws compared for reproducibility."""
    reference_size: int = 200_000
    """N of the volumetric reference for agreement."""
    n_sweep: tuple[int, ...] = (1_000, 3_000, 10_000, 30_000, 100_000, 300_000, 1_000_000)
    """N of the volumetric sweep; the largest is the reference."""
    ks: tuple[int, ...] = (10, 20, 40)
    """Subspace sizes of the N sweep."""
    k: int = 10
    """Modes compared in the band sweep."""


STABILITY_SCALES = {
    # Seconds: for tests of the machinery only.
    "test": StabilityScale(
        band_widths=(0.01, 0.1), draw_sizes=(500, 4_000), reference_size=8_000, n_sweep=(300, 1_000, 8_000), ks=(5, 10)
    ),
    # Minutes on 2 CPU cores.
    "quick": StabilityScale(),
    "paper": StabilityScale(
        draw_sizes=(10_000, 100_000, 1_000_000),
        reference_size=10_000_000,
        n_sweep=(1_000, 10_000, 100_000, 1_000_000, 10_000_000),
    ),
}


#: Learning-rate grids: last-layer methods, and the whole network.
LAST_LAYER_LEARNING_RATES = (1e-3, 1e-2, 1e-1)

ALL_PARAMETER_LEARNING_RATES = (1e-5, 1e-4, 1e-3)


@dataclass(frozen=True)
class ComparisonConfig:
    """Sizes and settings of one comparison."""

    methods: tuple[str, ...] = EDIT_METHODS
    """Methods to run (``genie`` adds the ``genie-warm`` row)."""
    edit_samples: int = 50_000
    """N, the shared sample points."""
    sampling: str = EDIT_SAMPLING
    """Their distribution around the model's zero level set."""
    surface_points: int = 4_000
    """M, surface points of the boundary-sensitivity methods."""
    steps: int = 400
    """Adam steps of the gradient methods (the paper's)."""
    last_layer_learning_rates: tuple[float, ...] = LAST_LAYER_LEARNING_RATES
    all_parameter_learning_rates: tuple[float, ...] = ALL_PARAMETER_LEARNING_RATES
    resolution: int = 128
    """Grid nodes per axis of every result's mesh."""
    metric_samples: int = 100_000
    """Points per surface for CD / HD."""
    head: int = 0
    seed: int = 0
    panel_size: int = 320
    """Pixels per panel of the side-by-side picture."""

    def __post_init__(self) -> None:
        unknown = [m for m in self.methods if m not in EDIT_METHODS]
        if unknown or not self.methods:
            raise GenieInputError(f"unknown method(s) {', '.join(unknown) or '(none)'}: use {', '.join(EDIT_METHODS)}")
        sizes = {
            "edit samples": self.edit_samples,
            "surface points": self.surface_points,
            "steps": self.steps,
            "metric samples": self.metric_samples,
            "resolution": self.resolution,
        }
        for name, value in sizes.items():
            if value < 1:
                raise GenieInputError(f"{name} must be positive, got {value}")
        if self.head < 0 or self.seed < 0:
            raise GenieInputError(f"head and seed must be >= 0, got {self.head} and {self.seed}")
        for rates in (self.last_layer_learning_rates, self.all_parameter_learning_rates):
            if not rates or not all(math.isfinite(r) and r > 0 for r in rates):
                raise GenieInputError(f"learning-rate grids must be non-empty and positive, got {rates}")

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass(frozen=True)
class ConstrainedStudyConfig:
    """Sizes of the constrained-edit study."""

    edit_samples: int = 50_000
    """N, edit samples of ``EDIT_SAMPLING`` around each head's own mesh."""
    resolution: int = 128
    """Marching-cubes resolution of every measured mesh."""
    move: float = 0.05
    """Drag (and grab) length along +x, normalized frame."""
    radius: float = DEFAULT_DRAG_RADIUS
    """Drag falloff radius, and the grab Kelvinlet's radius."""
    keep_beyond: float = 0.45
    """Keep region and far-surface distance from the handle."""
    gd_steps: int = DEFAULT_STEPS
    """Adam steps of the full-length gradient baseline."""
    penalty: float = 1.0
    """Each constraint row weighs this times all samples together in the gradient baseline."""
    seed: int = 0
    panel_size: int = 360

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


#: Default rms normal displacement of the mode gallery (``study modes``), SDF units.
DEFAULT_GALLERY_AMPLITUDE = MODE_AMPLITUDE


@dataclass(frozen=True, kw_only=True)
class LiftedStudyScale:
    """Sizes of the lifted-edit study: plain against lifted last layers, on the same samples."""

    name: str
    """The scale's name in :data:`LIFTED_SCALES`."""
    cells: tuple[int, ...] = (3, 4)
    """Functions per axis m of each lifted model; degree 2 needs m >= 3. m = 6 has 27,864 unknowns on the bunny,
    all of which the squeeze factorizes."""
    degree: int = 2
    """B-spline degree of every lift."""
    edit_samples: int = 50_000
    """N, the edit samples of ``EDIT_SAMPLING`` around the model's own mesh, shared by every method."""
    held_out_samples: int = 20_000
    """Samples of the same mixture (another seed) that no edit sees: the held-out error."""
    resolution: int = 128
    """Marching-cubes resolution of the base mesh and every edited mesh."""
    move: float = 0.05
    """Ear drag along +x from the topmost vertex, normalized frame."""
    radius: float = DEFAULT_DRAG_RADIUS
    """Ear drag falloff radius."""
    keep_beyond: float = 0.45
    """Keep region of the drags and the far-surface distance from the handle."""
    squeeze: float = 0.9
    """The squeeze target's height, relative to the shape's."""
    metric_samples: int = 100_000
    """Points per surface for Chamfer and Hausdorff distances to the squeeze target."""
    roughness_points: int = 2000
    """Surface points (at most) where the change's second derivatives are taken."""
    seed: int = 0

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


LIFTED_SCALES = {
    "test": LiftedStudyScale(
        name="test",
        cells=(3, 4),
        edit_samples=3000,
        held_out_samples=1000,
        resolution=40,
        metric_samples=2000,
        roughness_points=100,
    ),
    "quick": LiftedStudyScale(name="quick"),
    "paper": LiftedStudyScale(name="paper", cells=(3, 4, 6)),
}
