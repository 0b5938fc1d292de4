"""``torch.compile`` of the training forward, falling back to the eager forward wherever compiling fails.

Compiling is lazy: ``torch.compile`` returns at once and the work (tracing, code generation, a C++
compiler for inductor's CPU kernels) happens at the first call, which is also where a missing compiler, an
unsupported Python or an operator inductor cannot lower raises, and the backward graph is compiled at the
first backward pass. :class:`CompiledForward` makes the first call, and one backward pass of it (with
``torch.autograd.grad``, which leaves the parameters' ``.grad`` alone), inside a ``try``; any exception
logs one warning and every later call runs the eager forward, so a fit never fails for want of a compiler.
The seconds the first call took are kept (``compile_seconds``), so a caller can report them with the fit's.

Compiling costs tens of seconds before the first step on a CPU, more than short fits save, so the presets
leave it off (``FitConfig.forward``; docs/benchmarks.md has the measurements).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence

import torch

log = logging.getLogger(__name__)

Forward = Callable[[torch.Tensor], torch.Tensor]


def torch_compile(forward: Forward) -> Forward:
    """Return ``torch.compile(forward)``; separate so that tests can make compiling fail."""
    return torch.compile(forward, dynamic=False)


class CompiledForward:
    """Call ``torch.compile(eager)``, or ``eager`` itself once compiling or the first compiled call failed."""

    def __init__(self, eager: Forward, parameters: Sequence[torch.Tensor]) -> None:
        self.eager = eager
        self.parameters = [p for p in parameters if p.requires_grad]
        self.compiled: Forward | None = None
        self.failure: str | None = None
        self.compile_seconds = 0.0
        self._first = True
        try:
            self.compiled = torch_compile(eager)
        except Exception as exc:  # noqa: BLE001 - any failure to compile means: run eagerly
            self._fall_back(exc)

    @property
    def active(self) -> str:
        """``compiled`` while the compiled forward runs, ``eager`` after a fallback."""
        return "compiled" if self.compiled is not None else "eager"

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        if self.compiled is None:
            return self.eager(x)
        if not self._first:
            return self.compiled(x)
        t0 = time.perf_counter()
        try:
            out = self.compiled(x)
            if torch.is_grad_enabled() and self.parameters:
                torch.autograd.grad(out.sum(), self.parameters, retain_graph=True, allow_unused=True)
        except Exception as exc:  # noqa: BLE001 - the first call is where inductor's errors surface
            self._fall_back(exc)
            return self.eager(x)
        finally:
            self.compile_seconds = time.perf_counter() - t0
        self._first = False
        return out

    def _fall_back(self, exc: BaseException) -> None:
        self.compiled = None
        first_line = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        self.failure = f"{type(exc).__name__}: {first_line}"
        log.warning("torch.compile of the training forward failed (%s); training with the eager forward", self.failure)
