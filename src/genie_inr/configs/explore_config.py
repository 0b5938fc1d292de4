"""The settings of ``genie-inr explore``: random designs of a head's design space, checked and pictured."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import ModelOption, OutFolderOption, SeedOption, UpOption
from genie_inr.configs.space_config import DesignSpaceHead
from genie_inr.sampling.defaults import DEFAULT_GRAM_SAMPLES


@dataclass(frozen=True, kw_only=True)
class ExploreConfig(ModelOption, DesignSpaceHead, SeedOption, UpOption, OutFolderOption):
    """The design space, how many designs to draw and how far, and how to mesh them."""

    space: str | None = None
    """A stored design space."""
    num_modes: int = 10
    """Number of modes."""
    samples: int = 16
    """Random designs."""
    sigma: float = 0.01
    """Standard deviation of each c_j, SDF units."""
    n: int = DEFAULT_GRAM_SAMPLES
    """Volumetric Gram samples."""
    resolution: int = 64
    """Mesh resolution."""
    out: str = "explore"
