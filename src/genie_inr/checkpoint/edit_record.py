"""The record of one edit, as a checkpoint stores it in ``edits``, and the ``--json`` report that repeats it.

Every tool that writes an edited checkpoint (``genie-inr edit``, its ``--points`` edit, the viewer and a
design space) builds its record with :func:`edit_record`, so every record has the same keys, in this
order, with ``None`` where a key does not apply:

- ``tool``: which tool made the edit, one of :data:`EDIT_TOOLS`;
- ``head``: the edited head;
- ``target``: what the edit moved toward, in words;
- ``sampling``, ``n``, ``seed``: the Gram's sample distribution (:func:`genie_inr.sampling.parse_distribution`
  syntax, or where the points came from), its number of points and its seed;
- ``bias``: whether the last layer's bias was a parameter of the edit;
- ``ridge``, ``ridge_scale``, ``method``: the closed-form solve (:mod:`genie_inr.edit.ridge_solver`);
- ``diagnostics``: what the solve reports (its ``to_dict()``), or None without a solve;
- ``warnings``: the edit's warnings, one line each.

The tool's own fields (a drag's handles, the design coordinates, the sliders) follow these; each key
above is a named argument of :func:`edit_record`, so a tool's field cannot replace it. :func:`edit_report`
is the ``--json`` file of a command that wrote the checkpoint: the record plus the output's path, its
SHA-256 and the command's wall time.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from genie_inr.checkpoint.safetensors_file import Checkpoint
from genie_inr.model import LastLayerModel

#: The tools that record edits.
EDIT_TOOLS = ("edit", "edit --points", "view", "design space")
#: The keys every edit record holds, in order.
RECORD_KEYS = (
    "tool",
    "head",
    "target",
    "sampling",
    "n",
    "seed",
    "bias",
    "ridge",
    "ridge_scale",
    "method",
    "diagnostics",
    "warnings",
)


def edit_record(
    *,
    tool: str,
    head: int,
    target: str,
    sampling: str | None = None,
    n: int | None = None,
    seed: int | None = None,
    bias: bool = True,
    ridge: float | None = None,
    ridge_scale: str | None = None,
    method: str | None = None,
    diagnostics: Mapping[str, Any] | None = None,
    warnings: Sequence[str] = (),
    **details: Any,
) -> dict[str, Any]:
    """Return the record of one edit: the keys of :data:`RECORD_KEYS`, in order, then the tool's ``details``.

    Examples
    --------
    >>> record = edit_record(tool="view", head=0, target="sliders", modes={"3": 0.02})
    >>> list(record)[:3], record["diagnostics"], record["modes"]
    (['tool', 'head', 'target'], None, {'3': 0.02})
    """
    if tool not in EDIT_TOOLS:
        raise ValueError(f"unknown edit tool '{tool}': one of {', '.join(EDIT_TOOLS)}")
    record: dict[str, Any] = {
        "tool": tool,
        "head": int(head),
        "target": str(target),
        "sampling": sampling,
        "n": None if n is None else int(n),
        "seed": None if seed is None else int(seed),
        "bias": bool(bias),
        "ridge": None if ridge is None else float(ridge),
        "ridge_scale": ridge_scale,
        "method": method,
        "diagnostics": None if diagnostics is None else dict(diagnostics),
        "warnings": [str(w) for w in warnings],
    }
    record.update(details)
    return record


def checkpoint_with_edits(
    model: LastLayerModel, records: Sequence[Mapping[str, Any]], base: Checkpoint | None = None
) -> Checkpoint:
    """Return a checkpoint of ``model`` with ``base``'s frame, head names and training, its edits plus ``records``.

    Without a ``base`` the checkpoint has the identity frame, default head names and only ``records``.
    """
    new = [dict(r) for r in records]
    if base is None:
        return Checkpoint(model, edits=new)
    return Checkpoint(model, base.normalization, list(base.head_names), dict(base.training), "", base.edits + new)


def edit_report(record: Mapping[str, Any], output: str, output_sha256: str, seconds_command: float) -> dict[str, Any]:
    """Return the ``--json`` report of a command that wrote an edited checkpoint: the record as stored, and the file.

    ``output`` is the checkpoint's path and ``output_sha256`` the SHA-256 of its bytes
    (:func:`~genie_inr.checkpoint.save_checkpoint_with_sha256`); ``seconds_command`` is the command's wall time.
    """
    return {"output": str(output), "output_sha256": output_sha256, **record, "seconds_command": seconds_command}
