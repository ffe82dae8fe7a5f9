from . import average as average
from . import euler as euler
from . import points as points
from . import quat as quat
from . import registration as registration
from . import se3 as se3
from . import so3 as so3

__version__: str
