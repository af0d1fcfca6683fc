"""Does the linear design describe the boat? One reference step, linear loop against the engine.

For a depth step of a few metres, or a course change of a few degrees, from a straight and level
trim in calm water, the same step goes through

* the linear closed loop: the plane's linear model (``lin.vertical()`` or ``lin.horizontal()``)
  with the autopilot's linear form (``autopilot.lti()``; the loop ``ct.feedback(plane, K,
  sign=1)``), driven by the autopilot's own shaped reference (the filtered depth order; the
  turning heading reference, its rate and the rudder feedforward of that rate), simulated with
  python-control's ``forced_response``;
* the nonlinear engine: the same autopilots and estimator (``Controllers``) on the standard
  equations with the actuators (lag, rate and angle limits), the sensors (with their noise) and
  the propeller held at its trim rpm.

Both start at the trim point. Compared, for the tracked output (depth, heading) as its change
from the start: the peak, the overshoot, the settling time (within 2 % of the step, at least 5 cm
or 0.1 deg), and the RMS and the largest difference of the two over the run. The step then grows
(doubling, then bisection) until the two part: until the largest difference reaches
``threshold`` (10 %) of the step. The largest step within it is the linear design's range. (The
largest difference, not the RMS, decides: an RMS over the run is diluted by the settled tail, so
it depends on the run's length.)

What the linear loop leaves out, and so shows even for small steps: the controller's sampling,
the actuator lag, the estimator and the sensor noise (a floor of a few per cent); what grows
with the step: the rate and angle limits of the planes, large pitch angles, speed loss.

The autopilots are duck-typed (this module does not import ``controllers``): ``lti()``,
``reference_path(orders) -> (reference, rate)``, ``dt``, and for a course autopilot
``rate_feedforward``. python-control and matplotlib are imported inside the functions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..boats.records import KNOT
from ..errors import SimulationError

#: Default share of the step the largest difference may reach inside the linear range.
THRESHOLD = 0.10
#: Settling band, as a share of the step, and at least (the sensor noise's wander, for small steps):
SETTLING_BAND = 0.02
SETTLING_FLOOR = {"depth": 0.05, "course": math.radians(0.1)}      # m, rad
#: Time of the step after the start [s] (the shaped references start at the first order).
STEP_TIME = 5.0
#: Largest steps tried: depth [m], heading [rad].
LARGEST = {"depth": 64.0, "course": math.radians(160.0)}
PLANES = {"depth": ("z", ("delta_s", "delta_b")), "course": ("psi", ("delta_r",))}


@dataclass(frozen=True, eq=False)
class StepComparison:
    """One step through the linear loop and the engine (changes from the start, SI).

    t (k,) [s] controller ticks; reference, linear, nonlinear (k,) the shaped reference and the
    tracked output (depth [m] or heading [rad]); linear_orders, nonlinear_orders (k, surfaces)
    the surface orders from trim [rad]; status: the engine run's ('ok', 'surfaced', 'diverged').
    """

    plane: str
    size: float
    t: np.ndarray = field(repr=False)
    reference: np.ndarray = field(repr=False)
    linear: np.ndarray = field(repr=False)
    nonlinear: np.ndarray = field(repr=False)
    linear_orders: np.ndarray = field(repr=False)
    nonlinear_orders: np.ndarray = field(repr=False)
    surfaces: tuple[str, ...] = ()
    status: str = "ok"

    @property
    def _after(self) -> np.ndarray:
        return self.t >= STEP_TIME

    @property
    def rms_difference(self) -> float:
        """RMS of nonlinear - linear over the run from the step [m or rad] (inf if the run ended early)."""
        if self.status != "ok":
            return math.inf
        d = (self.nonlinear - self.linear)[self._after]
        return float(np.sqrt(np.mean(d * d)))

    @property
    def max_difference(self) -> float:
        """Largest |nonlinear - linear| over the run [m or rad] (inf if the run ended early)."""
        if self.status != "ok":
            return math.inf
        return float(np.max(np.abs(self.nonlinear - self.linear)))

    @property
    def relative_difference(self) -> float:
        """:attr:`max_difference` as a share of the step: what the linear range is judged by."""
        return self.max_difference / abs(self.size)

    def peak(self, which: str) -> float:
        """Largest change in the direction of the step [m or rad] ('linear' or 'nonlinear')."""
        y = getattr(self, which) * math.copysign(1.0, self.size)
        return float(np.max(y)) * math.copysign(1.0, self.size)

    def overshoot_percent(self, which: str) -> float:
        return max(0.0, 100.0 * (self.peak(which) / self.size - 1.0))

    def settling_time(self, which: str) -> float:
        """Time from the step after which the output stays within 2 % of the step (at least
        ``SETTLING_FLOOR``) [s] (inf: never)."""
        y = getattr(self, which)
        band = max(SETTLING_BAND * abs(self.size), SETTLING_FLOOR[self.plane])
        outside = np.flatnonzero(np.abs(y - self.size) > band)
        if len(outside) and outside[-1] == len(y) - 1:
            return math.inf
        return float(self.t[outside[-1] + 1] - STEP_TIME) if len(outside) else 0.0


@dataclass(frozen=True, eq=False)
class LinearRange:
    """Steps of growing size (in size order) and the largest whose largest difference stays
    within ``threshold`` of the step (``range``; ``apart`` the smallest beyond, None if none was)."""

    plane: str
    threshold: float
    steps: tuple[StepComparison, ...]
    conditions: str = ""

    @property
    def range(self) -> float | None:
        within = [s.size for s in self.steps if s.relative_difference <= self.threshold]
        return max(within, key=abs) if within else None

    @property
    def apart(self) -> float | None:
        beyond = [s.size for s in self.steps if s.relative_difference > self.threshold]
        return min(beyond, key=abs) if beyond else None

    def _size(self, value: float) -> str:
        return f"{value:.3g} m" if self.plane == "depth" else f"{math.degrees(value):.3g} deg"

    def report(self) -> str:
        unit, scale = ("m", 1.0) if self.plane == "depth" else ("deg", 180.0 / math.pi)
        what = "depth steps" if self.plane == "depth" else "course changes"
        lines = [f"linear against nonlinear, {what} ({self.conditions}; calm water; engine with its sensors, "
                 "actuators and estimator)",
                 f"  {'step':>8} {'peak lin/nl':>19} {'overshoot lin/nl':>17} {'settling lin/nl':>17} "
                 f"{'RMS difference':>15} {'largest difference':>24}",
                 f"  {'[' + unit + ']':>8} {'[' + unit + ']':>19} {'[%]':>17} {'[s]':>17} {'[' + unit + ']':>15} "
                 f"{'[' + unit + ']   [% of step]':>24}"]
        for s in self.steps:
            if s.status != "ok":
                lines.append(f"  {s.size * scale:8.3g}   nonlinear run {s.status}")
                continue
            lines.append(
                f"  {s.size * scale:8.3g} {s.peak('linear') * scale:9.3g} /{s.peak('nonlinear') * scale:8.3g} "
                f"{s.overshoot_percent('linear'):8.1f} /{s.overshoot_percent('nonlinear'):6.1f} "
                f"{s.settling_time('linear'):8.0f} /{s.settling_time('nonlinear'):6.0f} "
                f"{s.rms_difference * scale:15.3g} {s.max_difference * scale:11.3g} "
                f"{100 * s.relative_difference:12.1f}")
        limit = f"{100 * self.threshold:g} % of the step"
        if self.range is None:
            lines.append(f"  linear range: none (the smallest step already parts by more than {limit}: see what the "
                         "linear loop leaves out, an estimator's lag, the sampling, the actuators' lag and limits)")
        elif self.apart is None:
            lines.append(f"  linear range: at least {self._size(self.range)} (within {limit} up to the largest "
                         "step tried)")
        else:
            lines.append(f"  linear range: {what} up to {self._size(self.range)} (linear and nonlinear within {limit}; "
                         f"{100 * self._step(self.apart).relative_difference:.0f} % apart at {self._size(self.apart)})")
        return "\n".join(lines)

    def _step(self, size: float) -> StepComparison:
        return next(s for s in self.steps if s.size == size)


def _plane_model(lin, plane: str):
    """The python-control form of the plane's linear model."""
    sub = lin.vertical() if plane == "depth" else lin.horizontal()
    return getattr(sub, "ss", sub)


def linear_loop(plane_model, K, plane: str, rate_feedforward: float = 0.0):
    """The closed loop of ``plane_model`` and the controller ``K`` (its inputs named by the plane's
    outputs, its outputs by its inputs, u = K(y) as in ``ct.feedback(plane, K, sign=1)``), with
    the reference entering as the autopilots take it: every channel sees the tracked state
    minus the reference (z - z_ref; psi - psi_ref, r - r_ref) and the rudder gets
    ``rate_feedforward`` times the reference rate.

    Returns a ``StateSpace`` (continuous, or discrete at ``K.dt`` with the plane sampled by
    zero-order hold) with inputs ``reference``, ``reference_rate`` and outputs the tracked state
    and K's outputs (surface deviations [rad]).
    """
    import control as ct

    P = plane_model
    if K.isdtime(strict=True):
        P = ct.c2d(P, K.dt, "zoh")
    outs, ins, states = list(P.output_labels), list(P.input_labels), list(P.state_labels)
    missing = [n for n in K.input_labels if n not in outs] + [n for n in K.output_labels if n not in ins]
    if missing:
        raise ValueError(f"the controller's signals {', '.join(missing)} are not in the linear model "
                         f"(outputs {', '.join(outs)}; inputs {', '.join(ins)})")
    A, B, C = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C))
    Cy = C[[outs.index(n) for n in K.input_labels]]
    Bu = B[:, [ins.index(n) for n in K.output_labels]]
    Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    tracked, rate = PLANES[plane][0], ("r" if plane == "course" else None)
    R = np.zeros((Cy.shape[0], 2))
    R[:, 0] = Cy[:, states.index(tracked)]
    if rate is not None:
        R[:, 1] = Cy[:, states.index(rate)]
    F = np.zeros((Bu.shape[1], 2))
    if plane == "course":
        F[list(K.output_labels).index("delta_r"), 1] = rate_feedforward
    n, nk = A.shape[0], Ak.shape[0]
    A_cl = np.block([[A + Bu @ Dk @ Cy, Bu @ Ck], [Bk @ Cy, Ak]])
    B_cl = np.vstack([Bu @ (F - Dk @ R), -Bk @ R])
    e = np.zeros((1, n + nk))
    e[0, states.index(tracked)] = 1.0
    C_cl = np.vstack([e, np.hstack([Dk @ Cy, Ck])])
    D_cl = np.vstack([np.zeros((1, 2)), F - Dk @ R])
    return ct.ss(A_cl, B_cl, C_cl, D_cl, P.dt, inputs=["reference", "reference_rate"],
                 outputs=[tracked, *K.output_labels], name=f"{plane}_loop")


def _scenario(model, controllers, plane: str, size: float, duration: float, dt: float):
    from ..simulation.scenario import Scenario

    tp = controllers.trim
    common = dict(name=f"linear-check-{plane}", description=f"linear check: {plane} step {size:g}",
                  boat=model.boat.name, duration=duration, dt=dt,
                  controller_rate_hz=1.0 / controllers.depth.dt if plane == "depth" else 1.0 / controllers.course.dt,
                  seed=1, warmup=0.0, kind="manoeuvre", stop_on_surface=True, speed=tp.speed, depth=tp.depth,
                  heading=0.0, sea_state=0)
    orders = {"depth_orders": ((STEP_TIME, tp.depth + size),)} if plane == "depth" else \
        {"heading_orders": ((STEP_TIME, size),)}
    return Scenario(**common, **orders)


def _plant_dt(controller_dt: float) -> float:
    """The plant step: 0.1 s or less, a whole number of steps per controller tick."""
    return controller_dt / math.ceil(controller_dt / 0.1 - 1e-9)


def _duration(autopilot, plane: str, size: float) -> float:
    """Long enough for the reference to arrive and the loop to settle [s]."""
    if plane == "depth":
        tau = getattr(autopilot, "reference_time_constant", 0.0)
        return STEP_TIME + 300.0 + 8.0 * tau
    turn = getattr(autopilot, "turn_rate", 0.0)
    return STEP_TIME + 300.0 + (abs(size) / turn if turn > 0 else 0.0)


def compare_step(model, controllers, lin, plane: str, size: float, duration: float | None = None) -> StepComparison:
    """One ``plane`` ('depth' or 'course') step of ``size`` [m, or rad] through the linear loop and
    the engine.

    Parameters
    ----------
    model : StandardModel
    controllers : Controllers
        The autopilots and estimator the engine runs; ``trim`` the straight, level trim point
        the linear model ``lin`` was made at.
    lin : LinearMatrices or LinearModel
        The full linear model (or the plane's).
    size : float
        Depth step [m, + deeper] or heading change [rad, + to starboard].
    duration : float, optional
        Run length [s] (default: long enough for the shaped reference and 300 s to settle).
    """
    import control as ct

    from ..simulation.simulator import simulate

    ap = controllers.depth if plane == "depth" else controllers.course
    if ap is None:
        raise ValueError(f"the {plane} check needs a {plane} autopilot in the controllers")
    duration = duration or _duration(ap, plane, size)
    dt = _plant_dt(ap.dt)
    scenario = _scenario(model, controllers, plane, size, duration, dt)
    ticks = np.arange(int(round(duration / ap.dt)) + 1) * ap.dt
    start = controllers.trim.depth if plane == "depth" else 0.0
    orders = np.where(ticks >= STEP_TIME, start + size, start)
    ref, ref_rate = ap.reference_path(orders)
    ref = ref - start
    loop = linear_loop(_plane_model(lin, plane), ap.lti(), plane, float(getattr(ap, "rate_feedforward", 0.0)))
    resp = ct.forced_response(loop, ticks, np.vstack([ref, ref_rate]))
    y = np.asarray(resp.outputs)
    tracked, surfaces = PLANES[plane]
    status = "ok"
    try:
        run = simulate(model, scenario, controllers)
        status = run.metadata["status"]
    except SimulationError as exc:
        run, status = exc.partial, "diverged"
    per = int(round(ap.dt / dt))
    rows = np.arange(0, len(run.t), per)[:len(ticks)]
    nl = np.full(len(ticks), np.nan)
    nl[:len(rows)] = run[tracked][rows] - run[tracked][0]
    trim_u = [controllers.trim.value(s) for s in surfaces]
    nl_orders = np.full((len(ticks), len(surfaces)), np.nan)
    nl_orders[:len(rows)] = np.column_stack([run[f"{s}_order"][rows] for s in surfaces]) - trim_u
    if len(rows) < len(ticks) and status == "ok":
        status = "ended"
    lin_orders = np.column_stack([y[1 + list(loop.output_labels[1:]).index(s)] if s in loop.output_labels[1:]
                                  else np.zeros(len(ticks)) for s in surfaces])
    return StepComparison(plane=plane, size=float(size), t=ticks, reference=ref, linear=y[0], nonlinear=nl,
                          linear_orders=lin_orders, nonlinear_orders=nl_orders, surfaces=surfaces, status=status)


def linear_range(model, controllers, lin, plane: str, first: float | None = None, threshold: float = THRESHOLD,
                 largest: float | None = None, refine: int = 3) -> LinearRange:
    """Grow a ``plane`` step from ``first`` (1 m; 2 deg) by doubling until the largest difference
    of the linear loop and the engine exceeds ``threshold`` of the step (or ``largest``, 64 m or
    160 deg, is reached), then bisect ``refine`` times between the last step within and the first
    beyond. Returns every step compared."""
    first = first if first is not None else (1.0 if plane == "depth" else math.radians(2.0))
    largest = largest if largest is not None else LARGEST[plane]
    steps = []
    size = first
    while True:
        steps.append(compare_step(model, controllers, lin, plane, size))
        if steps[-1].relative_difference > threshold or abs(size) >= abs(largest):
            break
        size = math.copysign(min(abs(2 * size), abs(largest)), size)
    good = [s.size for s in steps if s.relative_difference <= threshold]
    bad = [s.size for s in steps if s.relative_difference > threshold]
    if good and bad:
        lo, hi = good[-1], bad[-1]
        for _ in range(refine):
            mid = 0.5 * (lo + hi)
            steps.append(compare_step(model, controllers, lin, plane, mid))
            if steps[-1].relative_difference <= threshold:
                lo = mid
            else:
                hi = mid
    tp = controllers.trim
    where = f"{getattr(model.boat, 'name', '')} at {tp.speed / KNOT:.1f} kn, {tp.depth:g} m"
    return LinearRange(plane=plane, threshold=threshold, steps=tuple(sorted(steps, key=lambda s: abs(s.size))),
                       conditions=where)


def save_check_plot(result: LinearRange, folder, stem: str | None = None):
    """The smallest step and the first that parts (or the largest), linear against nonlinear:
    the tracked output and the surface orders (``{stem}.png``, default ``check-{plane}``)."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    shown = [result.steps[0]]
    other = result.apart if result.apart is not None else result.steps[-1].size
    if other != shown[0].size:
        shown.append(result._step(other))
    depth = result.plane == "depth"
    scale = 1.0 if depth else 180.0 / math.pi
    unit = "m" if depth else "deg"
    fig, axes = plt.subplots(2, len(shown), figsize=(6 * len(shown), 6.5), sharex="col", squeeze=False)
    for col, s in enumerate(shown):
        ax = axes[0, col]
        ax.plot(s.t, s.reference * scale, color="0.5", lw=0.8, ls="--", label="shaped reference")
        ax.plot(s.t, s.linear * scale, label="linear loop (forced_response)")
        ax.plot(s.t, s.nonlinear * scale, label=f"nonlinear engine ({s.status})")
        ax.set_ylabel(("depth change" if depth else "heading change") + f" [{unit}]")
        if depth:
            ax.invert_yaxis()
        ax.set_title(f"{s.size * scale:.3g} {unit} step: largest difference {s.max_difference * scale:.3g} {unit} "
                     f"({100 * s.relative_difference:.1f} %), RMS {s.rms_difference * scale:.3g} {unit}\n"
                     f"peak {s.peak('linear') * scale:.3g} / "
                     f"{s.peak('nonlinear') * scale:.3g} {unit}, settling {s.settling_time('linear'):.0f} / "
                     f"{s.settling_time('nonlinear'):.0f} s (linear / nonlinear)", fontsize=9)
        ax.legend(fontsize=8)
        ax2 = axes[1, col]
        for j, name in enumerate(s.surfaces):
            line, = ax2.plot(s.t, np.degrees(s.linear_orders[:, j]), label=f"{name} linear")
            ax2.plot(s.t, np.degrees(s.nonlinear_orders[:, j]), color=line.get_color(), alpha=0.6, lw=0.8,
                     label=f"{name} nonlinear")
        ax2.set_ylabel("order from trim [deg]")
        ax2.set_xlabel("time [s]")
        ax2.legend(fontsize=8, ncol=2)
        for a in (ax, ax2):
            a.grid(alpha=0.3)
    if result.range is None:
        rng = "no linear range"
    else:
        rng = f"linear range {'at least ' if result.apart is None else ''}{result._size(result.range)}"
    fig.suptitle(f"{'Depth' if depth else 'Course'} autopilot, linear against nonlinear: {result.conditions}, "
                 f"calm water; {rng} (within {100 * result.threshold:g} % of the step)", fontsize=10)
    fig.tight_layout()
    path = folder / f"{stem or 'check-' + result.plane}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
