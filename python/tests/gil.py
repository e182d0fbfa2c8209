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


def parallel_speedup(work, other=None):
    """(serial time of ``work`` and ``other`` (default: ``work`` again), time of the two in two
    threads). Two calls on one object that serializes its calls (a controller's lock) cannot
    overlap: give two objects' works."""
    other = other or work
    t0 = time.perf_counter()
    work()
    other()
    serial = time.perf_counter() - t0
    threads = [threading.Thread(target=w) for w in (work, other)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return serial, time.perf_counter() - t0


def _cpu_times():
    with open("/proc/stat") as f:
        fields = [int(v) for v in f.readline().split()[1:]]
    return sum(fields), fields[3] + fields[4]  # all, idle + iowait (jiffies)


def idle_cores(span=0.5):
    """How many cores were idle over the last ``span`` seconds (from /proc/stat; the 1-minute
    load average lags by a minute)."""
    try:
        total0, idle0 = _cpu_times()
        time.sleep(span)
        total1, idle1 = _cpu_times()
    except (OSError, ValueError, IndexError):
        return 0.0
    if total1 <= total0:
        return 0.0
    return (os.cpu_count() or 1) * (idle1 - idle0) / (total1 - total0)


def machine_is_idle():
    """At least two cores, 1.6 of them idle right now (a busy machine cannot show a speed-up;
    CTest runs python.pytest alone, RUN_SERIAL)."""
    return (os.cpu_count() or 1) >= 2 and idle_cores() >= 1.6
