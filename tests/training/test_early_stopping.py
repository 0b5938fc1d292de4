"""The stopping rule: every head within the target, or (with patience) no progress for a while."""

from __future__ import annotations

import numpy as np
import pytest

from genie_inr.errors import GenieInputError
from genie_inr.training.early_stopping import EarlyStopping


def test_it_stops_when_every_head_is_within_the_target_and_not_before():
    rule = EarlyStopping(target=1e-3)
    assert rule.stop_reason(np.array([2e-3, 5e-4])) is None
    assert rule.stop_reason(np.array([1.1e-3, 1e-4])) is None
    assert rule.stop_reason(np.array([1e-3, 1e-4])) == "every head is within the held-out surface error 0.001"


def test_without_patience_a_plateau_never_stops_it():
    rule = EarlyStopping(target=1e-3)
    assert all(rule.stop_reason(np.array([5e-3])) is None for _ in range(50))


def test_with_patience_it_stops_after_that_many_checks_without_progress():
    rule = EarlyStopping(target=1e-4, patience=2, min_improvement=0.1)
    errors = [1e-2, 5e-3, 4.8e-3, 4.7e-3]  # the last two improve by less than 10%
    reasons = [rule.stop_reason(np.array([e])) for e in errors]
    assert reasons[:3] == [None, None, None]
    assert reasons[3] == "no head's held-out surface error improved by 10% in 2 checks"


def test_progress_on_any_head_resets_the_count():
    rule = EarlyStopping(target=1e-4, patience=2, min_improvement=0.1)
    for errors in ([1e-2, 1e-2], [1e-2, 5e-3], [1e-2, 5e-3], [1e-2, 2e-3], [1e-2, 2e-3]):
        assert rule.stop_reason(np.array(errors)) is None
    assert rule.stop_reason(np.array([1e-2, 2e-3])) is not None


@pytest.mark.parametrize(
    "kwargs", [{"target": -1.0}, {"target": 1e-3, "patience": -1}, {"target": 1e-3, "min_improvement": 1.0}]
)
def test_bad_settings_are_input_errors(kwargs):
    with pytest.raises(GenieInputError):
        EarlyStopping(**kwargs)
