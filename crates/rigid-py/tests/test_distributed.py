"""rigid.distributed: the partitioned average equals rigid.average.average, in the pass count
1 + iterations + 1, and reports invalid rows with their global row."""

import numpy as np
import pyarrow as pa
import pytest

import rigid
import rigid.distributed as d

TOL = {np.float64: 1e-12, np.float32: 2e-6}


def qdist(a, b):
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    return 2 * np.arccos(min(1.0, abs(float(a @ b)) / np.linalg.norm(a) / np.linalg.norm(b)))


def cuts(n):
    seven = [0, 0, 3, n // 7, n // 7 + 1, n // 2, n // 2, n - 5, n]
    return [[0, n], [0, n // 2 + 1, n], seven]


def data(n, dtype, seed=0, spread=0.2):
    rng = np.random.default_rng(seed)
    q = np.array([0.8, 0.2, -0.5, 0.3]) + spread * rng.normal(size=(n, 4))
    q[::3] *= -1
    return q.astype(dtype), rng.uniform(0, 2, n).astype(dtype)


def split(q, w, c):
    return [(q[a:b], None if w is None else w[a:b]) for a, b in zip(c[:-1], c[1:])]


@pytest.mark.parametrize("dtype", [np.float64, np.float32], ids=["f64", "f32"])
@pytest.mark.parametrize("weighted", [False, True])
@pytest.mark.parametrize(
    "opts",
    [{}, {"method": "chordal"}, {"max_iterations": 2, "tolerance": 1e-300}],
    ids=["geodesic", "chordal", "capped"],
)
def test_partitions_equal_the_local_average(dtype, weighted, opts):
    q, w = data(5001, dtype)
    w = w if weighted else None
    local = rigid.average.average(q, w, threads=1, **opts)
    for c in cuts(len(q)):
        passes = d.LocalPasses(split(q, w, c))
        r = d.average(passes, **opts)
        assert r["average"].dtype == dtype
        assert qdist(r["average"], local["average"]) <= TOL[dtype], c
        assert r["iterations"] == local["iterations"], c
        assert abs(r["residual"] - local["residual"]) <= TOL[dtype]
        assert (r["converged"], r["unique"]) == (local["converged"], local["unique"])
        assert r["passes"] == passes.count == 1 + r["iterations"] + 1


def test_start_first_and_given():
    q, w = data(999, np.float64, seed=3, spread=0.05)
    local = rigid.average.average(q, w, threads=1)
    for start in ["first", [0.8, 0.2, -0.5, 0.3]]:
        r = d.average(d.LocalPasses(split(q, w, cuts(999)[2])), start=start)
        # A tight set has one geodesic mean: the other starts reach the local one.
        assert qdist(r["average"], local["average"]) <= 1e-11
        assert r["converged"] and r["residual"] < 1e-12
    r = d.average(d.LocalPasses(split(q, w, [0, 999])), start="first")
    assert qdist(r["start"], q[0]) <= 1e-15


def test_invalid_rows_are_reported_with_their_global_row():
    q, w = data(3000, np.float64)
    bad = q.copy()
    bad[2750, 1] = np.nan
    bad_w = w.copy()
    bad_w[2901] = -1.0
    for c in cuts(3000):
        with pytest.raises(ValueError, match=r"quaternion at row 2750 is non-finite"):
            d.average(d.LocalPasses(split(bad, w, c)))
        # A bad weight is reported before a bad quaternion, as the local average does.
        with pytest.raises(ValueError, match=r"weight at row 2901 is negative"):
            d.average(d.LocalPasses(split(bad, bad_w, c)))
        with pytest.raises(ValueError, match="all weights are zero"):
            d.average(d.LocalPasses(split(q, np.zeros(3000), c)))
    with pytest.raises(ValueError, match="empty"):
        d.average(d.LocalPasses([]))
    with pytest.raises(ValueError, match="empty"):
        d.average(d.LocalPasses([(q[:0], None), (q[:0], None)]))


def test_merge_is_order_independent_and_checks_dtypes():
    q, w = data(4000, np.float64)
    parts = [d.moment_pass(q[a:b], w[a:b], offset=a) for a, b in [(0, 7), (7, 2000), (2000, 4000)]]
    fwd, rev = d.merge(parts), d.merge(parts[::-1])
    assert fwd["rows"] == rev["rows"] == 4000
    assert np.allclose(fwd["m"], rev["m"], rtol=1e-14, atol=0)
    p32 = d.moment_pass(q[:5].astype(np.float32))
    with pytest.raises(TypeError, match="float32 and float64"):
        d.merge_moment(parts[0], p32)
    with pytest.raises(ValueError, match="unknown kind"):
        d.merge([{"kind": "nope"}])
    with pytest.raises(ValueError, match="no .* entry"):
        d.merge_moment(parts[0], {"dtype": "float64"})


def test_error_pass_refuses_another_width_and_bad_lengths():
    q, w = data(100, np.float64)
    drv = d.AverageDriver(d.moment_pass(q, w))
    params = drv.next_pass()
    with pytest.raises(TypeError, match="float32"):
        d.error_pass(q.astype(np.float32), params=params)
    with pytest.raises(ValueError, match="lengths must be equal"):
        d.moment_pass(q, w[:50])


def test_row_keys_order_partitions_then_rows():
    assert d.split_key(d.row_key(3, 17)) == (3, 17)
    assert d.row_key(2, 2**32 - 1) < d.row_key(3, 0)
    with pytest.raises(ValueError, match="2\\^32"):
        d.row_key(0, 2**32)


def test_arrow_quats_checks_columns():
    t = pa.table({c: pa.array([1.0, 0.0]) for c in d.QUAT_COLUMNS})
    q, w = d.arrow_quats(t)
    assert q.shape == (2, 4) and q.dtype == np.float64 and w is None
    with pytest.raises(ValueError, match="no column 'w'"):
        d.arrow_quats(t, weight="w")
    t2 = t.set_column(1, "qx", pa.array([1.0, None]))
    with pytest.raises(ValueError, match="column 'qx': null at row 1"):
        d.arrow_quats(t2)
    t3 = t.set_column(1, "qx", pa.array([1.0, 0.0], pa.float32()))
    with pytest.raises(ValueError, match="mixed widths"):
        d.arrow_quats(t3)
    t4 = t.set_column(1, "qx", pa.array([1, 0]))
    with pytest.raises(ValueError, match="type int64"):
        d.arrow_quats(t4)
