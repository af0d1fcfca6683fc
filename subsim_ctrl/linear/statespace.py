"""The linear model as a python-control ``StateSpace`` (imported only when that form is asked for).

:class:`LinearModel` is what :func:`~subsim_ctrl.linear.linearize.linearize` returns and
what ``LinearMatrices.ss`` builds: the same numbers and names as the numpy-only
:class:`~subsim_ctrl.linear.linearize.LinearMatrices`, usable anywhere python-control
takes a ``StateSpace``.
"""

from __future__ import annotations

import copy

import control as ct

from .linearize import NamedLinear
from .trim import TrimPoint


class LinearModel(NamedLinear, ct.StateSpace):
    """A named linear model in deviation coordinates, with its trim point and boat.

    A :class:`control.StateSpace` (so ``ct.ss2tf(lin)``, ``ct.bode_plot(lin)``,
    ``ct.feedback(lin, K)``, ``lin.A`` and named-signal indexing all work) that also
    carries where it was linearised. Results of python-control operations on it are
    plain ``StateSpace`` objects: the trim belongs to this model only. ``subsystem``,
    ``vertical`` and ``horizontal`` return ``LinearModel`` objects.

    Parameters
    ----------
    A, B, C, D : array_like
        Deviation dynamics x_dev' = A x_dev + B u_dev, y_dev = C x_dev + D u_dev, with
        x_dev = x - trim.x and u_dev = u - trim.u (SI units, radians). Or one positional
        ``StateSpace`` to copy (its signal names are kept).
    trim : TrimPoint
        The operating point.
    boat : Boat
        The boat the model describes.
    **kwargs
        ``states``, ``inputs``, ``outputs``, ``name``: as for :class:`control.StateSpace`.

    Attributes
    ----------
    states, inputs, outputs : tuple of str
        Signal names (python-control's ``state_labels`` etc. as tuples).
    trim : TrimPoint
    boat : Boat
    """

    _matrices_hint = "print(ct.ss(model)) shows the matrices"

    def __init__(self, *args, trim: TrimPoint | None = None, boat=None, **kwargs):
        kwargs.setdefault("remove_useless_states", False)
        super().__init__(*args, **kwargs)
        self.trim = trim
        self.boat = boat

    def __deepcopy__(self, memo):
        """Deep copy (``lin.copy()``) sharing the frozen trim point and boat records."""
        memo[id(self.trim)], memo[id(self.boat)] = self.trim, self.boat
        new = self.__class__.__new__(self.__class__)
        memo[id(self)] = new
        for key, value in self.__dict__.items():
            new.__dict__[key] = copy.deepcopy(value, memo)
        return new

    @property
    def states(self) -> tuple[str, ...]:
        """State names (python-control's deprecated ``states`` count is ``nstates``)."""
        return tuple(self.state_labels)

    @property
    def inputs(self) -> tuple[str, ...]:
        return tuple(self.input_labels)

    @property
    def outputs(self) -> tuple[str, ...]:
        return tuple(self.output_labels)

    @property
    def ss(self) -> "LinearModel":
        """The model itself (as ``LinearMatrices.ss`` is the python-control form of those)."""
        return self

    def _restricted(self, A, B, C, D, states, inputs, outputs, name) -> "LinearModel":
        return LinearModel(A, B, C, D, states=list(states), inputs=list(inputs), outputs=list(outputs),
                           name=name, trim=self.trim, boat=self.boat)
