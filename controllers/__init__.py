"""Autopilots and estimators designed on the linear models of subsim_ctrl (the design side)."""

import subsim_ctrl.kernel_cache  # noqa: F401,E402  (numba's cache folder, before any kernel is defined)
