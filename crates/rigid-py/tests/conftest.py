"""Shared inputs of the rigid package tests: random and hard rotations in both widths."""

import numpy as np
import pytest

TOL = {np.float64: 1e-12, np.float32: 1e-5}


@pytest.fixture(params=[np.float64, np.float32], ids=["f64", "f32"])
def dtype(request):
    return request.param


def tol(dtype):
    return TOL[dtype]


def hard_rotvecs():
    """Rotation vectors at θ = 0, 1e-8, π − 1e-7 and π about several axes, plus random ones."""
    axes = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, -2, 0.5]], float)
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = [0.0, 1e-8, 1e-4, 0.5, np.pi - 1e-7, np.pi]
    rows = [a * t for a in axes for t in angles]
    rng = np.random.default_rng(1)
    r = rng.normal(size=(200, 3))
    r *= (rng.uniform(0, np.pi, size=200) / np.linalg.norm(r, axis=1))[:, None]
    return np.vstack([np.array(rows), r])


def mats_180():
    """Exact 180° rotation matrices about the axes and a diagonal."""
    out = [np.diag([1.0, -1, -1]), np.diag([-1.0, 1, -1]), np.diag([-1.0, -1, 1])]
    a = np.array([1.0, 1, 0]) / np.sqrt(2)
    out.append(2 * np.outer(a, a) - np.eye(3))
    return np.array(out)


def stamps_during(call):
    """Runs `call()` while another thread counts; returns (stamps inside the call, its length).

    With the GIL released the counter keeps running during the call (~50 000 stamps a second);
    with it held it runs at most one switch interval (5 ms) after the call starts.
    """
    import threading
    import time

    stamps = []
    stop = threading.Event()

    def spin():
        k = 0
        while not stop.is_set():
            k += 1
            if k % 100 == 0:
                stamps.append(time.perf_counter())

    t = threading.Thread(target=spin)
    t.start()
    time.sleep(0.05)
    start = time.perf_counter()
    call()
    end = time.perf_counter()
    stop.set()
    t.join()
    return [s for s in stamps if start + 0.015 < s < end - 0.005], end - start
