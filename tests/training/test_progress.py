"""The progress line's time left: the points still to draw at the rate so far."""

from __future__ import annotations

from genie_inr.training import progress


def test_the_time_left_counts_points_not_steps(monkeypatch):
    clock = iter([0.0, 10.0])
    monkeypatch.setattr(progress.time, "perf_counter", lambda: next(clock))
    bar = progress.FitProgress(4, enabled=False, batch_at=lambda s: 100 if s < 2 else 300)
    # after the first step (100 points) in 10 s: 700 points left at 10 points a second
    assert bar.seconds_left(0) == 70.0
