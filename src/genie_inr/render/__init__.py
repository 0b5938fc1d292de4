"""Pictures: headless PNG renders of meshes, side by side."""

from genie_inr.render.pictures import MAX_PANEL_SIZE, MIN_PANEL_SIZE, check_picture_size, render_meshes

__all__ = ["MAX_PANEL_SIZE", "MIN_PANEL_SIZE", "check_picture_size", "render_meshes"]
