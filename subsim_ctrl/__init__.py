"""subsim-ctrl: a closed-loop depth and course autopilot workbench.

Built on Gertler & Hagen (1967), "Standard Equations of Motion for Submarine
Simulation", NSRDC Report 2510.
"""

from .boats import Boat, BoatFileWarning, list_boats, load_boat
from .errors import (CoefficientFileError, ScenarioError, SimulationError, TrimError,
                     WorkbenchError)
from .layout import FORCES, INPUTS, STATES
from .model import StandardModel, build_model

__version__ = "0.1.0"

__all__ = [
    "Boat", "BoatFileWarning", "CoefficientFileError", "FORCES", "INPUTS", "STATES",
    "ScenarioError", "SimulationError", "StandardModel", "TrimError", "WorkbenchError",
    "build_model", "list_boats", "load_boat",
]
