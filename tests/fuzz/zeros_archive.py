"""An honest ``.npz`` of gigabytes of zeros in a few megabytes, written in well under a second.

``np.savez_compressed`` of 4 GB of zeros needs the 4 GB in memory and a minute of deflate. Here every member is
deflated chunk by chunk with a full flush between chunks: after a full flush the compressor starts afresh, so
all chunks of zeros compress to the same bytes, computed once and repeated. The CRC-32 of the data is combined
from the CRC of one chunk (zlib's ``crc32_combine``, in Python) instead of computed over gigabytes. The result
is a valid zip that ``zipfile`` and ``np.load`` read back (checked on a small archive in
``test_fuzz_special_files.py``).
"""

from __future__ import annotations

import io
import struct
import zlib
from pathlib import Path

import numpy as np

CHUNK = 1 << 20


def _gf2_times(matrix: list[int], vector: int) -> int:
    total, i = 0, 0
    while vector:
        if vector & 1:
            total ^= matrix[i]
        vector >>= 1
        i += 1
    return total


def _gf2_square(matrix: list[int]) -> list[int]:
    return [_gf2_times(matrix, matrix[n]) for n in range(32)]


def crc32_combine(crc1: int, crc2: int, len2: int) -> int:
    """Return the CRC-32 of A + B from crc(A), crc(B) and len(B) (zlib's algorithm)."""
    if len2 <= 0:
        return crc1
    odd = [0xEDB88320] + [1 << n for n in range(31)]  # the operator for one zero bit
    even = _gf2_square(odd)  # two zero bits
    odd = _gf2_square(even)  # four zero bits
    while True:
        even = _gf2_square(odd)
        if len2 & 1:
            crc1 = _gf2_times(even, crc1)
        len2 >>= 1
        if not len2:
            break
        odd = _gf2_square(even)
        if len2 & 1:
            crc1 = _gf2_times(odd, crc1)
        len2 >>= 1
        if not len2:
            break
    return crc1 ^ crc2


def _zeros_crc(n: int) -> int:
    """The CRC-32 of n zero bytes, by doubling from one chunk."""
    crc, power, power_len = 0, zlib.crc32(bytes(CHUNK)), CHUNK
    chunks, rest = divmod(n, CHUNK)
    while chunks:
        if chunks & 1:
            crc = crc32_combine(crc, power, power_len)
        power, power_len = crc32_combine(power, power, power_len), 2 * power_len
        chunks >>= 1
    return crc32_combine(crc, zlib.crc32(bytes(rest)), rest)


def _member(shape: tuple[int, ...]) -> tuple[bytes, int, int]:
    """Return (deflated bytes, CRC-32, size) of the .npy file of float64 zeros of ``shape``."""
    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(buffer, {"descr": "<f8", "fortran_order": False, "shape": shape})
    header = buffer.getvalue()
    n = 8 * int(np.prod(shape))
    deflate = zlib.compressobj(9, zlib.DEFLATED, -15)
    head = deflate.compress(header) + deflate.flush(zlib.Z_FULL_FLUSH)
    chunk = deflate.compress(bytes(CHUNK)) + deflate.flush(zlib.Z_FULL_FLUSH)
    rest = deflate.compress(bytes(n % CHUNK)) + deflate.flush(zlib.Z_FULL_FLUSH)
    data = b"".join([head, chunk * (n // CHUNK), rest, deflate.flush(zlib.Z_FINISH)])
    return data, crc32_combine(zlib.crc32(header), _zeros_crc(n), n), len(header) + n


def write_zeros_archive(path: Path, members: dict[str, tuple[int, ...]]) -> Path:
    """Write an .npz whose members (name -> shape) are float64 zeros, deflated; each member under 4 GiB."""
    local, central, offset = [], [], 0
    for name, shape in members.items():
        data, crc, size = _member(shape)
        if size >= 1 << 32:
            raise ValueError(f"member {name} of {size} bytes needs zip64, which this writer does not do")
        filename = (name + ".npy").encode()
        fields = struct.pack("<HHHHHIII", 20, 0, 8, 0, 33, crc, len(data), size)  # 1980-01-01 00:00
        record = b"PK\x03\x04" + fields + struct.pack("<HH", len(filename), 0) + filename
        central.append(
            b"PK\x01\x02"
            + struct.pack("<H", 20)
            + fields
            + struct.pack("<HHHHHII", len(filename), 0, 0, 0, 0, 0, offset)
            + filename
        )
        local.append(record + data)
        offset += len(record) + len(data)
    directory = b"".join(central)
    end = b"PK\x05\x06" + struct.pack("<HHHHIIH", 0, 0, len(central), len(central), len(directory), offset, 0)
    path.write_bytes(b"".join(local) + directory + end)
    return path
