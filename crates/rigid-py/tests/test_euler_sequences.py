"""rigid.euler with a sequence: all 24 of scipy's, intrinsic and extrinsic, against
scipy.spatial.transform.Rotation.from_euler / as_euler, including gimbal lock."""

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import rigid
from conftest import tol

AXES = "xyz"
SEQS = [a + b + c for a in AXES for b in AXES for c in AXES if a != b and b != c]
SEQS = SEQS + [s.upper() for s in SEQS]
assert len(SEQS) == 24


def wrapped(d):
    return (d + np.pi) % (2 * np.pi) - np.pi


def angles_for(seq, n, rng):
    proper = seq[0].lower() == seq[2].lower()
    a = rng.uniform(-np.pi, np.pi, size=(n, 3))
    # Keep away from gimbal lock for the direct angle comparison.
    a[:, 1] = rng.uniform(0.1, np.pi - 0.1, n) if proper else rng.uniform(-1.4, 1.4, n)
    return a


@pytest.mark.parametrize("seq", SEQS)
def test_to_quats_and_mats_match_scipy(seq, dtype):
    a = angles_for(seq, 300, np.random.default_rng(hash(seq) % 2**32))
    r = Rotation.from_euler(seq, a)
    q = rigid.euler.to_quats(a.astype(dtype), seq)
    want = r.as_quat(scalar_first=True)
    sign = np.sign(np.sum(q * want, axis=1))[:, None]
    assert q.dtype == dtype
    np.testing.assert_allclose(q * sign, want, atol=5 * tol(dtype))
    m = rigid.euler.to_mats(a.astype(dtype), seq)
    np.testing.assert_allclose(m, r.as_matrix(), atol=5 * tol(dtype))


@pytest.mark.parametrize("seq", SEQS)
def test_from_quats_and_mats_match_scipy(seq, dtype):
    a = angles_for(seq, 300, np.random.default_rng(7 + hash(seq) % 2**32))
    r = Rotation.from_euler(seq, a)
    want = r.as_euler(seq)
    t = 20 * tol(dtype)
    got, lock = rigid.euler.from_quats(r.as_quat(scalar_first=True).astype(dtype), seq)
    assert got.dtype == dtype and lock.dtype == np.uint8 and not lock.any()
    np.testing.assert_allclose(wrapped(got - want), 0, atol=t)
    got, lock = rigid.euler.from_mats(r.as_matrix().astype(dtype), seq)
    np.testing.assert_allclose(wrapped(got - want), 0, atol=t)
    # Ranges: first and third in [-pi, pi), second as the kind of sequence says.
    assert (got[:, [0, 2]] >= -np.pi).all() and (got[:, [0, 2]] < np.pi).all()


@pytest.mark.parametrize("seq", SEQS)
def test_gimbal_lock_flags_and_reproduces_the_rotation(seq):
    proper = seq[0].lower() == seq[2].lower()
    mids = [0.0, np.pi] if proper else [np.pi / 2, -np.pi / 2]
    rng = np.random.default_rng(3)
    for mid in mids:
        a = np.column_stack([rng.uniform(-3, 3, 20), np.full(20, mid), rng.uniform(-3, 3, 20)])
        r = Rotation.from_euler(seq, a)
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            sp = r.as_euler(seq)
        assert any("Gimbal lock" in str(x.message) for x in w), "scipy warns at lock"
        got, lock = rigid.euler.from_quats(r.as_quat(scalar_first=True), seq)
        # rigid flags the row instead of warning, puts the rotation in the first angle and
        # sets the third of the sequence as written to 0 (CONVENTIONS.md "Euler angles").
        assert set(lock.tolist()) <= {1, 2} and len(set(lock.tolist())) == 1
        assert (got[:, 2] == 0).all()
        np.testing.assert_allclose(rigid.euler.to_mats(got, seq), r.as_matrix(), atol=1e-7)
        np.testing.assert_allclose(Rotation.from_euler(seq, sp).as_matrix(), r.as_matrix(), atol=1e-7)
        np.testing.assert_allclose(wrapped(got[:, 1] - sp[:, 1]), 0, atol=1e-6)


def test_default_is_zyx_roll_pitch_yaw_and_seq_zyx_is_its_reverse():
    a = np.random.default_rng(4).uniform(-1, 1, size=(50, 3))
    m_default = rigid.euler.to_mats(a)
    m_seq = rigid.euler.to_mats(a[:, ::-1].copy(), "ZYX")
    np.testing.assert_allclose(m_default, m_seq, atol=1e-14)
    np.testing.assert_allclose(m_default, Rotation.from_euler("xyz", a).as_matrix(), atol=1e-14)


@pytest.mark.parametrize("bad", ["xyx ", "XyZ", "xxy", "abc", "", "zyxz"])
def test_bad_sequences_are_value_errors(bad):
    with pytest.raises(ValueError, match="Euler sequence"):
        rigid.euler.to_quats(np.zeros((2, 3)), bad)
    with pytest.raises(ValueError, match="Euler sequence"):
        rigid.euler.from_quats(np.tile([1.0, 0, 0, 0], (2, 1)), bad)


def test_sequences_c_and_f_order_and_bad_rows():
    rng = np.random.default_rng(5)
    q = Rotation.random(5000, random_state=6).as_quat(scalar_first=True)
    q[17] = 0
    q[4000] = np.nan
    c, lc = rigid.euler.from_quats(q, "yxz")
    f, lf = rigid.euler.from_quats(np.asfortranarray(q), "yxz")
    assert np.array_equal(c, f, equal_nan=True) and np.array_equal(lc, lf)
    assert np.isnan(c[17]).all() and np.isnan(c[4000]).all() and lc[17] == 0
    assert np.isfinite(np.delete(c, [17, 4000], axis=0)).all()
    a = rng.uniform(-1, 1, (5000, 3))
    assert np.array_equal(rigid.euler.to_quats(a, "ZXZ"), rigid.euler.to_quats(np.asfortranarray(a), "ZXZ"))
    one, lk = rigid.euler.from_quats(q[0], "xyz")
    assert one.shape == (3,) and isinstance(lk, int)
