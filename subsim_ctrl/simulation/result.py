"""The result of a run: labelled time histories, events, metadata and metrics."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..layout import INPUTS, STATES

#: Recorded signals, one column each (SI units, radians). Controller-rate signals are held
#: between controller ticks; the last group is computed after the run from the trajectory.
SIGNALS: tuple[str, ...] = STATES + INPUTS + (
    "delta_s_order", "delta_b_order", "delta_r_order", "rpm",
    "gauge", "depth_estimate", "depth_rate_estimate", "theta_estimate", "bias_estimate",
    "depth_order", "heading_order",
    "wave_Z", "wave_M", "suction_Z", "suction_M", "ballast_dW",
    "eta_sail", "eta_mast", "eta_hull", "sail_top_depth", "mast_head_depth", "hull_top_depth",
    "mast_exposure",
)
SIGNAL_INDEX = {name: i for i, name in enumerate(SIGNALS)}


@dataclass(frozen=True)
class Event:
    """Something that happened at ``time`` [s]: kind ('broach', 'surfaced', 'jam', ...) and detail."""

    time: float
    kind: str
    detail: str = ""


@dataclass(frozen=True, eq=False)
class RunResult:
    """A closed-loop run.

    Attributes
    ----------
    t : (n,) ndarray [s]
    data : (n, len(SIGNALS)) ndarray, columns named by ``signals``
    events : tuple of Event
    metadata : dict
        Scenario name and parameters, seed, boat, versions, metric parameters.
    metrics : dict
        Name -> value (SI or as the name says: ``_deg``, ``_percent``, counts).
    """

    t: np.ndarray
    data: np.ndarray = field(repr=False)
    events: tuple[Event, ...] = ()
    metadata: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)
    signals: tuple[str, ...] = SIGNALS
    complete: bool = True

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.signals.index(name)]
        except ValueError:
            raise KeyError(f"no signal {name!r}; signals are {', '.join(self.signals)}") from None
