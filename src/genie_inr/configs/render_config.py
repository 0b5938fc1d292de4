"""The settings of ``genie-inr render``: meshes side by side in a PNG."""

from __future__ import annotations

from dataclasses import dataclass

from genie_inr.configs.shared_options import OutputOption, UpOption


@dataclass(frozen=True, kw_only=True)
class RenderConfig(OutputOption, UpOption):
    """The meshes, their titles, and the picture's size and view."""

    meshes: list[str]
    """Mesh files or shape names, left to right."""
    output: str
    """Picture to write."""
    titles: list[str] | None = None
    """One title per mesh."""
    caption: str | None = None
    """A line of text under the pictures."""
    size: int = 800
    """Pixels per panel side."""
    separate_views: bool = False
    """Frame each mesh on its own, not all in one shared view (to compare)."""
