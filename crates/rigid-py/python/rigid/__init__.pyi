from . import arrow as arrow
from . import average as average
from . import euler as euler
from . import points as points
from . import quat as quat
from . import registration as registration
from . import se2 as se2
from . import se3 as se3
from . import so2 as so2
from . import so3 as so3
from . import trajectory as trajectory

__version__: str
