"""Where a result came from: the command line, the machine and the versions, saved beside every report."""

from __future__ import annotations

import os
import platform
import shlex
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
import torch


@dataclass(frozen=True)
class RunRecord:
    """The command that produced a result, and where it ran."""

    command: str
    """The command line, quoted so that it can be pasted into a shell."""
    machine: str
    """Operating system, processor, core count, torch version, and the GPU when one was used."""
    versions: dict[str, str]
    """Versions of genie-inr, torch, numpy and Python."""

    def to_dict(self) -> dict[str, object]:
        """Return a JSON-ready dict."""
        return asdict(self)


def machine_description(device: str | torch.device = "cpu") -> str:
    """Return a one-line description of this machine and, on CUDA, the GPU behind ``device``."""
    device = torch.device(device)
    cpu = platform.processor() or platform.machine()
    text = f"{platform.system()} {cpu}, {os.cpu_count()} logical cores, torch {torch.__version__}"
    if device.type == "cuda":
        text += f", {torch.cuda.get_device_name(device)}"
    return text


def run_record(argv: Sequence[str], device: str | torch.device = "cpu", program: str = "genie-inr") -> RunRecord:
    """Return the record of the run ``program argv...`` on ``device``."""
    from genie_inr import __version__

    return RunRecord(
        command=" ".join([program, *(shlex.quote(a) for a in argv)]),
        machine=machine_description(device),
        versions={
            "genie_inr": __version__,
            "torch": torch.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
        },
    )
