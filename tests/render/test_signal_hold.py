"""A signal that arrives while the interrupting signals are held is handled when the block ends, not inside it."""

import subprocess
import sys
import textwrap

PROGRAM = textwrap.dedent(
    """
    import os, signal, time
    from genie_inr.signal_hold import signals_held

    seen = []
    signal.signal(signal.SIGTERM, lambda signum, frame: seen.append("handled"))
    with signals_held():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)  # unheld, the handler would have run by now
        seen.append("inside")
    seen.append("after")
    os.kill(os.getpid(), signal.SIGTERM)  # and outside the block, at once
    time.sleep(0.05)
    print(",".join(seen))
    """
)


def test_a_held_signal_is_handled_when_the_block_ends():
    # in a process of its own: only a main thread handles signals, and pytest's workers may not run tests there
    run = subprocess.run([sys.executable, "-c", PROGRAM], capture_output=True, text=True, timeout=60, check=True)
    assert run.stdout.strip() == "inside,handled,after,handled"
