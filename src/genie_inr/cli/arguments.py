"""Argument types and options shared by several subcommands."""

from __future__ import annotations

import argparse

import torch

from genie_inr.checkpoint import Checkpoint, load_checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.mesh import MIN_RESOLUTION


def resolution(text: str) -> int:
    """argparse type: a grid resolution of at least MIN_RESOLUTION."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"resolution must be an integer, got '{text}'") from None
    if value < MIN_RESOLUTION:
        raise argparse.ArgumentTypeError(f"resolution must be at least {MIN_RESOLUTION}, got {value}")
    return value


def add_json_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--json PATH``."""
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON to PATH")


def load_checkpoint_head(path: str, head: int) -> Checkpoint:
    """Load the checkpoint at ``path`` and check that ``head`` is one of its heads."""
    ckpt = load_checkpoint(path)
    K = ckpt.model.num_heads
    if not 0 <= head < K:
        raise GenieInputError(f"head {head} out of range: {path} has {K} heads (0..{K - 1})")
    return ckpt


def resolve_device(name: str) -> torch.device:
    """Return the torch device for ``--device``: ``auto`` picks cuda when available."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    try:
        device = torch.device(name)
    except RuntimeError as exc:
        raise GenieInputError(f"unknown device '{name}'") from exc
    if device.type == "cuda" and not torch.cuda.is_available():
        raise GenieInputError("device 'cuda' asked for, but no CUDA device is available")
    return device
