"""Training configuration and the named presets ``test``, ``quick`` and ``paper``."""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields, replace

from genie_inr.errors import GenieInputError
from genie_inr.model import ArchitectureConfig, SirenConfig, architecture_config


@dataclass(frozen=True)
class FitConfig:
    """How to fit SDF heads to shapes."""

    steps: int = 2000
    """Number of Adam steps (one batch each)."""
    batch_size: int = 8192
    """Points per step, shared by all heads."""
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
    seed: int = 0
    """Seed for the training points, the initialization and the batch order."""
    architecture: ArchitectureConfig = field(default_factory=SirenConfig)
    """The network: a ``SirenConfig``, ``ReluPEConfig`` or ``DeepSDFConfig`` (``out_dim`` is set from the heads)."""

    def __post_init__(self) -> None:
        if self.steps < 1 or self.batch_size < 1 or self.num_points < 1:
            raise GenieInputError("steps, batch size and number of points must be positive")
        if self.lr_schedule not in ("cosine", "constant"):
            raise GenieInputError(f"unknown learning-rate schedule '{self.lr_schedule}'")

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


# A small, lower-frequency network: about 1 s on a CPU, with no floaters on the primitives
# (sphere and torus: CD ~0.003, HD ~0.008 at a 48^3 mesh).
_TEST_ARCH = SirenConfig(hidden_dim=64, hidden_layers=4, skip_in=(2,), w0=15.0, w0_hidden=15.0)


@dataclass(frozen=True)
class FitPreset:
    """A named training setting: the SIREN configuration, and the step the ReLU networks train with."""

    config: FitConfig
    """The configuration, with the authors' SIREN at this preset's width and depth."""
    relu_lr: float
    """Adam learning rate of the ReLU networks (``relu-pe``, ``deepsdf``), which need a larger step than SIREN's."""
    max_chamfer: float
    """The fit report's bound: a head whose Chamfer distance to its shape exceeds it failed (see ``fit_report``)."""


# Each preset's max_chamfer is several times the worst Chamfer distance it reaches on the shapes it is
# run on (docs/benchmarks.md, the fit report), so only a fit that failed crosses it.
# ReLU networks (relu-pe, deepsdf) train with a larger Adam step than SIREN's. Measured on the bunny
# at the test preset's width and depth, 1,500 steps: lr 3e-3 gave CD 0.007 (relu-pe) and 0.017
# (deepsdf), against 0.012 and 0.027 at 1e-3. Deeper networks get a smaller step.
PRESETS: dict[str, FitPreset] = {
    # Seconds on a CPU: for tests and smoke runs.
    "test": FitPreset(
        FitConfig(steps=300, batch_size=2048, num_points=20_000, lr=5e-4, architecture=_TEST_ARCH),
        relu_lr=3e-3,
        max_chamfer=0.1,
    ),
    # Minutes on 2 CPU cores: the authors' 8 x 128 network.
    "quick": FitPreset(FitConfig(), relu_lr=1e-3, max_chamfer=0.05),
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
    preset: str, arch: str = SirenConfig.name, overrides: Mapping[str, object] | None = None
) -> FitConfig:
    """Return the training configuration of ``preset`` for architecture ``arch``, with ``overrides`` applied.

    ``siren`` gets the preset's own network and learning rate. ``relu-pe`` and ``deepsdf`` get the
    same width, depth and (relu-pe) skip layers, so about as many parameters, and the preset's
    ``relu_lr``. ``overrides`` replaces fields of :class:`FitConfig` (``steps``, ``lr``, ``seed``, ...)
    or of the architecture's config (``num_frequencies``, ``latent_dim``, ``hidden_dim``, ...);
    None values are ignored.

    Examples
    --------
    >>> resolve_fit_config("quick", "relu-pe", {"steps": 10}).lr
    0.001
    >>> resolve_fit_config("quick", "relu-pe", {"steps": 10}).architecture.hidden_layers
    8
    """
    if preset not in PRESETS:
        raise GenieInputError(f"unknown preset '{preset}': use one of {', '.join(PRESETS)}")
    chosen = PRESETS[preset]
    siren = chosen.config.architecture
    assert isinstance(siren, SirenConfig)
    given = {k: v for k, v in (overrides or {}).items() if v is not None}
    fit_fields = {f.name for f in fields(FitConfig)} - {"architecture"}
    fit_changes = {k: v for k, v in given.items() if k in fit_fields}
    arch_changes = {k: v for k, v in given.items() if k not in fit_fields}
    if arch == SirenConfig.name:
        architecture: ArchitectureConfig = architecture_config(arch, **{**asdict(siren), **arch_changes})
        lr = chosen.config.lr
    else:
        base: dict[str, object] = {"hidden_dim": siren.hidden_dim, "hidden_layers": siren.hidden_layers}
        if arch == "relu-pe":
            base["skip_in"] = siren.skip_in
        architecture = architecture_config(arch, **{**base, **arch_changes})
        lr = chosen.relu_lr
    try:
        return replace(chosen.config, **{"lr": lr, **fit_changes, "architecture": architecture})  # type: ignore[arg-type]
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
