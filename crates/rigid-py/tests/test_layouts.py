"""Memory layouts: C-ordered arrays (read piece by piece through scratch), F-ordered ones
(read in place), other strides, out= of either order, broadcasting, thread counts, validation
reports, and the GIL on the piecewise path."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import rigid
from conftest import stamps_during

# Lengths around the piece size (2048 rows) and the serial threshold (16 Ki rows).
LENGTHS = [1, 7, 2047, 2048, 2049, 5000, 16383, 16385, 70_001]


def unary_cases(n, rng):
    rv = rng.normal(size=(n, 3))
    q = Rotation.from_rotvec(rv).as_quat(scalar_first=True)
    m = Rotation.from_rotvec(rv).as_matrix()
    p = np.column_stack([rng.normal(size=(n, 3)), q])
    tw = rng.normal(size=(n, 6))
    return [
        (rigid.quat.exp, rv), (rigid.quat.log, q), (rigid.quat.from_mats, m),
        (rigid.quat.normalize, 2 * q), (rigid.so3.exp, rv), (rigid.so3.log, m),
        (rigid.so3.from_quats, q), (rigid.se3.exp, tw), (rigid.se3.log, p),
        (rigid.se3.inverse, p), (rigid.se2.exp, rv), (rigid.so2.wrap, 5 * rv[:, 0].copy()),
    ]


@pytest.mark.parametrize("n", LENGTHS)
def test_c_f_strided_and_threads_agree_bit_for_bit(n):
    rng = np.random.default_rng(n)
    for f, x in unary_cases(n, rng):
        c = f(x, threads=1)
        assert c.flags.c_contiguous or n == 1
        for args in [dict(threads=2), dict(threads=None)]:
            assert np.array_equal(f(x, **args), c, equal_nan=True), (f.__name__, args)
        fx = np.asfortranarray(x)
        got = f(fx, threads=2)
        assert np.array_equal(got, c), f.__name__
        if x.ndim == 2 and n > 1:
            assert got.flags.f_contiguous, f.__name__  # F in, F out
            o = np.empty(c.shape, order="F")
            f(x, out=o, threads=2)
            assert np.array_equal(o, c), f.__name__  # C in, F out
            o = np.empty(c.shape)
            f(fx, out=o)
            assert np.array_equal(o, c), f.__name__  # F in, C out
        strided = np.repeat(x, 2, axis=0)[::2]
        assert np.array_equal(f(strided), c), f.__name__


@pytest.mark.parametrize("n", [3, 2049, 40_000])
def test_binary_broadcast_and_mixed_orders(n):
    rng = np.random.default_rng(1)
    qa = Rotation.random(n, random_state=2).as_quat(scalar_first=True)
    qb = Rotation.random(n, random_state=3).as_quat(scalar_first=True)
    full = rigid.quat.compose(qa, qb)
    assert np.array_equal(rigid.quat.compose(np.asfortranarray(qa), qb, threads=2), full)
    assert np.array_equal(rigid.quat.compose(qa, np.asfortranarray(qb)), full)
    # One quaternion, as (4,) or as one row (1, 4), is broadcast like numpy broadcasts.
    one = rigid.quat.compose(qa[0], qb)
    assert np.array_equal(rigid.quat.compose(qa[:1], qb), one)
    assert np.array_equal(rigid.quat.compose(np.tile(qa[0], (n, 1)), qb), one)
    pa = np.column_stack([rng.normal(size=(n, 3)), qa])
    pb = np.column_stack([rng.normal(size=(n, 3)), qb])
    c = rigid.se3.compose(pa, pb)
    tup = rigid.se3.compose((np.ascontiguousarray(pa[:, :3]), np.asfortranarray(pa[:, 3:])), pb)
    assert np.array_equal(c, tup)
    assert np.array_equal(rigid.se3.compose(pa[1], pb), rigid.se3.compose(np.tile(pa[1], (n, 1)), pb))


def test_transform_and_rotate_layouts():
    rng = np.random.default_rng(4)
    pts = rng.normal(size=(30_000, 3))
    pose = np.array([1.0, -2, 0.5, *Rotation.random(random_state=5).as_quat(scalar_first=True)])
    c = rigid.points.transform(pose, pts)
    f = rigid.points.transform(pose, np.asfortranarray(pts))
    np.testing.assert_allclose(c, f, atol=1e-13)
    r = Rotation.from_quat(pose[3:], scalar_first=True)
    np.testing.assert_allclose(c, r.apply(pts) + pose[:3], atol=1e-12)
    poses = np.tile(pose, (30_000, 1))
    np.testing.assert_allclose(rigid.points.transform(poses, pts), c, atol=1e-12)
    np.testing.assert_allclose(rigid.points.rotate(pose[3:], pts), r.apply(pts), atol=1e-12)
    o = np.empty((30_000, 3), order="F")
    rigid.points.rotate(pose[3:], pts, out=o)
    np.testing.assert_allclose(o, r.apply(pts), atol=1e-12)


def test_empty_arrays_of_every_new_function():
    z = np.zeros
    assert rigid.so2.wrap(z(0)).shape == (0,)
    assert rigid.se2.compose(z((0, 3)), z((0, 3))).shape == (0, 3)
    assert rigid.se2.act(z((0, 3)), z((0, 2))).shape == (0, 2)
    assert rigid.quat.slerp(z((0, 4)), z((0, 4)), z(0)).shape == (0, 4)
    assert rigid.se3.interpolate(z((0, 7)), z((0, 7)), 0.5).shape == (0, 7)
    assert rigid.trajectory.relative(z((0, 7))).shape == (0, 7)
    assert rigid.trajectory.accumulate(z((0, 7))).shape == (0, 7)
    assert rigid.quat.sign_continuity(z((0, 4))).shape == (0, 4)
    assert rigid.euler.to_quats(z((0, 3)), "XYZ").shape == (0, 4)
    assert rigid.quat.validate(z((0, 4))) == {"rows": 0, "bad": 0, "first_bad": None, "ok": True}


@pytest.mark.parametrize("f, shape", [
    (rigid.se2.compose, (4, 2)), (rigid.se2.act, (4, 4)), (rigid.quat.slerp, (4, 3)),
    (rigid.se3.interpolate, (4, 6)), (rigid.so2.compose, (4, 2)),
])
def test_wrong_shapes_and_dtypes_of_new_functions(f, shape):
    args = {rigid.se2.compose: 2, rigid.se2.act: 2, rigid.quat.slerp: 3, rigid.se3.interpolate: 3,
            rigid.so2.compose: 2}[f]
    with pytest.raises(TypeError, match="shape"):
        f(*([np.zeros(shape)] * args))
    with pytest.raises(TypeError, match="dtype"):
        f(*([np.zeros(shape, np.int32)] * args))


def test_validation_reports():
    q = Rotation.random(1000, random_state=6).as_quat(scalar_first=True)
    assert rigid.quat.validate(q) == {"rows": 1000, "bad": 0, "first_bad": None, "ok": True}
    q[[5, 700]] = 0
    q[900, 2] = np.nan
    for x in (q, np.asfortranarray(q), q.astype(np.float32)):
        assert rigid.quat.validate(x) == {"rows": 1000, "bad": 3, "first_bad": 5, "ok": False}
    m = Rotation.random(100, random_state=7).as_matrix()
    assert rigid.so3.validate(m)["ok"]
    m[42] *= 1.001  # det > 0 but not orthogonal: used as given elsewhere, reported here
    m[60] = -m[60]  # det < 0
    rep = rigid.so3.validate(m)
    assert rep["bad"] == 2 and rep["first_bad"] == 42
    assert rigid.so3.validate(m, tol=1.0)["first_bad"] == 60
    with pytest.raises(ValueError, match="tol"):
        rigid.so3.validate(m, tol=-1.0)
    p = np.column_stack([np.zeros((10, 3)), np.tile([1.0, 0, 0, 0], (10, 1))])
    p[8, 0] = np.inf
    assert rigid.se3.validate(p) == {"rows": 10, "bad": 1, "first_bad": 8, "ok": False}
    assert rigid.se3.validate((p[:, :3], p[:, 3:]))["first_bad"] == 8
    with pytest.raises(TypeError, match="shape"):
        rigid.quat.validate(q[0])


def test_gil_released_on_the_piecewise_path():
    rv = np.random.default_rng(8).normal(size=(4_000_000, 3))  # C order: piece by piece
    inside, took = stamps_during(
        lambda: rigid.quat.from_mats(rigid.so3.exp(rv, threads=2), threads=2))
    assert took > 0.03, took
    assert len(inside) > 1000, (len(inside), took)


@pytest.mark.parametrize("n", [1, 7, 2049, 70_001])
def test_per_point_rotations_and_poses_equal_in_every_layout(n):
    # C-ordered quaternions or (N, 7) poses with C-ordered points run the interleaved kernels
    # straight over the arrays; F-ordered ones the SoA kernels; a (t, q) tuple the piecewise
    # path: the same bits in all, bad rows included (a zero and a NaN quaternion row: NaN).
    rng = np.random.default_rng(n)
    pts = rng.normal(size=(n, 3))
    q = Rotation.random(n, random_state=n).as_quat(scalar_first=True) * 1.5
    q[n // 2] = 0.0
    q[-1, 2] = np.nan
    poses = np.column_stack([rng.normal(size=(n, 3)), q])
    for dt in (np.float32, np.float64):
        p32, q32, g32 = pts.astype(dt), q.astype(dt), poses.astype(dt)
        r_c = rigid.points.rotate(q32, p32)
        r_f = rigid.points.rotate(np.asfortranarray(q32), np.asfortranarray(p32))
        assert r_c.dtype == dt and np.array_equal(r_c, r_f, equal_nan=True)
        o = np.empty((n, 3), dtype=dt)
        rigid.points.rotate(q32, p32, out=o)
        assert np.array_equal(o, r_c, equal_nan=True)
        t_c = rigid.points.transform(g32, p32)
        t_f = rigid.points.transform(np.asfortranarray(g32), np.asfortranarray(p32))
        t_tuple = rigid.points.transform((g32[:, :3].copy(), g32[:, 3:].copy()), p32)
        assert np.array_equal(t_c, t_f, equal_nan=True)
        assert np.array_equal(t_c, t_tuple, equal_nan=True)
        assert np.isnan(t_c[n // 2]).all() and np.isnan(r_c[-1]).all()
    good = np.ones(n, dtype=bool)
    good[[n // 2, n - 1]] = False
    if good.any():
        r = Rotation.from_quat(q[good], scalar_first=True)
        np.testing.assert_allclose(rigid.points.rotate(q, pts)[good], r.apply(pts[good]), atol=1e-12)
