"""rigid.average.angle_mean against the lecture's iteration written in numpy (CONVENTIONS.md
"Averages", "Angles") and scipy's circular mean, and rigid.distributed.angle_mean over
partitions against the local mean: same answer, same iterations, invalid rows named by their
global row."""

import json
import pickle

import numpy as np
import pytest
import scipy.stats

import rigid
import rigid.distributed as d

TOL = {np.float64: 1e-12, np.float32: 2e-6}


def wrap(x):
    """r(θ) = −π + mod(θ + π, 2π) (CONVENTIONS.md "Angles")."""
    return -np.pi + np.mod(x + np.pi, 2 * np.pi)


def lecture_mean(b, w=None, start=None, tol=1e-12, max_iterations=100):
    """The lecture's angle mean in numpy: from the circular mean (or `start`), β̃ ← r(β̃ + Σ αⱼ
    r(βⱼ − β̃)) with weights normalised to sum 1, until |step| < tol."""
    b = np.asarray(b, np.float64)
    a = np.ones(len(b)) if w is None else np.asarray(w, np.float64)
    a = a / a.sum()
    if start is None:
        s, c = (a * np.sin(b)).sum(), (a * np.cos(b)).sum()
        m = wrap(b[0]) if s == 0 and c == 0 else wrap(np.arctan2(s, c))
    else:
        m = wrap(start)
    first, it = m, 0
    step = (a * wrap(b - m)).sum()
    while abs(step) >= tol and it < max_iterations:
        m = wrap(m + step)
        it += 1
        step = (a * wrap(b - m)).sum()
    return {"mean": m, "start": first, "iterations": it, "residual": abs(step)}


def cdist(a, b):
    return abs(wrap(a - b))


def spread(n, dtype, seed=0, center=2.9, sigma=1.3):
    """Angles around `center` wide enough that many cross ±π (several iterations)."""
    rng = np.random.default_rng(seed)
    b = center + sigma * rng.normal(size=n)
    return b.astype(dtype), rng.uniform(0, 2, n).astype(dtype)


@pytest.mark.parametrize("weighted", [False, True])
def test_equals_the_lecture_iteration(weighted):
    b, w = spread(3001, np.float64)
    w = w if weighted else None
    r = rigid.average.angle_mean(b, w)
    want = lecture_mean(b, w)
    assert set(r) == {"mean", "start", "iterations", "residual", "converged"}
    assert cdist(r["mean"], want["mean"]) <= 1e-12
    assert cdist(r["start"], want["start"]) <= 1e-12
    assert r["iterations"] == want["iterations"] >= 2
    assert r["converged"] and r["residual"] < 1e-12
    assert -np.pi <= r["mean"] < np.pi


def test_start_picks_the_solution_and_weights_move_the_mean():
    # CONVENTIONS.md's example: {170°, −101°, 270°} reaches −127° from the circular mean (−123°)
    # and −7° from 0°.
    b = np.radians([170.0, -101.0, 270.0])
    r = rigid.average.angle_mean(b)
    assert abs(np.degrees(r["start"]) - -123) < 0.5
    assert abs(np.degrees(r["mean"]) - -127) < 0.5
    r0 = rigid.average.angle_mean(b, start=0.0)
    assert r0["start"] == 0.0 and abs(np.degrees(r0["mean"]) - -7) < 0.5
    assert cdist(r0["mean"], lecture_mean(b, start=0.0)["mean"]) <= 1e-12
    # A given start is wrapped.
    r2 = rigid.average.angle_mean(b, start=2 * np.pi)
    assert r2["start"] == 0.0 and cdist(r2["mean"], r0["mean"]) <= 1e-15
    w = np.array([1.0, 0.0, 3.0])
    rw = rigid.average.angle_mean(b, w)
    assert cdist(rw["mean"], lecture_mean(b, w)["mean"]) <= 1e-12
    # Zero-weight rows do not count: the mean of 170° (×1) and −90° (×3) by the iteration.
    assert cdist(rw["mean"], rigid.average.angle_mean(b[[0, 2]], w[[0, 2]])["mean"]) <= 1e-15


def test_tight_cluster_equals_scipy_circmean():
    rng = np.random.default_rng(4)
    b = 1.2 + 0.01 * rng.normal(size=2000)
    r = rigid.average.angle_mean(b)
    # The lecture's mean and the circular mean agree to O(σ³) for a tight cluster.
    assert cdist(r["mean"], scipy.stats.circmean(b, high=np.pi, low=-np.pi)) < 1e-6
    assert cdist(r["mean"], b.mean()) <= 1e-12


def test_wraps_around_pi():
    b = np.array([np.pi - 0.1, -np.pi + 0.1, np.pi - 0.05, -np.pi + 0.05, np.pi - 0.02])
    r = rigid.average.angle_mean(b)
    want = lecture_mean(b)
    assert -np.pi <= r["mean"] < np.pi
    assert cdist(r["mean"], want["mean"]) <= 1e-12
    assert cdist(r["mean"], np.pi - 0.004) <= 1e-12
    # Angles given outside [−π, π) give the same mean.
    shifted = b + 2 * np.pi * np.array([1, -3, 2, 0, 5])
    assert cdist(rigid.average.angle_mean(shifted)["mean"], r["mean"]) <= 1e-12
    # A symmetric set about π: the mean is π, reported as −π (CONVENTIONS.md "Angles").
    s = rigid.average.angle_mean(np.array([np.pi - 0.1, -np.pi + 0.1]))
    assert cdist(s["mean"], np.pi) <= 1e-15 and -np.pi <= s["mean"] < np.pi


def test_float32_runs_in_float32():
    b, w = spread(5000, np.float64, seed=2)
    r64 = rigid.average.angle_mean(b, w)
    r32 = rigid.average.angle_mean(b.astype(np.float32), w.astype(np.float32))
    # The result is a float32 value (widened exactly), close to the f64 mean; f32 stops at 1e-6.
    assert r32["mean"] == float(np.float32(r32["mean"]))
    assert r32["start"] == float(np.float32(r32["start"]))
    assert cdist(r32["mean"], r64["mean"]) < 1e-5
    assert r32["converged"] and r32["residual"] < 1e-6
    want = lecture_mean(b.astype(np.float32), w.astype(np.float32), tol=1e-6)
    assert cdist(r32["mean"], want["mean"]) < 1e-5


def test_threads_and_layout_give_the_same_bits():
    b, w = spread(70_000, np.float64, seed=5)
    one = rigid.average.angle_mean(b, w, threads=1)
    two = rigid.average.angle_mean(b, w, threads=2)
    strided = rigid.average.angle_mean(np.repeat(b, 2)[::2], np.repeat(w, 2)[::2], threads=2)
    assert one == two == strided


def test_options_tolerance_and_cap():
    b, _ = spread(500, np.float64, seed=6)
    capped = rigid.average.angle_mean(b, max_iterations=1, tolerance=1e-300)
    assert capped["iterations"] == 1 and not capped["converged"]
    want = lecture_mean(b, tol=1e-300, max_iterations=1)
    assert cdist(capped["mean"], want["mean"]) <= 1e-12
    assert abs(capped["residual"] - want["residual"]) <= 1e-12
    loose = rigid.average.angle_mean(b, tolerance=10.0)
    assert loose["iterations"] == 0 and loose["mean"] == loose["start"]


def test_bad_input_is_named():
    b = np.linspace(-1, 1, 20)
    nan = b.copy()
    nan[7] = np.nan
    with pytest.raises(ValueError, match="angle at row 7 is NaN or infinite"):
        rigid.average.angle_mean(nan)
    inf = b.copy()
    inf[3] = -np.inf
    with pytest.raises(ValueError, match="angle at row 3 is NaN or infinite"):
        rigid.average.angle_mean(inf)
    w = np.ones(20)
    w[11] = -1
    with pytest.raises(ValueError, match="weight at row 11 is negative"):
        rigid.average.angle_mean(b, w)
    w[11] = np.nan
    with pytest.raises(ValueError, match="weight at row 11"):
        rigid.average.angle_mean(b, w)
    with pytest.raises(ValueError, match="empty"):
        rigid.average.angle_mean(np.zeros(0))
    with pytest.raises(ValueError, match="all weights are zero"):
        rigid.average.angle_mean(b, np.zeros(20))
    with pytest.raises(ValueError, match="tolerance"):
        rigid.average.angle_mean(b, tolerance=-1.0)
    with pytest.raises(ValueError, match="start NaN"):
        rigid.average.angle_mean(b, start=float("nan"))
    with pytest.raises(ValueError, match="start 1e300"):
        rigid.average.angle_mean(b.astype(np.float32), start=1e300)
    with pytest.raises(ValueError, match="threads"):
        rigid.average.angle_mean(b, threads=0)


def test_wrong_dtype_or_shape_is_a_type_error():
    with pytest.raises(TypeError):
        rigid.average.angle_mean(np.arange(5))
    with pytest.raises(TypeError):
        rigid.average.angle_mean(np.zeros((5, 2)))
    with pytest.raises(TypeError):
        rigid.average.angle_mean(np.zeros(5), np.ones(5, np.float32))
    with pytest.raises(ValueError, match="lengths must be equal"):
        rigid.average.angle_mean(np.zeros(5), np.ones(4))


# ---------------------------------------------------------------------------------------------
# Distributed
# ---------------------------------------------------------------------------------------------


def cuts(n):
    seven = [0, 0, 3, n // 7, n // 7 + 1, n // 2, n // 2, n - 5, n]
    return [[0, n], [0, n // 2 + 1, n], seven]


def split(b, w, c):
    return [(b[x:y], None if w is None else w[x:y]) for x, y in zip(c[:-1], c[1:])]


@pytest.mark.parametrize("dtype", [np.float64, np.float32], ids=["f64", "f32"])
@pytest.mark.parametrize("weighted", [False, True])
@pytest.mark.parametrize(
    "opts",
    [{}, {"start": 0.3}, {"max_iterations": 2, "tolerance": 1e-300}],
    ids=["default", "start", "capped"],
)
def test_partitions_equal_the_local_mean(dtype, weighted, opts):
    b, w = spread(5001, dtype, seed=1, sigma=2.0)
    w = w if weighted else None
    local = rigid.average.angle_mean(b, w, threads=1, **opts)
    assert local["iterations"] >= 2
    for c in cuts(len(b)):
        passes = d.LocalPasses(split(b, w, c))
        r = d.angle_mean(passes, **opts)
        assert cdist(r["mean"], local["mean"]) <= TOL[dtype], c
        assert cdist(r["start"], local["start"]) <= TOL[dtype], c
        assert r["iterations"] == local["iterations"], c
        assert abs(r["residual"] - local["residual"]) <= TOL[dtype]
        assert r["converged"] == local["converged"]
        assert r["passes"] == passes.count == 1 + r["iterations"] + 1
        if dtype == np.float32:
            assert r["mean"] == float(np.float32(r["mean"]))


def test_zero_resultant_starts_at_the_row_of_the_smallest_key():
    b = np.array([0.25, 1.5, -2.0, 3.0])
    # Partitions returned out of order: the first row is the one of the smallest key.
    parts = [d.angle_pass(b[k : k + 1], offset=k) for k in (3, 1, 0, 2)]
    merged = d.merge(parts)
    assert merged["first"] == (0, 0.25)
    assert d.AngleDriver(merged).next_pass()["mean"] != 0.25
    # No circular mean (a resultant of exactly zero): the iteration starts at that row's angle.
    merged["sin"] = merged["cos"] = 0.0
    assert d.AngleDriver(merged).next_pass()["mean"] == 0.25


def test_invalid_rows_are_reported_with_their_global_row():
    b, w = spread(3000, np.float64)
    parts = [0, 1000, 2000, 3000]
    bad = b.copy()
    bad[2500] = np.nan
    bad[2700] = np.inf
    with pytest.raises(ValueError, match=r"angle at row 2500 is NaN or infinite") as e:
        d.angle_mean(d.LocalPasses(split(bad, w, parts)))
    assert "partition" not in str(e.value)
    bad[1500] = np.inf
    for c in [parts, *cuts(3000)]:
        # The global smallest bad row, not the first partition's to report one.
        with pytest.raises(ValueError, match=r"angle at row 1500 is NaN"):
            d.angle_mean(d.LocalPasses(split(bad, w, c)))
    bad_w = w.copy()
    bad_w[2901] = -1.0
    with pytest.raises(ValueError, match=r"weight at row 2901 is negative"):
        d.angle_mean(d.LocalPasses(split(b, bad_w, parts)))
    # A bad angle is reported before a bad weight, as the local mean does.
    with pytest.raises(ValueError, match=r"angle at row 1500"):
        d.angle_mean(d.LocalPasses(split(bad, bad_w, parts)))
    with pytest.raises(ValueError, match="all weights are zero"):
        d.angle_mean(d.LocalPasses(split(b, np.zeros(3000), parts)))
    with pytest.raises(ValueError, match="empty"):
        d.angle_mean(d.LocalPasses([]))
    with pytest.raises(ValueError, match="empty"):
        d.angle_mean(d.LocalPasses([(b[:0], None), (b[:0], None)]))


def test_invalid_row_is_located_by_the_passes():
    class Keyed(d.LocalPasses):
        def locate(self, key):
            return f"row {key} (here)"

    b = np.zeros(10)
    b[4] = np.nan
    with pytest.raises(ValueError, match=r"angle at row 4 \(here\) is NaN"):
        d.angle_mean(Keyed(split(b, None, [0, 3, 10])))


def test_partials_pickle_and_round_trip_through_json():
    b, w = spread(4000, np.float64, seed=7)
    parts = [d.angle_pass(b[x:y], w[x:y], offset=x) for x, y in [(0, 7), (7, 2000), (2000, 4000)]]
    again = [d.loads(json.loads(json.dumps(d.dumps(p)))) for p in parts]
    assert d.merge(again) == d.merge(parts)
    assert pickle.loads(pickle.dumps(parts[1])) == parts[1]
    fwd, rev = d.merge(parts), d.merge(parts[::-1])
    assert fwd["rows"] == rev["rows"] == 4000 and fwd["first"] == (0, b[0])
    assert abs(fwd["sin"] - rev["sin"]) <= 1e-12 and abs(fwd["cos"] - rev["cos"]) <= 1e-12
    drv = d.AngleDriver(fwd)
    params = drv.next_pass()
    steps = [d.angle_step_pass(b[x:y], w[x:y], params=params) for x, y in [(0, 2000), (2000, 4000)]]
    step = d.merge([d.loads(d.dumps(s)) for s in steps])
    assert step["kind"] == "angle_step" and step["rows"] == 4000
    drv.step(step)


def test_merges_and_passes_check_dtypes():
    b, w = spread(100, np.float64)
    p64 = d.angle_pass(b, w)
    p32 = d.angle_pass(b.astype(np.float32))
    with pytest.raises(TypeError, match="float32 and float64"):
        d.merge_angle(p64, p32)
    params = d.AngleDriver(p64).next_pass()
    with pytest.raises(TypeError, match="angles are float32 but the angle mean runs in float64"):
        d.angle_step_pass(b.astype(np.float32), params=params)
    s32 = d.angle_step_pass(b.astype(np.float32), params=d.AngleDriver(p32).next_pass())
    with pytest.raises(TypeError, match="float32 and float64"):
        d.merge_angle_step(d.angle_step_pass(b, w, params=params), s32)
    with pytest.raises(ValueError, match="no .* entry"):
        d.merge_angle(p64, {"dtype": "float64"})
    with pytest.raises(ValueError, match="lengths must be equal"):
        d.angle_pass(b, w[:50])
    with pytest.raises(ValueError, match="start"):
        d.AngleDriver(p64, start=float("inf"))


def test_gil_released_during_a_long_mean():
    from conftest import stamps_during

    b, w = spread(4_000_000, np.float64, seed=8)
    rigid.average.angle_mean(b[:10], threads=1)  # warm up
    inside, took = stamps_during(lambda: rigid.average.angle_mean(b, w, threads=1))
    assert took > 0.03, took
    assert len(inside) > 1000, (len(inside), took)
