"""The two examples of Section V.

* Example 1, the flexible-joint robot: :mod:`nmpc_teach.examples.robot`.
* Example 2, the Ge-Li-Lee plant: :mod:`nmpc_teach.examples.ge_li_lee`.
"""

from .robot import *  # noqa: F401,F403
from .ge_li_lee import *  # noqa: F401,F403
from . import robot, ge_li_lee
