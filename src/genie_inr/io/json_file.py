"""JSON outputs: always strict JSON (RFC 8259), written atomically.

JSON has no NaN or infinity (Python's ``json`` writes ``NaN`` and ``Infinity``, which strict parsers
refuse). Every JSON that genie-inr writes (``--json`` files, ``results.json``, ``metrics.json``,
``deformation.json``, the JSON metadata of checkpoints) goes through :func:`json_text`, which applies
one rule, :func:`strict_json_data`:

- a NaN or infinite number becomes ``null``, and the object that holds it gets a companion field
  ``<key>_nonfinite`` naming the value: ``"nan"``, ``"inf"`` or ``"-inf"``.
  ``{"condition_number": inf}`` is written ``{"condition_number": null, "condition_number_nonfinite": "inf"}``;
- in a list (at any depth) held by a key, the companion maps the index path of each such entry (indices
  joined by ``/``) to its name: ``{"eigenvalues": [1.0, nan, [2.0, -inf]]}`` is written
  ``{"eigenvalues": [1.0, null, [2.0, null]], "eigenvalues_nonfinite": {"1": "nan", "2/1": "-inf"}}``;
- an object inside a list carries its own companions; a non-finite number that no key holds (the whole
  document, or an entry of a top-level list) becomes ``null`` with no companion.

:func:`restore_nonfinite` undoes the rule for readers of genie-inr's own JSON (checkpoint metadata).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from genie_inr.io.atomic_file import atomic_output_path

#: Suffix of the companion field that names a non-finite number written as ``null``.
NONFINITE_SUFFIX = "_nonfinite"
_NONFINITE_VALUES = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


def _nonfinite_name(x: float) -> str:
    return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")


def _encode(value: Any, found: dict[str, str], path: str) -> Any:
    """Return ``value`` with non-finite numbers as None; record their index paths (below the nearest key)."""
    if isinstance(value, dict):
        return _encode_object(value)
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, list | tuple):
        return [_encode(v, found, f"{path}/{i}" if path else str(i)) for i, v in enumerate(value)]
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        x = float(value)
        if math.isfinite(x):
            return x
        found[path] = _nonfinite_name(x)
        return None
    return value


def _encode_object(obj: dict[Any, Any]) -> dict[Any, Any]:
    out: dict[Any, Any] = {}
    for key, value in obj.items():
        found: dict[str, str] = {}
        out[key] = _encode(value, found, "")
        if found:
            companion = f"{key}{NONFINITE_SUFFIX}"
            if companion in obj:
                raise ValueError(f"cannot write {key!r} as strict JSON: its companion field {companion!r} is taken")
            out[companion] = found[""] if "" in found else found
    return out


def strict_json_data(data: Any) -> Any:
    """Return a copy of ``data`` that strict JSON can hold: NaN and infinities as ``null`` plus a companion field.

    See the module docstring for the rule. Tuples and NumPy arrays become lists and NumPy scalars Python
    numbers; anything else is left for :func:`json.dumps` to write (or refuse).

    Raises
    ------
    ValueError
        If an object already has the companion field of one of its non-finite numbers.

    Examples
    --------
    >>> strict_json_data({"cond": float("inf"), "eta": 0.5})
    {'cond': None, 'cond_nonfinite': 'inf', 'eta': 0.5}
    >>> strict_json_data({"lam": [1.0, float("nan")]})
    {'lam': [1.0, None], 'lam_nonfinite': {'1': 'nan'}}
    """
    return _encode(data, {}, "")


def json_text(data: Any, indent: int | None = 2) -> str:
    """Return ``data`` as strict JSON text (:func:`strict_json_data`, then ``allow_nan=False``)."""
    return json.dumps(strict_json_data(data), indent=indent, allow_nan=False)


def _restore_in_list(items: list[Any], marks: dict[Any, Any]) -> bool:
    """Put the numbers that ``marks`` names back into ``items``; return False (changing nothing) if they do not fit."""
    places = []
    for path, name in marks.items():
        if name not in _NONFINITE_VALUES or not isinstance(path, str):
            return False
        *parents, last = path.split("/")
        holder: Any = items
        try:
            for step in parents:
                holder = holder[int(step)]
            index = int(last)
            if not isinstance(holder, list) or not 0 <= index < len(holder) or holder[index] is not None:
                return False
        except (ValueError, IndexError, TypeError):
            return False
        places.append((holder, index, _NONFINITE_VALUES[name]))
    for holder, index, number in places:
        holder[index] = number
    return True


def restore_nonfinite(data: Any) -> Any:
    """Return a copy of JSON ``data`` with the non-finite numbers that :func:`strict_json_data` wrote as null put back.

    A companion field is consumed when it fits its field (a name for a ``null``, index paths of ``null``
    entries for a list) and kept as an ordinary field otherwise, so nothing a file holds is lost. Data
    without companions (older files, whose ``NaN``/``Infinity`` Python's parser reads) comes back unchanged.

    >>> restore_nonfinite({"cond": None, "cond_nonfinite": "inf"})
    {'cond': inf}
    """
    if isinstance(data, list):
        return [restore_nonfinite(v) for v in data]
    if not isinstance(data, dict):
        return data
    out = {key: restore_nonfinite(value) for key, value in data.items()}
    for key in list(out):
        companion = f"{key}{NONFINITE_SUFFIX}"
        if key not in out or companion not in out:
            continue
        marks, value = out[companion], out[key]
        if isinstance(marks, str) and marks in _NONFINITE_VALUES and value is None:
            out[key] = _NONFINITE_VALUES[marks]
        elif not (isinstance(marks, dict) and isinstance(value, list) and _restore_in_list(value, marks)):
            continue
        del out[companion]
    return out


def write_json(path: str | os.PathLike[str], data: Any) -> Path:
    """Write ``data`` as indented strict JSON (:func:`json_text`) to ``path`` atomically. Return the path."""
    out = Path(path)
    text = json_text(data) + "\n"
    with atomic_output_path(out) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return out
