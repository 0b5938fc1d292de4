"""When a fit may stop before its last step: every head's held-out surface error is small enough.

The fit measures each head's held-out surface error (:mod:`genie_inr.training.surface_error`) every
``check_every`` steps. It stops at the first check where every head is at or below ``target``: an easy
shape (a sphere, a torus) gets there long before the step budget, a detailed one may never, and runs it
all. With ``patience`` > 0 it also stops once no head has improved its best error by the fraction
``min_improvement`` for ``patience`` checks in a row (off by default: under a decaying learning rate a
plateau early on is often followed by progress).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError


@dataclass
class EarlyStopping:
    """The stopping rule of the module docstring; feed it every check's errors with :meth:`stop_reason`.

    Examples
    --------
    >>> rule = EarlyStopping(target=1e-3)
    >>> rule.stop_reason(np.array([5e-3, 2e-4])) is None
    True
    >>> rule.stop_reason(np.array([8e-4, 2e-4]))
    'every head is within the held-out surface error 0.001'
    """

    target: float
    """Held-out surface error (mean |f| on the surface, normalized units) at or below which a head is done."""
    patience: int = 0
    """Checks without relative improvement ``min_improvement`` after which the fit stops; 0 never."""
    min_improvement: float = 0.01
    """Relative decrease of a head's best error that counts as progress."""
    best: NDArray[np.float64] | None = field(default=None, init=False)
    stale_checks: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if not self.target >= 0.0 or self.patience < 0 or not 0.0 <= self.min_improvement < 1.0:
            raise GenieInputError("early stopping needs target >= 0, patience >= 0 and 0 <= min_improvement < 1")

    def stop_reason(self, errors: NDArray[np.float64]) -> str | None:
        """Record one check's per-head errors (K,); return why the fit should stop now, or None."""
        errors = np.asarray(errors, dtype=np.float64)
        if np.all(errors <= self.target):
            return f"every head is within the held-out surface error {self.target:g}"
        if self.best is None:
            self.best = errors.copy()
            return None
        improved = errors < self.best * (1.0 - self.min_improvement)
        self.best = np.minimum(self.best, errors)
        self.stale_checks = 0 if improved.any() else self.stale_checks + 1
        if self.patience and self.stale_checks >= self.patience:
            return f"no head's held-out surface error improved by {self.min_improvement:.0%} in {self.patience} checks"
        return None
