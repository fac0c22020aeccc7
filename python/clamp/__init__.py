"""clamp: teach a robot a skill from a few demonstrations and reproduce it in new situations,
and plan as GPMP2 does, as MAP inference on a factor graph (CLAMP, CoRL 2017).

Arrays are numpy arrays, row per sample: T positions in k dimensions are ``(T, k)``, a trajectory
of N + 1 support states of an n-joint robot ``(N + 1, n)``. Keyword arguments are the ``clamp``
command's flags with ``-`` written ``_`` and the same defaults. Errors are the exceptions of
:mod:`clamp.errors`. See docs/python.md.
"""

from . import errors
from ._clamp import *  # noqa: F401,F403
from ._clamp import HAS_GTSAM, __version__  # noqa: F401
from .errors import *  # noqa: F401,F403
