"""Every call releases the GIL while its kernel runs; the package imports without threads."""

import subprocess
import sys

import numpy as np

import rigid
from conftest import stamps_during


def test_gil_released_during_a_long_call():
    rv = np.random.default_rng(30).normal(size=(4_000_000, 3))
    rigid.quat.exp(rv[:10], threads=1)  # warm up
    inside, took = stamps_during(lambda: rigid.so3.exp(rv, threads=1))
    assert took > 0.03, took
    # Measured: ~50 000 stamps inside a 1 s call with the GIL released, ~50 with it held (a
    # build whose calls skipped `py.detach`).
    assert len(inside) > 1000, (len(inside), took)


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
