"""The settings of ``genie-inr demo``: the bundled bunny meshed, measured, rendered and edited."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import DeviceOption, OutFolderOption
from genie_inr.demo.defaults import DEMO_RESOLUTION


@dataclass(frozen=True, kw_only=True)
class DemoConfig(OutFolderOption, DeviceOption):
    """Where the demo writes, and how fine its meshes are."""

    out: str = "genie-demo"
    resolution: int = DEMO_RESOLUTION
    """Grid resolution."""
    no_edits: bool = False
    """Only mesh, measure and render; skip the editing part."""
