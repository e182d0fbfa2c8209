"""Checks that a call releases the GIL (shared by test_mpc.py and test_sim.py)."""

import os
import threading
import time


def longest_main_thread_stall(work):
    """Run ``work`` in a thread while this thread keeps executing Python code; return (the
    longest gap between two of this thread's ticks, the duration of ``work``). A call that held
    the GIL would stall this thread for its whole length."""
    done = threading.Event()
    span = {}

    def run():
        t0 = time.perf_counter()
        work()
        span["work"] = time.perf_counter() - t0
        done.set()

    worker = threading.Thread(target=run)
    # from before the start: the new thread may run (and, holding the GIL, finish) before
    # start() returns here
    last = time.perf_counter()
    worker.start()
    gap = 0.0
    while not done.is_set():
        now = time.perf_counter()
        gap = max(gap, now - last)
        last = now
    worker.join()
    return gap, span["work"]


def parallel_speedup(work):
    """(serial time of two calls, time of the two in two threads)."""
    t0 = time.perf_counter()
    work()
    work()
    serial = time.perf_counter() - t0
    threads = [threading.Thread(target=work) for _ in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return serial, time.perf_counter() - t0


def machine_is_idle():
    """At least two cores and a 1-minute load below 1 (a busy machine cannot show a speed-up)."""
    return (os.cpu_count() or 1) >= 2 and os.getloadavg()[0] < 1.0
