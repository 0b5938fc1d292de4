"""Runs over several processes with torch.distributed (``torchrun``): the process group and its reductions."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.distributed.peer_lost import PeerLostError
    from genie_inr.distributed.process_group import (
        DEFAULT_TIMEOUT_SECONDS,
        ProcessGroup,
        current_group,
        environment_world_size,
        init_from_environment,
        shutdown,
    )
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "DEFAULT_TIMEOUT_SECONDS",
    "PeerLostError",
    "ProcessGroup",
    "current_group",
    "environment_world_size",
    "init_from_environment",
    "shutdown",
]
