"""The fit's progress line: steps, loss, the held-out surface error at the last check, and the time left.

One tqdm line (on rank 0, when asked for), for example::

    fit 900/3000 steps [00:21], loss 1.2e-05, surface 1.4e-03 at 750 (stops at 5.0e-04), ETA 00:50

The time left counts work, not steps: the points still to be drawn (a coarse-to-fine schedule's later
steps draw more) at the rate of points per second so far. With early stopping it is an upper bound,
reached only if the held-out surface error never gets to its target. Every check is also logged
(``logging.INFO``), for runs without a terminal.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from tqdm.auto import tqdm

log = logging.getLogger(__name__)

#: Steps between updates of the loss shown.
LOSS_EVERY = 50
BAR_FORMAT = "{desc} {n_fmt}/{total_fmt} steps [{elapsed}]{postfix}"


class FitProgress:
    """The progress line of one fit; call :meth:`step` after every step and :meth:`checked` after every check.

    Parameters
    ----------
    steps : the step budget.
    enabled : whether to show the line.
    stop_at : the held-out surface error at which the fit stops early, if any.
    batch_at : the points step s draws (``FitConfig.batch_at``), for the time left; default one per step.
    """

    def __init__(
        self,
        steps: int,
        enabled: bool,
        stop_at: float | None = None,
        batch_at: Callable[[int], int] | None = None,
    ) -> None:
        self.steps = steps
        self.stop_at = stop_at
        self.loss = float("nan")
        self.surface = ""
        sizes = np.array([batch_at(s) if batch_at else 1 for s in range(steps)], dtype=np.float64)
        self.work_left = np.cumsum(sizes[::-1])[::-1]  # work_left[s]: points of steps s, s + 1, ...
        self.start = time.perf_counter()
        self.bar = tqdm(
            total=steps, desc="fit", disable=not enabled, dynamic_ncols=True, mininterval=0.5, bar_format=BAR_FORMAT
        )

    def seconds_left(self, step: int) -> float:
        """Return the time left after step ``step`` (0-based): the work still to do at the rate so far."""
        done = self.work_left[0] - (self.work_left[step + 1] if step + 1 < self.steps else 0.0)
        left = self.work_left[step + 1] if step + 1 < self.steps else 0.0
        return (time.perf_counter() - self.start) * left / max(done, 1.0)

    def step(self, step: int, loss: float) -> None:
        """Count step ``step`` (0-based), whose loss was ``loss``."""
        self.bar.update(1)
        if step % LOSS_EVERY == 0:
            self.loss = loss
            self._show(step)

    def checked(self, step: int, errors: NDArray[np.float64]) -> None:
        """Show the held-out surface errors (K,) measured after step ``step`` (the worst head's)."""
        self.surface = f"surface {float(np.max(errors)):.1e} at {step + 1}"
        if self.stop_at:
            self.surface += f" (stops at {self.stop_at:.1e})"
        log.info("fit: step %d, loss %.3e, held-out surface error %s", step + 1, self.loss, np.array2string(errors))
        self._show(step)

    def close(self) -> None:
        """End the line."""
        self.bar.close()

    def _show(self, step: int) -> None:
        parts = [f"loss {self.loss:.1e}"]
        if self.surface:
            parts.append(self.surface)
        parts.append(f"ETA {self.bar.format_interval(self.seconds_left(step))}")
        self.bar.set_postfix_str(", ".join(parts), refresh=False)
