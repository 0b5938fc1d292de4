"""The settings of ``genie-inr import``: an authors' GENIE model as a genie-inr checkpoint."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import OutputOption


@dataclass(frozen=True, kw_only=True)
class ImportConfig(OutputOption):
    """The authors' file, and the names of its heads."""

    file: str
    """Authors' model: .json export or .pth/.pt state dict."""
    output: str
    """Checkpoint to write."""
    head_names: list[str] | None = None
    """One name per head."""
