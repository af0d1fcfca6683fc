"""The standard-equations model as a python-control NonlinearIOSystem."""

from __future__ import annotations

import control as ct

from ..layout import INPUTS, STATES


def model_nlsys(model, name: str | None = None, forcing=None) -> ct.NonlinearIOSystem:
    """Wrap ``model.rhs`` as ``control.nlsys`` with the model's signal names.

    States and outputs: u v w p q r x y z phi theta psi; inputs: delta_s
    delta_b delta_r u_c (SI units, radians). ``forcing(t, x) -> (6,)`` [N, N m], if given, is
    an external load added to the equations at every evaluation (for example
    ``WaveLoads.total`` for a seaway).
    """

    def update(t, x, u, params):
        return model.rhs(t, x, u, None if forcing is None else forcing(t, x))

    return ct.nlsys(update, None, states=list(STATES), inputs=list(INPUTS),
                    outputs=list(STATES), name=name or model.boat.name)
