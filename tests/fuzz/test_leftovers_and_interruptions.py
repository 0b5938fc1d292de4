"""Nothing is left behind: an interrupted render removes its temporary picture, and a study that fails
validation creates no output folder."""

from __future__ import annotations

from bounded_cli import assert_refused
from interrupt_at import interrupt_at


def test_sigterm_during_render_leaves_no_temporary_file(tmp_path):
    # The render stops at its pause point (genie_inr.pause_point): inside the step that holds signals back while VTK
    # draws, its temporary picture created. SIGTERM is sent there, then the pause ends: no race with the render.
    argv = ["render", "sphere", "-o", str(tmp_path / "r.png"), "--size", "64"]
    code, err, paused_in = interrupt_at(argv, "render", at_pause=lambda: sorted(p.name for p in tmp_path.iterdir()))
    assert paused_in is not None
    assert len(paused_in) == 1 and paused_in[0].startswith(".r.png.") and paused_in[0].endswith(".tmp.png"), paused_in
    assert code == 130, err
    assert "interrupted" in err and "Traceback" not in err, err
    assert list(tmp_path.iterdir()) == []  # neither the picture nor its temporary file


def test_a_study_that_fails_validation_leaves_no_out_folder(work):
    assert_refused(["study", "modes", "A.safetensors", "--modes", "x,y", "--out", "st"], work, "--modes")
    assert_refused(["study", "modes", "A.safetensors", "--modes", "99", "--out", "st", "--n", "500"], work)
    assert_refused(["study", "enrichment", "--shapes", "nope", "--out", "st2"], work)
