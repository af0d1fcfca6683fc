"""Trim, linearisation, discretisation and stability analysis.

numpy and scipy.linalg only, except the python-control forms, imported when asked for:
``statespace.py`` (the linear model as a ``control.StateSpace``) and ``nlsys.py`` (the model
as a ``control.NonlinearIOSystem``).
"""
