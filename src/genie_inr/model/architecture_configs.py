"""The built-in architectures' configs, and a config by name: plain dataclasses, importable without torch.

Each config is a frozen dataclass with ``name``, ``out_dim``, ``to_dict`` and ``from_dict``; its field docstrings are
the help of ``genie-inr fit``. The networks they build are in :mod:`genie_inr.model.siren`,
:mod:`genie_inr.model.relu_pe` and :mod:`genie_inr.model.deepsdf`; :mod:`genie_inr.model.architectures` maps a name
to both.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import ClassVar, Protocol

from genie_inr.errors import GenieInputError


class MlpConfig(Protocol):
    """The fields :func:`check_mlp_config` reads and fills (of :class:`ReluPEConfig` and :class:`DeepSDFConfig`)."""

    @property
    def name(self) -> str: ...

    @property
    def in_dim(self) -> int: ...

    @property
    def hidden_dim(self) -> int: ...

    @property
    def hidden_layers(self) -> int: ...

    @property
    def out_dim(self) -> int: ...

    @property
    def skip_in(self) -> tuple[int, ...] | None: ...


def check_mlp_config(config: MlpConfig) -> None:
    """Fill a ReLU MLP config's default skip (the middle layer) and check its dimensions and skips.

    Shared by :class:`ReluPEConfig` and :class:`DeepSDFConfig`, frozen dataclasses with ``name``,
    ``in_dim``, ``hidden_dim``, ``hidden_layers``, ``out_dim`` and ``skip_in`` (None: the middle layer).
    """
    c = config
    layers = c.hidden_layers
    if c.skip_in is None:
        object.__setattr__(c, "skip_in", (layers // 2,) if layers > 1 else ())
    if min(layers, c.hidden_dim, c.out_dim, c.in_dim) < 1:
        raise ValueError(f"{c.name} dimensions must be positive")
    skips = tuple(c.skip_in or ())
    if any(i <= 0 or i >= layers for i in skips):
        raise ValueError(f"skip indices must lie in 1..{layers - 1}, got {skips}")


@dataclass(frozen=True)
class SirenConfig:
    """Architecture of a :class:`Siren`."""

    name: ClassVar[str] = "siren"

    in_dim: int = 3
    """Input dimension (3 for shapes)."""
    hidden_dim: int = 128
    """Width D of every hidden layer, and so of the features."""
    hidden_layers: int = 8
    """Number of sine layers."""
    out_dim: int = 1
    """Number of linear heads K."""
    w0: float = 30.0
    """Frequency of the first sine layer."""
    w0_hidden: float = 30.0
    """Frequency of the other sine layers."""
    skip_in: tuple[int, ...] = (4,)
    """Zero-based sine-layer indices whose input is cat([h, x]) / sqrt(2)."""

    def __post_init__(self) -> None:
        if self.hidden_layers < 1 or self.hidden_dim < 1 or self.out_dim < 1 or self.in_dim < 1:
            raise ValueError("SIREN dimensions must be positive")
        for what, w in (("w0", self.w0), ("w0_hidden", self.w0_hidden)):
            if not (math.isfinite(w) and w > 0.0):
                raise ValueError(f"{what} must be a positive finite number, got {w}")
        if any(i <= 0 or i >= self.hidden_layers for i in self.skip_in):
            raise ValueError(f"skip indices must lie in 1..{self.hidden_layers - 1}, got {self.skip_in}")

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready description."""
        d = asdict(self)
        d["skip_in"] = list(self.skip_in)
        return {"name": self.name, **d}

    @staticmethod
    def from_dict(data: dict[str, object]) -> SirenConfig:
        """Inverse of :meth:`to_dict`."""
        d = {k: v for k, v in data.items() if k != "name"}
        d["skip_in"] = tuple(d.get("skip_in", (4,)))  # type: ignore[arg-type]
        return SirenConfig(**d)  # type: ignore[arg-type]


@dataclass(frozen=True)
class ReluPEConfig:
    """Architecture of a :class:`ReluPE`."""

    name: ClassVar[str] = "relu-pe"

    in_dim: int = 3
    """Input dimension (3 for shapes)."""
    hidden_dim: int = 128
    """Width D of every hidden layer, and so of the features."""
    hidden_layers: int = 8
    """Number of ReLU layers."""
    out_dim: int = 1
    """Number of linear heads K."""
    num_frequencies: int = 6
    """L, the number of octaves 2^0 pi ... 2^(L-1) pi of the encoding (0: the raw input only)."""
    skip_in: tuple[int, ...] | None = None
    """Zero-based layer indices whose input is cat([h, encoding]); None (the default) becomes the middle layer."""

    def __post_init__(self) -> None:
        check_mlp_config(self)
        if self.num_frequencies < 0:
            raise ValueError(f"the number of frequencies must be >= 0, got {self.num_frequencies}")

    @property
    def skips(self) -> tuple[int, ...]:
        """The skip layers (``skip_in``, resolved)."""
        return tuple(self.skip_in or ())

    @property
    def encoding_dim(self) -> int:
        """Width of the positional encoding, in_dim * (1 + 2 L)."""
        return self.in_dim * (1 + 2 * self.num_frequencies)

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready description."""
        d = asdict(self)
        d["skip_in"] = list(self.skips)
        return {"name": self.name, **d}

    @staticmethod
    def from_dict(data: dict[str, object]) -> ReluPEConfig:
        """Inverse of :meth:`to_dict`."""
        d = {k: v for k, v in data.items() if k != "name"}
        if d.get("skip_in") is not None:
            d["skip_in"] = tuple(d["skip_in"])  # type: ignore[arg-type]
        return ReluPEConfig(**d)  # type: ignore[arg-type]


@dataclass(frozen=True)
class DeepSDFConfig:
    """Architecture of a :class:`DeepSDF` decoder."""

    name: ClassVar[str] = "deepsdf"

    in_dim: int = 3
    """Input dimension (3 for shapes)."""
    hidden_dim: int = 128
    """Width D of every hidden layer, and so of the features."""
    hidden_layers: int = 8
    """Number of weight-normalized ReLU layers."""
    out_dim: int = 1
    """Number of linear heads K."""
    latent_dim: int = 0
    """Length of the latent code concatenated to the input (0: no code)."""
    skip_in: tuple[int, ...] | None = None
    """Zero-based layer indices whose input is cat([h, latent, x]); None (the default) becomes the middle layer."""

    def __post_init__(self) -> None:
        check_mlp_config(self)
        if self.latent_dim < 0:
            raise ValueError(f"the latent dimension must be >= 0, got {self.latent_dim}")

    @property
    def skips(self) -> tuple[int, ...]:
        """The skip layers (``skip_in``, resolved)."""
        return tuple(self.skip_in or ())

    @property
    def input_dim(self) -> int:
        """Width of the decoder input cat([latent, x])."""
        return self.latent_dim + self.in_dim

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready description (the skip layers resolved)."""
        d = asdict(self)
        d["skip_in"] = list(self.skips)
        return {"name": self.name, **d}

    @staticmethod
    def from_dict(data: dict[str, object]) -> DeepSDFConfig:
        """Inverse of :meth:`to_dict`."""
        d = {k: v for k, v in data.items() if k != "name"}
        if d.get("skip_in") is not None:
            d["skip_in"] = tuple(d["skip_in"])  # type: ignore[arg-type]
        return DeepSDFConfig(**d)  # type: ignore[arg-type]


#: Any built-in architecture's config: a frozen dataclass with ``name``, ``out_dim``, ``to_dict`` and ``from_dict``.
ArchitectureConfig = SirenConfig | ReluPEConfig | DeepSDFConfig

#: name -> config class, in the order ``genie-inr fit --arch`` lists them.
ARCHITECTURE_CONFIGS: dict[str, type] = {
    SirenConfig.name: SirenConfig,
    ReluPEConfig.name: ReluPEConfig,
    DeepSDFConfig.name: DeepSDFConfig,
}


def check_architecture_name(name: str) -> None:
    """Raise GenieInputError unless ``name`` is a built-in architecture."""
    if name not in ARCHITECTURE_CONFIGS:
        raise GenieInputError(f"unknown architecture '{name}': use one of {', '.join(ARCHITECTURE_CONFIGS)}")


def architecture_config(name: str, **fields: object) -> ArchitectureConfig:
    """Return the config of architecture ``name`` with the given fields (None values are ignored)."""
    check_architecture_name(name)
    cls = ARCHITECTURE_CONFIGS[name]
    try:
        return cls(**{k: v for k, v in fields.items() if v is not None})
    except (TypeError, ValueError) as exc:
        raise GenieInputError(f"bad {name} architecture: {exc}") from exc
