"""EditDiagnostics.warnings: a large update and a mostly out-of-span target are flagged, an in-span edit is not."""

from __future__ import annotations

import numpy as np

from genie_inr.edit import EditSession


def test_noise_target_warns_and_in_span_blend_does_not(tiny_model):
    X = np.random.default_rng(0).uniform(-1, 1, (400, 3))
    session = EditSession(tiny_model, X)
    noise = session.solve(np.random.default_rng(1).normal(size=400), head=0).diagnostics
    warnings = noise.warnings()
    assert noise.eta < 0.5 and noise.update_relative > 1.0
    assert len(warnings) == 2
    assert warnings[0].startswith(f"the update is {noise.update_relative:.2%} of the head's own norm")
    assert warnings[1].startswith(f"eta = {noise.eta:.3f}")
    small = 0.01 * (session.head_output(1) - session.head_output(0))  # in span by construction
    assert session.solve(small, head=0).diagnostics.warnings() == []
