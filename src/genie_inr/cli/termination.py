"""SIGTERM handled like Ctrl-C: the running step unwinds, and its temporary files are removed."""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

from genie_inr.signal_hold import signal_handlers


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


@contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """While the block runs, SIGTERM (and SIGHUP) raise KeyboardInterrupt, as SIGINT does.

    So ``finally`` blocks run (atomic writes remove their temporary files) instead of the process
    dying mid-write. Outside the main thread signals cannot be handled, and nothing changes.
    """
    with signal_handlers(_raise_interrupt, [signal.SIGTERM] + ([signal.SIGHUP] if hasattr(signal, "SIGHUP") else [])):
        yield
