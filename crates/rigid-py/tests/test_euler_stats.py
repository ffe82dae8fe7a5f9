"""rigid.euler, rigid.average and rigid.registration against scipy."""

import numpy as np
from scipy.spatial.transform import Rotation

import rigid
from conftest import tol


def test_euler_round_trip_and_scipy(dtype):
    r = Rotation.random(200, random_state=20)
    ang, lock = rigid.euler.from_quats(r.as_quat(scalar_first=True).astype(dtype))
    assert ang.dtype == dtype and lock.dtype == np.uint8 and not lock.any()
    ref = r.as_euler("ZYX")  # intrinsic Z-Y-X: [yaw, pitch, roll]
    np.testing.assert_allclose(ang, ref[:, ::-1], atol=100 * tol(dtype), rtol=0)
    ang2, _ = rigid.euler.from_mats(r.as_matrix().astype(dtype))
    np.testing.assert_allclose(ang2, ang, atol=100 * tol(dtype), rtol=0)
    m = rigid.euler.to_mats(ang)
    np.testing.assert_allclose(m, r.as_matrix(), atol=100 * tol(dtype), rtol=0)
    q = rigid.euler.to_quats(ang.astype(np.float64))
    np.testing.assert_allclose(Rotation.from_quat(q, scalar_first=True).as_matrix(), r.as_matrix(),
                               atol=100 * tol(dtype), rtol=0)


def test_euler_gimbal_lock(dtype):
    angles = np.array([[0.3, np.pi / 2, 0.2], [0.3, -np.pi / 2, 0.2], [0.1, 0.2, 0.3]])
    m = rigid.euler.to_mats(angles.astype(dtype))
    ang, lock = rigid.euler.from_mats(m)
    np.testing.assert_array_equal(lock, [1, 2, 0])
    assert ang[0, 0] == 0 and ang[1, 0] == 0  # roll = 0 at lock, yaw takes it all
    np.testing.assert_allclose(rigid.euler.to_mats(ang), m, atol=100 * tol(dtype), rtol=0)
    a1, l1 = rigid.euler.from_mats(m[0])
    assert a1.shape == (3,) and l1 == 1


def test_average_matches_scipy_mean(dtype):
    base = Rotation.from_rotvec([0.3, -0.2, 0.5])
    noise = Rotation.from_rotvec(np.random.default_rng(21).normal(scale=0.05, size=(400, 3)))
    r = base * noise
    q = r.as_quat(scalar_first=True)
    q[::2] *= -1  # either sign
    res = rigid.average.average(q.astype(dtype), method="chordal")
    ref = r.mean().as_quat(scalar_first=True)  # scipy's mean is the chordal (Markley) average
    np.testing.assert_allclose(res["average"], ref * np.sign(ref[0]), atol=10 * tol(dtype), rtol=0)
    assert res["converged"] and res["unique"] and res["iterations"] == 0
    geo = rigid.average.average(q.astype(dtype))
    assert geo["converged"] and geo["average"].dtype == dtype
    assert Rotation.from_quat(geo["average"].astype(np.float64), scalar_first=True).inv() \
        .__mul__(r.mean()).magnitude() < 1e-2
    w = np.zeros(400, dtype)
    w[5] = 1
    one = rigid.average.average(q.astype(dtype), w)
    np.testing.assert_allclose(np.abs(one["average"]), np.abs(q[5]), atol=10 * tol(dtype))


def test_register_recovers_pose(dtype):
    rng = np.random.default_rng(22)
    a = rng.normal(size=(100, 3))
    r = Rotation.from_rotvec([0.4, 0.1, -0.7])
    t = np.array([1.0, -2.0, 0.5])
    b = 2.5 * r.apply(a) + t
    res = rigid.registration.register(a.astype(dtype), b.astype(dtype), scale=True)
    pose = res["pose"]
    assert pose.dtype == dtype and pose.shape == (7,) and pose[3] >= 0
    np.testing.assert_allclose(pose[:3], t, atol=1e3 * tol(dtype))
    np.testing.assert_allclose(pose[3:], r.as_quat(scalar_first=True), atol=1e2 * tol(dtype))
    assert abs(res["scale"] - 2.5) < 1e2 * tol(dtype) and res["rmsd"] < 1e3 * tol(dtype)
    rigid_only = rigid.registration.register(a, r.apply(a) + t, np.ones(100))
    assert rigid_only["scale"] == 1.0 and rigid_only["rmsd"] < 1e-10
