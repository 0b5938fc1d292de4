"""Special files as inputs: every reader refuses a FIFO, a device, a socket or a folder, naming it, unopened.

The CLI side (each input role of each command, under a memory and time limit, /dev/zero included) is
``tests/fuzz/test_fuzz_special_files.py``. Here: the one check itself, and every library reader of a
user-given path called directly (the Python API has no CLI in front of it).
"""

from __future__ import annotations

import os
import socket
import stat
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from genie_inr.checkpoint import load_checkpoint, read_safetensors_header
from genie_inr.deform import load_vertex_selection
from genie_inr.design import load_design_space
from genie_inr.errors import GenieInputError
from genie_inr.interop import load_authors_model
from genie_inr.io import (
    file_kind,
    load_user_array,
    open_regular_file,
    open_user_arrays,
    regular_files,
    require_regular_file,
)
from genie_inr.shapes import load_mesh, load_point_cloud, make_shape

#: Seconds after which a reader still blocked on a FIFO is released (a writer opens and closes it), so that
#: a regression fails (the reader sees an empty file, not a refusal) instead of hanging the suite.
RELEASE_AFTER_S = 20.0


@contextmanager
def released_fifo(path: Path) -> Iterator[Path]:
    """Make a FIFO at ``path``; if a reader blocks on it, open its write end after a while so the reader returns."""
    os.mkfifo(path)
    done = threading.Event()

    def release() -> None:
        if done.wait(RELEASE_AFTER_S):
            return
        try:
            fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)  # succeeds only while a reader has it open
        except OSError:
            return
        os.close(fd)

    watchdog = threading.Thread(target=release, daemon=True)
    watchdog.start()
    try:
        yield path
    finally:
        done.set()
        watchdog.join()


# -- the one check ---------------------------------------------------------------------------------------------


def test_a_regular_file_and_a_link_to_one_are_accepted(tmp_path):
    f = tmp_path / "a.obj"
    f.write_text("v 0 0 0\n")
    link = tmp_path / "link.obj"
    link.symlink_to(f)
    assert require_regular_file(f, "mesh file") == f
    assert require_regular_file(link, "mesh file") == link
    with open_regular_file(link, "mesh file") as handle:
        assert handle.read() == b"v 0 0 0\n"
        assert handle.name == str(link)  # readers name the file after the path, not the descriptor


KINDS = {
    "fifo": "a FIFO",
    "directory": "a directory",
    "socket": "a socket",
    "dev-zero": "a character device",
    "dev-null": "a character device",
}


@contextmanager
def special_file(kind: str, path: Path) -> Iterator[Path]:
    """Yield a special file of ``kind`` at ``path`` (the devices are the system's own, elsewhere)."""
    if kind == "fifo":
        with released_fifo(path) as fifo:
            yield fifo
    elif kind == "directory":
        path.mkdir()
        yield path
    elif kind == "socket":
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
            s.bind(str(path))  # the socket file stays after the socket is closed
        yield path
    else:
        yield Path("/dev/" + kind.removeprefix("dev-"))


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_anything_but_a_regular_file_is_refused_with_the_path_and_its_kind(tmp_path, kind):
    with special_file(kind, tmp_path / "input.obj") as path:
        for check in (require_regular_file, open_regular_file):
            with pytest.raises(GenieInputError) as refused:
                check(path, "mesh file")
            assert str(refused.value) == f"mesh file {path} is {KINDS[kind]}, not a regular file"
        link = tmp_path / "link.obj"
        link.symlink_to(path)  # a link is followed: what it points to is judged
        with pytest.raises(GenieInputError) as refused:
            require_regular_file(link, "mesh file")
        assert str(refused.value) == f"mesh file {link} is {KINDS[kind]}, not a regular file"


def test_folders_pass_only_where_a_folder_is_accepted(tmp_path):
    assert require_regular_file(tmp_path, "--targets", folder_ok=True) == tmp_path
    with released_fifo(tmp_path / "f.obj") as fifo, pytest.raises(GenieInputError, match="is a FIFO"):
        require_regular_file(fifo, "--targets", folder_ok=True)
    with pytest.raises(GenieInputError, match=r"^--targets not found: "):
        require_regular_file(tmp_path / "missing", "--targets", folder_ok=True)


def test_a_fifo_put_in_place_after_the_check_is_refused_by_the_opened_file(tmp_path, monkeypatch):
    """open_regular_file checks the opened descriptor too (fstat), and opening does not block."""
    monkeypatch.setattr(regular_files, "require_regular_file", lambda path, what: Path(path))  # the swap
    with released_fifo(tmp_path / "late.obj") as fifo, pytest.raises(GenieInputError, match="is a FIFO"):
        open_regular_file(fifo, "mesh file")


def test_file_kind_names_every_kind():
    assert file_kind(stat.S_IFREG) == "a regular file"
    assert file_kind(stat.S_IFDIR) == "a directory"
    assert file_kind(stat.S_IFIFO) == "a FIFO"
    assert file_kind(stat.S_IFCHR) == "a character device"
    assert file_kind(stat.S_IFBLK) == "a block device"
    assert file_kind(stat.S_IFSOCK) == "a socket"


# -- every library reader of a user path -----------------------------------------------------------------------


def _arrays(path: Path) -> None:
    with open_user_arrays(path, "y file") as arrays:
        arrays.load("y")


#: (suffix, reader) for each library function that opens a user-given path.
READERS: dict[str, tuple[str, Callable[[Path], object]]] = {
    "load_mesh": (".obj", load_mesh),
    "make_shape": (".ply", make_shape),
    "load_point_cloud npy": (".npy", load_point_cloud),
    "load_point_cloud xyz": (".xyz", load_point_cloud),
    "load_point_cloud ply": (".ply", load_point_cloud),
    "load_checkpoint": (".safetensors", load_checkpoint),
    "read_safetensors_header": (".safetensors", read_safetensors_header),
    "load_design_space": (".safetensors", lambda p: load_design_space(p, None)),  # type: ignore[arg-type]
    "load_authors_model json": (".json", load_authors_model),
    "load_authors_model pth": (".pth", load_authors_model),
    "load_vertex_selection": (".txt", lambda p: load_vertex_selection(p, 10)),
    "open_user_arrays": (".npz", _arrays),
    "load_user_array": (".npy", lambda p: load_user_array(p, "points file", ndim=2)),
}


@pytest.mark.parametrize("reader", sorted(READERS))
@pytest.mark.parametrize("kind", ["fifo", "directory", "socket", "dev-null"])
def test_every_reader_refuses_a_special_file_naming_it(tmp_path, reader, kind):
    """/dev/null is the device safe to read by mistake (empty); /dev/zero is read under limits, by the CLI tests."""
    suffix, read = READERS[reader]
    with special_file(kind, tmp_path / f"input{suffix}") as path, pytest.raises(GenieInputError) as refused:
        read(path)
    message = str(refused.value)
    assert f"{path} is {KINDS[kind]}, not a regular file" in message, message
    assert "\n" not in message
