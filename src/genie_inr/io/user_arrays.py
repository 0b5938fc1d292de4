"""Arrays from user ``.npy`` and ``.npz`` files, their declared shapes and dtypes checked before any data is read.

A ``.npy`` file starts with a header that declares the array's dtype and shape; an ``.npz`` is a zip of
such files, usually compressed, so 4 GB of zeros fit in 4 MB. :func:`open_user_arrays` reads only the
headers (a few hundred bytes of each member, decompressed), and refuses before anything else is read:

- a dtype that is not real numbers (complex, text, Python objects, booleans, records, dates);
- a declared size larger than the data the file holds (the member's size in the zip directory, or
  the bytes after the header of a ``.npy``), more than ``MAX_ARRAY_ELEMENTS`` elements, or more memory
  than this process has (the array, and its float64 copy unless it is float64);

and a caller checks the declared shapes (lengths that must agree, a count against a budget) before it
asks for the data. Nothing is ever unpickled (``allow_pickle=False``).

Examples
--------
>>> import tempfile, numpy as np
>>> from pathlib import Path
>>> path = Path(tempfile.mkdtemp()) / "y.npz"
>>> np.savez_compressed(path, points=np.zeros((5, 3)), y=np.ones(5, dtype=np.float32))
>>> with open_user_arrays(path, "y file") as arrays:
...     arrays.shape("points"), arrays.load("y").dtype.name
((5, 3), 'float64')
"""

from __future__ import annotations

import math
import os
import zipfile
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, BinaryIO

import numpy as np
from numpy.typing import NDArray

from genie_inr.errors import GenieInputError
from genie_inr.io.regular_files import open_regular_file
from genie_inr.memory import available_memory_bytes, format_bytes

#: Most elements one user array may declare: 10**9 points (the most any count option accepts,
#: ``genie_inr.cli.validation.MAX_COUNT``) of up to six columns (points with normals).
MAX_ARRAY_ELEMENTS = 6 * 10**9
#: The name under which a ``.npy`` file's one array is known (``np.savez`` names positional arrays so too).
NPY_ARRAY = "arr_0"

_ZIP_MAGIC = b"PK\x03\x04"
_REFUSED_KINDS = {
    "c": "complex numbers",
    "U": "text",
    "S": "bytes",
    "O": "Python objects",
    "b": "booleans",
    "V": "records",
    "M": "dates",
    "m": "time spans",
}


@dataclass(frozen=True)
class DeclaredArray:
    """What a ``.npy`` header declares: shape, dtype and memory order, and how many data bytes follow it."""

    shape: tuple[int, ...]
    dtype: np.dtype
    fortran_order: bool
    data_bytes: int

    @property
    def count(self) -> int:
        """The number of elements the shape declares."""
        return math.prod(self.shape)


def _read_header(fp: IO[bytes], size: int, label: str) -> DeclaredArray:
    """Read the ``.npy`` header at ``fp`` (``size`` bytes in all) and check what it declares against ``size``."""
    try:
        version = np.lib.format.read_magic(fp)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(fp)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(fp)
        else:  # 3.0 only adds UTF-8 field names of records, which are refused anyway
            raise ValueError(f"unsupported .npy format version {version[0]}.{version[1]}")
    except (ValueError, OSError, EOFError, SyntaxError, TypeError, zipfile.BadZipFile, zlib.error) as exc:
        raise GenieInputError(f"{label}: not a NumPy array file ({str(exc)[:80]})") from None
    if dtype.hasobject or dtype.kind in _REFUSED_KINDS:
        kind = "Python objects" if dtype.hasobject else _REFUSED_KINDS[dtype.kind]
        raise GenieInputError(f"{label} holds {kind} ({str(dtype)[:40]}), not real numbers")
    declared = DeclaredArray(tuple(int(d) for d in shape), dtype, bool(fortran), size - fp.tell())
    if declared.count > MAX_ARRAY_ELEMENTS:
        raise GenieInputError(
            f"{label} declares shape {declared.shape}: more than the {MAX_ARRAY_ELEMENTS:.0e} elements allowed"
        )
    needed = declared.count * dtype.itemsize
    if needed > declared.data_bytes:
        raise GenieInputError(
            f"{label} declares shape {declared.shape} of {dtype} ({needed} bytes) but holds {declared.data_bytes}"
        )
    total = needed + (0 if dtype == np.float64 else declared.count * 8)  # as stored, and its float64 copy
    available = available_memory_bytes()
    if total > available:
        raise GenieInputError(
            f"{label} declares shape {declared.shape} of {dtype}, which needs about "
            f"{format_bytes(total)} of memory, more than the {format_bytes(available)} available"
        )
    return declared


class UserArrays:
    """The arrays of one open ``.npy`` or ``.npz`` file; use :func:`open_user_arrays`.

    ``names`` lists the arrays (``("arr_0",)`` for a ``.npy``); :meth:`shape` returns a declared shape
    after checking its header, :meth:`load` the data as float64.
    """

    def __init__(self, handle: BinaryIO, path: Path, what: str) -> None:
        self.path, self.what = path, what
        self._handle = handle
        self._size = os.fstat(handle.fileno()).st_size
        self._declared: dict[str, DeclaredArray] = {}
        self._zip: zipfile.ZipFile | None = None
        if handle.read(4) == _ZIP_MAGIC:
            handle.seek(0)
            try:
                self._zip = zipfile.ZipFile(handle)
            except (zipfile.BadZipFile, ValueError, OSError, EOFError) as exc:
                raise GenieInputError(f"{what} {path}: not an .npz archive ({str(exc)[:80]})") from None
            members = [m.filename for m in self._zip.infolist() if m.filename.endswith(".npy")]
            self.names = tuple(m[: -len(".npy")] for m in members)
        else:
            handle.seek(0)
            self.names = (NPY_ARRAY,)
        self.is_archive = self._zip is not None

    def _label(self, name: str) -> str:
        return f"array '{name[:40]}' in {self.what} {self.path}" if self.is_archive else f"{self.what} {self.path}"

    def declared(self, name: str) -> DeclaredArray:
        """Return the checked header of array ``name``; only its header is read (decompressed, if need be)."""
        if name not in self.names:
            raise GenieInputError(f"{self.what} {self.path} has no array '{name[:40]}' (it holds {self._listed()})")
        if name not in self._declared:
            if self._zip is None:
                self._handle.seek(0)
                self._declared[name] = _read_header(self._handle, self._size, self._label(name))
            else:
                info = self._zip.getinfo(name + ".npy")
                try:
                    with self._zip.open(info) as member:
                        self._declared[name] = _read_header(member, info.file_size, self._label(name))
                except (zipfile.BadZipFile, NotImplementedError, OSError, EOFError, zlib.error) as exc:
                    raise GenieInputError(f"{self._label(name)}: unreadable ({str(exc)[:80]})") from None
        return self._declared[name]

    def _listed(self) -> str:
        shown = ", ".join(repr(n[:40]) for n in self.names[:8])
        return (shown + ", ..." if len(self.names) > 8 else shown) or "no arrays"

    def shape(self, name: str = NPY_ARRAY) -> tuple[int, ...]:
        """Return the shape array ``name`` declares (checked: real numbers, data present, fits in memory)."""
        return self.declared(name).shape

    def load(self, name: str = NPY_ARRAY) -> NDArray[np.float64]:
        """Return array ``name`` as float64 (of its declared shape); its header is checked first."""
        self.declared(name)
        try:
            if self._zip is None:
                self._handle.seek(0)
                data = np.lib.format.read_array(self._handle, allow_pickle=False)
            else:
                with self._zip.open(name + ".npy") as member:
                    data = np.lib.format.read_array(member, allow_pickle=False)
        except (ValueError, OSError, EOFError, zipfile.BadZipFile, NotImplementedError, zlib.error) as exc:
            raise GenieInputError(f"{self._label(name)}: unreadable ({str(exc)[:80]})") from None
        return np.asarray(data, dtype=np.float64)

    def close(self) -> None:
        """Close the file."""
        if self._zip is not None:
            self._zip.close()
        self._handle.close()


@contextmanager
def open_user_arrays(path: str | os.PathLike[str], what: str) -> Iterator[UserArrays]:
    """Open a user's ``.npy`` or ``.npz`` file (told apart by content) to read declared shapes, then data.

    Parameters
    ----------
    path : the file; it must be a regular file (:func:`genie_inr.io.require_regular_file`).
    what : what the file is, for messages (``"y file"``, ``"--fix-points"``).

    Raises
    ------
    GenieInputError
        If the file is missing or not a regular file, is neither format, or (when an array is asked for)
        lacks it or its header declares other than real numbers, more data than the file holds, or more
        memory than is available. Every message names the file (and the array, in an archive).
    """
    handle = open_regular_file(path, what)
    try:
        arrays = UserArrays(handle, Path(path), what)
    except BaseException:
        handle.close()
        raise
    try:
        yield arrays
    finally:
        arrays.close()


def load_user_array(
    path: str | os.PathLike[str], what: str, ndim: int, columns: tuple[int, ...] | None = None
) -> NDArray[np.float64]:
    """Return the one array of a user ``.npy`` file as float64, its shape checked from the header first.

    Parameters
    ----------
    path : the ``.npy`` file.
    what : what it is, for messages.
    ndim : the number of dimensions it must have.
    columns : the accepted sizes of its last dimension (``(3, 6)``: points, or points with normals);
        None accepts any.

    Raises
    ------
    GenieInputError
        As :func:`open_user_arrays`, and if the file is an archive or the declared shape is not of
        ``ndim`` dimensions with one of ``columns`` columns.
    """
    with open_user_arrays(path, what) as arrays:
        if arrays.is_archive:
            raise GenieInputError(f"{what} {path} is an .npz archive; give a .npy file of one array")
        shape = arrays.shape()
        if len(shape) != ndim or (columns is not None and shape[-1] not in columns):
            want = f"({', '.join(['n'] * (ndim - 1) + [' or '.join(map(str, columns))])})" if columns else f"{ndim}D"
            raise GenieInputError(f"{what} {path} must hold an array of shape {want}, got shape {shape}")
        return arrays.load()
