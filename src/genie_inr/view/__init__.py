"""The interactive editor: mode sliders, head blends and target edits in the browser."""

from genie_inr.view.editor import BLEND_RANGE, MeshUpdate, ShapeEditor, TargetProposal
from genie_inr.view.server import MODE_RANGE, EditorServer

__all__ = ["BLEND_RANGE", "MODE_RANGE", "EditorServer", "MeshUpdate", "ShapeEditor", "TargetProposal"]
