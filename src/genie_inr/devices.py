"""The torch devices genie-inr runs on: ``cpu``, ``cuda``, ``cuda:N`` and ``mps``, checked before any work.

Torch itself accepts many more names (``meta``, ``xla``, ``hpu``, ``privateuseone``...), which hold no data
or need a backend genie-inr does not drive; they used to fail deep inside a command with torch's own
message. :func:`compute_device` is the one place a device name is turned into a :class:`torch.device`.

Importing this module does not import torch: :func:`always_available` answers for ``auto`` and ``cpu`` without
it, so the CLI can check paths first and import torch only for a command that runs.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from genie_inr.errors import GenieInputError

if TYPE_CHECKING:
    import torch

_CUDA_INDEX = re.compile(r"cuda:(0|[1-9][0-9]{0,3})")
#: The names every machine resolves: :func:`compute_device` never refuses them.
ALWAYS_AVAILABLE = ("auto", "cpu", "cpu:0")


def always_available(name: object) -> bool:
    """Whether ``name`` is a device every machine has (``auto``, ``cpu``), which :func:`compute_device` accepts."""
    return isinstance(name, str) and name.strip() in ALWAYS_AVAILABLE


def _accepted() -> str:
    """What to use instead, for the error message: the names this machine accepts."""
    import torch

    names = ["auto", "cpu"]
    if torch.cuda.is_available():
        count = torch.cuda.device_count()
        names += ["cuda", "cuda:0" if count == 1 else f"cuda:0..cuda:{count - 1}"]
    if _mps_available():
        names.append("mps")
    return f"genie-inr runs on cpu, cuda, cuda:N and mps; on this machine use {', '.join(names)}"


def _mps_available() -> bool:
    import torch

    backend = getattr(torch.backends, "mps", None)
    return bool(backend is not None and backend.is_available())


def compute_device(name: str | torch.device = "auto") -> torch.device:
    """Return the torch device ``name`` asks for, after checking that genie-inr can run there.

    Accepted: ``auto`` (cuda when available, else cpu), ``cpu``, ``cuda``, ``cuda:N`` (an available
    device) and ``mps`` (when available); a :class:`torch.device` is checked the same way.

    Raises
    ------
    GenieInputError
        For any other name (``meta``, ``xla``, ``cuda:7`` on a one-GPU machine, ``cuda`` without CUDA); the
        message lists the devices this machine accepts.

    Examples
    --------
    >>> compute_device("cpu")
    device(type='cpu')
    >>> compute_device("meta")
    Traceback (most recent call last):
    ...
    genie_inr.errors.GenieInputError: unknown device 'meta': genie-inr runs on cpu, cuda, cuda:N and mps; ...
    """
    import torch

    if isinstance(name, torch.device):
        text = str(name)
    elif isinstance(name, str):
        text = name.strip()
    else:
        raise GenieInputError(f"a device must be a name such as cpu or cuda, got {type(name).__name__}")
    if text == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if text in ("cpu", "cpu:0"):
        return torch.device("cpu")
    if text == "cuda" or _CUDA_INDEX.fullmatch(text):
        if not torch.cuda.is_available():
            raise GenieInputError(f"device '{text}' asked for, but no CUDA device is available: {_accepted()}")
        device = torch.device(text)
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise GenieInputError(
                f"device '{text}' asked for, but this machine has {torch.cuda.device_count()} CUDA devices: "
                f"{_accepted()}"
            )
        return device
    if text == "mps":
        if not _mps_available():
            raise GenieInputError(f"device 'mps' asked for, but MPS is not available here: {_accepted()}")
        return torch.device("mps")
    shown = text if len(text) <= 40 else text[:37] + "..."
    raise GenieInputError(f"unknown device '{shown}': {_accepted()}")
