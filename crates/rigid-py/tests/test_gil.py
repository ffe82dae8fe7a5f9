"""Every call releases the GIL while its kernel runs; the package imports without threads."""

import subprocess
import sys
import threading
import time

import numpy as np

import rigid


def test_gil_released_during_a_long_call():
    rv = np.random.default_rng(30).normal(size=(4_000_000, 3))
    stamps = []
    stop = threading.Event()

    def spin():
        k = 0
        while not stop.is_set():
            k += 1
            if k % 100 == 0:
                stamps.append(time.perf_counter())

    rigid.quat.exp(rv[:10], threads=1)  # warm up
    t = threading.Thread(target=spin)
    t.start()
    time.sleep(0.05)
    start = time.perf_counter()
    rigid.so3.exp(rv, threads=1)
    end = time.perf_counter()
    stop.set()
    t.join()
    # With the GIL held, the counter thread can run at most one switch interval (5 ms) after
    # `start` is read and none until the call returns: count its progress well inside the call.
    inside = [s for s in stamps if start + 0.015 < s < end - 0.005]
    assert end - start > 0.03, end - start
    # Measured: ~50 000 stamps inside a 1 s call with the GIL released, ~50 with it held (a
    # build whose calls skipped `py.detach`).
    assert len(inside) > 1000, (len(inside), end - start)


def test_import_starts_no_threads():
    code = "import threading, os, rigid; print(len(os.listdir('/proc/self/task')))"
    n = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert int(n.stdout) == 1, n.stdout


def test_nothing_panics_on_hostile_inputs():
    # Wrong-dtype poses in tuples, zero-size matrices, huge values: exceptions or numbers only.
    huge = np.full((3, 4), 1e308)
    assert np.isfinite(rigid.quat.normalize(huge)).all()
    tiny = np.full((3, 4), 1e-320)
    assert np.isfinite(rigid.quat.normalize(tiny)).all()
    for bad in [(np.zeros((2, 3), np.float32), np.zeros((2, 4))), (np.zeros(3), np.zeros((2, 4)))]:
        try:
            rigid.se3.inverse(bad)
        except (TypeError, ValueError):
            pass
    assert rigid.se3.exp(np.zeros((0, 6))).shape == (0, 7)
    assert rigid.euler.from_quats(np.zeros((0, 4)))[1].shape == (0,)
