"""What the paper prints: the two examples of Section V, and small systems of Section II's classes.

* Example 1, the flexible-joint robot (eq. 14, Table I): :mod:`nmpc_teach.examples.robot`.
* Example 2, the Ge-Li-Lee plant (eq. 15 and the "actual plant"):
  :mod:`nmpc_teach.examples.ge_li_lee`.
* Small teaching systems of Section II's classes (linear, form (2)) for notebooks 01-03:
  :mod:`nmpc_teach.examples.systems`.
* Several inputs and outputs (notebook 09): Johansson's quadruple tank,
  :mod:`nmpc_teach.examples.quadruple_tank`, and python-control's aircraft example,
  :mod:`nmpc_teach.examples.aircraft`.
* A model of one's own (notebook 11): an exothermic CSTR at an open-loop unstable operating
  point, :mod:`nmpc_teach.examples.cstr`.

The names of the two examples are also available here (``nmpc_teach.examples.ge_li_lee_model``).
Examples import blocks only.
"""

from .robot import *  # noqa: F401,F403
from .ge_li_lee import *  # noqa: F401,F403
from . import robot, ge_li_lee, systems, quadruple_tank, aircraft, cstr  # noqa: F401
