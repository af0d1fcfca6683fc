"""Linearisation about a trim point: named A, B, C, D in deviation coordinates.

Central differences with per-variable scaled steps on the same right-hand side
the simulator integrates. A, B, C, D act on deviations from the trim point,
which stays attached to the result.

Two forms of the same numbers:

* :class:`LinearMatrices` (:func:`linear_matrices`): a frozen record of the matrices, their
  signal names, the trim point and the boat. numpy only; the design code and every run
  use it.
* :class:`~subsim_ctrl.linear.statespace.LinearModel` (:func:`linearize`, or
  ``matrices.ss``): the same model as a ``control.StateSpace``, for python-control's
  functions. python-control is imported only when this form is built.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..boats.records import KNOT
from ..errors import TrimError
from ..layout import INPUTS, N_FORCES, N_INPUTS, N_STATES, STATE_INDEX, STATES
from ..model.outputs import OUTPUTS, outputs
from .trim import VARIABLE_SCALE, TrimPoint, trim

if TYPE_CHECKING:                      # the python-control form, imported only when built
    from .statespace import LinearModel

#: Relative finite-difference step (times each variable's typical magnitude).
FD_STEP = 1e-5
#: Derivatives that must vanish for the point to be a steady motion (x, y always move;
#: psi moves at the turn rate, which is checked against the trim's own value).
STEADY = ("u", "v", "w", "p", "q", "r", "z", "phi", "theta")
EQUILIBRIUM_TOLERANCE = 1e-6

VERTICAL_STATES = ("w", "q", "z", "theta")
VERTICAL_INPUTS = ("delta_s", "delta_b")
VERTICAL_OUTPUTS = ("depth", "pitch", "depth_gauge", "w", "q", "z", "theta")
HORIZONTAL_STATES = ("v", "r", "psi", "p", "phi")
HORIZONTAL_INPUTS = ("delta_r",)
HORIZONTAL_OUTPUTS = ("heading", "v", "r", "psi", "p", "phi")


class NamedLinear:
    """What both forms of a linear model share: restriction by signal name and the texts.

    Subclasses provide ``A, B, C, D`` (arrays), ``states, inputs, outputs`` (tuples of
    str), ``name``, ``trim`` (TrimPoint), ``boat`` and ``_restricted(A, B, C, D, states,
    inputs, outputs, name)``, which builds a model of their own kind.
    """

    #: Where the printed summary points for the numbers.
    _matrices_hint = "model.A etc. show the matrices; model.ss is the python-control form"

    @property
    def speed(self) -> float:
        """Trim speed u [m/s]."""
        return self.trim.speed

    def conditions(self) -> str:
        """'generic, 8.0 kn, 18.0 m' (plus the turn rate in a steady turn)."""
        boat = getattr(self.boat, "name", None) or (self.trim.boat_name if self.trim else "?")
        if self.trim is None:
            return boat
        return f"{boat}, {self.trim.conditions()}"

    def __repr__(self) -> str:
        return (f"<{type(self).__name__} {self.name}: {self.conditions()}; states {list(self.states)}; "
                f"inputs {list(self.inputs)}; outputs {list(self.outputs)}>")

    def __str__(self) -> str:
        def names(kind, labels):
            return f"  {kind} ({len(labels)}): {' '.join(labels)}"

        shapes = ", ".join(f"{k} {m.shape[0]}x{m.shape[1]}"
                           for k, m in zip("ABCD", (self.A, self.B, self.C, self.D)))
        return "\n".join([
            f"{type(self).__name__} {self.name}: {self.conditions()}",
            names("states", self.states), names("inputs", self.inputs), names("outputs", self.outputs),
            f"  deviations from the trim point; {shapes} ({self._matrices_hint})"])

    def subsystem(self, states, inputs, outputs, name: str | None = None):
        """The model restricted to the named states, inputs and outputs (by name, not slicing).

        Raises
        ------
        KeyError
            Naming every signal that is not in this model.
        """
        S, I, O = self.states, self.inputs, self.outputs
        missing = [n for n in states if n not in S] + [n for n in inputs if n not in I] + \
                  [n for n in outputs if n not in O]
        if missing:
            raise KeyError(f"not in this linear model: {', '.join(missing)}")
        ix = [S.index(n) for n in states]
        iu = [I.index(n) for n in inputs]
        iy = [O.index(n) for n in outputs]
        A, B, C, D = (np.asarray(m) for m in (self.A, self.B, self.C, self.D))
        return self._restricted(A[np.ix_(ix, ix)], B[np.ix_(ix, iu)], C[np.ix_(iy, ix)], D[np.ix_(iy, iu)],
                                tuple(states), tuple(inputs), tuple(outputs), name or self.name)

    def vertical(self):
        """w q z theta; delta_s delta_b; depth pitch depth_gauge (and the states)."""
        return self.subsystem(VERTICAL_STATES, VERTICAL_INPUTS, VERTICAL_OUTPUTS,
                              name=_plane_name(self.name, "vertical"))

    def horizontal(self, roll: bool = True):
        """v r psi (and p phi); delta_r; heading and the states."""
        states = HORIZONTAL_STATES if roll else HORIZONTAL_STATES[:3]
        outs = tuple(o for o in HORIZONTAL_OUTPUTS if roll or o not in ("p", "phi"))
        return self.subsystem(states, HORIZONTAL_INPUTS, outs, name=_plane_name(self.name, "horizontal"))


def _plane_name(name: str, plane: str) -> str:
    base = name.removesuffix("_vertical").removesuffix("_horizontal")
    return f"{base}_{plane}"


def _frozen(a, shape: tuple[int, int], what: str) -> np.ndarray:
    out = np.array(a, dtype=float, ndmin=2)
    if out.shape != shape:
        raise ValueError(f"{what} must have shape {shape} for the signal names given, got {out.shape}")
    out.flags.writeable = False
    return out


@dataclass(frozen=True, eq=False, repr=False)
class LinearMatrices(NamedLinear):
    """A named linear model in deviation coordinates, with its trim point and boat (numpy only).

    x_dev' = A x_dev + B u_dev, y_dev = C x_dev + D u_dev, with x_dev = x - trim.x and
    u_dev = u - trim.u (SI units, radians).

    Attributes
    ----------
    A : (n, n) ndarray, read-only
    B : (n, m) ndarray, read-only
    C : (p, n) ndarray, read-only
    D : (p, m) ndarray, read-only
    states, inputs, outputs : tuple of str
        Signal names (n, m and p of them), as in ``layout.STATES``, ``INPUTS`` and
        ``model.outputs.OUTPUTS``.
    name : str
    trim : TrimPoint
        The operating point.
    boat : Boat
        The boat the model describes.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    name: str = "linear"
    trim: TrimPoint | None = None
    boat: object = None

    def __post_init__(self):
        S, I, O = (tuple(v) for v in (self.states, self.inputs, self.outputs))
        n, m, p = len(S), len(I), len(O)
        for key, value in (("states", S), ("inputs", I), ("outputs", O)):
            object.__setattr__(self, key, value)
        for key, shape in (("A", (n, n)), ("B", (n, m)), ("C", (p, n)), ("D", (p, m))):
            object.__setattr__(self, key, _frozen(getattr(self, key), shape, key))

    def _restricted(self, A, B, C, D, states, inputs, outputs, name) -> "LinearMatrices":
        return LinearMatrices(A, B, C, D, states, inputs, outputs, name=name, trim=self.trim, boat=self.boat)

    @property
    def ss(self) -> LinearModel:
        """The python-control form: a :class:`~subsim_ctrl.linear.statespace.LinearModel`
        (a ``control.StateSpace``) with the same matrices, names, trim and boat. Built on
        every call; imports python-control."""
        from .statespace import LinearModel

        return LinearModel(np.array(self.A), np.array(self.B), np.array(self.C), np.array(self.D),
                           states=list(self.states), inputs=list(self.inputs), outputs=list(self.outputs),
                           name=self.name, trim=self.trim, boat=self.boat)


def check_equilibrium(model, point: TrimPoint, tolerance: float = EQUILIBRIUM_TOLERANCE) -> None:
    """Raise TrimError unless ``point`` is a steady motion of ``model`` (rows in ``STEADY``)."""
    xdot = model.rhs(0.0, point.x, point.u)
    bad = {n: float(xdot[STATE_INDEX[n]]) for n in STEADY if abs(xdot[STATE_INDEX[n]]) > tolerance}
    if abs(xdot[STATE_INDEX["psi"]] - point.turn_rate) > tolerance:
        bad["psi"] = float(xdot[STATE_INDEX["psi"]] - point.turn_rate)
    if bad:
        listing = ", ".join(f"d{n}/dt = {v:.3g}" for n, v in sorted(bad.items(), key=lambda kv: -abs(kv[1])))
        raise TrimError(f"not an equilibrium, refusing to linearise: {listing}", residuals=bad)


def jacobians(model, x0: np.ndarray, u0: np.ndarray, gauge: np.ndarray):
    """(A, B, C, D) by central differences; steps scaled per variable (``VARIABLE_SCALE``)."""
    hx = FD_STEP * np.array([max(abs(x0[i]), VARIABLE_SCALE[n]) for i, n in enumerate(STATES)])
    hu = FD_STEP * np.array([max(abs(u0[i]), VARIABLE_SCALE[n]) for i, n in enumerate(INPUTS)])
    # Evaluate all perturbations as one batch through the same kernel.
    dx = np.concatenate([np.diag(hx), -np.diag(hx), np.zeros((2 * N_INPUTS, N_STATES))])
    du = np.concatenate([np.zeros((2 * N_STATES, N_INPUTS)), np.diag(hu), -np.diag(hu)])
    X = x0 + dx
    U = u0 + du
    # A read-only zero load of the batch's own shape: the compiled equations then see the
    # argument types of the one-boat call trim has already made (one compiled signature, not two).
    no_load = np.zeros((len(X), N_FORCES))
    no_load.flags.writeable = False
    F = model.rhs(0.0, X, U, no_load)
    Y = outputs(X, gauge)
    n, m = N_STATES, N_INPUTS
    A = ((F[:n] - F[n:2 * n]) / (2 * hx)[:, None]).T
    B = ((F[2 * n:2 * n + m] - F[2 * n + m:]) / (2 * hu)[:, None]).T
    C = ((Y[:n] - Y[n:2 * n]) / (2 * hx)[:, None]).T
    D = ((Y[2 * n:2 * n + m] - Y[2 * n + m:]) / (2 * hu)[:, None]).T
    return A, B, C, D


def linear_matrices(model, point: TrimPoint, name: str | None = None) -> LinearMatrices:
    """Linearise ``model`` about a trim point (numpy only).

    Returns
    -------
    LinearMatrices
        States ``STATES``, inputs ``INPUTS`` and outputs ``OUTPUTS`` (the states, then
        depth, pitch, heading, depth_gauge), in deviation coordinates, carrying ``trim``
        and ``boat``.

    Raises
    ------
    TrimError
        If the point is not a steady motion of the model.
    """
    check_equilibrium(model, point)
    A, B, C, D = jacobians(model, point.x, point.u, model.boat.geometry.depth_gauge.as_array())
    label = name or f"{model.boat.name}_{point.speed / KNOT:.1f}kn"
    return LinearMatrices(A, B, C, D, STATES, INPUTS, OUTPUTS, name=label.replace(".", "_"),
                          trim=point, boat=model.boat)


def linearize(model, point: TrimPoint, name: str | None = None) -> LinearModel:
    """Linearise ``model`` about a trim point, as a python-control state-space model.

    Returns
    -------
    LinearModel
        ``linear_matrices(model, point, name).ss``: a ``control.StateSpace`` with the
        signal names, carrying ``trim`` and ``boat`` (imports python-control).

    Raises
    ------
    TrimError
        If the point is not a steady motion of the model.
    """
    return linear_matrices(model, point, name).ss


@dataclass(frozen=True)
class Schedule:
    """Linear models at several speeds (for gain scheduling); ``speeds`` in m/s."""

    speeds: tuple[float, ...]
    models: tuple[LinearModel, ...]

    def nearest(self, speed: float) -> LinearModel:
        """The linear model whose trim speed is nearest ``speed`` [m/s]."""
        i = int(np.argmin([abs(s - speed) for s in self.speeds]))
        return self.models[i]

    def __repr__(self) -> str:
        boat = self.models[0].conditions().split(",")[0] if self.models else "?"
        depths = sorted({round(m.trim.depth, 1) for m in self.models})
        return (f"<Schedule {boat}: {len(self.models)} linear models at "
                f"{', '.join(f'{s / KNOT:g}' for s in self.speeds)} kn, "
                f"{', '.join(f'{d:g}' for d in depths)} m>")


def linearize_over(model, speeds_kn, depth: float, **trim_kwargs) -> Schedule:
    """Trim and linearise at each speed [kn] (level flight at ``depth`` [m]); python-control form."""
    models = tuple(linearize(model, trim(model, s, depth, **trim_kwargs)) for s in speeds_kn)
    return Schedule(speeds=tuple(s * KNOT for s in speeds_kn), models=models)
