"""Outputs that commit together: a command writes all of its files, or none of them.

Inside :func:`output_transaction`, every :func:`~genie_inr.io.atomic_output_path` write (checkpoints,
meshes, pictures, JSON) is staged: its temporary sibling is written and synced, but not renamed. When
the block ends normally, every staged file is renamed onto its target, in the order written, with the
interrupting signals held back (so Ctrl-C or SIGTERM cannot stop it half-way). When the block raises
(a refused input, a failed write, an interruption), every staged temporary file is removed and the
targets are left as they were: a ``--json`` that cannot be written leaves no checkpoint or mesh behind.

Writing the same target twice in one transaction keeps the last version. A file written in the block
cannot be read back before the block ends (it is not there yet): commands stage only their final outputs.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from genie_inr.errors import GenieInputError
from genie_inr.io.output_paths import check_not_protected
from genie_inr.signal_hold import signals_held


@dataclass
class _Transaction:
    staged: dict[Path, tuple[Path, Path]] = field(default_factory=dict)
    """Resolved target -> (temporary file, target as given), in the order first written."""


_current: contextvars.ContextVar[_Transaction | None] = contextvars.ContextVar(
    "genie_inr_output_transaction", default=None
)


def stage_output(tmp: Path, out: Path) -> bool:
    """Stage the written temporary file ``tmp`` for ``out`` in the running transaction; False if there is none.

    Called by :func:`~genie_inr.io.atomic_output_path` once ``tmp`` is complete and synced.
    """
    transaction = _current.get()
    if transaction is None:
        return False
    key = Path(os.path.abspath(out))
    earlier = transaction.staged.pop(key, None)
    if earlier is not None and earlier[0] != tmp:
        earlier[0].unlink(missing_ok=True)
    transaction.staged[key] = (tmp, out)
    return True


def _discard(transaction: _Transaction) -> None:
    for tmp, _ in transaction.staged.values():
        tmp.unlink(missing_ok=True)
    transaction.staged.clear()


def _commit(transaction: _Transaction) -> None:
    with signals_held():
        try:
            for _, out in transaction.staged.values():
                check_not_protected(out)
            for key, (tmp, out) in list(transaction.staged.items()):
                try:
                    os.replace(tmp, out)
                except OSError as exc:
                    raise GenieInputError(f"cannot write {out}: {exc.strerror or exc}") from exc
                del transaction.staged[key]
        finally:
            _discard(transaction)


@contextlib.contextmanager
def output_transaction() -> Iterator[None]:
    """While the block runs, stage every atomic write; rename them all when it ends, or remove them all if it raises.

    A transaction inside another joins it: the outermost one commits.

    Raises
    ------
    GenieInputError
        If a rename fails at the commit (the target's folder vanished, say): the files not yet renamed
        are removed; the ones before it stay renamed.
    """
    if _current.get() is not None:
        yield
        return
    transaction = _Transaction()
    token = _current.set(transaction)
    try:
        yield
    except BaseException:
        _current.reset(token)
        _discard(transaction)
        raise
    _current.reset(token)
    _commit(transaction)
