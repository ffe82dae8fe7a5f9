"""rigid.se3 and rigid.points against scipy and numpy, both widths, both pose forms."""

import numpy as np
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

import rigid
from conftest import tol


def random_poses(n, seed):
    rng = np.random.default_rng(seed)
    r = Rotation.random(n, random_state=seed)
    t = rng.normal(size=(n, 3))
    return r, t, np.hstack([t, r.as_quat(scalar_first=True)])


def test_transform_one_pose_matches_scipy_apply(dtype):
    r, t, p = random_poses(1, 10)
    pts = np.random.default_rng(11).normal(size=(500, 3))
    ref = r[0].apply(pts) + t[0]
    for P in (p[0].astype(dtype), (t[0].astype(dtype), p[0, 3:].astype(dtype))):
        for order in "CF":
            x = np.asarray(pts.astype(dtype), order=order)
            y = rigid.points.transform(P, x)
            assert y.dtype == dtype
            assert y.flags.f_contiguous if order == "F" else y.flags.c_contiguous
            np.testing.assert_allclose(y, ref, atol=10 * tol(dtype), rtol=0)
            for out_order in "CF":
                out = np.zeros((500, 3), dtype, order=out_order)
                assert rigid.points.transform(P, x, out=out) is out
                np.testing.assert_allclose(out, ref, atol=10 * tol(dtype), rtol=0)


def test_transform_per_point_poses(dtype):
    r, t, p = random_poses(300, 12)
    pts = np.random.default_rng(13).normal(size=(300, 3))
    ref = r.apply(pts) + t
    y = rigid.points.transform(p.astype(dtype), pts.astype(dtype))
    np.testing.assert_allclose(y, ref, atol=10 * tol(dtype), rtol=0)
    y2 = rigid.points.transform((t.astype(dtype), p[:, 3:].astype(dtype)), pts.astype(dtype))
    np.testing.assert_array_equal(y, y2)


def test_rotate_quaternion_matrix_and_per_point(dtype):
    r = Rotation.random(200, random_state=14)
    pts = np.random.default_rng(15).normal(size=(200, 3))
    q = r.as_quat(scalar_first=True)
    np.testing.assert_allclose(rigid.points.rotate(q[0].astype(dtype), pts.astype(dtype)),
                               r[0].apply(pts), atol=10 * tol(dtype), rtol=0)
    np.testing.assert_allclose(rigid.points.rotate(r[0].as_matrix().astype(dtype), pts.astype(dtype)),
                               r[0].apply(pts), atol=10 * tol(dtype), rtol=0)
    np.testing.assert_allclose(rigid.points.rotate(q.astype(dtype), pts.astype(dtype)),
                               r.apply(pts), atol=10 * tol(dtype), rtol=0)
    np.testing.assert_allclose(
        rigid.points.rotate(q[0].astype(dtype), np.asfortranarray(pts.astype(dtype))),
        r[0].apply(pts), atol=10 * tol(dtype), rtol=0)


def test_nan_points_stay_nan_and_bad_pose_rows_give_nan(dtype):
    pts = np.array([[1, 2, 3], [np.nan, 0, 0]], dtype)
    y = rigid.points.transform(np.array([1, 0, 0, 1, 0, 0, 0], dtype), pts)
    np.testing.assert_allclose(y[0], [2, 2, 3])
    assert np.isnan(y[1]).all()
    poses = np.array([[0, 0, 0, 1, 0, 0, 0], [0, 0, 0, 0, 0, 0, 0]], dtype)
    y = rigid.points.transform(poses, np.ones((2, 3), dtype))
    np.testing.assert_allclose(y[0], [1, 1, 1])
    assert np.isnan(y[1]).all()


def test_se3_compose_inverse(dtype):
    ra, ta, pa = random_poses(50, 16)
    rb, tb, pb = random_poses(50, 17)
    c = rigid.se3.compose(pa.astype(dtype), pb.astype(dtype))
    np.testing.assert_allclose(c[:, :3], ta + ra.apply(tb), atol=10 * tol(dtype), rtol=0)
    d = np.abs(c[:, 3:] - (ra * rb).as_quat(scalar_first=True)).max(axis=1)
    d = np.minimum(d, np.abs(c[:, 3:] + (ra * rb).as_quat(scalar_first=True)).max(axis=1))
    assert d.max() < 10 * tol(dtype)
    left = rigid.se3.compose(pa[0].astype(dtype), pb.astype(dtype))
    np.testing.assert_allclose(left[:, :3], ta[0] + ra[0].apply(tb), atol=10 * tol(dtype), rtol=0)
    right = rigid.se3.compose((ta.astype(dtype), pa[:, 3:].astype(dtype)), pb[0].astype(dtype))
    np.testing.assert_allclose(right[:, :3], ta + ra.apply(tb[0]), atol=10 * tol(dtype), rtol=0)
    inv = rigid.se3.inverse(pa.astype(dtype))
    ident = rigid.se3.compose(pa.astype(dtype), inv)
    np.testing.assert_allclose(ident[:, :3], 0, atol=10 * tol(dtype))
    np.testing.assert_allclose(np.abs(ident[:, 3]), 1, atol=10 * tol(dtype))
    assert rigid.se3.inverse(pa[0].astype(dtype)).shape == (7,)


def test_se3_exp_matches_expm_and_log_inverts(dtype):
    rng = np.random.default_rng(18)
    z = rng.normal(size=(40, 6))
    z[0] = 0
    z[1, 3:] = 0  # pure translation
    z[2, 3:] = [np.pi, 0, 0]  # θ = π
    g = rigid.se3.exp(z.astype(dtype))
    for i in range(len(z)):
        v, w = z[i, :3], z[i, 3:]
        hat = np.zeros((4, 4))
        hat[:3, :3] = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
        hat[:3, 3] = v
        ref = expm(hat)
        np.testing.assert_allclose(g[i, :3], ref[:3, 3], atol=100 * tol(dtype), rtol=0)
        R = Rotation.from_quat(g[i, 3:].astype(np.float64), scalar_first=True).as_matrix()
        np.testing.assert_allclose(R, ref[:3, :3], atol=100 * tol(dtype), rtol=0)
    back = rigid.se3.exp(rigid.se3.log(g))
    np.testing.assert_allclose(back[:, :3], g[:, :3], atol=100 * tol(dtype), rtol=0)
