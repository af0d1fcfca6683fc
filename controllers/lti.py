"""Autopilots from python-control: any linear controller, run by the engine (:func:`from_lti`).

A depth or course autopilot designed in python-control (a lead-lag on ``lin.vertical()``, state
feedback with an observer, an LQG, a loop-shaped or H2 design, gains from
``ct.create_statefbk_iosystem``) is a linear system K from measurements to surface orders. The
engine runs it like the built-in autopilots, in compiled code (``LTI_DEPTH`` and ``LTI_COURSE``
in :mod:`subsim_ctrl.simulation.controller_steps`), with their reference shaping, surface limits
and an anti-windup.

Signals. K's inputs and outputs are matched by name (``K.input_labels``, ``K.output_labels``),
deviations from the trim point of the linear model it was designed on, SI units and radians:

==================  =========================================================================
depth autopilot     measurement vector m, in this order (``DEPTH_SIGNALS``)
``heave_rate``      w [m/s] (the estimate's depth rate + u sin theta); also ``w``
``pitch_rate``      q [rad/s]; also ``q``
``depth_error``     depth - ordered depth after the reference filter [m], + too deep; also
                    ``z`` and ``depth`` (the linear model's depth, taken about the order)
``pitch``           theta - trim theta [rad]; also ``theta``
course autopilot    (``COURSE_SIGNALS``)
``yaw_rate``        r - r_ref [rad/s] (r_ref: the turning reference's rate); also ``r``
``heading_error``   wrap(psi - psi_ref) [rad], psi_ref turning toward the order; also ``psi``
                    and ``heading``
==================  =========================================================================

Any other output of the linear model that is a combination of these states (``depth_gauge``,
z - x_g cos(theta0) theta) is accepted and formed from them. The horizontal states the workbench
does not measure (``v``, ``p``, ``phi``) are accepted only with zero gain (as in the built-ins'
``.lti()``). Outputs are surface deviations from trim [rad]: ``delta_s``, ``delta_b`` (a depth
autopilot) or ``delta_r`` (a course autopilot); a surface K does not drive stays at trim. Any
other name is an :class:`LTIError` that lists the known ones.

References are shaped as for the built-ins: the depth order through a first-order filter
(``reference_time_constant``, 20 s; 0 for none), the heading reference turning toward the order at
``turn_rate_deg_s`` (0.5 deg/s), with an optional rudder feedforward of its turn rate. The
autopilot sees only the errors, so K regulates about the ordered depth and heading.

Sampling. A continuous K (``K.dt == 0``) is discretised at the controller period ``dt`` by
``ct.c2d`` with ``method``: 'zoh' (zero-order hold, the default; the built-ins' integrators are
this: x[k+1] = x[k] + dt e[k]) or 'tustin' (bilinear). A discrete K must have ``K.dt == dt``.

Anti-windup by back-calculation (Astrom & Wittenmark, *Computer-Controlled Systems*, 3rd ed.,
1997, sec. 9.4, "anti-windup for a general controller"). With the discrete controller
x[k+1] = A x + B m, u = C x + D m, and u_lim the order after the surface's angle and rate limits:

    x[k+1] = A x + B m + L (u_lim - u)

Nothing changes while no surface is at a limit. While one is, the controller's state is driven
by the order actually given, through A - L C. L is chosen so that every mode of A slower than the
tracking time T_t (``anti_windup_time_s``, 10 s) is reflected inside the circle
rho = exp(-dt / (2 T_t)) (lambda -> rho^2 / conj(lambda), the minimum-energy observer gain of
the dual Riccati equation for (A / rho, C)), and the faster ones are left alone: an integrator
then tracks the limited order with time constant T_t. ``anti_windup_time_s=None`` turns it off.

python-control is imported inside :func:`from_lti` and ``lti()`` only (a run's import path
stays free of it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
import scipy.linalg

from subsim_ctrl.errors import WorkbenchError
from subsim_ctrl.linear.linearize import HORIZONTAL_OUTPUTS, HORIZONTAL_STATES, VERTICAL_OUTPUTS, VERTICAL_STATES
from subsim_ctrl.signals import CourseMeasurement, CourseReference, DepthMeasurement, DepthReference, PlaneCommand

from . import analysis
from .arrays import matvec, read_only, sin, stack
from .course import reference_path as heading_path
from .course import turned_reference, wrap
from .depth import filtered_order
from .depth import reference_path as depth_path
from .limits import SurfaceLimits, surface_limits

#: The measurement vector of an LTI depth autopilot (the engine's order) and of a course one.
DEPTH_SIGNALS = ("heave_rate", "pitch_rate", "depth_error", "pitch")
COURSE_SIGNALS = ("yaw_rate", "heading_error")
#: The surfaces each drives.
DEPTH_SURFACES = ("delta_s", "delta_b")
COURSE_SURFACES = ("delta_r",)
SIGNAL_UNITS = {"heave_rate": "m/s", "pitch_rate": "rad/s", "depth_error": "m", "pitch": "rad",
                "yaw_rate": "rad/s", "heading_error": "rad"}
#: The linear model's state behind each measurement (the same signal under the model's name).
STATE_OF = {"heave_rate": "w", "pitch_rate": "q", "depth_error": "z", "pitch": "theta",
            "yaw_rate": "r", "heading_error": "psi"}
#: Horizontal states the workbench does not measure: accepted only with zero gain.
UNMEASURED = ("v", "p", "phi")
METHODS = ("zoh", "tustin")


class LTIError(WorkbenchError, ValueError):
    """A python-control controller :func:`from_lti` cannot run.

    Attributes
    ----------
    names : tuple of str
        The offending signal names (empty when the problem is not a name).
    known : tuple of str
        The names that would be accepted there.
    """

    def __init__(self, message: str, names=(), known=()):
        self.names = tuple(names)
        self.known = tuple(known)
        super().__init__(message)


@dataclass(frozen=True)
class LTIDepthState:
    """Run-time state of an LTI depth autopilot: the controller state x (n,), the last limited
    plane orders [rad] and the filtered depth order [m] (nan until the first step)."""

    x: np.ndarray
    delta_s: float = 0.0
    delta_b: float = 0.0
    reference: float = math.nan


@dataclass(frozen=True)
class LTICourseState:
    """Run-time state of an LTI course autopilot: the controller state x (n,), the last limited
    rudder order [rad] and the heading reference [rad] (nan until the first step)."""

    x: np.ndarray
    delta_r: float = 0.0
    reference: float = math.nan


@dataclass(frozen=True, eq=False)
class _LTIAutopilot:
    """The discrete controller, folded onto the measurement vector m and the surfaces (SI).

    A (n, n), B (n, m), C (k, n), D (k, m): x[k+1] = A x + B m, u = C x + D m (u from trim);
    L (n, k) the back-calculation gain. ``continuous`` holds (A, B, C, D) of K before sampling
    (None for a discrete K). ``plant_A``, ``plant_B``: the plane's linear model (states
    ``_states``, inputs the surfaces) at the trim, for the report and :meth:`lti`.
    """

    A: np.ndarray = field(repr=False)
    B: np.ndarray = field(repr=False)
    C: np.ndarray = field(repr=False)
    D: np.ndarray = field(repr=False)
    L: np.ndarray = field(repr=False)
    dt: float
    speed: float
    plant_A: np.ndarray = field(repr=False)
    plant_B: np.ndarray = field(repr=False)
    continuous: tuple | None = field(default=None, repr=False)
    method: str = "zoh"
    anti_windup_time_s: float | None = 10.0
    signal_map: tuple = ()       # (K's input name, what it is on the workbench)
    name: str = "lti"

    #: The measurement vector, the surfaces, the plane's states and its linear model's outputs.
    _signals: ClassVar[tuple] = ()
    _surfaces: ClassVar[tuple] = ()
    _states: ClassVar[tuple] = ()
    _outputs: ClassVar[tuple] = ()

    @property
    def order(self) -> int:
        return self.A.shape[0]

    @property
    def rate_hz(self) -> float:
        return 1.0 / self.dt

    def _measurement_map(self) -> np.ndarray:
        """M (m, n_plane): the measurement vector from the plane's states (linear, at the trim)."""
        M = np.zeros((len(self._signals), len(self._states)))
        for i, s in enumerate(self._signals):
            M[i, self._states.index(STATE_OF[s])] = 1.0
        return M

    def lti(self, discrete: bool = False):
        """The controller as python-control sees it, as the built-ins' ``lti()``.

        Inputs are the outputs of the plane's linear model (``lin.vertical()`` or
        ``lin.horizontal()``), outputs the surface deviations [rad], so the designed loop is
        ``ct.feedback(plane, ap.lti(), sign=1)``. Continuous (K before sampling) unless K was
        discrete or ``discrete`` is asked for (then the sampled controller the engine runs, at
        ``dt``).
        """
        import control as ct

        outs = self._outputs
        into = np.zeros((len(self._signals), len(outs)))
        for i, s in enumerate(self._signals):
            into[i, outs.index(STATE_OF[s])] = 1.0
        use_discrete = discrete or self.continuous is None
        A, B, C, D = (self.A, self.B, self.C, self.D) if use_discrete else self.continuous
        states = [f"x[{i}]" for i in range(A.shape[0])]
        return ct.ss(np.array(A), np.array(B) @ into, np.array(C), np.array(D) @ into, self.dt if use_discrete else 0,
                     states=states, inputs=list(outs), outputs=list(self._surfaces), name=self.name)

    def anti_windup_poles(self) -> np.ndarray:
        """Eigenvalues of A - L C (z-plane): the controller's modes while a surface is at a limit."""
        return np.linalg.eigvals(self.A - self.L @ self.C) if self.order else np.zeros(0)

    def closed_loop_poles(self) -> np.ndarray:
        """Poles of the linear loop with the plane's model (continuous K: s-plane; a discrete K:
        the sampled loop's, as ln(z) / dt)."""
        A_cl, _ = self._loop()
        poles = np.linalg.eigvals(A_cl)
        return poles if self.continuous is not None else np.log(poles.astype(complex)) / self.dt

    def _loop(self):
        """(A_cl, parts): the loop of the plane's model (states x) and K (state xk) on u = C xk + D M x."""
        M = self._measurement_map()
        Ap, Bp = np.asarray(self.plant_A), np.asarray(self.plant_B)
        if self.continuous is not None:
            Ak, Bk, Ck, Dk = self.continuous
        else:
            from subsim_ctrl.linear.discrete import zoh

            Ap, Bp = zoh(Ap, Bp, self.dt)
            Ak, Bk, Ck, Dk = self.A, self.B, self.C, self.D
        n, nk = Ap.shape[0], Ak.shape[0]
        A_cl = np.block([[Ap + Bp @ Dk @ M, Bp @ Ck], [Bk @ M, Ak]]) if nk else Ap + Bp @ Dk @ M
        return A_cl, (Ap, Bp, Ak, Bk, Ck, Dk, M, n)

    def margins(self) -> list[analysis.LoopMargins]:
        """Gain and phase margins with the loop broken at each surface in turn (continuous K)."""
        if self.continuous is None:
            return []
        _, (Ap, Bp, Ak, Bk, Ck, Dk, M, n) = self._loop()
        return analysis.dynamic_loop_margins(Ap, Bp, Ak, Bk @ M, Ck, Dk @ M, self._surfaces)

    def report(self) -> str:
        what = "depth" if self._surfaces == DEPTH_SURFACES else "course"
        sampled = (f"continuous, sampled by {self.method}" if self.continuous is not None
                   else "discrete")
        states = f"{self.order} state" + ("" if self.order == 1 else "s")
        lines = [f"{what} autopilot {self.name} (python-control, {states}) at "
                 f"{self.speed / 0.514444:.1f} kn, {self.rate_hz:g} Hz: {sampled}",
                 "  inputs: " + ", ".join(f"{k} -> {v}" for k, v in self.signal_map),
                 "  outputs: " + ", ".join(self._surfaces) + " [rad from trim], limited to " + ", ".join(
                     f"+-{math.degrees(lim.max_angle):g} deg at {math.degrees(lim.max_rate):g} deg/s"
                     for lim in self._limits()),
                 "  " + self._reference_text()]
        if self.anti_windup_time_s is None or not self.order:
            lines.append("  anti-windup: none" + (" needed (no states)" if not self.order else ""))
        else:
            radius = float(np.max(np.abs(self.anti_windup_poles())))
            lines.append(f"  anti-windup: back-calculation, tracking time {self.anti_windup_time_s:g} s "
                         f"(slowest mode at a limit |z| {radius:.4f}, {-self.dt / math.log(radius):.1f} s)")
        poles = self.closed_loop_poles()
        lines += ["  closed-loop poles with the linear model:"] + analysis.format_poles(poles)
        if np.any(poles.real > 0):
            lines.append("  the linear loop is UNSTABLE: poles with a positive real part")
        margins = self.margins()
        if margins:
            lines += ["  margins (loop broken at the plant input):"] + analysis.format_margins(margins)
        return "\n".join(lines)

    def _update(self, state, m, u, limited) -> np.ndarray:
        """x[k+1] = A x + B m + L (limited - u)."""
        return matvec(self.A, state.x) + matvec(self.B, m) + matvec(self.L, limited - u)


@dataclass(frozen=True, eq=False)
class LTIDepthAutopilot(_LTIAutopilot):
    """A linear depth autopilot from python-control (:func:`from_lti`); the same interface as
    the built-ins (``step(state, DepthMeasurement, DepthReference) -> (state, PlaneCommand)``)."""

    trim_delta_s: float = 0.0
    trim_delta_b: float = 0.0
    trim_theta: float = 0.0
    stern: SurfaceLimits = SurfaceLimits(0.0, 0.0)
    bow: SurfaceLimits = SurfaceLimits(0.0, 0.0)
    reference_time_constant: float = 20.0

    _signals = DEPTH_SIGNALS
    _surfaces = DEPTH_SURFACES
    _states = VERTICAL_STATES
    _outputs = VERTICAL_OUTPUTS

    def _limits(self) -> tuple[SurfaceLimits, ...]:
        return self.stern, self.bow

    def initial_state(self) -> LTIDepthState:
        """Controller state zero, planes at their trim angles."""
        return LTIDepthState(np.zeros(self.order), self.trim_delta_s, self.trim_delta_b, math.nan)

    def reference_path(self, orders) -> tuple[np.ndarray, np.ndarray]:
        """(reference [m], its rate [m/s]) the autopilot tracks for depth orders (k,), one per tick."""
        return depth_path(orders, self.dt, self.reference_time_constant)

    def _reference_text(self) -> str:
        tau = self.reference_time_constant
        return (f"reference: the depth order through a {tau:g} s first-order filter" if tau > 0
                else "reference: the depth order as given")

    def step(self, state: LTIDepthState, measurement: DepthMeasurement, reference: DepthReference):
        m = measurement
        ref = filtered_order(reference.depth, state.reference, self.dt, self.reference_time_constant)
        w = m.depth_rate + m.speed * sin(m.theta)          # from z' = w cos(theta) - u sin(theta)
        meas = stack(w, m.q, m.depth - ref, m.theta - self.trim_theta)
        u = matvec(self.C, state.x) + matvec(self.D, meas)
        ds = self.stern.apply(self.trim_delta_s + u[..., 0], state.delta_s, self.dt)
        db = self.bow.apply(self.trim_delta_b + u[..., 1], state.delta_b, self.dt)
        x = self._update(state, meas, u, stack(ds - self.trim_delta_s, db - self.trim_delta_b))
        return LTIDepthState(x, ds, db, ref), PlaneCommand(ds, db)

    def kernel(self, n: int):
        """The engine's compiled step (``controller_steps.lti_depth_step``)."""
        from subsim_ctrl.simulation import controller_steps as cs

        par = cs.flat(self, n, self.trim_delta_s, self.trim_delta_b, self.trim_theta, self.dt, self.stern.max_angle,
                      self.stern.max_rate, self.bow.max_angle, self.bow.max_rate, self.reference_time_constant,
                      float(self.order), self.A, self.B, self.C, self.D, self.L)
        state = np.zeros((n, len(cs.LTI_DEPTH_STATE) + self.order))
        state[:, 0], state[:, 1], state[:, 2] = par[:, 0], par[:, 1], math.nan
        return cs.ControllerKernel(cs.LTI_DEPTH, par, state)


@dataclass(frozen=True, eq=False)
class LTICourseAutopilot(_LTIAutopilot):
    """A linear course autopilot from python-control (:func:`from_lti`); the same interface as
    the built-ins (``step(state, CourseMeasurement, CourseReference) -> (state, rudder)``)."""

    trim_delta_r: float = 0.0
    rudder: SurfaceLimits = SurfaceLimits(0.0, 0.0)
    turn_rate: float = math.radians(0.5)      # the reference turns toward a new order at this rate [rad/s]
    rate_feedforward: float = 0.0             # rudder per reference turn rate [rad per rad/s]

    _signals = COURSE_SIGNALS
    _surfaces = COURSE_SURFACES
    _states = HORIZONTAL_STATES
    _outputs = HORIZONTAL_OUTPUTS

    def _limits(self) -> tuple[SurfaceLimits, ...]:
        return (self.rudder,)

    def initial_state(self) -> LTICourseState:
        """Controller state zero, rudder at its trim angle."""
        return LTICourseState(np.zeros(self.order), self.trim_delta_r, math.nan)

    def reference_path(self, orders) -> tuple[np.ndarray, np.ndarray]:
        """(reference heading [rad], its rate [rad/s]) for heading orders (k,), one per tick."""
        return heading_path(orders, self.turn_rate, self.dt)

    def _reference_text(self) -> str:
        ff = f", rudder feedforward {self.rate_feedforward:+.4g} rad per rad/s of its rate" \
            if self.rate_feedforward else ""
        return f"reference: turns toward the heading order at {math.degrees(self.turn_rate):g} deg/s{ff}"

    def step(self, state: LTICourseState, measurement: CourseMeasurement, reference: CourseReference):
        ref, ref_rate = turned_reference(reference.psi, state.reference, self.turn_rate, self.dt)
        meas = stack(measurement.r - ref_rate, wrap(measurement.psi - ref))
        u = matvec(self.C, state.x) + matvec(self.D, meas)
        u = u + stack(self.rate_feedforward * ref_rate)
        limited = self.rudder.apply(self.trim_delta_r + u[..., 0], state.delta_r, self.dt)
        x = self._update(state, meas, u, stack(limited - self.trim_delta_r))
        return LTICourseState(x, limited, ref), limited

    def kernel(self, n: int):
        """The engine's compiled step (``controller_steps.lti_course_step``)."""
        from subsim_ctrl.simulation import controller_steps as cs

        par = cs.flat(self, n, self.trim_delta_r, self.dt, self.rudder.max_angle, self.rudder.max_rate,
                      self.turn_rate, self.rate_feedforward, float(self.order), self.A, self.B, self.C, self.D,
                      self.L)
        state = np.zeros((n, len(cs.LTI_COURSE_STATE) + self.order))
        state[:, 0], state[:, 1] = par[:, 0], math.nan
        return cs.ControllerKernel(cs.LTI_COURSE, par, state)


# --- from python-control ------------------------------------------------------------------------
def _state_space(K):
    """K as a StateSpace with its names (a MIMO transfer function realised element by element:
    python-control needs slycot for that)."""
    import control as ct

    if isinstance(K, ct.StateSpace):
        return K
    if not isinstance(K, ct.TransferFunction):
        raise LTIError(f"from_lti takes a python-control StateSpace or TransferFunction, got {type(K).__name__}"
                       + (" (a nonlinear or interconnected I/O system: linearise it, ct.linearize, or build it "
                          "with ct.ss)" if isinstance(K, ct.InputOutputSystem) else ""))
    try:
        return ct.ss(K)
    except ct.ControlMIMONotImplemented:
        pass
    except ValueError as exc:
        raise LTIError(f"{K.name}: {exc}") from None
    dt = K.dt
    parts = [[ct.ss(ct.tf(K.num[i][j], K.den[i][j], dt)) for j in range(K.ninputs)] for i in range(K.noutputs)]
    n = sum(p.nstates for row in parts for p in row)
    A, B = np.zeros((n, n)), np.zeros((n, K.ninputs))
    C, D = np.zeros((K.noutputs, n)), np.zeros((K.noutputs, K.ninputs))
    at = 0
    for i, row in enumerate(parts):
        for j, p in enumerate(row):
            k = p.nstates
            A[at:at + k, at:at + k], B[at:at + k, j], C[i, at:at + k] = p.A, p.B[:, 0], p.C[0]
            D[i, j] = p.D[0, 0]
            at += k
    return ct.ss(A, B, C, D, dt, inputs=K.input_labels, outputs=K.output_labels, name=K.name)


def _plane(lin, states):
    """The plane's linear model (states ``states``) from ``lin`` (full or that plane)."""
    if tuple(lin.states) == tuple(states):
        return lin
    if not set(states) <= set(lin.states):
        plane = "vertical" if states == VERTICAL_STATES else "horizontal"
        raise LTIError(f"K is a {'depth' if plane == 'vertical' else 'course'} autopilot and lin ({lin.name}) has no "
                       f"{', '.join(s for s in states if s not in lin.states)}: pass the full linear model or "
                       f"lin.{plane}()")
    return lin.vertical() if states == VERTICAL_STATES else lin.horizontal()


def _side(outputs) -> str:
    outs = set(outputs)
    if outs and outs <= set(DEPTH_SURFACES):
        return "depth"
    if outs and outs <= set(COURSE_SURFACES):
        return "course"
    unknown = sorted(outs - set(DEPTH_SURFACES + COURSE_SURFACES))
    if unknown:
        raise LTIError(f"K's output(s) {', '.join(unknown)} are not workbench surfaces; known: "
                       f"{', '.join(DEPTH_SURFACES + COURSE_SURFACES)} (name them with "
                       "K.update_names(outputs=[...]))", unknown, DEPTH_SURFACES + COURSE_SURFACES)
    raise LTIError("K drives both planes and the rudder: split it into a depth autopilot (delta_s, delta_b) and "
                   "a course autopilot (delta_r), and combine them in Controllers(depth=..., course=...)",
                   sorted(outs), ())


def _known(signals, plane) -> tuple[str, ...]:
    names = list(signals) + [STATE_OF[s] for s in signals]
    names += [o for o in plane.outputs if o not in names]
    return tuple(dict.fromkeys(names))


def _input_map(K, signals, plane) -> tuple[np.ndarray, list[tuple[str, str]]]:
    """S (n_in, m): K's inputs from the measurement vector m, and what each input is."""
    by_state = {STATE_OF[s]: i for i, s in enumerate(signals)}
    states, outs = tuple(plane.states), tuple(plane.outputs)
    C, D = np.asarray(plane.C), np.asarray(plane.D)
    B, Dk = np.asarray(K.B), np.asarray(K.D)
    S = np.zeros((K.ninputs, len(signals)))
    described, unknown, unmeasured = [], [], []
    for j, name in enumerate(K.input_labels):
        used = bool(np.any(B[:, j]) or np.any(Dk[:, j]))
        if name in signals or name in by_state:
            i = signals.index(name) if name in signals else by_state[name]
            S[j, i] = 1.0
            described.append((name, f"{signals[i]} [{SIGNAL_UNITS[signals[i]]}]" if used else "unused (zero gain)"))
        elif name in outs or name in states:
            row = C[outs.index(name)] if name in outs else np.eye(len(states))[states.index(name)]
            scale = max(float(np.abs(row).max()), 1e-300)
            off = [s for s, c in zip(states, row) if abs(c) > 1e-9 * scale and s not in by_state]
            if (off or (name in outs and np.any(D[outs.index(name)]))) and used:
                unmeasured.append(name)
                continue
            for s, c in zip(states, row):
                if s in by_state:
                    S[j, by_state[s]] = c
            terms = [(signals[by_state[s]], c) for s, c in zip(states, row) if s in by_state and abs(c) > 1e-9 * scale]
            if not used or not terms:
                described.append((name, "unused (zero gain)"))
            elif len(terms) == 1 and abs(terms[0][1] - 1.0) < 1e-9:
                described.append((name, f"{terms[0][0]} [{SIGNAL_UNITS[terms[0][0]]}]"))
            else:
                described.append((name, " ".join(f"{c:+.4g} {sig}" for sig, c in terms).lstrip("+")))
        else:
            unknown.append(name)
    known = _known(signals, plane)
    if unknown:
        raise LTIError(f"K's input(s) {', '.join(unknown)} are not workbench signals of a "
                       f"{'depth' if signals == DEPTH_SIGNALS else 'course'} autopilot; known: {', '.join(known)} "
                       "(name them with K.update_names(inputs=[...]))", unknown, known)
    if unmeasured:
        raise LTIError(f"K's input(s) {', '.join(unmeasured)} need states the workbench does not measure "
                       f"({', '.join(UNMEASURED)}): their gains must be zero", unmeasured, known)
    return S, described


def _output_map(K, surfaces) -> np.ndarray:
    """Y (k, n_out): the surfaces from K's outputs."""
    names = list(K.output_labels)
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise LTIError(f"K has more than one output named {', '.join(twice)}", twice, surfaces)
    Y = np.zeros((len(surfaces), len(names)))
    for j, name in enumerate(names):
        Y[surfaces.index(name), j] = 1.0
    return Y


def back_calculation_gain(A: np.ndarray, C: np.ndarray, dt: float, tracking_time: float | None) -> np.ndarray:
    """L (n, k) of the back-calculation x <- A x + B m + L (u_lim - u) (module docstring).

    The minimum-energy gain of the dual discrete Riccati equation for (A / rho, C), rho =
    exp(-dt / (2 tracking_time)): it reflects every eigenvalue of A outside the circle rho to
    rho^2 / conj(lambda) and leaves the others (an integrator goes to exp(-dt / tracking_time)).
    Zero for ``tracking_time`` None or a controller without states.
    """
    n, k = A.shape[0], C.shape[0]
    if tracking_time is None or n == 0:
        return np.zeros((n, k))
    if not tracking_time > 0:
        raise LTIError(f"anti_windup_time_s must be positive (or None for no anti-windup), got {tracking_time}")
    rho = math.exp(-dt / (2.0 * tracking_time))
    Ar = A / rho
    for q in (0.0, 1e-12):
        try:
            P = scipy.linalg.solve_discrete_are(Ar.T, C.T, q * np.eye(n), np.eye(k))
        except (np.linalg.LinAlgError, ValueError):
            continue
        L = rho * (Ar @ P @ C.T @ np.linalg.inv(C @ P @ C.T + np.eye(k)))
        if np.all(np.isfinite(L)) and np.max(np.abs(np.linalg.eigvals(A - L @ C))) <= rho + 1e-6:
            return L
    raise LTIError("no anti-windup gain: a controller mode slower than the tracking time does not show in its "
                   "outputs; remove it (ct.minreal(K)) or pass anti_windup_time_s=None")


def from_lti(K, lin, dt: float = 0.1, method: str = "zoh", reference_time_constant: float = 20.0,
             turn_rate_deg_s: float = 0.5, rate_feedforward: float = 0.0, anti_windup_time_s: float | None = 10.0,
             name: str = "lti"):
    """An autopilot the engine runs, from a python-control linear controller K.

    Parameters
    ----------
    K : control.StateSpace or control.TransferFunction
        From named measurements to named surface deviations (module docstring): outputs
        delta_s and/or delta_b make a depth autopilot, delta_r a course autopilot. Continuous
        (``K.dt == 0``) or discrete at ``dt``.
    lin : LinearMatrices or LinearModel
        The linear model K was designed on (full, or ``lin.vertical()`` / ``lin.horizontal()``):
        its trim point is the operating point, its boat gives the surface limits, its outputs
        the names K may use besides the workbench's.
    dt : float
        Controller period [s] (``1 / controller_rate_hz`` of the scenario it runs in).
    method : {'zoh', 'tustin'}
        How a continuous K is sampled (``ct.c2d``).
    reference_time_constant : float
        Depth autopilot: first-order filter on the depth order [s] (0: none).
    turn_rate_deg_s : float
        Course autopilot: rate at which the heading reference turns toward a new order [deg/s]
        (0: the order at once).
    rate_feedforward : float
        Course autopilot: rudder added per rad/s of the reference's turn rate [rad per rad/s]
        (0: none; the built-ins use 1 / K of the Nomoto model).
    anti_windup_time_s : float or None
        Back-calculation tracking time T_t [s]; None: no anti-windup.
    name : str

    Returns
    -------
    LTIDepthAutopilot or LTICourseAutopilot

    Raises
    ------
    LTIError
        For a signal name the workbench does not know (the message lists the known ones), a
        gain on an unmeasured state, an improper or wrongly sampled K, or a K without names.
    """
    import control as ct

    if method not in METHODS:
        raise LTIError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if not (dt > 0):
        raise LTIError(f"dt must be a positive controller period [s], got {dt}")
    sys = _state_space(K)
    side = _side(sys.output_labels)
    depth_side = side == "depth"
    signals, surfaces = (DEPTH_SIGNALS, DEPTH_SURFACES) if depth_side else (COURSE_SIGNALS, COURSE_SURFACES)
    plane = _plane(lin, VERTICAL_STATES if depth_side else HORIZONTAL_STATES)
    S, described = _input_map(sys, signals, plane)
    Y = _output_map(sys, surfaces)
    continuous = sys.dt is None or (sys.dt is not True and sys.dt == 0)
    if continuous:
        folded = tuple(read_only(M) for M in (sys.A, np.asarray(sys.B) @ S, Y @ np.asarray(sys.C),
                                              Y @ np.asarray(sys.D) @ S))
        sampled = ct.c2d(sys, dt, method)
    else:
        if sys.dt is not True and abs(sys.dt - dt) > 1e-9 * dt:
            raise LTIError(f"K is discrete at dt = {sys.dt:g} s and the controller runs at dt = {dt:g} s: give a "
                           "continuous K (sampled here), or one designed at the controller period")
        folded, sampled = None, sys
    A = np.asarray(sampled.A, dtype=float).reshape(sys.nstates, sys.nstates)
    B = np.asarray(sampled.B, dtype=float).reshape(sys.nstates, sys.ninputs) @ S
    C = Y @ np.asarray(sampled.C, dtype=float).reshape(sys.noutputs, sys.nstates)
    D = Y @ np.asarray(sampled.D, dtype=float) @ S
    L = back_calculation_gain(A, C, dt, anti_windup_time_s)
    boat, tp = plane.boat, plane.trim
    common = dict(A=read_only(A), B=read_only(B), C=read_only(C), D=read_only(D), L=read_only(L), dt=float(dt),
                  speed=tp.speed, plant_A=read_only(plane.A),
                  plant_B=read_only(np.asarray(plane.B)[:, [list(plane.inputs).index(s) for s in surfaces]]),
                  continuous=folded, method=method if continuous else "discrete",
                  anti_windup_time_s=anti_windup_time_s, signal_map=tuple(described), name=name)
    if depth_side:
        has_bow = boat.limits.delta_b_max > 0 and np.any(np.asarray(common["plant_B"])[:, 1] != 0)
        return LTIDepthAutopilot(**common, trim_delta_s=tp.value("delta_s"), trim_delta_b=tp.value("delta_b"),
                                 trim_theta=tp.value("theta"), stern=surface_limits(boat, "delta_s"),
                                 bow=surface_limits(boat, "delta_b") if has_bow else SurfaceLimits(0.0, 0.0),
                                 reference_time_constant=float(reference_time_constant))
    return LTICourseAutopilot(**common, trim_delta_r=tp.value("delta_r"), rudder=surface_limits(boat, "delta_r"),
                              turn_rate=math.radians(turn_rate_deg_s), rate_feedforward=float(rate_feedforward))
