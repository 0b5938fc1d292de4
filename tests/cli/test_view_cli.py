"""``genie-inr mesh --method band`` and ``genie-inr view``'s bad input."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest

from genie_inr.checkpoint import Checkpoint, save_checkpoint
from genie_inr.cli import main
from genie_inr.cli.termination import stop_signal_waiter
from genie_inr.metrics import surface_distances
from genie_inr.shapes import load_mesh


@pytest.fixture()
def edited_model(closed_form_model, tmp_path):
    path = tmp_path / "edited.safetensors"
    save_checkpoint(path, Checkpoint(closed_form_model, edits=[{"head": 0, "target": "a recorded edit"}]))
    return path


def test_edited_checkpoints_mesh_through_the_band_and_match_dense(edited_model, tmp_path):
    band, dense = tmp_path / "band.ply", tmp_path / "dense.ply"
    assert (
        main(["mesh", str(edited_model), "-o", str(band), "--resolution", "40", "--json", str(tmp_path / "b.json")])
        == 0
    )
    assert json.loads((tmp_path / "b.json").read_text())["method"] == "band"  # auto: the checkpoint has edits
    assert main(["mesh", str(edited_model), "-o", str(dense), "--resolution", "40", "--method", "dense"]) == 0
    (Vb, Fb), (Vd, Fd) = load_mesh(band), load_mesh(dense)
    assert (len(Vb), len(Fb)) == (len(Vd), len(Fd))
    assert surface_distances(Vb, Fb, Vd, Fd, n=5000).chamfer < 1e-6


def run_bad(argv, capsys):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_view_bad_input_gives_one_line_errors(edited_model, tmp_path, capsys):
    assert "not found" in run_bad(["view", str(tmp_path / "missing.safetensors")], capsys)
    assert "--port" in run_bad(["view", str(edited_model), "--port", "70000"], capsys)
    assert "--memory-budget" in run_bad(["view", str(edited_model), "--memory-budget", "0"], capsys)
    assert "--memory-budget" in run_bad(
        ["mesh", str(edited_model), "-o", str(tmp_path / "m.ply"), "--memory-budget", "-1"], capsys
    )


def test_view_started_in_the_background_stops_cleanly_on_sigint(edited_model):
    # preexec_fn ignores SIGINT in the child, as a shell does for a job started with '&'.
    stop_signal = signal.SIGINT
    proc = subprocess.Popen(
        [sys.executable, "-m", "genie_inr", "view", str(edited_model), "--port", "0", "--resolution", "24"]
        + ["--num-modes", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    try:
        assert proc.stdout is not None
        lines = []
        while not lines or "editor ready" not in lines[-1]:  # after viser's banner
            lines.append(proc.stdout.readline())
            assert lines[-1], "".join(lines)  # EOF before the editor was ready
        proc.send_signal(stop_signal)
        output, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, output
    assert f"editor stopped ({signal.Signals(stop_signal).name})" in output


@pytest.mark.parametrize("stop_signal", [signal.SIGINT, signal.SIGTERM])
def test_the_editor_waits_for_sigint_or_sigterm_even_when_sigint_is_ignored(stop_signal):
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # as in a background job
    try:
        wait = stop_signal_waiter()
        os.kill(os.getpid(), stop_signal)  # sent before the wait (right after "editor ready"): caught, not lost
        assert wait() == signal.Signals(stop_signal).name
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN  # the handlers are put back
    finally:
        signal.signal(signal.SIGINT, previous)
