"""Running the CLI on hostile input under resource limits, and checking that it refused cleanly.

:func:`run_bounded` forks, caps the child's address space and CPU time, runs
``genie_inr.cli.main.main(argv)`` in it (in-process: no interpreter start-up), and returns the
exit code and what it printed. :func:`assert_refused` is the property every hostile input must
satisfy: exit 2, at most two lines on stderr, no traceback, no file added, removed or changed in
the working folder (temporary files included), every input byte-identical.

A command line that argparse alone refuses runs no command; :func:`run_bounded` runs ``main`` on it
in this process instead (most of the option fuzzing: a fork per example cost more than the test).
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import hashlib
import importlib
import io
import json
import os
import resource
import select
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from unittest import mock

from genie_inr.cli.main import build_parser, main  # imported once here, so each forked child starts warm

#: The module of ``main`` (``genie_inr.cli.main`` the attribute is the function: the package re-exports it).
cli_main = importlib.import_module("genie_inr.cli.main")

#: Extra address space the child may map beyond what the parent already has (torch maps a lot up front).
MEMORY_HEADROOM = 3 << 30
#: CPU seconds and wall seconds a refusal may take.
CPU_LIMIT_S = 60
WALL_LIMIT_S = 120


@dataclass(frozen=True)
class CliResult:
    code: int
    stdout: str
    stderr: str
    seconds: float


def _address_space_bytes() -> int:
    with open("/proc/self/status", encoding="ascii") as handle:
        for line in handle:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


@functools.cache
def _parser(command: str | None = "") -> argparse.ArgumentParser:
    """The CLI's parser for ``command`` (as main asks for it; "" every command), built once: parse_args keeps no
    state between calls."""
    return build_parser(command)


def _refused_by_the_parser(argv: list[str], cwd: Path) -> bool:
    """Whether argparse alone refuses ``argv`` (in ``cwd``): then ``main`` returns before any command runs."""
    with contextlib.chdir(cwd), contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        try:
            _parser().parse_args(argv)
        except SystemExit as exc:
            return exc.code != 0
    return False


def _sequential_vtk_after_fork() -> None:
    """In a forked child, run VTK sequentially: the parent's VTK thread pool does not survive the fork.

    A worker that meshed with flying edges on several threads (:func:`genie_inr.mesh.block_marching.use_vtk_threads`)
    holds a pool of STDThread workers; a child forked from it would wait forever in the first parallel VTK loop
    (a render's normals, flying edges) for threads that exist only in the parent. VTK's results do not depend
    on its thread count.
    """
    if "vtkmodules.vtkCommonCore" not in sys.modules:
        return  # VTK starts afresh in the child
    from vtkmodules.vtkCommonCore import vtkSMPTools

    from genie_inr.mesh import block_marching

    vtkSMPTools.SetBackend("Sequential")
    block_marching.use_vtk_threads = lambda threads: None


def run_bounded(argv: list[str], cwd: Path) -> CliResult:
    """Run the CLI in a forked child under memory and CPU limits; return its exit code and output.

    When the parser alone refuses ``argv``, no command can run: ``main`` runs in this process on
    the parser built once per session (the same exit code and output, without the cost of a fork
    and of building the parser, which dominate such a refusal).
    """
    if _refused_by_the_parser(argv, cwd):
        out, err = io.StringIO(), io.StringIO()
        t0 = time.monotonic()
        with contextlib.ExitStack() as stack:
            stack.enter_context(contextlib.chdir(cwd))
            stack.enter_context(contextlib.redirect_stdout(out))
            stack.enter_context(contextlib.redirect_stderr(err))
            stack.enter_context(mock.patch.object(cli_main, "build_parser", _parser))  # built once, not per call
            code = main(argv)
        return CliResult(code, out.getvalue()[-20000:], err.getvalue()[-20000:], time.monotonic() - t0)
    read_fd, write_fd = os.pipe()
    limit = _address_space_bytes() + MEMORY_HEADROOM
    t0 = time.monotonic()
    pid = os.fork()
    if pid == 0:  # child
        os.close(read_fd)
        code, out, err = 1, io.StringIO(), io.StringIO()
        try:
            _sequential_vtk_after_fork()
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
            resource.setrlimit(resource.RLIMIT_CPU, (CPU_LIMIT_S, CPU_LIMIT_S))
            os.chdir(cwd)
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    code = main(argv)
                except SystemExit as exc:
                    code = exc.code if isinstance(exc.code, int) else 2
        except BaseException as exc:  # noqa: BLE001  (report anything that escaped main)
            err.write(f"Traceback (escaped main): {type(exc).__name__}: {exc}\n")
            code = 99
        payload = json.dumps({"code": code, "stdout": out.getvalue()[-20000:], "stderr": err.getvalue()[-20000:]})
        with os.fdopen(write_fd, "w") as pipe:
            pipe.write(payload)
        os._exit(0)
    os.close(write_fd)
    chunks: list[bytes] = []
    try:
        while True:  # wait for output at most until the wall limit, so a child that hangs fails the test
            left = WALL_LIMIT_S - (time.monotonic() - t0)
            if left <= 0 or not select.select([read_fd], [], [], left)[0]:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                raise AssertionError(f"genie-inr {' '.join(argv)[:200]} ran past {WALL_LIMIT_S} s")
            chunk = os.read(read_fd, 1 << 16)
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        os.close(read_fd)
    _, status = os.waitpid(pid, 0)
    seconds = time.monotonic() - t0
    if not chunks:
        signum = os.WTERMSIG(status) if os.WIFSIGNALED(status) else None
        raise AssertionError(f"genie-inr {' '.join(argv)[:200]} died (status {status}, signal {signum})")
    data = json.loads(b"".join(chunks).decode("utf-8"))
    return CliResult(data["code"], data["stdout"], data["stderr"], seconds)


def folder_state(folder: Path) -> dict[str, str]:
    """Return {relative path: sha256} of every file under ``folder`` (hidden and temporary files included)."""
    state = {}
    for path in sorted(folder.rglob("*")):
        if path.is_file() or path.is_symlink():
            try:
                state[str(path.relative_to(folder))] = hashlib.sha256(path.read_bytes()).hexdigest()
            except OSError:
                state[str(path.relative_to(folder))] = "unreadable"
        elif path.is_dir():
            state[str(path.relative_to(folder)) + "/"] = "folder"
    return state


def assert_refused(argv: list[str], cwd: Path, message: str | None = None) -> CliResult:
    """Run ``argv`` in ``cwd`` and assert a clean refusal: exit 2, <= 2 stderr lines, no traceback, nothing changed."""
    before = folder_state(cwd)
    result = run_bounded(argv, cwd)
    after = folder_state(cwd)
    shown = f"genie-inr {' '.join(argv)[:300]} -> exit {result.code}: {result.stderr[:600]!r}"
    assert result.code == 2, shown
    lines = result.stderr.strip().splitlines()
    assert 1 <= len(lines) <= 2, shown
    assert "Traceback" not in result.stderr and "Traceback" not in result.stdout, shown
    assert all(len(line) <= 600 for line in lines), shown
    assert after == before, f"{shown}: files changed: {sorted(set(after.items()) ^ set(before.items()))[:5]}"
    if message is not None:
        assert message in result.stderr, shown
    return result
