"""quat.slerp against scipy's Slerp, se3.interpolate against scipy's RigidTransform (or the
definition a Exp(t Log(a⁻¹ b))), and the rigid.trajectory functions against numpy references."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

import rigid
from conftest import tol


def same_rotation(q, want, t):
    d = np.abs(np.sum(q * want, axis=-1))
    np.testing.assert_allclose(d, 1.0, atol=t)


def poses(n, seed):
    g = np.random.default_rng(seed)
    q = Rotation.random(n, random_state=seed).as_quat(scalar_first=True)
    return np.column_stack([g.normal(size=(n, 3)) * 3, q])


def test_slerp_matches_scipy(dtype):
    r = Rotation.random(400, random_state=1)
    qa = r.as_quat(scalar_first=True)
    qb = Rotation.random(400, random_state=2).as_quat(scalar_first=True)
    ts = np.random.default_rng(3).uniform(0, 1, 400)
    got = rigid.quat.slerp(qa.astype(dtype), qb.astype(dtype), ts.astype(dtype))
    assert got.dtype == dtype
    for i in range(0, 400, 40):
        s = Slerp([0, 1], Rotation.from_quat([qa[i], qb[i]], scalar_first=True))
        same_rotation(got[i], s(ts[i]).as_quat(scalar_first=True), 10 * tol(dtype))
    # One t for every row (a float), and one quaternion broadcast.
    half = rigid.quat.slerp(qa, qb, 0.5)
    np.testing.assert_allclose(half, rigid.quat.slerp(qa, qb, np.full(400, 0.5)), atol=1e-15)
    ends = rigid.quat.slerp(qa[0], qb, np.ones(400))
    same_rotation(ends, qb, 1e-12)
    same_rotation(rigid.quat.slerp(qa, qb, 0.0), qa, 1e-12)
    with pytest.raises(ValueError, match="rotation"):
        rigid.quat.slerp(np.zeros(4), qb, 0.5)
    with pytest.raises(TypeError):
        rigid.quat.slerp(qa, qb, np.full(400, 0.5, np.float32))


def test_slerp_hard_cases():
    a = np.tile([1.0, 0, 0, 0], (3, 1))
    b = np.array([[0.0, 1, 0, 0], [-1.0, 0, 0, 0], [np.cos(5e-9), np.sin(5e-9), 0, 0]])
    got = rigid.quat.slerp(a, b, 0.5)
    same_rotation(got[0], [np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0], 1e-12)  # exactly π apart
    same_rotation(got[1], [1.0, 0, 0, 0], 1e-12)  # -q is the same rotation: no motion
    same_rotation(got[2], [np.cos(2.5e-9), np.sin(2.5e-9), 0, 0], 1e-15)
    bad = rigid.quat.slerp(np.array([[0.0, 0, 0, 0]]), b[:1], 0.5)
    assert np.isnan(bad).all()


def test_se3_interpolate_matches_scipy(dtype):
    pa, pb = poses(300, 4), poses(300, 5)
    ts = np.random.default_rng(6).uniform(-0.5, 1.5, 300)
    got = rigid.se3.interpolate(pa.astype(dtype), pb.astype(dtype), ts.astype(dtype))
    assert got.dtype == dtype and got.shape == (300, 7)
    try:
        from scipy.spatial.transform import RigidTransform
    except ImportError:  # older scipy: the definition a Exp(t Log(a⁻¹ b)) through rigid.se3
        RigidTransform = None
    if RigidTransform is not None:
        ta = RigidTransform.from_components(pa[:, :3], Rotation.from_quat(pa[:, 3:], scalar_first=True))
        tb = RigidTransform.from_components(pb[:, :3], Rotation.from_quat(pb[:, 3:], scalar_first=True))
        rel = (ta.inv() * tb).as_exp_coords()  # scipy: (rotvec, translation) order
        want = ta * RigidTransform.from_exp_coords(rel * ts[:, None])
        t, r = want.as_components()
        np.testing.assert_allclose(got[:, :3], t, atol=200 * tol(dtype))
        same_rotation(got[:, 3:], r.as_quat(scalar_first=True), 20 * tol(dtype))
    twist = rigid.se3.log(rigid.se3.compose(rigid.se3.inverse(pa), pb))
    ref = rigid.se3.compose(pa, rigid.se3.exp(twist * ts[:, None]))
    np.testing.assert_allclose(got[:, :3], ref[:, :3], atol=200 * tol(dtype))
    # t = 0 gives a, t = 1 gives b; one pose broadcast; a bad broadcast pose is a ValueError.
    np.testing.assert_allclose(rigid.se3.interpolate(pa, pb, 0.0), pa, atol=1e-12)
    end = rigid.se3.interpolate(pa, pb, 1.0)
    np.testing.assert_allclose(end[:, :3], pb[:, :3], atol=1e-9)
    same_rotation(end[:, 3:], pb[:, 3:], 1e-12)
    assert rigid.se3.interpolate(pa[0], pb, 0.5).shape == (300, 7)
    with pytest.raises(ValueError, match="rigid motion"):
        rigid.se3.interpolate(np.array([np.nan, 0, 0, 1, 0, 0, 0]), pb, 0.5)


def test_relative_and_accumulate_invert_each_other(dtype):
    p = poses(50_000, 7).astype(dtype)
    rel = rigid.trajectory.relative(p)
    np.testing.assert_array_equal(rel[0], p[0] / np.r_[1, 1, 1, [np.linalg.norm(p[0, 3:])] * 4])
    # rel[k] = p[k-1]⁻¹ p[k]
    want = rigid.se3.ominus(p[1:], p[:-1])
    np.testing.assert_allclose(rel[1:], want, atol=10 * tol(dtype))
    back = rigid.trajectory.accumulate(rel)
    t = 1e-9 if dtype == np.float64 else 5e-3
    np.testing.assert_allclose(back[:, :3], p[:, :3], atol=t * 100)
    same_rotation(back[:, 3:], p[:, 3:], t)
    # The scan gives the same bits on one thread and two, C and F order.
    assert np.array_equal(back, rigid.trajectory.accumulate(rel, threads=1))
    assert np.array_equal(back, rigid.trajectory.accumulate(np.asfortranarray(rel), threads=2))


def test_quat_product_scan_and_integration():
    q = Rotation.random(1000, random_state=8).as_quat(scalar_first=True)
    got = rigid.trajectory.quat_product_scan(q)
    acc = Rotation.identity()
    for k in range(1000):
        acc = acc * Rotation.from_quat(q[k], scalar_first=True)
        if k % 97 == 0:
            same_rotation(got[k], acc.as_quat(scalar_first=True), 1e-12)
    rev = rigid.trajectory.quat_product_scan(q[:3], reversed=True, init=q[5])
    r3 = (Rotation.from_quat(q[2], scalar_first=True) * Rotation.from_quat(q[1], scalar_first=True)
          * Rotation.from_quat(q[0], scalar_first=True) * Rotation.from_quat(q[5], scalar_first=True))
    same_rotation(rev[2], r3.as_quat(scalar_first=True), 1e-12)
    with pytest.raises(ValueError, match="init"):
        rigid.trajectory.quat_product_scan(q, init=np.zeros(4))
    w = np.random.default_rng(9).normal(size=(500, 3))
    dt = np.full(500, 0.01)
    body = rigid.trajectory.integrate_angular_velocity(w, dt, frame="body")
    world = rigid.trajectory.integrate_angular_velocity(w, 0.01, frame="world")
    rb = rw = Rotation.identity()
    for k in range(500):
        step = Rotation.from_rotvec(w[k] * 0.01)
        rb, rw = rb * step, step * rw
    same_rotation(body[-1], rb.as_quat(scalar_first=True), 1e-12)
    same_rotation(world[-1], rw.as_quat(scalar_first=True), 1e-12)
    with pytest.raises(ValueError, match="frame"):
        rigid.trajectory.integrate_angular_velocity(w, dt, frame="local")


def test_sample_and_deskew(dtype):
    traj = poses(20, 10).astype(dtype)
    tt = 1.7e9 + np.arange(20) * 0.1  # Unix times: f64 keeps the microseconds
    times = 1.7e9 + np.random.default_rng(11).uniform(0, 1.9, 300)
    got = rigid.trajectory.sample(tt, traj, times)
    assert got.dtype == dtype and got.shape == (300, 7)
    k = np.searchsorted(tt, times, side="right") - 1
    u = (times - tt[k]) / (tt[k + 1] - tt[k])
    t64 = traj.astype(float)
    lin = t64[k, :3] + u[:, None] * (t64[k + 1, :3] - t64[k, :3])
    np.testing.assert_allclose(got[:, :3], lin, atol=50 * tol(dtype))
    for i in range(0, 300, 30):
        s = Slerp([0, 1], Rotation.from_quat(t64[[k[i], k[i] + 1], 3:], scalar_first=True))
        same_rotation(got[i, 3:], s(u[i]).as_quat(scalar_first=True), 10 * tol(dtype))
    pts = np.random.default_rng(12).normal(size=(300, 3)).astype(dtype)
    moved = rigid.trajectory.deskew(tt, traj, pts, times)
    np.testing.assert_allclose(moved, rigid.points.transform(got, pts), atol=50 * tol(dtype))
    with pytest.raises(ValueError, match="row 3"):
        bad = tt.copy()
        bad[3] = bad[2]
        rigid.trajectory.sample(bad, traj, times)
    late = times.copy()
    late[7] = tt[-1] + 1
    with pytest.raises(ValueError, match="7"):
        rigid.trajectory.sample(tt, traj, late)
    clamped = rigid.trajectory.sample(tt, traj, late, out_of_range="clamp")
    np.testing.assert_allclose(clamped[7, :3], traj[-1, :3], atol=tol(dtype))
    with pytest.raises(TypeError, match="float64"):
        rigid.trajectory.sample(tt.astype(np.float32), traj, times)
    with pytest.raises(TypeError, match="batch"):
        rigid.trajectory.sample(tt[:1], traj[0], times)
