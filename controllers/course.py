"""Course autopilots on the rudder, designed on the horizontal-plane linear model.

Both act on heading error e = wrap(psi - psi_ref) (so a 350 deg -> 10 deg order
turns 20 deg to starboard, not 340 to port), yaw rate r and the integral of e:

    delta_r = delta_r0 - (k_p e + k_d (r - r_ref) + k_i int e)

where the reference psi_ref turns toward a new order at ``turn_rate`` (0.5 deg/s by
default) with r_ref its rate, so a large course change is a steady turn, not a step.

Gains come from the first-order Nomoto model T r' + r = K delta_r fitted to the
(v, r) subsystem of the linear model (K its steady gain, T = T1 + T2 - T3). For
a directionally unstable boat T < 0, which the formulas carry through.
:func:`design_pid` places the three closed-loop poles; :func:`design_lqr`
solves the discrete LQR on (r, e, int e). Margins are checked on the full
horizontal model (v, r, psi, p, phi).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import analysis
from .arrays import absolute, clip, isnan, read_only, select
from .limits import SurfaceLimits, surface_limits
from .riccati import dlqr
from subsim_ctrl.linear.discrete import zoh
from subsim_ctrl.linear.linearize import HORIZONTAL_OUTPUTS
from subsim_ctrl.signals import CourseMeasurement, CourseReference

STATES = ("v", "r", "psi", "p", "phi")


def wrap(a):
    """Wrap angles [rad] to (-pi, pi] (floats or arrays)."""
    return -((-a + math.pi) % (2 * math.pi) - math.pi)


def turned_reference(order, previous, turn_rate, dt: float):
    """(reference heading [rad], its rate [rad/s]): the reference turns toward the heading
    ``order`` at ``turn_rate`` [rad/s] (at once for turn_rate <= 0), sampled every ``dt`` [s];
    it starts at the first order (``previous`` nan). Floats or arrays (a stacked batch)."""
    start = isnan(previous) | (turn_rate <= 0)
    base = select(start, order, previous)
    step = clip(wrap(order - base), -turn_rate * dt, turn_rate * dt)
    return select(start, order, wrap(base + step)), select(start, 0.0, step / dt)


def reference_path(orders, turn_rate: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(reference heading (k,) [rad], its rate (k,) [rad/s]) for heading orders (k,), one per
    tick, through :func:`turned_reference` from rest."""
    ref, rate = np.empty(len(orders)), np.empty(len(orders))
    prev = math.nan
    for i, order in enumerate(np.asarray(orders, dtype=float)):
        ref[i], rate[i] = turned_reference(float(order), prev, turn_rate, dt)
        prev = ref[i]
    return ref, rate


@dataclass(frozen=True)
class CourseAutopilotState:
    """Run-time state: heading-error integral [rad s], the last limited rudder order [rad] and
    the heading reference [rad] turning toward the order (nan until the first step)."""

    integral: float = 0.0
    delta_r: float = 0.0
    reference: float = math.nan


@dataclass(frozen=True)
class NomotoModel:
    """First-order Nomoto model of yaw: T r' + r = K delta_r (K [1/s], T [s])."""

    K: float
    T: float


def nomoto(horiz) -> NomotoModel:
    """Fit K and T from the (v, r) subsystem: r/delta = K (1 + T3 s) / ((1 + T1 s)(1 + T2 s)).

    For v' = a_vv v + a_vr r + b_v delta, r' = a_rv v + a_rr r + b_r delta the transfer
    function is r/delta = (b_r s + a_rv b_v - a_vv b_r) / (s^2 - (a_vv + a_rr) s + det A), so
    K = (a_rv b_v - a_vv b_r) / det A, T3 = b_r / (a_rv b_v - a_vv b_r) and
    T1 + T2 = -(a_vv + a_rr) / det A.
    """
    S = horiz.states
    iv, ir = S.index("v"), S.index("r")
    A = np.asarray(horiz.A)
    b = np.asarray(horiz.B)[:, horiz.inputs.index("delta_r")]
    a_vv, a_vr, a_rv, a_rr = A[iv, iv], A[iv, ir], A[ir, iv], A[ir, ir]
    b_v, b_r = b[iv], b[ir]
    det = a_vv * a_rr - a_vr * a_rv
    num0 = a_rv * b_v - a_vv * b_r                     # constant term of the numerator
    K = num0 / det
    T3 = b_r / num0 if num0 != 0 else 0.0
    T12 = -(a_vv + a_rr) / det
    return NomotoModel(K=float(K), T=float(T12 - T3))


@dataclass(frozen=True)
class CourseAutopilot(analysis.StateFeedbackLoops):
    """A heading PID (from pole placement or LQR) with rudder limits and anti-windup."""

    k_p: float                  # rad of rudder per rad of heading error
    k_d: float                  # rad per rad/s of yaw rate
    k_i: float                  # rad per rad s
    trim_delta_r: float
    speed: float
    dt: float
    rudder: SurfaceLimits
    integral_limit: float
    nomoto: NomotoModel
    turn_rate: float             # the reference turns toward a new order at this rate [rad/s]
    A: np.ndarray = field(repr=False)
    B: np.ndarray = field(repr=False)
    name: str = ""

    def initial_state(self) -> CourseAutopilotState:
        return CourseAutopilotState(0.0, self.trim_delta_r, math.nan)

    def _reference(self, state: CourseAutopilotState, order):
        """(reference heading, reference yaw rate): a new order is turned to at ``turn_rate``."""
        return turned_reference(order, state.reference, self.turn_rate, self.dt)

    def reference_path(self, orders) -> tuple[np.ndarray, np.ndarray]:
        """(reference heading [rad], its rate [rad/s]) for heading orders (k,), one per tick."""
        return reference_path(orders, self.turn_rate, self.dt)

    def step(self, state: CourseAutopilotState, measurement: CourseMeasurement,
             reference: CourseReference):
        ref, ref_rate = self._reference(state, reference.psi)
        e = wrap(measurement.psi - ref)
        order = (self.trim_delta_r + self.rate_feedforward * ref_rate
                 - (self.k_p * e + self.k_d * (measurement.r - ref_rate) + self.k_i * state.integral))
        limited = self.rudder.apply(order, state.delta_r, self.dt)
        integral = select(absolute(limited) < self.rudder.max_angle - 1e-12,
                          clip(state.integral + e * self.dt, -self.integral_limit, self.integral_limit),
                          state.integral)
        return CourseAutopilotState(integral, limited, ref), limited

    @property
    def rate_feedforward(self):
        """Rudder per yaw rate of the ordered turn, 1 / K of the Nomoto model [rad per rad/s]: a
        course change is turned at the reference's rate by the rudder that steadies that rate,
        not by the integrator (0 without a yaw response)."""
        K = np.asarray(self.nomoto.K, dtype=float)
        return np.where(K != 0, 1.0 / np.where(K != 0, K, 1.0), 0.0) if K.ndim else (1.0 / float(K) if K else 0.0)

    def kernel(self, n: int):
        """The engine's compiled step (``subsim_ctrl.simulation.controller_steps``)."""
        from subsim_ctrl.simulation import controller_steps as cs

        par = cs.flat(self, n, self.k_p, self.k_d, self.k_i, self.trim_delta_r, self.dt, self.rudder.max_angle,
                      self.rudder.max_rate, self.integral_limit, self.turn_rate, self.rate_feedforward)
        state = np.stack([np.zeros(n), par[:, 3], np.full(n, math.nan)], axis=1)
        return cs.ControllerKernel(cs.HEADING_PID, par, state)

    def linear_gain(self) -> np.ndarray:
        """K (1, 6) on [v, r, psi_err, p, phi, int e]."""
        return np.array([[0.0, self.k_d, self.k_p, 0.0, 0.0, self.k_i]])

    def lti(self, discrete: bool = False):
        """The linear controller as a python-control ``StateSpace``, at the design trim point.

        Inputs are the outputs of ``lin.horizontal()`` (``HORIZONTAL_OUTPUTS``: heading, v, r,
        psi, p, phi; the gains on r and psi), the output the rudder deviation delta_r [rad]
        itself, one state: the heading-error integral [rad s]. So the designed loop is
        ``ct.feedback(lin.horizontal(), ap.lti(), sign=1)``, whose poles are
        :meth:`closed_loop_poles`. Unsaturated, on a steady course (no turning reference, so no
        yaw-rate feedforward). ``discrete``: zero-order hold at ``dt`` instead of continuous.
        """
        K = self.linear_gain()
        B_k = np.zeros((1, len(HORIZONTAL_OUTPUTS)))
        B_k[0, HORIZONTAL_OUTPUTS.index("psi")] = 1.0
        D_k = np.zeros((1, len(HORIZONTAL_OUTPUTS)))
        D_k[0, [HORIZONTAL_OUTPUTS.index(n) for n in STATES]] = -K[0, :5]
        return analysis.controller_ss(np.zeros((1, 1)), B_k, -K[:, 5:], D_k, ("heading_error_integral",),
                                      HORIZONTAL_OUTPUTS, ("delta_r",), self.dt, discrete, f"course_{self.name}")

    _tracked = STATES.index("psi")
    _input_names = ("delta_r",)

    def heading_step(self, size: float = math.radians(10.0), t_end: float = 600.0) -> analysis.StepSummary:
        A_aug, B_aug = self._augmented()
        K = self.linear_gain()
        ipsi = STATES.index("psi")
        ref_row = B_aug @ K[:, ipsi] + np.eye(6)[5] * -1.0
        out = np.zeros(6)
        out[ipsi] = 1.0
        return analysis.reference_step(A_aug, B_aug, K, out, ref_row, size, ("delta_r",), t_end)

    def report(self) -> str:
        st = self.heading_step()
        lines = [f"course autopilot {self.name} at {self.speed / 0.514444:.1f} kn, {1 / self.dt:g} Hz",
                 f"  Nomoto model: K {self.nomoto.K:+.4g} 1/s, T {self.nomoto.T:+.1f} s"
                 + ("  (T < 0: directionally unstable)" if self.nomoto.T < 0 else ""),
                 f"  gains: k_p {self.k_p:+.4g}, k_d {self.k_d:+.4g} s, k_i {self.k_i:+.4g} 1/s "
                 "(delta_r = trim - (k_p e + k_d r + k_i int e))",
                 "  closed-loop poles:"] + analysis.format_poles(self.closed_loop_poles())
        lines += ["  margins (loop broken at the rudder):"] + analysis.format_margins(self.margins())
        lines += [f"  10 deg heading step: rise {st.rise_time:.0f} s, settling {st.settling_time:.0f} s, "
                  f"overshoot {st.overshoot_percent:.1f} %, rudder peak "
                  f"{math.degrees(st.peak_commands['delta_r']):.1f} deg, "
                  f"{math.degrees(st.peak_rates['delta_r']):.2f} deg/s"]
        return "\n".join(lines)


def _horizontal_matrices(horiz):
    sub = horiz if horiz.states == STATES else horiz.horizontal()
    A = np.asarray(sub.A)
    B = np.asarray(sub.B)[:, [sub.inputs.index("delta_r")]]
    return sub, A, B


def _make(sub, A, B, k_p, k_d, k_i, dt, integral_limit, model, name, turn_rate) -> CourseAutopilot:
    return CourseAutopilot(k_p=float(k_p), k_d=float(k_d), k_i=float(k_i), turn_rate=turn_rate,
                           trim_delta_r=sub.trim.value("delta_r"), speed=sub.trim.speed, dt=dt,
                           rudder=surface_limits(sub.boat, "delta_r"), integral_limit=integral_limit,
                           nomoto=model, A=read_only(A), B=read_only(B), name=name)


def design_pid(horiz, bandwidth_rad_s: float = 0.03, damping: float = 0.8, integral_ratio: float = 0.25,
               dt: float = 0.1, integral_limit: float = math.radians(30.0) * 100,
               turn_rate_deg_s: float = 0.5) -> CourseAutopilot:
    """Heading PID by pole placement on the Nomoto model: poles at omega (damping) and integral_ratio omega."""
    sub, A, B = _horizontal_matrices(horiz)
    model = nomoto(sub)
    w = bandwidth_rad_s
    c2 = 2 * damping * w + integral_ratio * w
    c1 = w ** 2 + 2 * damping * integral_ratio * w ** 2
    c0 = integral_ratio * w ** 3
    K, T = model.K, model.T
    k_d = (c2 * T - 1.0) / K
    k_p = c1 * T / K
    k_i = c0 * T / K
    return _make(sub, A, B, k_p, k_d, k_i, dt, integral_limit, model, "pid", math.radians(turn_rate_deg_s))


def design_lqr(horiz, q_heading: float = 1 / math.radians(2.0) ** 2, q_r: float = 1 / math.radians(0.5) ** 2,
               q_integral: float = 1 / (math.radians(2.0) * 60) ** 2, r_rudder: float = 1 / math.radians(2.0) ** 2,
               dt: float = 0.1, integral_limit: float = math.radians(30.0) * 100,
               turn_rate_deg_s: float = 0.5) -> CourseAutopilot:
    """Discrete LQR on the Nomoto states (r, e, int e)."""
    sub, A, B = _horizontal_matrices(horiz)
    model = nomoto(sub)
    An = np.array([[-1 / model.T, 0, 0], [1, 0, 0], [0, 1, 0]])
    Bn = np.array([[model.K / model.T], [0], [0]])
    Kd = dlqr(*zoh(An, Bn, dt), np.diag([q_r, q_heading, q_integral]), np.array([[r_rudder]]))
    k_d, k_p, k_i = Kd[0]
    return _make(sub, A, B, k_p, k_d, k_i, dt, integral_limit, model, "lqr", math.radians(turn_rate_deg_s))
