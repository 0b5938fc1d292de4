"""Signal handlers set for the length of a block, and the interrupting signals held back over a step.

A signal handler that raises (Ctrl-C, and SIGTERM under the CLI's :func:`~genie_inr.cli.termination.
terminate_as_interrupt`) runs between two bytecodes of whatever the main thread is doing, including the
Python code that a C extension runs while it initializes or calls back. Cut there, VTK's import crashed the
interpreter (SIGSEGV, about one time in eight when SIGTERM arrived during ``genie-inr render``), so no cleanup
ran. A signal mask cannot hold a signal back here: the kernel hands a process's signal to any thread that
does not block it (torch's and BLAS's threads among them), and the main thread then runs the handler anyway.
So while the step runs, the handlers only record what arrived (:func:`signals_held`), and when it ends the
first signal recorded is raised again, to the handlers that were there before.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from types import FrameType

Handler = Callable[[int, FrameType | None], None]

#: Ctrl-C, SIGTERM and, where it exists, SIGHUP.
INTERRUPTING_SIGNALS = (signal.SIGINT, signal.SIGTERM) + ((signal.SIGHUP,) if hasattr(signal, "SIGHUP") else ())


@contextmanager
def signal_handlers(handler: Handler, signals: Sequence[int]) -> Iterator[None]:
    """While the block runs, ``handler`` handles ``signals``; the handlers before it come back after.

    Only the main thread can set handlers: elsewhere nothing changes.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, handler) for s in signals}
    try:
        yield
    finally:
        for s, before in previous.items():
            signal.signal(s, before)


@contextmanager
def signals_held() -> Iterator[None]:
    """While the block runs, hold the :data:`INTERRUPTING_SIGNALS` back; the first that arrives is raised at its end.

    Outside the main thread (where handlers cannot be set) nothing changes.
    """
    arrived: list[int] = []

    def record(signum: int, frame: FrameType | None) -> None:
        arrived.append(signum)

    try:
        with signal_handlers(record, INTERRUPTING_SIGNALS):
            yield
    finally:
        if arrived:
            signal.raise_signal(arrived[0])  # to the handler (or default action) that was there before
