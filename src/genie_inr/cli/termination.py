"""SIGTERM handled like Ctrl-C: the running step unwinds, and its temporary files are removed."""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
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


def stop_signal_waiter() -> Callable[[], str]:
    """Catch SIGINT and SIGTERM from now on; return a function that blocks until one arrives and returns its name.

    Handlers are installed explicitly because a shell starts a background job with SIGINT ignored, and SIGTERM's
    default would end the process without stopping the server. They go in before "editor ready" is printed, so a
    signal sent as soon as that line appears is not lost; the waiting function puts the old handlers back.
    """
    stop = threading.Event()
    received: list[str] = []

    def handle(signum: int, _frame: object) -> None:
        received.append(signal.Signals(signum).name)
        stop.set()

    previous = {s: signal.signal(s, handle) for s in (signal.SIGINT, signal.SIGTERM)}

    def wait() -> str:
        try:
            while not stop.wait(3600):
                pass
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)
        return received[0]

    return wait
