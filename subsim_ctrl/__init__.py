"""subsim-ctrl: a closed-loop depth and course autopilot workbench.

Built on Gertler & Hagen (1967), "Standard Equations of Motion for Submarine
Simulation", NSRDC Report 2510.
"""

from . import kernel_cache  # noqa: F401  (first: numba's cache folder, before any kernel is defined)
from .boats import Boat, BoatFileWarning, list_boats, load_boat
from .errors import (CoefficientFileError, ScenarioError, SimulationError, TrimError,
                     WorkbenchError)
from .layout import FORCES, INPUTS, STATES
from .model import StandardModel, build_model

from .linear.linearize import LinearMatrices, linear_matrices, linearize, linearize_over
from .linear.trim import TrimPoint, TrimSpec, solve_trim, trim
from .seaway import Seaway
from .sensors import DepthGauge, InertialUnit, SpeedLog

__version__ = "0.1.0"

#: Imported on first use: ``LinearModel`` is a python-control class (``linearize`` imports
#: python-control only when called); the validity check brings scipy.integrate.
_LAZY = {
    "LinearModel": ("subsim_ctrl.linear.statespace", "LinearModel"),
    "check_linear_validity": ("subsim_ctrl.linear.validity", "check_linear_validity"),
}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'subsim_ctrl' has no attribute {name!r}")

__all__ = [
    "Boat", "BoatFileWarning", "CoefficientFileError", "FORCES", "INPUTS", "STATES",
    "ScenarioError", "SimulationError", "StandardModel", "TrimError", "WorkbenchError",
    "TrimPoint", "TrimSpec", "build_model", "check_linear_validity", "linearize", "linearize_over",
    "list_boats", "load_boat", "solve_trim", "trim", "LinearMatrices", "LinearModel", "linear_matrices",
    "Seaway", "DepthGauge",
    "InertialUnit", "SpeedLog",
]
