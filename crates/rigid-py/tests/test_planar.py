"""rigid.so2 and rigid.se2 against numpy reference formulas (CONVENTIONS.md "SO(2) and SE(2)")."""

import numpy as np
import pytest

import rigid
from conftest import tol


def r(a):
    return -np.pi + np.mod(a + np.pi, 2 * np.pi)


def rot(t):
    c, s = np.cos(t), np.sin(t)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def ref_compose(a, b):
    p = a[:, :2] + np.einsum("nij,nj->ni", rot(a[:, 2]), b[:, :2])
    return np.column_stack([p, r(a[:, 2] + b[:, 2])])


def ref_inverse(a):
    p = -np.einsum("nji,nj->ni", rot(a[:, 2]), a[:, :2])
    return np.column_stack([p, r(-a[:, 2])])


def ref_exp(z):
    w = z[:, 2]
    small = np.abs(w) < 1e-4  # series there: 1 - cos ω cancels
    ws = np.where(small, 1.0, w)
    A = np.where(small, 1 - w**2 / 6, np.sin(ws) / ws)
    B = np.where(small, w / 2 - w**3 / 24, (1 - np.cos(ws)) / ws)
    x = A * z[:, 0] - B * z[:, 1]
    y = B * z[:, 0] + A * z[:, 1]
    return np.column_stack([x, y, r(w)])


def planar(n, seed, scale=3.0):
    g = np.random.default_rng(seed)
    return np.column_stack([g.normal(size=(n, 2)) * 5, g.uniform(-scale, scale, n)])


def close_angles(a, b, t):
    d = np.abs(r(a - b))
    assert (d <= t).all(), d.max()


def test_so2_wrap_compose_ominus(dtype):
    a = np.random.default_rng(0).uniform(-20, 20, 3000).astype(dtype)
    b = np.random.default_rng(1).uniform(-20, 20, 3000).astype(dtype)
    t = 50 * tol(dtype)
    w = rigid.so2.wrap(a)
    assert w.dtype == dtype and w.shape == (3000,)
    assert (w >= -np.pi).all() and (w < np.pi).all()
    close_angles(w, a.astype(float), t)
    close_angles(rigid.so2.compose(a, b), a.astype(float) + b, t)
    close_angles(rigid.so2.ominus(a, b), a.astype(float) - b, t)


def test_so2_edges_and_broadcast():
    x = np.array([np.pi, -np.pi, 0.0, 3 * np.pi, np.nan, np.inf, -np.inf, 1.0])
    w = rigid.so2.wrap(x)
    assert w[0] == -np.pi and w[1] == -np.pi and w[2] == 0.0 and w[7] == 1.0
    assert np.isnan(w[4:7]).all()
    np.testing.assert_allclose(w[3], -np.pi, atol=1e-15)
    # One angle (a float, or a 0-d array) against many; one angle alone gives a 0-d array.
    a = np.linspace(-3, 3, 7)
    np.testing.assert_allclose(rigid.so2.compose(a, 0.5), r(a + 0.5), atol=1e-15)
    np.testing.assert_allclose(rigid.so2.ominus(np.array(0.5), a), r(0.5 - a), atol=1e-15)
    assert rigid.so2.wrap(np.array(4.0)).shape == ()
    assert rigid.so2.compose(np.zeros(0), np.zeros(0)).shape == (0,)
    with pytest.raises(ValueError, match="rows"):
        rigid.so2.compose(np.zeros(3), np.zeros(4))
    with pytest.raises(TypeError, match="shape"):
        rigid.so2.wrap(np.zeros((3, 1)))
    with pytest.raises(TypeError):
        rigid.so2.compose(np.zeros(3), np.zeros(3, np.float32))


def test_se2_compose_inverse_ominus(dtype):
    a, b = planar(2500, 2), planar(2500, 3)
    t = 50 * tol(dtype)
    c = rigid.se2.compose(a.astype(dtype), b.astype(dtype))
    assert c.dtype == dtype and c.shape == (2500, 3)
    want = ref_compose(a, b)
    np.testing.assert_allclose(c[:, :2], want[:, :2], atol=t * 20)
    close_angles(c[:, 2], want[:, 2], t)
    inv = rigid.se2.inverse(a.astype(dtype))
    want = ref_inverse(a)
    np.testing.assert_allclose(inv[:, :2], want[:, :2], atol=t * 20)
    close_angles(inv[:, 2], want[:, 2], t)
    # b ⊖ a = a⁻¹ b
    om = rigid.se2.ominus(b.astype(dtype), a.astype(dtype))
    want = ref_compose(ref_inverse(a), b)
    np.testing.assert_allclose(om[:, :2], want[:, :2], atol=t * 20)
    close_angles(om[:, 2], want[:, 2], t)
    # One pose broadcast on either side.
    left = rigid.se2.compose(a[0].astype(dtype), b.astype(dtype))
    want = ref_compose(np.tile(a[0], (2500, 1)), b)
    np.testing.assert_allclose(left[:, :2], want[:, :2], atol=t * 20)


def test_se2_exp_log_act(dtype):
    z = planar(2000, 4, scale=np.pi - 1e-3)
    z[:5, 2] = [0.0, 1e-9, -1e-9, np.pi - 1e-7, -np.pi]
    t = 50 * tol(dtype)
    g = rigid.se2.exp(z.astype(dtype))
    want = ref_exp(z)
    np.testing.assert_allclose(g[:, :2], want[:, :2], atol=t * 20)
    close_angles(g[:, 2], want[:, 2], t)
    back = rigid.se2.log(g)
    np.testing.assert_allclose(back[5:, :2], z[5:, :2], rtol=1e-3 if dtype == np.float32 else 1e-9, atol=t * 50)
    close_angles(back[:, 2], z[:, 2], 2 * t)
    pts = np.random.default_rng(5).normal(size=(2000, 2))
    moved = rigid.se2.act(g, pts.astype(dtype))
    want = np.einsum("nij,nj->ni", rot(g[:, 2].astype(float)), pts) + g[:, :2]
    np.testing.assert_allclose(moved, want, atol=t * 20)
    one = rigid.se2.act(g[0], pts.astype(dtype))
    want = pts @ rot(float(g[0, 2])).T + g[0, :2]
    np.testing.assert_allclose(one, want, atol=t * 20)
    assert rigid.se2.act(g[0], pts[0].astype(dtype)).shape == (2,)


def test_se2_layouts_agree_bit_for_bit():
    a, b = planar(10_001, 6), planar(10_001, 7)
    c = rigid.se2.compose(a, b)
    f = rigid.se2.compose(np.asfortranarray(a), np.asfortranarray(b))
    assert f.flags.f_contiguous and np.array_equal(c, f)
    o = np.empty((10_001, 3), order="F")
    rigid.se2.compose(a, b, out=o, threads=2)
    assert np.array_equal(o, c)
