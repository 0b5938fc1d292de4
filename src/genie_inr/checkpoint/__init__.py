"""Checkpoints: safetensors weights with JSON metadata, written atomically."""

from genie_inr.checkpoint.safetensors_file import Checkpoint, load_checkpoint, save_checkpoint

__all__ = ["Checkpoint", "load_checkpoint", "save_checkpoint"]
