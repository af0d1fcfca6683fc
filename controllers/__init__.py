"""Autopilots and estimators designed on the linear models of subsim_ctrl (the design side)."""
