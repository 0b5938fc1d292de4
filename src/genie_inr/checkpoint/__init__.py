"""Checkpoints: safetensors weights with JSON metadata, written atomically, and the bundled ones."""

from genie_inr.checkpoint.base_shape import checkpoint_base_shape, sampling_surface
from genie_inr.checkpoint.bundled import (
    BUNDLED_MODELS,
    BUNNY_CAPTION,
    bundled_bunny_checkpoint,
    bundled_checkpoint,
    model_caption,
    model_path,
)
from genie_inr.checkpoint.safetensors_file import Checkpoint, load_checkpoint, save_checkpoint

__all__ = [
    "BUNDLED_MODELS",
    "BUNNY_CAPTION",
    "Checkpoint",
    "bundled_bunny_checkpoint",
    "bundled_checkpoint",
    "checkpoint_base_shape",
    "load_checkpoint",
    "model_caption",
    "model_path",
    "sampling_surface",
    "save_checkpoint",
]
