"""Wrong dtypes, shapes, out= arrays and lengths: TypeError / ValueError, never a panic."""

import numpy as np
import pytest

import rigid


@pytest.mark.parametrize("bad", [
    np.zeros((5, 3), np.int64), np.zeros((5, 3), np.float16), np.zeros((5, 3), complex),
    np.zeros((5, 3), object), [[0.0, 0.0, 0.0]], "abc", None,
])
def test_wrong_dtypes_and_types_are_type_errors(bad):
    with pytest.raises(TypeError):
        rigid.quat.exp(bad)


@pytest.mark.parametrize("shape", [(5,), (5, 4), (5, 3, 1), (3, 4), (), (2,)])
def test_wrong_shapes_are_type_errors(shape):
    with pytest.raises(TypeError, match="shape"):
        rigid.quat.exp(np.zeros(shape))


def test_out_checked():
    rv = np.zeros((4, 3))
    with pytest.raises(TypeError, match="dtype"):
        rigid.quat.exp(rv, out=np.zeros((4, 4), np.float32))
    with pytest.raises(ValueError, match="shape"):
        rigid.quat.exp(rv, out=np.zeros((5, 4)))
    with pytest.raises(ValueError, match="contiguous"):
        rigid.quat.exp(rv, out=np.zeros((4, 8))[:, ::2])
    ro = np.zeros((4, 4))
    ro.flags.writeable = False
    with pytest.raises(ValueError):
        rigid.quat.exp(rv, out=ro)
    q = np.tile([1.0, 0, 0, 0], (4, 1))
    with pytest.raises(ValueError, match="share memory"):
        rigid.quat.normalize(q, out=q)  # an out that is the input is refused, not raced
    with pytest.raises(TypeError):
        rigid.quat.exp(rv, out=[0.0])


def test_mixed_dtypes_and_lengths():
    a = np.tile([1.0, 0, 0, 0], (4, 1))
    with pytest.raises(TypeError, match="dtype"):
        rigid.quat.compose(a, a.astype(np.float32))
    with pytest.raises(ValueError, match="rows"):
        rigid.quat.compose(a, a[:3])
    with pytest.raises(ValueError, match="rows"):
        rigid.points.transform(np.tile([0, 0, 0, 1.0, 0, 0, 0], (3, 1)), np.zeros((4, 3)))


def test_bad_broadcast_values_are_value_errors():
    pts = np.zeros((3, 3))
    with pytest.raises(ValueError, match="rotation"):
        rigid.points.rotate(np.zeros(4), pts)
    with pytest.raises(ValueError, match="rotation matrix"):
        rigid.points.rotate(2 * np.eye(3), pts)
    with pytest.raises(ValueError, match="rigid motion"):
        rigid.points.transform(np.array([np.nan, 0, 0, 1, 0, 0, 0]), pts)
    with pytest.raises(ValueError):
        rigid.quat.compose(np.array([np.inf, 0, 0, 0]), np.tile([1.0, 0, 0, 0], (2, 1)))
    with pytest.raises(TypeError, match="from_mats"):
        rigid.points.rotate(np.tile(np.eye(3), (3, 1, 1)), pts)
    with pytest.raises(TypeError):
        rigid.se3.inverse((np.zeros((2, 3)), np.zeros((2, 4)), np.zeros(2)))


def test_average_and_register_errors_name_the_row():
    q = np.tile([1.0, 0, 0, 0], (5, 1))
    with pytest.raises(ValueError, match="empty"):
        rigid.average.average(np.zeros((0, 4)))
    with pytest.raises(ValueError, match="row 2"):
        rigid.average.average(q, np.array([1.0, 1, -1, 1, 1]))
    with pytest.raises(ValueError, match="rows"):
        rigid.average.average(q, np.ones(4))
    with pytest.raises(ValueError, match="zero"):
        rigid.average.average(q, np.zeros(5))
    bad = q.copy()
    bad[3] = 0
    with pytest.raises(ValueError, match="row 3"):
        rigid.average.average(bad)
    with pytest.raises(ValueError, match="method"):
        rigid.average.average(q, method="mean")
    with pytest.raises(ValueError, match="tolerance"):
        rigid.average.average(q, tolerance=-1.0)
    with pytest.raises(TypeError):
        rigid.average.average(q, np.ones(5, np.float32))
    a = np.random.default_rng(0).normal(size=(6, 3))
    with pytest.raises(ValueError):
        rigid.registration.register(a[:2], a[:2])  # fewer than 3 points
    with pytest.raises(ValueError):
        rigid.registration.register(a, a[:5])
    line = np.outer(np.arange(6.0), [1, 2, 3])
    with pytest.raises(ValueError):
        rigid.registration.register(line, line)  # collinear
    nan = a.copy()
    nan[4, 1] = np.nan
    with pytest.raises(ValueError, match="4"):
        rigid.registration.register(nan, a)


def test_every_function_has_a_stub_and_a_docstring():
    import ast
    import pathlib

    root = pathlib.Path(rigid.__file__).parent
    for name in ("quat", "so3", "se3", "so2", "se2", "euler", "points", "trajectory", "average",
                 "registration"):
        mod = getattr(rigid, name)
        public = {f for f in dir(mod) if not f.startswith("_")}
        stub = ast.parse((root / f"{name}.pyi").read_text())
        stubbed = {d.name for d in stub.body if isinstance(d, ast.FunctionDef)}
        assert public == stubbed, (name, public ^ stubbed)
        for f in public:
            doc = getattr(mod, f).__doc__
            assert doc and len(doc) > 80, (name, f)
        assert mod.__doc__
