"""rigid.quat and rigid.so3 against scipy's Rotation, on random and hard inputs, both widths."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import rigid
from conftest import hard_rotvecs, mats_180, tol


def same_rotation(q, p, atol):
    """q and p (N, 4) are the same rotations (q and −q are one rotation)."""
    d = np.minimum(np.abs(q - p).max(axis=1), np.abs(q + p).max(axis=1))
    assert d.max() <= atol, d.max()


def test_quat_exp_matches_scipy(dtype):
    rv = hard_rotvecs()
    q = rigid.quat.exp(rv.astype(dtype))
    assert q.dtype == dtype and q.shape == (len(rv), 4)
    ref = Rotation.from_rotvec(rv).as_quat(scalar_first=True)
    np.testing.assert_allclose(q, ref, atol=tol(dtype), rtol=0)


def test_quat_log_matches_scipy(dtype):
    rv = hard_rotvecs()
    q = Rotation.from_rotvec(rv).as_quat(scalar_first=True)
    w = rigid.quat.log(q.astype(dtype))
    assert w.dtype == dtype
    ref = Rotation.from_quat(q, scalar_first=True).as_rotvec()
    # At θ = π, ω and −ω are one rotation: compare as rotations there, as vectors elsewhere.
    theta = np.linalg.norm(ref, axis=1)
    far = theta < np.pi - 1e-6
    np.testing.assert_allclose(w[far], ref[far], atol=tol(dtype) * 10, rtol=0)
    same_rotation(rigid.quat.exp(w.astype(np.float64)), q, 10 * tol(dtype))
    assert np.all(np.linalg.norm(w.astype(np.float64), axis=1) <= np.pi + 1e-6)


def test_so3_exp_log_match_scipy(dtype):
    rv = hard_rotvecs()
    m = rigid.so3.exp(rv.astype(dtype))
    assert m.dtype == dtype and m.shape == (len(rv), 3, 3)
    np.testing.assert_allclose(m, Rotation.from_rotvec(rv).as_matrix(), atol=tol(dtype), rtol=0)
    back = rigid.so3.log(Rotation.from_rotvec(rv).as_matrix().astype(dtype))
    np.testing.assert_allclose(
        rigid.so3.exp(back.astype(np.float64)), Rotation.from_rotvec(rv).as_matrix(),
        atol=10 * tol(dtype), rtol=0,
    )


def test_from_mats_matches_scipy_at_180_degrees(dtype):
    m = np.vstack([mats_180(), Rotation.random(100, random_state=2).as_matrix()])
    q = rigid.quat.from_mats(m.astype(dtype))
    same_rotation(q, Rotation.from_matrix(m).as_quat(scalar_first=True), tol(dtype))
    # canonical sign: w > 0, or w = 0 and the first non-zero of x, y, z positive
    assert np.all((q[:, 0] > 0) | ((q[:, 0] == 0) & (q[:, 1:][np.arange(len(q)), np.argmax(q[:, 1:] != 0, axis=1)] > 0)))
    rv = rigid.so3.log(mats_180().astype(dtype))
    np.testing.assert_allclose(np.linalg.norm(rv, axis=1), np.pi, atol=tol(dtype))


def test_so3_from_quats_matches_scipy(dtype):
    q = Rotation.random(50, random_state=3).as_quat(scalar_first=True)
    m = rigid.so3.from_quats((3.0 * q).astype(dtype))  # any norm is normalised
    np.testing.assert_allclose(m, Rotation.from_quat(q, scalar_first=True).as_matrix(), atol=tol(dtype), rtol=0)


def test_compose_inverse_and_broadcast(dtype):
    a = Rotation.random(40, random_state=4)
    b = Rotation.random(40, random_state=5)
    qa = a.as_quat(scalar_first=True).astype(dtype)
    qb = b.as_quat(scalar_first=True).astype(dtype)
    same_rotation(rigid.quat.compose(qa, qb), (a * b).as_quat(scalar_first=True), tol(dtype))
    same_rotation(rigid.quat.compose(qa[0], qb), (a[0] * b).as_quat(scalar_first=True), tol(dtype))
    same_rotation(rigid.quat.compose(qa, qb[0]), (a * b[0]).as_quat(scalar_first=True), tol(dtype))
    one = rigid.quat.compose(qa[0], qb[0])
    assert one.shape == (4,)
    same_rotation(rigid.quat.inverse(qa), a.inv().as_quat(scalar_first=True), tol(dtype))


def test_normalize_and_canonical(dtype):
    q = np.array([[2.0, 0, 0, 0], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 0, 0]], dtype)
    n = rigid.quat.normalize(q)
    np.testing.assert_allclose(n[:3], [[1, 0, 0, 0], [-1, 0, 0, 0], [0, -1, 0, 0]])
    assert np.isnan(n[3]).all()
    c = rigid.quat.canonical(n[:3])
    np.testing.assert_allclose(c, [[1, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0]])


def test_nan_and_zero_quaternions_give_nan_rows(dtype):
    q = np.array([[1, 0, 0, 0], [0, 0, 0, 0], [np.nan, 0, 0, 1], [0, 1, 0, 0]], dtype)
    for out in (rigid.quat.log(q), rigid.so3.from_quats(q).reshape(4, 9)):
        assert not np.isnan(out[0]).any() and not np.isnan(out[3]).any()
        assert np.isnan(out[1]).all() and np.isnan(out[2]).all()
    m = np.array([np.eye(3), -np.eye(3), np.full((3, 3), np.nan)], dtype)  # det ≤ 0, NaN
    r = rigid.so3.log(m)
    assert not np.isnan(r[0]).any() and np.isnan(r[1:]).all()


def test_c_and_f_order_and_out(dtype):
    rv = hard_rotvecs().astype(dtype)
    ref = rigid.quat.exp(rv)
    assert ref.flags.c_contiguous
    f = rigid.quat.exp(np.asfortranarray(rv))
    assert f.flags.f_contiguous  # F in, F out: no copy on either side
    np.testing.assert_array_equal(f, ref)
    for order in "CF":
        out = np.zeros((len(rv), 4), dtype, order=order)
        r = rigid.quat.exp(rv, out=out)
        assert r is out
        np.testing.assert_array_equal(out, ref)
    strided = np.repeat(rv, 2, axis=0)[::2]  # neither C- nor F-contiguous: copied
    np.testing.assert_array_equal(rigid.quat.exp(strided), ref)
    m = rigid.so3.exp(rv)
    mf = rigid.so3.exp(np.asfortranarray(rv))
    assert mf.flags.f_contiguous
    np.testing.assert_array_equal(mf, m)
    np.testing.assert_array_equal(rigid.so3.log(np.asfortranarray(m)), rigid.so3.log(m))


def test_single_elements(dtype):
    q = rigid.quat.exp(np.array([0.0, 0.0, np.pi / 2], dtype))
    assert q.shape == (4,)
    np.testing.assert_allclose(q, [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], atol=tol(dtype))
    assert rigid.so3.exp(np.zeros(3, dtype)).shape == (3, 3)
    assert rigid.so3.log(np.eye(3, dtype=dtype)).shape == (3,)


def test_empty_arrays(dtype):
    for f, shape in [(rigid.quat.exp, (0, 3)), (rigid.quat.log, (0, 4)), (rigid.so3.exp, (0, 3)),
                     (rigid.so3.log, (0, 3, 3)), (rigid.quat.from_mats, (0, 3, 3))]:
        r = f(np.zeros(shape, dtype))
        assert r.shape[0] == 0 and r.dtype == dtype


def test_threads_give_the_same_bits():
    rv = np.random.default_rng(7).normal(size=(300_000, 3))
    one = rigid.quat.exp(rv, threads=1)
    np.testing.assert_array_equal(one, rigid.quat.exp(rv, threads=2))
    np.testing.assert_array_equal(one, rigid.quat.exp(rv))
    with pytest.raises(ValueError, match="threads"):
        rigid.quat.exp(rv, threads=0)
