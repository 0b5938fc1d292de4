import numpy as np

from genie_inr.mesh.band_store import run_values


def test_run_values_are_bit_for_bit_the_same_on_any_thread_count():
    rng = np.random.default_rng(2)
    A = rng.standard_normal((200, 8, 33)).astype(np.float32)
    v = rng.standard_normal(33).astype(np.float32)
    slots = np.flatnonzero(rng.random(200) < 0.6)  # runs of every length, gaps between them
    one = run_values(A, slots, v)
    np.testing.assert_allclose(one, A[slots] @ v, rtol=1e-5, atol=1e-5)
    for threads in (2, 3, 64):  # more threads than runs leaves some with none
        np.testing.assert_array_equal(run_values(A, slots, v, threads), one)
    assert run_values(A, slots[:1], v, 2).shape == (1, 8)
