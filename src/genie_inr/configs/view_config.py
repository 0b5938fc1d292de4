"""The settings of ``genie-inr view``: the browser editor."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import DeviceOption, LiftOptions, MemoryBudgetOption, ModelOption


@dataclass(frozen=True, kw_only=True)
class ViewConfig(ModelOption, LiftOptions, MemoryBudgetOption, DeviceOption):
    """Where the editor listens, what it shows, and the folder it may write in."""

    port: int = 8080
    """Port to listen on (0 picks a free one)."""
    host: str = "127.0.0.1"
    """Address to bind; the loopback default reaches this machine only."""
    resolution: int = 128
    """Grid nodes per axis."""
    num_modes: int = 10
    """Mode sliders."""
    marching_cubes: str = "flying-edges"
    """How the shown meshes are made: VTK's flying edges (fastest) or skimage's Lewiner, as genie-inr mesh (they
    differ only in ambiguous cells; exported meshes are always Lewiner's)."""
    root: str = "."
    """Folder that save, export and target paths must lie in (. is the working folder)."""
