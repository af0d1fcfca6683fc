"""Stack designs of the same structure into one batch design (gains per boat, one step call).

The step functions of the LQR depth autopilot, the course autopilots and the steady-state
Kalman estimator are written for floats and arrays alike, so a design whose parameters are
arrays (one entry per boat) steps the whole batch at once.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np


def _equal(values) -> bool:
    first = values[0]
    try:
        return all(np.array_equal(np.asarray(v), np.asarray(first)) for v in values[1:])
    except (TypeError, ValueError):
        return all(v == first for v in values[1:])


def stack(designs, force: bool = False):
    """One object like ``designs[0]`` whose numeric fields are stacked on a new first axis.

    Fields equal across the designs stay as they are unless ``force``: then every numeric
    parameter is stacked, so that a batch of one boat runs exactly the arithmetic of a batch
    of many (a case's result must not depend on the batch it ran in).
    """
    first = designs[0]
    kinds = {type(d) for d in designs}
    if len(kinds) != 1:
        raise ValueError(f"cannot stack designs of different kinds: {sorted(k.__name__ for k in kinds)}")
    out = copy.copy(first)
    for name in (f.name for f in dataclasses.fields(first)):
        values = [getattr(d, name) for d in designs]
        if values[0] is None or isinstance(values[0], (str, bool)):
            continue
        if name == "dt":
            if not _equal(values):
                raise ValueError("designs in one batch need the same sample period")
            continue
        if dataclasses.is_dataclass(values[0]):
            object.__setattr__(out, name, stack(values, force))
        elif force or not _equal(values):
            try:
                object.__setattr__(out, name, np.stack([np.asarray(v, dtype=float) for v in values]))
            except (TypeError, ValueError):
                continue
    object.__setattr__(out, "stacked", True)     # the engine steps it with arrays, one entry per case
    return out
