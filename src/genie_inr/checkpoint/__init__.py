"""Checkpoints: safetensors weights with JSON metadata, written atomically."""

from genie_inr.checkpoint.base_shape import checkpoint_base_shape, sampling_surface
from genie_inr.checkpoint.safetensors_file import Checkpoint, load_checkpoint, save_checkpoint

__all__ = ["Checkpoint", "checkpoint_base_shape", "load_checkpoint", "sampling_surface", "save_checkpoint"]
