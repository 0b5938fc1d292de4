"""Runs over several processes with torch.distributed (``torchrun``): the process group and its reductions."""

from genie_inr.distributed.process_group import (
    DEFAULT_TIMEOUT_SECONDS,
    PeerLostError,
    ProcessGroup,
    current_group,
    environment_world_size,
    init_from_environment,
    shutdown,
)

__all__ = [
    "DEFAULT_TIMEOUT_SECONDS",
    "PeerLostError",
    "ProcessGroup",
    "current_group",
    "environment_world_size",
    "init_from_environment",
    "shutdown",
]
