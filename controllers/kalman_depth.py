"""Depth estimation: a Kalman filter that separates the low-frequency depth from the waves.

The filter (the predict and update steps of filterpy's ``KalmanFilter``, written out in numpy;
the run-time state x, P is explicit and passed in and out of ``step``) has nine states, in
deviation from the trim point:

    w q z theta      low-frequency vertical-plane motion (the linear model, driven by the planes)
    b                heave-acceleration bias [m/s^2]: slow suction and trim error (random walk)
    xi_z, xi_z'      wave part of the depth-gauge reading (depth + pressure head at wave frequency)
    xi_t, xi_t'      wave part of pitch (xi_t' is the wave part of q)

Each wave part is the second-order model xi'' + 2 lambda w0 xi' + w0^2 xi = noise centred on
the expected encounter frequency w0 = |w_p - k_p U cos(beta)|, its intensity set from the sea
state so that its variance matches the expected wave signal (the pressure-head RMS at the
design depth; the pitch response of the linear model to the first-order wave moment).

Measurements: depth gauge (z - x_g theta + xi_z), pitch (theta + xi_t) and pitch rate
(q + xi_t'). The autopilot acts on the low-frequency estimate, so it does not chase waves.
With ``steady_state`` the filter steps with the constant gain the covariance recursion
converges to, from scipy's discrete Riccati solver (:func:`controllers.riccati.kalman_gain`).
:meth:`KalmanDepthEstimator.filterpy` hands out the design as a filterpy ``KalmanFilter``.

Alternatives with the same interface, so their effect can be compared: :class:`NoFilter`
(raw readings, depth rate by a filtered derivative) and :class:`NotchFilter` (a notch at w0
on depth, pitch and pitch rate; Fossen's MSS ``notchFilter`` form).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from subsim_ctrl.boats.records import KNOT
from subsim_ctrl.errors import WorkbenchWarning
from subsim_ctrl.linear.discrete import van_loan, zoh
from subsim_ctrl.model import build_model
from subsim_ctrl.seaway import Seaway
from subsim_ctrl.seaway.loads import WaveLoads
from subsim_ctrl.sensors import DepthGauge, InertialUnit

from subsim_ctrl.signals import DepthMeasurement, DepthSensors, PlaneCommand

from .arrays import cos, matvec, quadratic, sin, stack
from .riccati import kalman_gain

if TYPE_CHECKING:                # filterpy is imported only by KalmanDepthEstimator.filterpy()
    from filterpy.kalman import KalmanFilter

STATES = ("w", "q", "z", "theta", "b", "xi_z", "xi_z_dot", "xi_t", "xi_t_dot")
MEASUREMENTS = ("gauge", "theta", "q")


@dataclass(frozen=True)
class KalmanState:
    """Run-time state of the filter: estimate x (9,), covariance P (9, 9), last NIS."""

    x: np.ndarray
    P: np.ndarray
    nis: float = math.nan


def encounter_frequency(omega: float, speed: float, heading: float, g: float = 9.81) -> float:
    """w_e = |w - (w^2 / g) U cos(beta)| [rad/s]; beta = pi head seas, 0 following (Lloyd)."""
    return abs(omega - omega ** 2 / g * speed * math.cos(heading))


def _predict(F, B, Q, x, P, u):
    """Prior (x, P): x <- F x + B u, P <- F P F' + Q (filterpy's ``KalmanFilter.predict``)."""
    return F @ x + B @ u, F @ P @ F.T + Q


def _update(H, R, x, P, z):
    """Posterior (x, P, NIS) after measurement z (filterpy's ``KalmanFilter.update``).

    Innovation y = z - H x with covariance S = H P H' + R, gain K = P H' S^-1, x <- x + K y
    and the Joseph form P <- (I - K H) P (I - K H)' + K R K' (symmetric and positive for any
    gain); NIS = y' S^-1 y.
    """
    y = z - H @ x
    PHT = P @ H.T
    SI = np.linalg.inv(H @ PHT + R)
    K = PHT @ SI
    I_KH = np.eye(len(x)) - K @ H
    return x + K @ y, I_KH @ P @ I_KH.T + K @ R @ K.T, float(y @ SI @ y)


@dataclass(frozen=True, eq=False)
class KalmanDepthEstimator:
    """The designed filter (parameters) with step functions over :class:`KalmanState`."""

    F: np.ndarray = field(repr=False)
    B: np.ndarray = field(repr=False)
    H: np.ndarray = field(repr=False)
    Q: np.ndarray = field(repr=False)
    R: np.ndarray = field(repr=False)
    P0: np.ndarray = field(repr=False)
    dt: float
    omega0: float                 # wave-model centre [rad/s]
    damping: float                # lambda
    wave_sigma_depth: float       # m
    wave_sigma_pitch: float       # rad
    bias_sigma_rate: float        # m/s^2 per sqrt(s)
    trim_depth: float
    trim_theta: float
    trim_delta_s: float
    trim_delta_b: float
    trim_gauge: float
    speed: float
    description: str = ""
    steady_state: bool = False    # True: constant gain K (the converged covariance recursion)
    _K: np.ndarray = field(repr=False, default=None)     # (9, 3) steady-state gain
    _SI: np.ndarray = field(repr=False, default=None)    # (3, 3) inverse innovation covariance

    def __post_init__(self):
        if self.steady_state:
            K, P_prior = kalman_gain(self.F, self.H, self.Q, self.R)
            object.__setattr__(self, "_K", K)
            object.__setattr__(self, "_SI", np.linalg.inv(self.H @ P_prior @ self.H.T + self.R))

    @property
    def rate_hz(self) -> float:
        return 1.0 / self.dt

    def initial_state(self) -> KalmanState:
        """Zero deviation from the trim point, with the stationary covariance."""
        return KalmanState(np.zeros(len(STATES)), self.P0.copy())

    def step(self, state: KalmanState, measurement: DepthSensors, command: PlaneCommand):
        """One predict (with the planes ordered over the last period) and one update.

        Returns (new state, low-frequency DepthMeasurement for the autopilot). Inputs are
        not modified.
        """
        u = stack(command.delta_s - self.trim_delta_s, command.delta_b - self.trim_delta_b)
        z = stack(measurement.gauge - self.trim_gauge, measurement.theta - self.trim_theta, measurement.q)
        if self.steady_state:       # also a stacked batch: F (n, 9, 9), x (n, 9) ...
            x_prior = matvec(self.F, state.x) + matvec(self.B, u)
            y = z - matvec(self.H, x_prior)
            new = KalmanState(x_prior + matvec(self._K, y), state.P, quadratic(y, self._SI))
            return new, self.estimate(new, measurement.speed)
        x, P = _predict(self.F, self.B, self.Q, state.x, state.P, u)
        new = KalmanState(*_update(self.H, self.R, x, P, z))
        return new, self.estimate(new, measurement.speed)

    def estimate(self, state: KalmanState, speed: float) -> DepthMeasurement:
        """The low-frequency estimate as the autopilot's measurement."""
        x = state.x
        w, q, z, th = x[..., 0], x[..., 1], x[..., 2], x[..., 3]
        theta = self.trim_theta + th
        depth = self.trim_depth + z
        if x.ndim == 1:
            w, q, depth, theta = float(w), float(q), float(depth), float(theta)
        depth_rate = w * cos(theta) - speed * sin(theta)
        return DepthMeasurement(depth, depth_rate, theta, q, speed, x[..., STATES.index("b")])

    def kernel(self, n: int):
        """The engine's compiled step (``subsim_ctrl.simulation.controller_steps``); None without a
        steady-state gain (the covariance-propagating filter runs in Python)."""
        if not self.steady_state:
            return None
        from subsim_ctrl.simulation import controller_steps as cs

        par = cs.flat(self, n, self.F, self.B, self.H, self._K, self._SI, self.trim_delta_s, self.trim_delta_b,
                      self.trim_gauge, self.trim_theta, self.trim_depth)
        state = np.zeros((n, len(STATES) + 1))
        state[:, -1] = math.nan
        return cs.ControllerKernel(cs.KALMAN_STEADY, par, state)

    def wave_estimate(self, state: KalmanState) -> tuple[float, float]:
        """(wave part of the gauge reading [m], wave part of pitch [rad])."""
        return state.x[..., STATES.index("xi_z")], state.x[..., STATES.index("xi_t")]

    def bias_estimate(self, state: KalmanState) -> float:
        """Heave-acceleration bias [m/s^2] (negative: pulled toward the surface)."""
        return state.x[..., STATES.index("b")]

    # --- for users of filterpy ----------------------------------------------------------------
    def filterpy(self) -> KalmanFilter:
        """A fresh, configured filterpy ``KalmanFilter`` for your own predict/update loop.

        F, B, H, Q and R are the design's (copies), P the initial covariance ``P0`` and x
        zero: the boat at its trim point. The filter works in deviation coordinates, like
        :meth:`step` (which propagates the covariance every call unless ``steady_state``);
        build its vectors with :meth:`input_column` and :meth:`measurement_column`::

            f = kf.filterpy()
            f.predict(u=kf.input_column(command))     # planes ordered over the last period
            f.update(kf.measurement_column(sensors))  # gauge, pitch, pitch rate
            depth = kf.trim_depth + f.x[STATES.index("z"), 0]

        Returns
        -------
        filterpy.kalman.KalmanFilter
            dim_x 9 (``STATES``), dim_z 3 (``MEASUREMENTS``), dim_u 2 (delta_s, delta_b).
        """
        from filterpy.kalman import KalmanFilter

        kf = KalmanFilter(dim_x=len(STATES), dim_z=len(MEASUREMENTS), dim_u=2)
        kf.F, kf.B, kf.H = self.F.copy(), self.B.copy(), self.H.copy()
        kf.Q, kf.R = self.Q.copy(), self.R.copy()
        kf.P = self.P0.copy()
        kf.x = np.zeros((len(STATES), 1))
        return kf

    def input_column(self, command: PlaneCommand) -> np.ndarray:
        """(2, 1) plane orders as deviations from trim [rad], for filterpy's ``predict(u=...)``."""
        return np.array([[command.delta_s - self.trim_delta_s], [command.delta_b - self.trim_delta_b]])

    def measurement_column(self, measurement: DepthSensors) -> np.ndarray:
        """(3, 1) readings as deviations from trim (gauge [m], pitch [rad], pitch rate [rad/s]),
        for filterpy's ``update(z)``."""
        return np.array([[measurement.gauge - self.trim_gauge], [measurement.theta - self.trim_theta],
                         [measurement.q]])

    # --- analysis ----------------------------------------------------------------------------
    def steady_state_gain(self) -> np.ndarray:
        """Kalman gain K (9, 3) the covariance recursion converges to (discrete Riccati equation)."""
        return np.array(self._K) if self._K is not None else kalman_gain(self.F, self.H, self.Q, self.R)[0]

    def lti(self):
        """The filter as a discrete python-control ``StateSpace`` (dt = the filter period), with
        the steady-state gain K (the limit of the covariance recursion, which :meth:`step`
        propagates unless ``steady_state``).

        Inputs (deviations from the trim): ``depth_gauge`` [m] (the gauge reading), ``theta``
        [rad], ``q`` [rad/s], ``delta_s``, ``delta_b`` [rad] (the planes' angles at the reading);
        outputs the posterior estimate of every state, ``w_hat`` ... ``xi_t_dot_hat``
        (``STATES``), so that ``w_hat, q_hat, z_hat, theta_hat`` feed an autopilot's ``w, q, z,
        theta``. One step: x = (I - K H)(F x_prev + B u) + K y, the state being the last
        posterior (so C = A and D = B).
        """
        import control as ct

        K = self.steady_state_gain()
        n = len(STATES)
        IKH = np.eye(n) - K @ self.H
        A = IKH @ self.F
        B = np.hstack([K, IKH @ self.B])
        return ct.ss(A, B, A, B, self.dt, states=[f"{s}_prev" for s in STATES],
                     inputs=["depth_gauge", "theta", "q", "delta_s", "delta_b"],
                     outputs=[f"{s}_hat" for s in STATES], name="kalman_depth")

    def depth_response(self, omega) -> np.ndarray:
        """|depth estimate / gauge reading| at frequencies omega [rad/s] (steady-state filter)."""
        K = self.steady_state_gain()
        n = len(STATES)
        IKH = np.eye(n) - K @ self.H
        Fc = self.F @ IKH
        col = MEASUREMENTS.index("gauge")
        iz = STATES.index("z")
        out = []
        for w in np.atleast_1d(omega):
            zz = np.exp(1j * w * self.dt)
            G = IKH @ np.linalg.solve(zz * np.eye(n) - Fc, self.F @ K) + K
            out.append(abs(G[iz, col]))
        return np.array(out)

    def report(self) -> str:
        K = self.steady_state_gain()
        att = self.depth_response([self.omega0, 0.2 * self.omega0, 1e-4])
        mode = "steady-state gain" if self.steady_state else "covariance propagated every step"
        lines = [f"Kalman depth estimator ({self.description}), {self.rate_hz:g} Hz, {mode}",
                 "  estimates: low-frequency w, q, depth, pitch; heave bias b (suction, trim error); "
                 "wave parts of the gauge and of pitch",
                 f"  wave model: xi'' + 2 {self.damping:g} w0 xi' + w0^2 xi = noise, w0 = {self.omega0:.3f} rad/s "
                 f"(T_e {2 * math.pi / self.omega0:.1f} s); sigma {self.wave_sigma_depth:.3f} m on the gauge, "
                 f"{math.degrees(self.wave_sigma_pitch):.3f} deg on pitch",
                 f"  heave-bias random walk {self.bias_sigma_rate:.2e} m/s^2/sqrt(s)",
                 "  steady-state gains K (rows: states; columns: gauge, theta, q):"]
        for name, row in zip(STATES, K):
            lines.append(f"    {name:<9} " + "  ".join(f"{v:+.4g}" for v in row))
        lines += [f"  depth estimate per gauge reading: {20 * math.log10(att[0]):+.1f} dB at w0, "
                  f"{20 * math.log10(att[1]):+.1f} dB at w0/5, {20 * math.log10(att[2]):+.2f} dB at low frequency"]
        return "\n".join(lines)


def _wave_pitch_sigma(vert, seaway, speed: float, depth: float, omega0: float) -> float:
    """Pitch RMS from the first-order wave pitch moment through the linear pitch response at w0."""
    boat = vert.boat
    first, _ = WaveLoads(seaway, boat).along_track(np.arange(0.0, 1200.0, 1.0), speed, depth)
    M_rms = float(np.std(first[:, 4]))
    Minv = np.linalg.inv(build_model(boat).M)
    A = np.asarray(vert.A)
    E = np.array([Minv[2, 4], Minv[4, 4], 0.0, 0.0])        # pitch moment into (w, q, z, theta)
    ith = vert.states.index("theta")
    G = np.linalg.solve(1j * omega0 * np.eye(4) - A, E)[ith]
    return abs(G) * M_rms


#: A design speed this far from the linear model's trim speed draws a warning [kn].
SPEED_MISMATCH_KN = 0.05


def _design_speed(vert, speed_kn: float | None, what: str) -> float:
    """The design speed [m/s]: ``speed_kn`` or the trim speed; warns when they differ."""
    trim_speed = vert.trim.speed
    if speed_kn is None:
        return trim_speed
    if abs(speed_kn - trim_speed / KNOT) > SPEED_MISMATCH_KN:
        warnings.warn(f"{what} designed for {speed_kn:g} kn on a model linearised at "
                      f"{trim_speed / KNOT:.1f} kn ({getattr(vert, 'name', 'the linear model')}): the wave "
                      f"model uses {speed_kn:g} kn, the plant model {trim_speed / KNOT:.1f} kn; linearise at "
                      f"{speed_kn:g} kn for a consistent design", WorkbenchWarning, stacklevel=3)
    return speed_kn * KNOT


def design(vert, sea_state: int | None = 5, speed_kn: float | None = None, dt: float = 0.1,
           heading_deg: float = 180.0, seaway: Seaway | None = None, gauge: DepthGauge | None = None,
           imu: InertialUnit | None = None, damping: float = 0.1, bias_time_s: float = 60.0,
           model_noise: float = 1e-3, steady_state: bool = False) -> KalmanDepthEstimator:
    """Design the Kalman depth estimator on the vertical-plane linear model.

    Parameters
    ----------
    vert : LinearModel
        ``lin.vertical()``: its trim gives the depth and, by default, the speed.
    sea_state : int, optional
        Design sea state (NATO/Bales); or give ``seaway``.
    speed_kn : float, optional
        Speed for the encounter frequency [kn] (default: the trim speed). A speed other
        than the trim speed draws a :class:`~subsim_ctrl.errors.WorkbenchWarning`: the
        plant part of the filter is still the model at the trim speed.
    dt : float
        Filter period [s].
    heading_deg : float
        Encounter heading (180 head seas).
    damping : float
        Relative damping lambda of the wave models.
    bias_time_s : float
        Time over which the bias may change by the expected suction acceleration [s].
    model_noise : float
        Process noise on w' and q' [m/s^2, rad/s^2 per sqrt(s)] for model error.
    steady_state : bool
        Step with the constant gain the covariance recursion converges to (the usual autopilot
        implementation, and several times cheaper) instead of propagating P every step.
    """
    if vert.states != ("w", "q", "z", "theta"):
        vert = vert.vertical()
    boat = vert.boat
    tp = vert.trim
    speed = _design_speed(vert, speed_kn, "Kalman depth estimator")
    depth = tp.depth
    sea = seaway or Seaway.from_sea_state(sea_state, heading_deg=heading_deg, seed=0)
    gauge = gauge or DepthGauge(boat)
    imu = imu or InertialUnit()
    omega_p = 2 * math.pi / sea.Tp
    omega0 = max(encounter_frequency(omega_p, speed, sea.heading), 0.2)
    sigma_z = max(sea.expected_pressure_head_rms(depth), 1e-3)
    sigma_t = max(_wave_pitch_sigma(vert, sea, speed, depth, omega0), 1e-5)
    # suction acceleration scale: closed-form mean force over the heave mass
    heave_mass = build_model(boat).M[2, 2]
    b_scale = max(sea.mean_suction(boat.displacement_m3, depth, boat.rho) / heave_mass, 1e-4)
    bias_rate = b_scale / math.sqrt(bias_time_s)

    A4 = np.asarray(vert.A)
    B4 = np.asarray(vert.B)
    n = len(STATES)
    A = np.zeros((n, n))
    A[:4, :4] = A4
    A[0, 4] = 1.0                                      # heave bias enters w'
    for i0 in (5, 7):
        A[i0, i0 + 1] = 1.0
        A[i0 + 1, i0] = -omega0 ** 2
        A[i0 + 1, i0 + 1] = -2 * damping * omega0
    Bc = np.zeros((n, 2))
    Bc[:4] = B4
    q_wave = lambda s: 4 * damping * omega0 ** 3 * s ** 2  # noqa: E731  stationary variance s^2
    Gn = np.diag(np.sqrt([model_noise ** 2, model_noise ** 2, 0.0, 0.0, bias_rate ** 2, 0.0,
                          q_wave(sigma_z), 0.0, q_wave(sigma_t)]))
    F, Qd = van_loan(A, Gn, dt)
    _, Bd = zoh(A, Bc, dt)
    x_g = boat.geometry.depth_gauge.x
    H = np.zeros((3, n))
    H[0, 2], H[0, 3], H[0, STATES.index("xi_z")] = 1.0, -x_g * math.cos(tp.value("theta")), 1.0
    H[1, 3], H[1, STATES.index("xi_t")] = 1.0, 1.0
    H[2, 1], H[2, STATES.index("xi_t_dot")] = 1.0, 1.0
    R = np.diag([gauge.noise_m ** 2 + gauge.quantisation_m ** 2 / 12, imu.angle_noise_rad ** 2,
                 imu.rate_noise_rad_s ** 2])
    P0 = np.diag([0.1 ** 2, math.radians(0.2) ** 2, 1.0, math.radians(1.0) ** 2, (3 * b_scale) ** 2,
                  sigma_z ** 2, (omega0 * sigma_z) ** 2, sigma_t ** 2, (omega0 * sigma_t) ** 2])
    desc = (f"{boat.name}, {speed / KNOT:.1f} kn at {depth:.1f} m, {sea.describe()}")
    return KalmanDepthEstimator(
        F=F, B=Bd, H=H, Q=Qd, R=R, P0=P0, dt=dt, omega0=omega0, damping=damping,
        wave_sigma_depth=sigma_z, wave_sigma_pitch=sigma_t, bias_sigma_rate=bias_rate,
        trim_depth=depth, trim_theta=tp.value("theta"), trim_delta_s=tp.value("delta_s"),
        trim_delta_b=tp.value("delta_b"),
        trim_gauge=float(gauge.still_water_depth(tp.x)), speed=speed, description=desc,
        steady_state=steady_state)


# --- the alternatives -------------------------------------------------------------------------
@dataclass(frozen=True)
class SimpleFilterState:
    """State of the no-filter and notch estimators: biquad memories and the last depth."""

    notch: tuple = ()            # per channel (x1, x2, y1, y2)
    depth: float = math.nan      # last depth [m] for the derivative
    rate: float = 0.0            # filtered depth rate [m/s]


def _biquad(omega0: float, zeta: float, dt: float):
    """Discrete notch (s^2 + 2 zeta w0 s + w0^2) / (s^2 + 2 w0 s + w0^2), bilinear with prewarp."""
    c = omega0 / math.tan(omega0 * dt / 2)
    a0 = c * c + 2 * omega0 * c + omega0 ** 2
    b = np.array([c * c + 2 * zeta * omega0 * c + omega0 ** 2, 2 * (omega0 ** 2 - c * c),
                  c * c - 2 * zeta * omega0 * c + omega0 ** 2]) / a0
    a = np.array([1.0, 2 * (omega0 ** 2 - c * c) / a0, (c * c - 2 * omega0 * c + omega0 ** 2) / a0])
    return b, a


@dataclass(frozen=True)
class NotchFilter:
    """Notch at the encounter frequency on gauge, pitch and pitch rate; depth rate by a
    filtered derivative of the notched depth (time constant ``rate_time_constant``)."""

    dt: float
    omega0: float
    zeta: float
    gauge_x: float              # gauge position forward of the reference point [m]
    gauge_z: float              # gauge position below the reference point [m]
    rate_time_constant: float = 2.0
    enabled: bool = True        # False: the no-filter alternative

    @property
    def rate_hz(self) -> float:
        return 1.0 / self.dt

    def initial_state(self) -> SimpleFilterState:
        return SimpleFilterState(notch=((math.nan,) * 4,) * 3)

    def _notch(self, mem, value):
        if not self.enabled:
            return mem, value
        b, a = _biquad(self.omega0, self.zeta, self.dt)
        x1, x2, y1, y2 = mem
        if math.isnan(x1):       # start at rest on the first reading
            x1 = x2 = y1 = y2 = value
        y = b[0] * value + b[1] * x1 + b[2] * x2 - a[1] * y1 - a[2] * y2
        return (value, x1, y, y1), y

    def step(self, state: SimpleFilterState, measurement: DepthSensors, command: PlaneCommand):
        mems = list(state.notch)
        mems[0], gauge = self._notch(mems[0], measurement.gauge)
        mems[1], theta = self._notch(mems[1], measurement.theta)
        mems[2], q = self._notch(mems[2], measurement.q)
        depth = gauge + self.gauge_x * math.sin(theta) - self.gauge_z * math.cos(theta)
        if math.isnan(state.depth):
            rate = 0.0
        else:
            a = self.dt / (self.rate_time_constant + self.dt)
            rate = state.rate + a * ((depth - state.depth) / self.dt - state.rate)
        new = SimpleFilterState(tuple(mems), depth, rate)
        return new, DepthMeasurement(depth, rate, theta, q, measurement.speed)

    def kernel(self, n: int):
        """The engine's compiled step (``subsim_ctrl.simulation.controller_steps``)."""
        from subsim_ctrl.simulation import controller_steps as cs

        fields = [cs.per_case(self, v, n)[:, 0] for v in (self.omega0, self.zeta, self.gauge_x, self.gauge_z,
                                                          self.rate_time_constant)]
        rows = []
        for omega0, zeta, gx, gz, tc in zip(*fields):
            b, a = _biquad(omega0, zeta, self.dt)
            rows.append([float(self.enabled), *b, a[1], a[2], gx, gz, self.dt, tc])
        state = np.full((n, 14), math.nan)
        state[:, 13] = 0.0
        return cs.ControllerKernel(cs.NOTCH, np.array(rows, dtype=float), state)

    def lti(self, theta0: float = 0.0):
        """The filter as a discrete python-control ``StateSpace`` (dt = the filter period).

        Inputs (deviations from the trim): ``depth_gauge`` [m] (the gauge reading), ``theta``
        [rad], ``q`` [rad/s]; outputs ``depth_hat`` [m], ``depth_rate_hat`` [m/s], ``theta_hat``
        [rad], ``q_hat`` [rad/s]. Each reading goes through the notch (none when disabled); the
        gauge's lever arm, depth = gauge + x_g sin(theta) - z_g cos(theta), is linearised about
        the pitch ``theta0`` [rad]; the depth rate is the filtered difference
        (a / dt)(z - 1) / (z - (1 - a)), a = dt / (rate_time_constant + dt).
        """
        import control as ct

        dt = self.dt

        def notch(name, out):
            if not self.enabled:
                return ct.ss([], [], [], [[1.0]], dt, inputs=[name], outputs=[out])
            b, a = _biquad(self.omega0, self.zeta, dt)
            return ct.ss(ct.tf(b, a, dt), inputs=[name], outputs=[out], name=f"notch_{name}")

        lever = self.gauge_x * math.cos(theta0) + self.gauge_z * math.sin(theta0)
        a = dt / (self.rate_time_constant + dt)
        parts = [notch("depth_gauge", "gauge_notched"), notch("theta", "theta_hat"), notch("q", "q_hat"),
                 ct.ss([], [], [], [[1.0, lever]], dt, inputs=["gauge_notched", "theta_hat"], outputs=["depth_hat"]),
                 ct.ss(ct.tf([a / dt, -a / dt], [1.0, -(1.0 - a)], dt), inputs=["depth_hat"],
                       outputs=["depth_rate_hat"], name="depth_rate")]
        inputs, outputs = ["depth_gauge", "theta", "q"], ["depth_hat", "depth_rate_hat", "theta_hat", "q_hat"]
        loop = ct.interconnect(parts, inplist=inputs, outlist=outputs)
        return ct.ss(loop.A, loop.B, loop.C, loop.D, dt, inputs=inputs, outputs=outputs,
                     name="notch" if self.enabled else "no_filter")

    def depth_response(self, omega) -> np.ndarray:
        """|h(j w)| of the notch (1 when disabled)."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        if not self.enabled:
            return np.ones_like(w)
        s = 1j * w
        w0, z = self.omega0, self.zeta
        return np.abs((s * s + 2 * z * w0 * s + w0 ** 2) / (s * s + 2 * w0 * s + w0 ** 2))

    def report(self) -> str:
        if not self.enabled:
            return "no filter: raw gauge depth (lever arm removed), pitch and pitch rate"
        return (f"notch filter at {self.omega0:.3f} rad/s (zeta {self.zeta:g}) on gauge, pitch and q; "
                f"{20 * math.log10(self.depth_response([self.omega0])[0] + 1e-300):.0f} dB at the centre")


def design_notch(vert, sea_state: int | None = 5, speed_kn: float | None = None, dt: float = 0.1,
                 heading_deg: float = 180.0, seaway: Seaway | None = None, zeta: float = 0.1) -> NotchFilter:
    """A notch estimator centred on the expected encounter frequency."""
    boat = vert.boat
    speed = _design_speed(vert, speed_kn, "notch filter")
    sea = seaway or Seaway.from_sea_state(sea_state, heading_deg=heading_deg, seed=0)
    omega0 = max(encounter_frequency(2 * math.pi / sea.Tp, speed, sea.heading), 0.2)
    g = boat.geometry.depth_gauge
    return NotchFilter(dt=dt, omega0=omega0, zeta=zeta, gauge_x=g.x, gauge_z=g.z)


def no_filter(vert, dt: float = 0.1) -> NotchFilter:
    """Raw readings (the comparison case): depth from the gauge with the lever arm removed."""
    g = vert.boat.geometry.depth_gauge
    return NotchFilter(dt=dt, omega0=1.0, zeta=1.0, gauge_x=g.x, gauge_z=g.z, enabled=False)
