"""A safetensors file's header, read and checked without loading any tensor.

Layout: 8 bytes little-endian header length n, n bytes of JSON ``{"__metadata__": {str: str},
name: {"dtype", "shape", "data_offsets": [begin, end]}, ...}``, then the tensor bytes. Reading
the header costs at most the file's size; what it promises (shapes, offsets) is checked against
the file's size, so a crafted file cannot ask for more memory than it holds.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

from genie_inr.errors import GenieInputError
from genie_inr.io.regular_files import open_regular_file

#: Bytes per element of the dtypes a genie-inr checkpoint may hold (floating point only).
FLOAT_DTYPES = {"F64": 8, "F32": 4, "F16": 2, "BF16": 2}
#: Bytes per element of every safetensors dtype, to check the offsets of any tensor.
DTYPE_SIZES = {
    **FLOAT_DTYPES,
    "I64": 8,
    "I32": 4,
    "I16": 2,
    "I8": 1,
    "U8": 1,
    "BOOL": 1,
    "U16": 2,
    "U32": 4,
    "U64": 8,
    "F8_E4M3": 1,
    "F8_E5M2": 1,
}


@dataclass(frozen=True)
class SafetensorsHeader:
    """What a safetensors header says: string metadata and, per tensor, its dtype and shape."""

    metadata: dict[str, str]
    dtypes: dict[str, str]
    shapes: dict[str, tuple[int, ...]]

    @property
    def size_bound(self) -> int:
        """The largest of the number of tensors and any tensor dimension: no honest config field exceeds it."""
        dims = [d for shape in self.shapes.values() for d in shape]
        return max([len(self.shapes), *dims])


def read_safetensors_header(path: str | Path) -> SafetensorsHeader:
    """Return the header of the safetensors file at ``path``, checked against the file's size.

    Raises
    ------
    GenieInputError
        If the path is not a regular file (a FIFO or a device is refused before it is opened, and never
        read), the file is shorter than its header says, the header is not the JSON object of the format,
        or a tensor's shape, dtype or byte range does not fit the file.
    """
    p = Path(path)
    with open_regular_file(p, "checkpoint file") as handle:
        size = os.fstat(handle.fileno()).st_size
        head = handle.read(8)
        if len(head) < 8:
            raise GenieInputError(f"not a safetensors file (shorter than 8 bytes): {p}")
        n = int.from_bytes(head, "little")
        if n > size - 8:
            raise GenieInputError(f"not a safetensors file (header length {n} exceeds the file's {size} bytes): {p}")
        raw = handle.read(n)
    try:
        header = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise GenieInputError(f"not a safetensors file (header is not JSON): {p}") from exc
    if not isinstance(header, dict):
        raise GenieInputError(f"not a safetensors file (header is not a JSON object): {p}")
    metadata = header.pop("__metadata__", None) or {}
    if not isinstance(metadata, dict) or not all(isinstance(v, str) for v in metadata.values()):
        raise GenieInputError(f"safetensors metadata must map names to strings: {p}")
    data_size = size - 8 - n
    dtypes: dict[str, str] = {}
    shapes: dict[str, tuple[int, ...]] = {}
    for name, info in header.items():
        label = f"tensor '{name[:60]}' in {p}"
        if not isinstance(info, dict):
            raise GenieInputError(f"{label}: header entry is not an object")
        dtype, shape, offsets = info.get("dtype"), info.get("shape"), info.get("data_offsets")
        if dtype not in DTYPE_SIZES:
            raise GenieInputError(f"{label}: unknown dtype {str(dtype)[:20]}")
        if not (
            isinstance(shape, list) and all(isinstance(d, int) and not isinstance(d, bool) and d >= 0 for d in shape)
        ):
            raise GenieInputError(f"{label}: shape must be a list of non-negative integers")
        if not (
            isinstance(offsets, list)
            and len(offsets) == 2
            and all(isinstance(o, int) for o in offsets)
            and 0 <= offsets[0] <= offsets[1] <= data_size
        ):
            raise GenieInputError(f"{label}: byte range lies outside the file")
        if (offsets[1] - offsets[0]) != math.prod(shape) * DTYPE_SIZES[dtype]:
            raise GenieInputError(f"{label}: byte range does not match shape {shape} of {dtype}")
        dtypes[name] = dtype
        shapes[name] = tuple(shape)
    return SafetensorsHeader(metadata, dtypes, shapes)
