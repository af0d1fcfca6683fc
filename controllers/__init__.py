"""Autopilots and estimators designed on the linear models of subsim_ctrl (the design side).

``from_lti(K, lin, ...)`` turns a python-control controller into an autopilot the engine runs
(:mod:`controllers.lti`).
"""

import subsim_ctrl.kernel_cache  # noqa: F401,E402  (numba's cache folder, before any kernel is defined)

from .lti import from_lti  # noqa: E402

__all__ = ["from_lti"]
