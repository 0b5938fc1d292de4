"""Who may drive the editor, and which files it may touch.

- A per-run secret token is part of the editor's URL path (``http://127.0.0.1:PORT/TOKEN/``), as in
  Jupyter; viser's page opens its websocket at the page's own path, ``ws://127.0.0.1:PORT/TOKEN``.
  Every HTTP request and websocket handshake without the token is refused with 403, and so is a
  handshake whose ``Origin`` header is not the editor's own address (a page on another site that
  the user happens to visit cannot connect even if it guessed the port).
- :class:`WorkingFolder` keeps save, export and target paths inside one folder (the working folder
  or ``--root``) and refuses to overwrite an existing file unless asked to.

viser has no hook for its websocket handshake: it passes its own ``process_request`` (which serves
the page) to ``websockets.asyncio.server.serve``. :func:`guarded_serve` wraps that function while
one viser server starts, so the handshake runs :meth:`EditorAccess.check_request` first and then
viser's handler with the token stripped from the path.

The page itself gets one script ahead of viser's (:data:`IDLE_PAGE_SCRIPT`): viser's client draws
on demand but also redraws the whole scene once a second as a "heartbeat", which in a software
WebGL browser holds the main thread for about a second each time. The editor requests a frame
for everything it changes (viser's own messages do), so the heartbeat is not started.
"""

from __future__ import annotations

import contextlib
import http
import os
import secrets
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from genie_inr.errors import GenieInputError

LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1", "[::1]")

_serve_lock = threading.Lock()

#: Run before viser's bundle: skip its 1 s redraw heartbeat, ``setInterval(() => invalidate(), 1000)``
#: (a zero-argument arrow calling one function, every 1000 ms); count what was skipped.
IDLE_PAGE_SCRIPT = """<script>(() => {
  const setInterval0 = window.setInterval.bind(window);
  window.__genieSkippedHeartbeats = 0;
  window.setInterval = (fn, delay, ...rest) => {
    if (delay === 1000 && typeof fn === "function" && /^\\(\\)\\s*=>\\s*[\\w$]+\\(\\)$/.test(String(fn))) {
      window.__genieSkippedHeartbeats += 1;
      return 0;
    }
    return setInterval0(fn, delay, ...rest);
  };
})();</script>"""


class EditorAccess:
    """The token and the allowed origins of one editor run.

    Parameters
    ----------
    host : the address the editor binds; its name is accepted in ``Origin`` besides the loopback names.
    token : the secret; a fresh random one by default.
    page_script : put :data:`IDLE_PAGE_SCRIPT` into the page (False: viser's page as it is, redrawing
        once a second; for comparisons).
    """

    def __init__(self, host: str, token: str | None = None, page_script: bool = True) -> None:
        self.token = token or secrets.token_urlsafe(24)
        self.host_names = {*LOOPBACK_NAMES, host}
        self.page_script = page_script

    def strip_token(self, path: str) -> str | None:
        """Return the request path without the leading ``/TOKEN`` (query kept), or None if the token is absent."""
        route, _, query = path.partition("?")
        prefix = f"/{self.token}"
        head, rest = route[: len(prefix)], route[len(prefix) :]
        if not secrets.compare_digest(head.encode(), prefix.encode()) or (rest and not rest.startswith("/")):
            return None
        return (rest or "/") + (f"?{query}" if query else "")

    def origin_allowed(self, origin: str | None, host_header: str | None) -> bool:
        """True for no Origin (not a browser), or an Origin that is this editor's own http address."""
        if origin is None:
            return True
        parts = urlsplit(origin)
        if parts.scheme not in ("http", "https") or parts.hostname is None:
            return False
        hostname = parts.hostname if ":" not in parts.hostname else f"[{parts.hostname}]"
        if parts.hostname not in self.host_names and hostname not in self.host_names:
            return False
        return host_header is not None and parts.netloc.lower() == host_header.lower()

    def refusal(self, path: str, headers: Any) -> str | None:
        """Return why a request is refused, or None when it may go on."""
        if self.strip_token(path) is None:
            return "missing or wrong token: open the URL that genie-inr view printed"
        if headers.get("Upgrade", "").lower() == "websocket" and not self.origin_allowed(
            headers.get("Origin"), headers.get("Host")
        ):
            return "websocket connection from a foreign origin refused"
        return None

    def wrap_process_request(self, viser_handler: Callable[..., Any] | None) -> Callable[..., Any]:
        """Return a websockets ``process_request``: refuse bad requests, else run viser's without the token."""
        from websockets.http11 import Request

        def process_request(connection: Any, request: Any) -> Any:
            reason = self.refusal(request.path, request.headers)
            if reason is not None:
                return connection.respond(http.HTTPStatus.FORBIDDEN, reason + "\n")
            stripped = self.strip_token(request.path) or "/"
            if viser_handler is None:
                return None
            page = stripped.partition("?")[0] in ("/", "/index.html") and not request.headers.get("Upgrade")
            if self.page_script and page:
                return _with_page_script(viser_handler(connection, Request(stripped, _identity_encoding(request))))
            return viser_handler(connection, Request(stripped, request.headers))

        return process_request


def _identity_encoding(request: Any) -> Any:
    """Return the request's headers asking for an uncompressed body (so the page can be edited)."""
    from websockets.datastructures import Headers

    headers = Headers(request.headers)
    if "Accept-Encoding" in headers:
        del headers["Accept-Encoding"]
    return headers


def _with_page_script(response: Any) -> Any:
    """Return viser's page response with :data:`IDLE_PAGE_SCRIPT` first in its head (other responses unchanged)."""
    from websockets.datastructures import Headers
    from websockets.http11 import Response

    if response is None or response.status_code != http.HTTPStatus.OK or b"<head>" not in response.body:
        return response
    body = response.body.replace(b"<head>", b"<head>" + IDLE_PAGE_SCRIPT.encode(), 1)
    headers = Headers(response.headers)
    del headers["Content-Length"]  # a Headers item is a list: replace, do not add
    headers["Content-Length"] = str(len(body))
    return Response(response.status_code, response.reason_phrase, headers, body)


@contextlib.contextmanager
def guarded_serve(access: EditorAccess) -> Iterator[None]:
    """While the block runs (one viser server starting), websockets servers check ``access`` first."""
    import websockets.asyncio.server as ws_server

    with _serve_lock:
        original = ws_server.serve

        def serve(*args: Any, **kwargs: Any) -> Any:
            kwargs["process_request"] = access.wrap_process_request(kwargs.get("process_request"))
            return original(*args, **kwargs)

        ws_server.serve = serve  # type: ignore[assignment, misc]
        try:
            yield
        finally:
            ws_server.serve = original  # type: ignore[misc]


class WorkingFolder:
    """The folder the editor may read targets from and write checkpoints and meshes to.

    Parameters
    ----------
    root : the folder; relative paths are taken inside it.
    protected : files never to be written (the checkpoint being edited).
    """

    def __init__(self, root: str | os.PathLike[str], protected: tuple[str | os.PathLike[str], ...] = ()) -> None:
        self.root = Path(root).resolve()
        if not self.root.is_dir():
            raise GenieInputError(f"editor root folder does not exist: {root}")
        self.protected = [Path(p).resolve() for p in protected]

    def inside(self, path: str | os.PathLike[str], what: str) -> Path:
        """Return ``path`` resolved (links followed) inside the root, or raise GenieInputError."""
        text = str(path).strip()
        if not text:
            raise GenieInputError(f"give a {what} path")
        p = Path(text).expanduser()
        resolved = (p if p.is_absolute() else self.root / p).resolve()
        if resolved != self.root and self.root not in resolved.parents:
            raise GenieInputError(f"{what} path {text[:120]} is outside the editor's folder {self.root}")
        return resolved

    def output(self, path: str | os.PathLike[str], what: str, overwrite: bool = False) -> Path:
        """Return an output path inside the root: never a protected input, an existing file only with ``overwrite``."""
        out = self.inside(path, what)
        if out in self.protected:
            raise GenieInputError(f"{what} path {out.name} is the checkpoint being edited: save under another name")
        if out.exists() and not overwrite:
            raise GenieInputError(f"{out.name} exists: tick 'overwrite existing files' to replace it")
        return out
