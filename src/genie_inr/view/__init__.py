"""The interactive editor: mode sliders, head blends and target edits in the browser."""

from genie_inr.view.editor import BLEND_RANGE, MODE_RANGE, ShapeEditor
from genie_inr.view.editor_updates import BandReport, MeshUpdate, TargetProposal
from genie_inr.view.server import EditorServer

__all__ = ["BLEND_RANGE", "MODE_RANGE", "BandReport", "EditorServer", "MeshUpdate", "ShapeEditor", "TargetProposal"]
