"""Checkpoints: safetensors weights with JSON metadata, written atomically."""

from genie_inr.checkpoint.base_shape import checkpoint_base_shape, sampling_surface
from genie_inr.checkpoint.safetensors_file import (
    Checkpoint,
    check_finite_tensors,
    load_checkpoint,
    save_checkpoint,
    save_checkpoint_with_sha256,
)
from genie_inr.checkpoint.safetensors_header import SafetensorsHeader, read_safetensors_header

__all__ = [
    "Checkpoint",
    "SafetensorsHeader",
    "check_finite_tensors",
    "checkpoint_base_shape",
    "load_checkpoint",
    "read_safetensors_header",
    "sampling_surface",
    "save_checkpoint",
    "save_checkpoint_with_sha256",
]
