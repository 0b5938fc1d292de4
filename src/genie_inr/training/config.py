"""Training configuration and the named presets ``test``, ``quick`` and ``paper``."""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields, replace

from genie_inr.errors import GenieInputError
from genie_inr.model.architecture_configs import ArchitectureConfig, SirenConfig, architecture_config

#: How the last layer trains (``FitConfig.last_layer``).
LAST_LAYER_MODES = ("adam", "closed-form")
#: The training forwards (``FitConfig.forward``).
FORWARDS = ("eager", "fused", "compiled")


@dataclass(frozen=True)
class FitConfig:
    """How to fit SDF heads to shapes."""

    steps: int = 2000
    """Number of Adam steps (one batch each)."""
    batch_size: int = 8192
    """Points per step, shared by all heads."""
    coarse_batch_size: int = 0
    """Points per step during the first ``coarse_fraction`` of the steps (coarse to fine); 0: ``batch_size`` always."""
    coarse_fraction: float = 0.5
    """Fraction of the steps that draw ``coarse_batch_size`` points."""
    num_points: int = 300_000
    """Size of the fixed training set, drawn once before training and split over the shapes."""
    sampling: str = "0.2*surface+0.3*band:0.01+0.3*band:0.05+0.2*volumetric"
    """Training distribution around each shape (syntax of ``parse_distribution``)."""
    lr: float = 1e-4
    """Initial Adam learning rate."""
    lr_schedule: str = "cosine"
    """``cosine`` (decay to ``lr * lr_final_factor``) or ``constant``."""
    lr_final_factor: float = 0.05
    """Final learning rate as a fraction of ``lr``, for the cosine schedule."""
    eikonal_weight: float = 0.0
    """Weight of the eikonal term mean (|grad f| - 1)^2 per head; 0 turns it off."""
    last_layer: str = "adam"
    """``adam`` (trained with the trunk) or ``closed-form`` (each step every head's ridge least-squares fit to the
    batch's SDF values, Adam on the trunk only: variable projection, ``training.last_layer_fit``)."""
    solve_every: int = 0
    """With ``adam``: every this many steps the last layer is replaced by its closed-form solve on ``solve_points``
    training points (Adam's moments kept); 0: never."""
    last_layer_ridge: float = 1e-8
    """Ridge of the closed-form last layer, relative to the mean eigenvalue of its Gram."""
    last_layer_memory: float = 0.0
    """Closed form: weight in [0, 1) of the earlier batches' normal equations (decayed each step) in the solve."""
    solve_points: int = 0
    """Training points of each periodic solve, and of one last solve after the last step (any ``last_layer``);
    0: no solves."""
    solve_band: float = 0.0
    """Solves draw their points among the training points within this distance of a head's surface; 0: all."""
    forward: str = "eager"
    """Training forward: ``eager``, ``fused`` (SIREN sine layers as single autograd nodes, the same gradients;
    others and eikonal fits run eager) or ``compiled`` (``torch.compile``, eager where it fails)."""
    check_every: int = 0
    """Steps between held-out surface-error checks (progress line, early stopping); 0: none."""
    held_out_points: int = 4096
    """Held-out surface points per head of each check."""
    stop_surface_error: float = 0.0
    """Stop at the first check where every head's held-out surface error (mean |f|) is at or below it; 0: never."""
    seed: int = 0
    """Seed for the training points, the initialization and the batch order."""
    architecture: ArchitectureConfig = field(default_factory=SirenConfig)
    """The network: a ``SirenConfig``, ``ReluPEConfig`` or ``DeepSDFConfig`` (``out_dim`` is set from the heads)."""

    def __post_init__(self) -> None:
        if self.steps < 1 or self.batch_size < 1 or self.num_points < 1:
            raise GenieInputError("steps, batch size and number of points must be positive")
        if self.coarse_batch_size < 0 or not 0.0 <= self.coarse_fraction <= 1.0:
            raise GenieInputError("the coarse batch size must be >= 0 and its fraction of the steps in [0, 1]")
        if self.lr_schedule not in ("cosine", "constant"):
            raise GenieInputError(f"unknown learning-rate schedule '{self.lr_schedule}'")
        if self.last_layer not in LAST_LAYER_MODES:
            modes = " or ".join(LAST_LAYER_MODES)
            raise GenieInputError(f"unknown last-layer training '{self.last_layer}': use {modes}")
        if self.forward not in FORWARDS:
            raise GenieInputError(f"unknown training forward '{self.forward}': use one of {', '.join(FORWARDS)}")
        if not (0.0 <= self.last_layer_memory < 1.0) or not (0.0 <= self.last_layer_ridge < math.inf):
            raise GenieInputError("the last layer's memory must lie in [0, 1) and its ridge be non-negative")
        if min(self.solve_points, self.solve_every, self.check_every) < 0 or self.held_out_points < 1:
            raise GenieInputError("solve points and the solve and check intervals must be >= 0, held-out points > 0")
        if not self.solve_band >= 0.0:
            raise GenieInputError(f"the solves' band must be non-negative, got {self.solve_band}")
        if not self.stop_surface_error >= 0.0:
            raise GenieInputError(f"the stopping surface error must be non-negative, got {self.stop_surface_error}")

    def batch_at(self, step: int) -> int:
        """Return the batch size of step ``step`` (0-based): the coarse batch early on, then ``batch_size``."""
        if self.coarse_batch_size and step < self.coarse_fraction * self.steps:
            return self.coarse_batch_size
        return self.batch_size

    def learning_rate(self, step: int) -> float:
        """Return the learning rate at ``step`` (0-based)."""
        if self.lr_schedule == "constant" or self.steps == 1:
            return self.lr
        low = self.lr * self.lr_final_factor
        return low + 0.5 * (self.lr - low) * (1.0 + math.cos(math.pi * step / (self.steps - 1)))

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready description."""
        d = asdict(self)
        d["architecture"] = self.architecture.to_dict()
        return d


# A small, lower-frequency network: quick on a CPU, with no floaters on the primitives (sphere and torus).
_TEST_ARCH = SirenConfig(hidden_dim=64, hidden_layers=4, skip_in=(2,), w0=15.0, w0_hidden=15.0)


#: The ``quick`` preset's schedule (see ``PRESETS``).
QUICK = FitConfig(
    steps=3000,
    batch_size=2048,
    coarse_batch_size=1024,
    coarse_fraction=0.5,
    solve_every=250,
    solve_points=32_768,
    solve_band=0.02,
    forward="fused",
    check_every=250,
    stop_surface_error=5e-4,
)

#: The schedules of :func:`resolve_fit_config`: a preset's own (current), or its legacy one where it has one.
SCHEDULES = ("current", "legacy")


@dataclass(frozen=True)
class FitPreset:
    """A named training setting: the SIREN configuration, and the step the ReLU networks train with."""

    config: FitConfig
    """The configuration, with the authors' SIREN at this preset's width and depth."""
    relu_lr: float
    """Adam learning rate of the ReLU networks (``relu-pe``, ``deepsdf``), which need a larger step than SIREN's."""
    max_chamfer: float
    """The fit report's bound: a head whose Chamfer distance to its shape exceeds it failed (see ``fit_report``)."""
    legacy: FitConfig | None = None
    """The preset's legacy schedule, where it has one (Adam on every layer, batch 8,192, no held-out checks)."""


# Each preset's max_chamfer is several times the worst Chamfer distance it reaches on the shapes it is
# run on (docs/benchmarks.md, the fit report), so only a fit that failed crosses it.
# ReLU networks (relu-pe, deepsdf) train with a larger Adam step than SIREN's: at the test preset's width and
# depth they fit the bunny better at 3e-3 than at 1e-3 (docs/architectures.md). Deeper networks get a smaller step.
PRESETS: dict[str, FitPreset] = {
    # Seconds on a CPU: for tests and smoke runs.
    "test": FitPreset(
        FitConfig(steps=300, batch_size=2048, num_points=20_000, lr=5e-4, architecture=_TEST_ARCH),
        relu_lr=3e-3,
        max_chamfer=0.1,
    ),
    # The authors' 8 x 128 network on 2 CPU cores: 3,000 steps of 1,024 points for the first half and 2,048 after
    # (the legacy schedule: 2,000 steps of 8,192, Adam on every layer), the last layer solved in closed form on
    # the band every 250 steps and at the end, fused sine layers, and a stop for easy shapes once the held-out
    # surface error is 5e-4 (docs/benchmarks.md, "Fitting in seconds: the quick schedule").
    "quick": FitPreset(QUICK, relu_lr=1e-3, max_chamfer=0.05, legacy=FitConfig()),
    # The paper's setting, for a GPU: 60,000 volumetric points, batch 40,960, 20,000 epochs
    # (two batches per epoch, so 40,000 steps).
    "paper": FitPreset(
        FitConfig(
            steps=20_000 * math.ceil(60_000 / 40_960),
            batch_size=40_960,
            num_points=60_000,
            sampling="volumetric",
            lr=1e-4,
        ),
        relu_lr=5e-4,
        max_chamfer=0.05,
    ),
}


def resolve_fit_config(
    preset: str,
    arch: str = SirenConfig.name,
    overrides: Mapping[str, object] | None = None,
    schedule: str = "current",
) -> FitConfig:
    """Return the training configuration of ``preset`` for architecture ``arch``, with ``overrides`` applied.

    ``siren`` gets the preset's own network and learning rate. ``relu-pe`` and ``deepsdf`` get the
    same width, depth and (relu-pe) skip layers, so about as many parameters, and the preset's
    ``relu_lr``. ``overrides`` replaces fields of :class:`FitConfig` (``steps``, ``lr``, ``seed``, ...)
    or of the architecture's config (``num_frequencies``, ``latent_dim``, ``hidden_dim``, ...);
    None values are ignored. ``schedule="legacy"`` starts from the preset's legacy schedule
    (``FitPreset.legacy``; the same as ``current`` for presets without one), so the two can be compared
    (``bench/fit_speed.py``).

    Examples
    --------
    >>> resolve_fit_config("quick", "relu-pe", {"steps": 10}).lr
    0.001
    >>> resolve_fit_config("quick", "relu-pe", {"steps": 10}).architecture.hidden_layers
    8
    """
    if preset not in PRESETS:
        raise GenieInputError(f"unknown preset '{preset}': use one of {', '.join(PRESETS)}")
    if schedule not in SCHEDULES:
        raise GenieInputError(f"unknown schedule '{schedule}': use one of {', '.join(SCHEDULES)}")
    chosen = PRESETS[preset]
    base_config = chosen.legacy if schedule == "legacy" and chosen.legacy is not None else chosen.config
    siren = base_config.architecture
    assert isinstance(siren, SirenConfig)
    given = {k: v for k, v in (overrides or {}).items() if v is not None}
    fit_fields = {f.name for f in fields(FitConfig)} - {"architecture"}
    fit_changes = {k: v for k, v in given.items() if k in fit_fields}
    arch_changes = {k: v for k, v in given.items() if k not in fit_fields}
    if arch == SirenConfig.name:
        architecture: ArchitectureConfig = architecture_config(arch, **{**asdict(siren), **arch_changes})
        lr = base_config.lr
    else:
        base: dict[str, object] = {"hidden_dim": siren.hidden_dim, "hidden_layers": siren.hidden_layers}
        if arch == "relu-pe":
            base["skip_in"] = siren.skip_in
        architecture = architecture_config(arch, **{**base, **arch_changes})
        lr = chosen.relu_lr
    try:
        return replace(base_config, **{"lr": lr, **fit_changes, "architecture": architecture})  # type: ignore[arg-type]
    except TypeError as exc:
        raise GenieInputError(f"bad training setting: {exc}") from exc


def preset_config(name: str, **overrides: object) -> FitConfig:
    """Deprecated: ``resolve_fit_config(name, "siren", overrides)``; kept for one release."""
    warnings.warn(
        "preset_config is deprecated and will be removed in 0.3: use genie_inr.resolve_fit_config",
        DeprecationWarning,
        stacklevel=2,
    )
    return resolve_fit_config(name, SirenConfig.name, overrides)
