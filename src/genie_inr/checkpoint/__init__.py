"""Checkpoints: safetensors weights with JSON metadata, written atomically, and the bundled ones."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.checkpoint.base_shape import checkpoint_base_shape, sampling_surface
    from genie_inr.checkpoint.bundled import (
        BUNDLED_MODELS,
        BUNNY_CAPTION,
        bundled_bunny_checkpoint,
        bundled_checkpoint,
        model_caption,
        model_path,
    )
    from genie_inr.checkpoint.edit_record import (
        EDIT_TOOLS,
        RECORD_KEYS,
        checkpoint_with_edits,
        edit_record,
        edit_report,
    )
    from genie_inr.checkpoint.lifted_copy import lifted_checkpoint
    from genie_inr.checkpoint.safetensors_file import (
        Checkpoint,
        check_finite_tensors,
        load_checkpoint,
        save_checkpoint,
        save_checkpoint_with_sha256,
    )
    from genie_inr.checkpoint.safetensors_header import SafetensorsHeader, read_safetensors_header
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "BUNDLED_MODELS",
    "BUNNY_CAPTION",
    "Checkpoint",
    "EDIT_TOOLS",
    "RECORD_KEYS",
    "SafetensorsHeader",
    "bundled_bunny_checkpoint",
    "bundled_checkpoint",
    "check_finite_tensors",
    "checkpoint_base_shape",
    "checkpoint_with_edits",
    "edit_record",
    "edit_report",
    "load_checkpoint",
    "model_caption",
    "model_path",
    "read_safetensors_header",
    "sampling_surface",
    "save_checkpoint",
    "save_checkpoint_with_sha256",
    "lifted_checkpoint",
]
