"""Progress and cancellation of long runs: deterministic, no timed signals.

Each test makes the cancelling event happen from inside the run (a progress callback), so the
outcome does not depend on how fast the machine is.
"""

from __future__ import annotations

import ctypes
import threading

import pytest
from conftest import assert_valid, uniform

import tingrow

N = 300_000  # ~600 000 triangles: about nine progress calls


@pytest.fixture(scope="module")
def points():
    return uniform(N, seed=50)


def test_progress_is_reported_and_counts_up(points):
    calls = []
    tri = tingrow.triangulate(points, progress=lambda done, total: calls.append((done, total)))
    assert_valid(points, tri.triangles)
    assert len(calls) >= 3
    done = [d for d, _ in calls]
    assert done == sorted(done) and done[0] > 0
    assert all(d <= t for d, t in calls)


def test_a_token_cancelled_from_another_thread_stops_the_run(points):
    token = tingrow.CancelToken()
    calls = []

    def on_progress(done, total):
        calls.append(done)
        if len(calls) == 2:
            # Another thread cancels; wait for it so the engine's next look sees the flag.
            stopper = threading.Thread(target=token.cancel)
            stopper.start()
            stopper.join()

    with pytest.raises(tingrow.CancelledError) as info:
        tingrow.triangulate(points, progress=on_progress, cancel=token)
    assert info.value.kind == "cancelled"
    assert token.cancelled and len(calls) == 2, "stopped right after the cancel"
    # The token keeps cancelling; a fresh one does not.
    with pytest.raises(tingrow.CancelledError):
        tingrow.triangulate(points[:100_000], cancel=token)
    tri = tingrow.triangulate(points, cancel=tingrow.CancelToken())
    assert_valid(points, tri.triangles)


def test_a_token_cancelled_before_the_call_stops_at_the_first_look(points):
    token = tingrow.CancelToken()
    token.cancel()
    assert repr(token) == "CancelToken(cancelled=True)"
    with pytest.raises(tingrow.CancelledError):
        tingrow.triangulate(points, cancel=token)


def test_a_progress_callback_returning_false_cancels(points):
    calls = []

    def on_progress(done, total):
        calls.append(done)
        return len(calls) < 3  # True, True, False

    with pytest.raises(tingrow.CancelledError):
        tingrow.triangulate(points, progress=on_progress)
    assert len(calls) == 3
    # Falsy values other than False itself (None, 0) do not cancel.
    tri = tingrow.triangulate(points, progress=lambda d, t: None)
    assert_valid(points, tri.triangles)


def test_keyboard_interrupt_raised_by_a_callback_propagates_unchanged(points):
    def on_progress(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tingrow.triangulate(points, progress=on_progress)


def test_any_exception_of_the_callback_propagates_unchanged(points):
    class Stop(Exception):
        pass

    def on_progress(done, total):
        raise Stop(f"at {done}")

    with pytest.raises(Stop, match="at "):
        tingrow.triangulate(points, progress=on_progress)


def test_a_pending_sigint_is_seen_by_the_engine(points):
    # PyErr_SetInterrupt marks SIGINT as arrived, exactly as the C signal handler does, without
    # running any Python code; only the engine's own PyErr_CheckSignals can then turn it into
    # KeyboardInterrupt. Calling it (through ctypes, holding the GIL) as the progress callback
    # makes the "signal" arrive mid-run, deterministically. ctypes ignores the two arguments.
    set_interrupt = ctypes.pythonapi.PyErr_SetInterrupt
    set_interrupt.restype = None
    assert threading.current_thread() is threading.main_thread()
    with pytest.raises(KeyboardInterrupt):
        tingrow.triangulate(points, progress=set_interrupt)
    tri = tingrow.triangulate(points)  # nothing is left pending
    assert_valid(points, tri.triangles)


def test_cancelling_one_run_leaves_other_threads_running(points):
    token = tingrow.CancelToken()
    started = threading.Event()
    results = {}

    def cancelled_run():
        def on_progress(done, total):
            started.set()
            token.cancel()

        try:
            tingrow.triangulate(points, progress=on_progress, cancel=token)
        except tingrow.CancelledError:
            results["cancelled"] = True

    def full_run():
        started.wait()
        results["full"] = tingrow.triangulate(points)

    threads = [threading.Thread(target=cancelled_run), threading.Thread(target=full_run)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results["cancelled"]
    assert_valid(points, results["full"].triangles)
