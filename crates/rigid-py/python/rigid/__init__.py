"""rigid: rigid-body motion in batch over numpy arrays.

The numpy API of the Rust crates rigid-batch / rigid-core. Modules and function names are the
batch crate's (``rigid_batch::f64::quat::exp`` is ``rigid.quat.exp``); conventions are those of
the repository's CONVENTIONS.md: quaternions scalar first ``(w, x, y, z)`` (Hamilton), poses
world-from-body ``(tx, ty, tz, qw, qx, qy, qz)``, matrices row-major ``(N, 3, 3)``, twists
``(vx, vy, vz, wx, wy, wz)``, Euler Z-Y-X ``(roll, pitch, yaw)``.

Every function takes float32 or float64 arrays and returns the same dtype (other dtypes are a
TypeError), C- or F-ordered, releases the GIL while it runs and takes ``threads=`` (None: every
core; 1: the calling thread only). Thread pools are created on the first call that needs them,
never at import.

Modules: ``rigid.quat``, ``rigid.so3``, ``rigid.se3``, ``rigid.so2``, ``rigid.se2``,
``rigid.euler`` (Z-Y-X and the 24 scipy sequences), ``rigid.points``, ``rigid.trajectory``,
``rigid.average``, ``rigid.registration``; ``rigid.arrow`` (the ``rigid`` command's commands
over Arrow tables: pyarrow, polars, anything with ``__arrow_c_stream__``); ``rigid.distributed``,
``rigid.spark`` and ``rigid.ray`` (rigid inside Spark and Ray Data, imported on demand; the
quaternion average and the angle mean over a whole dataset as map-reduce passes).
"""

import sys as _sys

from . import _rigid
from ._rigid import (
    arrow,
    average,
    euler,
    points,
    quat,
    registration,
    se2,
    se3,
    so2,
    so3,
    trajectory,
)

__version__: str = _rigid.__version__

_MODULES = (
    "quat", "so3", "se3", "so2", "se2", "euler", "points", "trajectory", "average", "registration",
    "arrow",
)

# `import rigid.quat` and `from rigid.quat import exp` find the extension's submodules.
for _name in _MODULES:
    _sys.modules[f"{__name__}.{_name}"] = getattr(_rigid, _name)
del _name

__all__ = [*_MODULES, "__version__"]
