"""The editor opens only for its own page: token in the URL, own Origin; files stay inside its folder.

Measured with a real websocket client against a running server: a handshake from a foreign Origin,
or without the token, is refused with HTTP 403 and receives nothing.
"""

from __future__ import annotations

import urllib.error
import urllib.request
from urllib.parse import urlsplit

import msgspec
import numpy as np
import pytest
import viser
import zstandard
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from genie_inr.checkpoint import Checkpoint
from genie_inr.errors import GenieInputError
from genie_inr.view import EditorServer, ShapeEditor
from genie_inr.view.access import EditorAccess, WorkingFolder

PROTOCOL = f"viser-v{viser.__version__}"


@pytest.fixture(scope="module")
def server(closed_form_model, tmp_path_factory):
    editor = ShapeEditor(Checkpoint(closed_form_model), 32, num_modes=2, num_samples=2000)
    root = tmp_path_factory.mktemp("access-root")
    model = root / "model.safetensors"
    model.write_bytes(b"the checkpoint being edited")
    srv = EditorServer(editor, port=0, root=root, protected=(model,))
    yield srv
    srv.stop()


def _address(server) -> tuple[str, str]:
    parts = urlsplit(server.url)
    return parts.netloc, server.access.token


def test_the_printed_url_carries_a_long_random_token(server):
    netloc, token = _address(server)
    assert server.url == f"http://{netloc}/{token}/" and len(token) >= 32
    assert EditorAccess("127.0.0.1").token != EditorAccess("127.0.0.1").token


def _replayed_scene(ws) -> list[tuple[dict, list[bytes]]]:
    """Return viser's replay of the scene to a new client: each message with the binary buffers of its frame.

    A frame is 8 bytes msgpack size, 8 bytes compressed size, the zstd-compressed msgpack window (``messages``,
    ``binaryBufferLengths``), then the buffers, each 8-byte aligned. The replay ends with ``ReplayDoneMessage``.
    """
    replay: list[tuple[dict, list[bytes]]] = []
    while not any(m["type"] == "ReplayDoneMessage" for m, _ in replay):
        frame = ws.recv(timeout=20)
        size, compressed = int.from_bytes(frame[:8], "little"), int.from_bytes(frame[8:16], "little")
        window = msgspec.msgpack.decode(
            zstandard.ZstdDecompressor().decompress(frame[16 : 16 + compressed], max_output_size=size)
        )
        buffers, start = [], 16 + compressed
        for n in window["binaryBufferLengths"]:
            start += -start % 8
            buffers.append(frame[start : start + n])
            start += n
        assert start == len(frame)
        replay += [(m, buffers) for m in window["messages"]]
    return replay


def test_own_origin_with_the_token_connects_and_receives_the_scene(server):
    netloc, token = _address(server)
    with connect(f"ws://{netloc}/{token}", subprotocols=[PROTOCOL], origin=f"http://{netloc}") as ws:
        replay = _replayed_scene(ws)
    # The scene holds the editor's current mesh, bit for bit (float32 vertices, uint32 faces).
    message, buffers = [(m, b) for m, b in replay if m["type"] == "MeshMessage" and m["name"] == "/shape"][-1]
    props = message["props"]
    V = np.frombuffer(buffers[props["vertices"]["__binary_index"]], dtype=props["vertices"]["dtype"])
    F = np.frombuffer(buffers[props["faces"]["__binary_index"]], dtype=props["faces"]["dtype"])
    shown = server.editor.last_update
    np.testing.assert_array_equal(V.reshape(-1, 3), shown.V.astype(np.float32))
    np.testing.assert_array_equal(F.reshape(-1, 3), shown.F)


@pytest.mark.parametrize("origin", ["http://evil.example", "http://evil.example:1234", "null", "file://"])
def test_a_foreign_origin_is_refused_even_with_the_token(server, origin):
    netloc, token = _address(server)
    with pytest.raises(InvalidStatus) as refused:
        with connect(f"ws://{netloc}/{token}", subprotocols=[PROTOCOL], origin=origin):  # type: ignore[arg-type]
            pass
    assert refused.value.response.status_code == 403


@pytest.mark.parametrize("path", ["", "/", "/wrong-token", "/?token=x"])
def test_a_connection_without_the_token_is_refused(server, path):
    netloc, token = _address(server)
    with pytest.raises(InvalidStatus) as refused:
        with connect(f"ws://{netloc}{path}", subprotocols=[PROTOCOL], origin=f"http://{netloc}"):
            pass
    assert refused.value.response.status_code == 403
    assert not (path and token in path)


def test_the_page_is_served_only_under_the_token(server):
    netloc, token = _address(server)
    with urllib.request.urlopen(f"http://{netloc}/{token}/", timeout=20) as page:
        assert page.status == 200 and b"<html" in page.read(4096).lower()
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(f"http://{netloc}/", timeout=20)
    refused.value.close()  # an HTTPError holds its response open; the server would wait for it when it stops
    assert refused.value.code == 403


def test_save_export_and_target_paths_stay_inside_the_root_and_never_overwrite_unasked(server, tmp_path):
    root = server.folder.root
    with pytest.raises(GenieInputError, match="outside the editor's folder"):
        server.save(str(tmp_path / "elsewhere.safetensors"))
    with pytest.raises(GenieInputError, match="outside the editor's folder"):
        server.export("../escape.ply")
    with pytest.raises(GenieInputError, match="outside the editor's folder"):
        server.propose_target("/etc/passwd")
    (root / "link").symlink_to(tmp_path)
    with pytest.raises(GenieInputError, match="outside the editor's folder"):
        server.export("link/through-a-symlink.ply")  # resolved before the check
    assert not (tmp_path / "through-a-symlink.ply").exists()
    with pytest.raises(GenieInputError, match="checkpoint being edited"):
        server.save("model.safetensors", overwrite=True)
    assert (root / "model.safetensors").read_bytes() == b"the checkpoint being edited"
    first = server.export("shape.ply")
    before = first.read_bytes()
    with pytest.raises(GenieInputError, match="exists: tick 'overwrite existing files'"):
        server.export("shape.ply")
    assert first.read_bytes() == before
    assert server.export("shape.ply", overwrite=True) == first


def test_working_folder_refuses_an_empty_path_and_a_missing_root(tmp_path):
    with pytest.raises(GenieInputError, match="does not exist"):
        WorkingFolder(tmp_path / "missing")
    with pytest.raises(GenieInputError, match="give a"):
        WorkingFolder(tmp_path).inside("  ", "target mesh")
