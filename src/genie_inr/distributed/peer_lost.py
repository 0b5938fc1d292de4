"""The error of a rank whose peer stopped: its own module, so the CLI catches it without importing torch."""

from __future__ import annotations


class PeerLostError(RuntimeError):
    """Another rank stopped (crashed, was killed, or timed out) while this one waited on it."""

    @classmethod
    def during(cls, what: str, rank: int, exc: BaseException) -> PeerLostError:
        """Return the error for rank ``rank`` losing a peer during ``what``, with the backend's first sentence."""
        return cls(f"rank {rank}: a peer rank stopped or timed out during {what} ({_first_sentence(exc)})")


def _first_sentence(exc: BaseException) -> str:
    """Return the first sentence of the backend's message, at most 200 characters, on one line."""
    lines = str(exc).strip().splitlines()
    text = lines[0] if lines else type(exc).__name__
    return text.split(". ")[0][:200]
