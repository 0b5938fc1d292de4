"""Pictures: headless PNG renders of meshes, side by side."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.render.defaults import MAX_PANEL_SIZE, MIN_PANEL_SIZE
    from genie_inr.render.pictures import check_picture_size, render_meshes
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = ["MAX_PANEL_SIZE", "MIN_PANEL_SIZE", "check_picture_size", "render_meshes"]
