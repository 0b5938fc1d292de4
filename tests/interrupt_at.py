"""Interrupting a CLI run at a known point: the test side of :mod:`genie_inr.pause_point`.

:func:`interrupt_at` starts ``python -m genie_inr ARGV`` with the pause point set, waits for the line that says
the command reached it, lets the caller look at the folder (the command is stopped there), sends SIGTERM and
ends the pause. A watchdog kills a command that never gets there, so a regression fails instead of hanging.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from genie_inr.pause_point import PAUSE_VARIABLE, paused_line

#: Seconds after which a command that has not finished is killed (a hang guard, not a timing assertion).
HANG_GUARD_S = 600

T = TypeVar("T")


def interrupt_at(
    argv: list[str], point: str, cwd: Path | None = None, at_pause: Callable[[], T] | None = None
) -> tuple[int, str, T | None]:
    """Run ``genie-inr argv`` to pause point ``point`` and send SIGTERM there.

    Returns the exit code, everything the command wrote to stderr, and what ``at_pause()`` returned while the
    command waited at the point (None without it). Raises AssertionError if the command ended before the point.
    """
    env = {**os.environ, "OMP_NUM_THREADS": "1", PAUSE_VARIABLE: point}
    proc = subprocess.Popen(
        [sys.executable, "-m", "genie_inr", *argv],
        stdin=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=cwd,
    )
    assert proc.stdin is not None and proc.stderr is not None
    watchdog = threading.Timer(HANG_GUARD_S, proc.kill)
    watchdog.start()
    try:
        before = []
        for line in proc.stderr:  # ends early only if the process exits (or the watchdog kills it)
            if line.rstrip("\n") == paused_line(point):
                break
            before.append(line)
        else:
            raise AssertionError(f"{argv[0]} did not reach its pause point (exit {proc.wait()}): {''.join(before)}")
        seen = at_pause() if at_pause is not None else None
        proc.send_signal(signal.SIGTERM)
        proc.stdin.close()  # the signal is pending before the pause ends
        err = "".join(before) + proc.stderr.read()
        return proc.wait(), err, seen
    finally:
        watchdog.cancel()
        if proc.poll() is None:
            proc.kill()
            proc.wait()
