"""The process group of a ``torchrun`` launch, seen as rank, world size and a few float64 reductions.

genie-inr schedules nothing itself: ``torchrun`` starts the processes and sets ``RANK``,
``WORLD_SIZE``, ``LOCAL_RANK``, ``MASTER_ADDR`` and ``MASTER_PORT``; :func:`init_from_environment`
joins them with ``gloo`` on the CPU or ``nccl`` on CUDA. Outside ``torchrun`` (no ``WORLD_SIZE``,
or a world of one) nothing is initialized and :func:`current_group` is the single process, so
every caller can ask "which chunks are mine?" and "sum this over the ranks" without a branch.

What is distributed: the chunks of a Gram accumulation (each rank sums its own H^T H and one
``all_reduce`` combines them), the rows of a feature matrix (gathered to every rank), and the
gradients of training (DDP). Everything else, the eigensolve and the edit solve included, is
tiny and runs on every rank identically; only rank 0 writes files.
"""

from __future__ import annotations

import datetime
import logging
import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
import torch.distributed as dist
from numpy.typing import NDArray

from genie_inr.distributed.peer_lost import PeerLostError
from genie_inr.errors import GenieInputError

log = logging.getLogger(__name__)

#: Seconds a collective waits for a peer before it fails (``GENIE_INR_DIST_TIMEOUT`` overrides).
DEFAULT_TIMEOUT_SECONDS = 120.0


@dataclass(frozen=True)
class ProcessGroup:
    """This process's place in the run: ``rank`` of ``world_size`` processes joined by ``backend``."""

    rank: int = 0
    world_size: int = 1
    backend: str = "none"
    """``gloo``, ``nccl``, or ``none`` for a single process."""
    local_rank: int = 0

    @property
    def is_main(self) -> bool:
        """Whether this is rank 0, the one that prints and writes."""
        return self.rank == 0

    @property
    def distributed(self) -> bool:
        """Whether there is more than one process."""
        return self.world_size > 1

    def owned_chunks(self, num_chunks: int) -> range:
        """Return the chunk indices this rank handles: i with i mod world_size == rank (round robin)."""
        return range(self.rank, num_chunks, self.world_size)

    def device(self, requested: torch.device) -> torch.device:
        """Return the device this rank computes on: its own GPU (``cuda:LOCAL_RANK``) when CUDA was asked for."""
        if requested.type == "cuda" and self.distributed:
            return torch.device("cuda", self.local_rank)
        return requested

    def sum(self, array: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the element-wise sum of ``array`` over every rank (float64; ``array`` itself is not changed)."""
        if not self.distributed:
            return np.array(array, dtype=np.float64)
        tensor = torch.from_numpy(np.array(array, dtype=np.float64)).to(self._collective_device())
        _collective(dist.all_reduce, tensor, op=dist.ReduceOp.SUM)
        return tensor.cpu().numpy()

    def sum_tensor(self, tensor: torch.Tensor) -> torch.Tensor:
        """Sum a tensor over every rank in place (it stays on its device; nccl needs CUDA tensors) and return it."""
        if self.distributed:
            _collective(dist.all_reduce, tensor, op=dist.ReduceOp.SUM)
        return tensor

    def gather_objects(self, value: object) -> list[object]:
        """Return every rank's ``value`` (picklable, small), in rank order."""
        if not self.distributed:
            return [value]
        out: list[object] = [None] * self.world_size
        _collective(dist.all_gather_object, out, value)
        return out

    def barrier(self) -> None:
        """Wait until every rank gets here."""
        if self.distributed:
            _collective(dist.barrier)

    def _collective_device(self) -> torch.device:
        return torch.device("cuda", self.local_rank) if self.backend == "nccl" else torch.device("cpu")


def _collective(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """Run one collective; a peer that died or timed out becomes a :class:`PeerLostError` with one line."""
    try:
        return fn(*args, **kwargs)
    except (RuntimeError, dist.DistBackendError) as exc:
        rank = dist.get_rank() if dist.is_initialized() else 0
        raise PeerLostError.during(fn.__name__, rank, exc) from exc


def current_group() -> ProcessGroup:
    """Return the initialized process group, or the single process when there is none."""
    if not (dist.is_available() and dist.is_initialized()):
        return ProcessGroup()
    return ProcessGroup(
        dist.get_rank(), dist.get_world_size(), str(dist.get_backend()), int(os.environ.get("LOCAL_RANK", "0"))
    )


def init_from_environment(device: torch.device | str = "cpu") -> ProcessGroup:
    """Join the ``torchrun`` process group named by the environment, if any, and return it.

    The backend follows the device: ``nccl`` for CUDA, ``gloo`` for the CPU. Without ``WORLD_SIZE``
    (or with a world of one) this returns the single process and initializes nothing. Calling it
    again returns the group already joined.
    """
    if environment_world_size() <= 1:
        return ProcessGroup()
    if dist.is_initialized():
        return current_group()
    if not dist.is_available():
        raise GenieInputError("this torch build has no torch.distributed: run without torchrun")
    device = torch.device(device)
    backend = "nccl" if device.type == "cuda" else "gloo"
    if backend == "nccl":
        if not torch.cuda.is_available():
            raise GenieInputError("device 'cuda' asked for, but no CUDA device is available")
        torch.cuda.set_device(int(os.environ.get("LOCAL_RANK", "0")))
    timeout = _environment_number("GENIE_INR_DIST_TIMEOUT", DEFAULT_TIMEOUT_SECONDS, float)
    if not 0 < timeout < float("inf"):
        raise GenieInputError(f"GENIE_INR_DIST_TIMEOUT must be a positive number of seconds, got {timeout}")
    dist.init_process_group(backend=backend, timeout=datetime.timedelta(seconds=timeout))
    group = current_group()
    log.info("rank %d of %d joined the %s process group", group.rank, group.world_size, backend)
    return group


def environment_world_size() -> int:
    """Return the world size torchrun set in ``WORLD_SIZE`` (1 outside torchrun); refuse a non-integer."""
    return int(_environment_number("WORLD_SIZE", 1, int))


def _environment_number(name: str, default: float, kind: type) -> Any:
    """Return the environment variable ``name`` read as ``kind`` (int or float), or ``default`` when unset."""
    text = os.environ.get(name, "").strip()
    if not text:
        return kind(default)
    try:
        return kind(text)
    except ValueError:
        raise GenieInputError(f"environment variable {name} must be a number, got '{text[:40]}'") from None


def shutdown() -> None:
    """Leave the process group, if one was joined."""
    if dist.is_available() and dist.is_initialized():
        dist.destroy_process_group()
