"""Progress and cancellation of long runs: deterministic, no timed signals.

Each test makes the cancelling event happen from inside the run (a progress callback), so the
outcome does not depend on how fast the machine is. With one engine thread the number of
callback calls is exact; with all cores the engine's workers report independently, so only
bounds are asserted.
"""

from __future__ import annotations

import ctypes
import os
import signal
import threading

import pytest
from conftest import assert_valid, uniform

import tingrow

N = 300_000  # ~600 000 triangles: several progress calls per run
THREADS = [1, 0]
# With several workers, calls already past the "stop?" check when the stop came still finish.
SLACK = {1: 0, 0: 2 * (os.cpu_count() or 1)}


@pytest.fixture(scope="module")
def points():
    return uniform(N, seed=50)


@pytest.mark.parametrize("threads", THREADS)
def test_progress_is_reported(points, threads):
    calls = []
    tri = tingrow.triangulate(points, threads=threads, progress=lambda done, total: calls.append((done, total)))
    assert_valid(points, tri.triangles)
    assert len(calls) >= 3
    assert all(0 < d <= t for d, t in calls)
    if threads == 1:
        done = [d for d, _ in calls]
        assert done == sorted(done), "one engine counts up"


@pytest.mark.parametrize("threads", THREADS)
def test_a_token_cancelled_from_another_thread_stops_the_run(points, threads):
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
        tingrow.triangulate(points, threads=threads, progress=on_progress, cancel=token)
    assert info.value.kind == "cancelled"
    assert token.cancelled
    assert 2 <= len(calls) <= 2 + SLACK[threads], "stopped right after the cancel"
    # The token keeps cancelling; a fresh one does not.
    with pytest.raises(tingrow.CancelledError):
        tingrow.triangulate(points, threads=threads, cancel=token)
    tri = tingrow.triangulate(points, threads=threads, cancel=tingrow.CancelToken())
    assert_valid(points, tri.triangles)


def test_a_token_cancelled_before_the_call_stops_at_the_first_look(points):
    token = tingrow.CancelToken()
    assert repr(token) == "CancelToken(cancelled=False)"
    token.cancel()
    assert repr(token) == "CancelToken(cancelled=True)"
    calls = []
    with pytest.raises(tingrow.CancelledError):
        tingrow.triangulate(points, threads=1, cancel=token, progress=lambda d, t: calls.append(d))
    assert calls == [], "a cancelled token is looked at before the callback"


@pytest.mark.parametrize("threads", THREADS)
def test_a_progress_callback_returning_false_cancels(points, threads):
    calls = []

    def on_progress(done, total):
        calls.append(done)
        return len(calls) < 3  # True, True, False

    with pytest.raises(tingrow.CancelledError):
        tingrow.triangulate(points, threads=threads, progress=on_progress)
    assert 3 <= len(calls) <= 3 + SLACK[threads]
    # Falsy values other than False itself (None, 0) do not cancel.
    tri = tingrow.triangulate(points, threads=threads, progress=lambda d, t: 0)
    assert_valid(points, tri.triangles)


@pytest.mark.parametrize("threads", THREADS)
def test_keyboard_interrupt_raised_by_a_callback_propagates_unchanged(points, threads):
    calls = []

    def on_progress(done, total):
        calls.append(done)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tingrow.triangulate(points, threads=threads, progress=on_progress)
    assert 1 <= len(calls) <= 1 + SLACK[threads]


def test_any_exception_of_the_callback_propagates_unchanged(points):
    class Stop(Exception):
        pass

    def on_progress(done, total):
        raise Stop(f"at {done}")

    with pytest.raises(Stop, match="at 65536"):
        tingrow.triangulate(points, threads=1, progress=on_progress)


def interrupt_function():
    """PyErr_SetInterrupt as a callable: marks SIGINT as arrived, exactly as the C signal
    handler does, without running any Python code. ctypes holds the GIL while calling it and
    ignores the (done, total) arguments."""
    set_interrupt = ctypes.pythonapi.PyErr_SetInterrupt
    set_interrupt.restype = None
    return set_interrupt


def test_a_sigint_during_the_run_is_seen_by_the_engine(points):
    # Used as the progress callback, PyErr_SetInterrupt makes "Ctrl-C" arrive mid-run. The
    # Python-level SIGINT handler cancels a token: if tingrow's own PyErr_CheckSignals runs the
    # handler during the run, the run stops with CancelledError; if nobody looked until the
    # call returned, it would return normally. So this tells the two apart, deterministically.
    assert threading.current_thread() is threading.main_thread()
    token = tingrow.CancelToken()
    previous = signal.signal(signal.SIGINT, lambda signum, frame: token.cancel())
    try:
        with pytest.raises(tingrow.CancelledError):
            tingrow.triangulate(points, threads=1, progress=interrupt_function(), cancel=token)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert token.cancelled


@pytest.mark.parametrize("threads", THREADS)
def test_ctrl_c_during_the_run_raises_keyboard_interrupt(points, threads):
    # Python's own Ctrl-C handler, as in an interactive session. (A process started in the
    # background by a non-interactive shell inherits SIGINT ignored, and Python then leaves
    # it ignored; install the default handler for this test either way.)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            tingrow.triangulate(points, threads=threads, progress=interrupt_function())
    finally:
        signal.signal(signal.SIGINT, previous)
    tri = tingrow.triangulate(points, threads=threads)  # nothing is left pending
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


def test_reading_and_cancelling_in_a_worker_thread(points):
    # Off the main thread there is no signal watchdog; tokens and callbacks still work.
    token = tingrow.CancelToken()
    outcome = []

    def work():
        try:
            tingrow.triangulate(points, threads=1, cancel=token, progress=lambda d, t: token.cancel())
        except tingrow.CancelledError:
            outcome.append("cancelled")

    t = threading.Thread(target=work)
    t.start()
    t.join()
    assert outcome == ["cancelled"]
