"""Jobs run without the GIL; a progress callback sees every step; an exception it raises, or
Ctrl-C (KeyboardInterrupt), stops the job at once and reaches the caller unchanged."""

import os
import signal
import threading
import time

import pytest

from conftest import smg
from test_views import many_users


def test_the_callback_sees_every_iteration(storage_scenario, g2_scenario):
    events = []
    smg.learn(storage_scenario, iterations=25, progress=events.append)
    assert [(e.task, e.done, e.total) for e in events] == [("FP+MDP iteration", k, 25) for k in range(1, 26)]
    assert all(e.value is None and not e.phase for e in events)

    events = []
    smg.price(g2_scenario, progress=events.append)
    points = len(g2_scenario.grid["alpha"]) * len(g2_scenario.grid["beta"])
    assert [(e.task, e.done, e.total) for e in events] == [("pricing grid point", k, points)
                                                           for k in range(1, points + 1)]

    events = []
    solution = smg.solve(g2_scenario, solver="fip", progress=events.append)
    assert [e.done for e in events] == list(range(1, solution.fip["iterations"] + 1))
    assert [e.value for e in events] == solution.fip["max_delta_v"].tolist()  # FIP's max dV per iteration

    events = []
    smg.run_report(storage_scenario, learn_iterations=5, progress=events.append)
    assert any(e.phase for e in events)  # each job of the report announces itself
    assert [e.done for e in events if e.task == "FP+MDP iteration"] == [1, 2, 3, 4, 5]


class Stop(Exception):
    pass


def test_an_exception_in_the_callback_stops_the_job(storage_scenario):
    seen = []

    def stop_at_seven(event):
        seen.append(event.done)
        if event.done == 7:
            raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        smg.learn(storage_scenario, iterations=10_000, progress=stop_at_seven)
    assert seen == list(range(1, 8))
    # Nothing is left behind: the next job runs normally.
    assert smg.learn(storage_scenario, iterations=3).iterations == 3


@pytest.fixture
def ctrl_c_raises():
    """Python's own SIGINT handler for the test, whatever the process inherited: a process started
    in the background by a shell without job control ignores SIGINT, and Python then installs no
    handler, so Ctrl-C would not reach the job (the test would run its 10^9 iterations)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_interrupts_a_long_learn(storage_scenario, ctrl_c_raises):
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            smg.learn(storage_scenario, iterations=10**9, nashconv="none", checkpoint_every=0)
    finally:
        timer.cancel()
    # 10^9 iterations would take hours; the job stopped within the signal-check interval (50 ms of progress).
    assert time.monotonic() - start < 30
    assert smg.learn(storage_scenario, iterations=3).iterations == 3


def test_the_gil_is_released_while_a_job_runs():
    scenario = many_users(300_000)
    count = [0]
    running = threading.Event()
    done = threading.Event()

    def count_while_running():
        running.set()
        while not done.is_set():
            count[0] += 1

    thread = threading.Thread(target=count_while_running)
    thread.start()
    running.wait()
    try:
        before = count[0]
        # The potential maximiser: no progress callbacks at all. Solved again until the solves
        # have taken 50 ms in all, whatever the machine's speed (one took 9.7 ms on an idle one).
        seconds = 0.0
        while seconds < 0.05:
            seconds += smg.solve(scenario).seconds
        during = count[0] - before
    finally:
        done.set()
        thread.join()
    # With the GIL held for the whole solve, the counting thread could not have run.
    assert during > 1000, f"the other thread counted {during} times during {seconds:.3f} s of solves"


def test_each_step_says_its_time_its_rate_and_what_is_left(storage_scenario):
    events = []
    smg.learn(storage_scenario, iterations=200, progress=events.append)
    first, middle, last = events[0], events[99], events[-1]
    assert first.elapsed_seconds == 0 and first.steps_per_second is None  # the count's clock starts there
    elapsed = [e.elapsed_seconds for e in events]
    assert elapsed == sorted(elapsed) and last.elapsed_seconds > 0
    # 99 steps since the clock started, 100 left of 200:
    assert middle.steps_per_second == pytest.approx(99 / middle.elapsed_seconds)
    assert middle.remaining_seconds == pytest.approx(100 / middle.steps_per_second)
    assert last.remaining_seconds == 0
