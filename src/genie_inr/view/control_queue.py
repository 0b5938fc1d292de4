"""The browser's control events, run in order on one thread, a control's burst of moves reduced to its latest.

A slider dragged in the page sends a value for every mouse move, and a handle drag a pose; each costs a
re-mesh of tens of milliseconds. viser hands every event to a thread pool, so without this queue the moves
wait on the editor's lock one after another and the page shows positions the mouse left long ago. Here a
move that arrives while the previous one is being meshed replaces that control's waiting move, so the next
mesh shows where the mouse is now. Events of other controls (a button, another slider) keep their place:
only consecutive requests of one control are merged, so "move, commit" never commits before the move.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable, Hashable
from typing import Any

Request = tuple[Hashable | None, Callable[..., Any], tuple[Any, ...]]


class ControlQueue:
    """A worker thread that runs submitted actions in order, keeping only the latest of consecutive same-key ones.

    Parameters
    ----------
    run : callable
        Called on the worker thread as ``run(action, *args)`` for each request (it should catch what the
        action raises: an escaping exception ends the worker).
    name : str
        The worker thread's name.
    """

    def __init__(self, run: Callable[..., Any], name: str = "genie-inr-controls") -> None:
        self._run = run
        self._requests: deque[Request] = deque()
        self._changed = threading.Condition()
        self._busy = False
        self._stopping = False
        self.merged = 0
        """How many requests were replaced by a later one of the same control before they ran."""
        self._thread = threading.Thread(target=self._serve, name=name, daemon=True)
        self._thread.start()

    def submit(self, key: Hashable | None, action: Callable[..., Any], *args: Any) -> None:
        """Queue ``action(*args)``, replacing the last waiting request if it has the same ``key`` (None: never)."""
        with self._changed:
            if self._stopping:
                return
            if key is not None and self._requests and self._requests[-1][0] == key:
                self._requests[-1] = (key, action, args)
                self.merged += 1
            else:
                self._requests.append((key, action, args))
            self._changed.notify_all()

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Wait until every submitted request has run; return False on timeout."""
        with self._changed:
            return self._changed.wait_for(lambda: not self._requests and not self._busy, timeout)

    @property
    def alive(self) -> bool:
        """Whether the worker thread still runs."""
        return self._thread.is_alive()

    def stop(self, timeout: float = 30.0) -> None:
        """Drop waiting requests and refuse new ones; wait (at most ``timeout`` s) for the running one to end."""
        with self._changed:
            self._stopping = True
            self._requests.clear()
            self._changed.notify_all()
        if self._thread is not threading.current_thread():
            self._thread.join(timeout)

    def _serve(self) -> None:
        while True:
            with self._changed:
                while not self._requests and not self._stopping:
                    self._changed.wait()
                if self._stopping:
                    return
                _, action, args = self._requests.popleft()
                self._busy = True
            try:
                self._run(action, *args)
            finally:
                with self._changed:
                    self._busy = False
                    self._changed.notify_all()
