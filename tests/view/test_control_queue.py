"""The control queue: in order, one at a time, a control's burst reduced to its latest request."""

from __future__ import annotations

import threading

from genie_inr.view.control_queue import ControlQueue


def _run(action, *args):
    action(*args)


def _blocked_queue():
    """A queue whose first request waits for ``release``; return (queue, log, release)."""
    log: list[tuple] = []
    started, release = threading.Event(), threading.Event()

    def first():
        started.set()
        release.wait(10)
        log.append(("first",))

    queue = ControlQueue(_run)
    queue.submit("slider", first)
    assert started.wait(10)
    return queue, log, release


def test_a_burst_of_one_control_runs_only_its_latest_value():
    queue, log, release = _blocked_queue()
    for value in range(10):
        queue.submit("slider", lambda v: log.append(("slider", v)), value)
    release.set()
    assert queue.wait_idle(10)
    assert log == [("first",), ("slider", 9)]
    assert queue.merged == 9  # 0 waited behind the running request; 1..9 each replaced the waiting one
    queue.stop()


def test_other_controls_keep_their_place_so_a_commit_never_overtakes_a_move():
    queue, log, release = _blocked_queue()
    queue.submit("slider", lambda v: log.append(("slider", v)), 1)
    queue.submit(None, lambda: log.append(("commit",)))
    queue.submit("slider", lambda v: log.append(("slider", v)), 2)
    queue.submit("slider", lambda v: log.append(("slider", v)), 3)
    queue.submit(None, lambda: log.append(("undo",)))
    queue.submit(None, lambda: log.append(("undo",)))  # key None: never merged
    release.set()
    assert queue.wait_idle(10)
    assert log == [("first",), ("slider", 1), ("commit",), ("slider", 3), ("undo",), ("undo",)]
    assert queue.merged == 1
    queue.stop()


def test_requests_run_one_at_a_time_on_one_thread():
    threads, overlap, running = set(), [], threading.Lock()

    def action():
        if not running.acquire(blocking=False):
            overlap.append(True)
            return
        threads.add(threading.get_ident())
        running.release()

    queue = ControlQueue(_run)
    submitters = [threading.Thread(target=lambda: [queue.submit(None, action) for _ in range(50)]) for _ in range(4)]
    for t in submitters:
        t.start()
    for t in submitters:
        t.join()
    assert queue.wait_idle(10)
    assert not overlap
    assert len(threads) == 1 and threading.get_ident() not in threads
    queue.stop()


def test_stop_drops_waiting_requests_refuses_new_ones_and_ends_the_worker():
    queue, log, release = _blocked_queue()
    queue.submit(None, lambda: log.append(("late",)))
    queue.stop(timeout=0)  # the first request is still running
    assert queue.alive
    queue.submit(None, lambda: log.append(("after stop",)))
    release.set()
    queue.stop(timeout=10)
    assert not queue.alive
    assert log == [("first",)]
