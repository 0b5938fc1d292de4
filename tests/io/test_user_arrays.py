"""User arrays (.npy, .npz): declared dtype, shape and size are judged from the headers, before any data is read.

The CLI regressions (``edit --points`` complex, ``--fix-points`` text, an ``--y`` archive of 3.9 GB of zeros in
4 MB) run in ``tests/fuzz/test_fuzz_special_files.py``, under a memory limit.
"""

from __future__ import annotations

import io
import os
import pickle
import zipfile
from pathlib import Path

import numpy as np
import pytest

from genie_inr.errors import GenieInputError
from genie_inr.io import MAX_ARRAY_ELEMENTS, load_user_array, open_user_arrays, user_arrays


def _npy_header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    """The bytes of a version 1.0 .npy header (magic included) declaring ``shape`` of ``descr``, without data."""
    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(buffer, {"descr": descr, "fortran_order": False, "shape": shape})
    return buffer.getvalue()


def test_arrays_come_back_as_float64_exactly(tmp_path):
    P = np.arange(15, dtype=np.float32).reshape(5, 3) / 7
    np.save(tmp_path / "p.npy", P)
    out = load_user_array(tmp_path / "p.npy", "points file", ndim=2, columns=(3, 6))
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, P.astype(np.float64))
    np.savez_compressed(tmp_path / "y.npz", points=P, y=np.arange(5, dtype=np.int16))
    with open_user_arrays(tmp_path / "y.npz", "y file") as arrays:
        assert arrays.is_archive and set(arrays.names) == {"points", "y"}
        assert (arrays.shape("points"), arrays.shape("y")) == ((5, 3), (5,))
        np.testing.assert_array_equal(arrays.load("y"), np.arange(5, dtype=np.float64))
    fortran = np.asfortranarray(np.arange(12.0).reshape(4, 3))
    np.save(tmp_path / "f.npy", fortran)
    np.testing.assert_array_equal(load_user_array(tmp_path / "f.npy", "points file", ndim=2), fortran)


@pytest.mark.parametrize(
    ("array", "kind"),
    [
        (np.ones((4, 3), dtype=np.complex128), "complex numbers"),
        (np.array([["1", "2", "3"]]), "text"),
        (np.array([[b"1", b"2", b"3"]]), "bytes"),
        (np.ones((4, 3), dtype=bool), "booleans"),
        (np.zeros(4, dtype=[("x", "<f8"), ("y", "<f8")]), "records"),
        (np.array(["2024-01-01"] * 3, dtype="datetime64[D]").reshape(1, 3), "dates"),
    ],
    ids=["complex", "text", "bytes", "bool", "records", "dates"],
)
@pytest.mark.parametrize("container", ["npy", "npz"])
def test_arrays_that_are_not_real_numbers_are_refused_by_their_dtype(tmp_path, array, kind, container):
    path = tmp_path / f"a.{container}"
    if container == "npy":
        np.save(path, array)
    else:
        np.savez_compressed(path, points=array)
    with pytest.raises(GenieInputError) as refused, open_user_arrays(path, "points file") as arrays:
        arrays.load(arrays.names[0])
    message = str(refused.value)
    assert f"holds {kind} (" in message and message.endswith("not real numbers") and str(path) in message


def test_an_object_array_is_refused_before_its_pickle_runs(tmp_path):
    marker = tmp_path / "pickle-ran"

    class Payload:
        def __reduce__(self):
            return (os.mkdir, (str(marker),))

    path = tmp_path / "evil.npy"
    path.write_bytes(_npy_header((1,), "|O") + pickle.dumps(Payload()))
    with pytest.raises(GenieInputError, match="holds Python objects"):
        load_user_array(path, "points file", ndim=1)
    assert not marker.exists()


def test_a_header_claiming_more_data_than_the_file_holds_is_refused(tmp_path):
    path = tmp_path / "liar.npy"
    path.write_bytes(_npy_header((10**6, 3)) + bytes(24))
    with pytest.raises(GenieInputError) as refused:
        load_user_array(path, "points file", ndim=2)
    assert str(refused.value) == (
        f"points file {path} declares shape (1000000, 3) of float64 (24000000 bytes) but holds 24"
    )
    archive = tmp_path / "liar.npz"
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("points.npy", _npy_header((10**6, 3)) + bytes(24))
    with pytest.raises(GenieInputError, match=r"array 'points' in y file .*liar.npz declares shape .* but holds 24$"):
        with open_user_arrays(archive, "y file") as arrays:
            arrays.shape("points")


def test_more_elements_than_any_input_may_hold_are_refused_from_the_header(tmp_path):
    path = tmp_path / "huge.npy"
    path.write_bytes(_npy_header((MAX_ARRAY_ELEMENTS + 1,)))
    with pytest.raises(GenieInputError, match=r"declares shape \(6000000001,\): more than the 6e\+09 elements"):
        load_user_array(path, "y file", ndim=1)


def test_an_array_that_cannot_fit_in_memory_is_refused_before_it_is_read(tmp_path, monkeypatch):
    np.save(tmp_path / "f64.npy", np.zeros(100))  # 800 bytes, read as they are
    np.save(tmp_path / "i32.npy", np.zeros(100, dtype=np.int32))  # 400 bytes, and an 800-byte float64 copy
    for name, need, shown in (("f64.npy", 800, "800 B"), ("i32.npy", 1200, "1.17 KB")):
        monkeypatch.setattr(user_arrays, "available_memory_bytes", lambda need=need: need - 1)
        with pytest.raises(GenieInputError, match=rf"needs about {shown} of memory, more than the"):
            load_user_array(tmp_path / name, "y file", ndim=1)
        monkeypatch.setattr(user_arrays, "available_memory_bytes", lambda need=need: need)
        assert load_user_array(tmp_path / name, "y file", ndim=1).shape == (100,)


def test_a_declared_shape_is_read_without_decompressing_the_data(tmp_path, monkeypatch):
    """64 MB of zeros compress to 64 KB; reading the shape decompresses the header's bytes only."""
    np.savez_compressed(tmp_path / "zeros.npz", points=np.zeros((8 << 20) // 3 * 3).reshape(-1, 3))
    decompressed = []
    read = zipfile.ZipExtFile.read

    def counting_read(self, n=-1):
        data = read(self, n)
        decompressed.append(len(data))
        return data

    monkeypatch.setattr(zipfile.ZipExtFile, "read", counting_read)
    with open_user_arrays(tmp_path / "zeros.npz", "y file") as arrays:
        assert arrays.shape("points") == ((8 << 20) // 3, 3)
    assert 0 < sum(decompressed) <= 4096


def test_shape_and_container_mistakes_are_named(tmp_path):
    np.save(tmp_path / "flat.npy", np.zeros(6))
    with pytest.raises(GenieInputError, match=r"must hold an array of shape \(n, 3 or 6\), got shape \(6,\)"):
        load_user_array(tmp_path / "flat.npy", "point file", ndim=2, columns=(3, 6))
    np.savez(tmp_path / "a.npz", points=np.zeros((2, 3)))
    with pytest.raises(GenieInputError, match=r"is an .npz archive; give a .npy file"):
        load_user_array(tmp_path / "a.npz", "point file", ndim=2)
    with pytest.raises(GenieInputError, match=r"has no array 'y' \(it holds 'points'\)"):
        with open_user_arrays(tmp_path / "a.npz", "y file") as arrays:
            arrays.load("y")
    (tmp_path / "text.npy").write_text("1 2 3\n")
    with pytest.raises(GenieInputError, match=r"text.npy: not a NumPy array file"):
        load_user_array(tmp_path / "text.npy", "point file", ndim=2)
    (tmp_path / "broken.npz").write_bytes(b"PK\x03\x04" + bytes(40))
    with pytest.raises(GenieInputError, match=r"broken.npz: not an .npz archive"):
        with open_user_arrays(tmp_path / "broken.npz", "y file"):
            pass


def test_files_are_closed_after_use(tmp_path):
    np.save(tmp_path / "p.npy", np.zeros((2, 3)))
    before = len(os.listdir("/proc/self/fd"))
    for _ in range(20):
        load_user_array(tmp_path / "p.npy", "points file", ndim=2)
        with pytest.raises(GenieInputError):
            load_user_array(tmp_path / "p.npy", "points file", ndim=1)
    assert len(os.listdir("/proc/self/fd")) == before


def test_a_path_is_refused_unless_it_is_a_regular_file(tmp_path):
    with pytest.raises(GenieInputError, match=r"is a directory, not a regular file"):
        load_user_array(tmp_path, "points file", ndim=2)
    with pytest.raises(GenieInputError, match=r"^points file not found: "):
        load_user_array(Path(tmp_path / "missing.npy"), "points file", ndim=2)
