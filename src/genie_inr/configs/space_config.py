"""The settings of ``genie-inr space``: a head's design space, written to a file."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.sampling_options import SamplingOptions
from genie_inr.configs.shared_options import HeadOption, JsonOption, ModelOption, OutputOption


@dataclass(frozen=True, kw_only=True)
class DesignSpaceHead(HeadOption):
    """The head a design space is built on (``space``, ``explore``)."""

    head: int = HeadOption.head
    """Head whose design space it is."""


@dataclass(frozen=True, kw_only=True)
class SpaceConfig(ModelOption, DesignSpaceHead, SamplingOptions, OutputOption, JsonOption):
    """Which modes span the design space, and on which samples."""

    num_modes: int = 20
    """Number of modes."""
    bounds: bool = False
    """Also find and print the one-piece range of each c_j."""
    output: str
    """File to write."""
