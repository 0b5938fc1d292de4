"""Numbers out of range and nonsense values are user input errors: exit 2 with one line, never exit 1, and
checked before any native code runs."""

from __future__ import annotations

import pytest
from bounded_cli import assert_refused


@pytest.mark.parametrize(
    "argv",
    [
        ["edit", "A.safetensors", "--amplitudes", "", "-o", "B.safetensors"],
        ["fit", "sphere", "-o", "x.safetensors", "--lr", "nan"],
        ["fit", "sphere", "-o", "x.safetensors", "--lr", "-1"],
        ["metrics", "sphere", "sphere", "--metric-samples", "0"],
        ["mesh", "A.safetensors", "-o", "m.ply", "--resolution", "100000"],
        ["mesh", "A.safetensors", "-o", "m.ply", "--resolution", "4096"],
        ["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", "B.safetensors", "--n", "1e12"],
        ["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", "B.safetensors", "--n", "1000000000"],
        ["mesh", "A.safetensors", "-o", "/proc/self/m.ply"],
        ["metrics", "sphere", "sphere", "--json", "/proc/self/x.json"],
        ["study", "modes", "A.safetensors", "--n", "-5", "--out", "st"],
        [
            "deform",
            "sphere",
            "--brush",
            "grab",
            "--center=0,0,0",
            "--radius",
            "1",
            "--move",
            "1,0,0",
            "--steps",
            "1000000",
            "-o",
            "d",
        ],
        ["modes", "A.safetensors", "--n", "10000000000"],
        ["modes", "A.safetensors", "--n", "900000000"],
    ],
)
def test_user_input_is_exit_2_never_exit_1(work, argv):
    result = assert_refused(argv, work)
    assert "failed:" not in result.stderr


def test_render_size_is_checked_before_native_code(work):
    for size in ("100000", "-10", "0"):
        assert_refused(["render", "sphere", "-o", "r.png", "--size", size], work, "--size")
    assert_refused(["render", *["sphere"] * 6, "-o", "r.png", "--size", "4000"], work, "more than 16384 pixels")


def test_a_zero_target_has_no_eta(work):
    assert_refused(
        ["edit", "A.safetensors", "--amplitudes", "1=0", "-o", "B.safetensors", "--n", "500"], work, "eta is undefined"
    )
