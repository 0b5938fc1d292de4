"""Pictures: headless PNG renders of meshes, side by side."""

from genie_inr.render.pictures import render_meshes

__all__ = ["render_meshes"]
