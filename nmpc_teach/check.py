"""The old name of :mod:`nmpc_teach.exercises`, the notebooks' exercise checks.

Notebooks handed out before the rename import ``nmpc_teach.check``: every name is the same
object as in :mod:`nmpc_teach.exercises` (import from there in new code).
"""

from .exercises import *  # noqa: F403  (the old name of the same module)
from .exercises import FAILED, PASSED, WIDTH, __all__  # noqa: F401
