"""The hybrid simulator: the only loop over time in a run.

Between controller ticks the plant is integrated with the orders held (zero-order hold):
each plant step of ``dt`` advances the actuators (lag, rate, angle, jams), the propulsion
(delays and machinery lag, giving u_c), the ballast tanks, then one RK4 step of the standard
equations with the wave loads, suction, ballast and stall loads held over the step (the wave
loads sampled at the step's midpoint: its time and the pose predicted there, which keeps the
sampling error second order in dt). At every
controller tick (``controller_rate_hz``) the sensors are read, the estimator and then the
autopilots step. Controllers are passed in (designed elsewhere); nothing here imports them.

A state that goes non-finite stops the run with a SimulationError naming the time and the
first non-finite signal, carrying the result so far. A broach (sail or hull top above the
local wave surface) is an event in the result; reaching the surface with ``stop_on_surface``
ends the run as an event, not an error.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..boats.records import KNOT
from ..errors import ScenarioError, SimulationError
from ..integrators import RK4, first_non_finite
from ..layout import N_FORCES, N_STATES, STATE_INDEX, STATES
from ..model.outputs import hull_top_depth, point_position
from ..model.rhs import midpoint_pose
from ..seaway import Seaway
from ..seaway.loads import WaveLoads
from ..sensors import DepthGauge, InertialUnit, SpeedLog
from ..signals import CourseMeasurement, CourseReference, DepthReference, DepthSensors, PlaneCommand
from ..submodels.actuators import SURFACES, Jam, OrderPattern, actuator_specs, actuator_step
from ..submodels.ballast import BallastEvent, ballast_forcing, ballast_step, initial_tanks
from ..submodels.propulsion import Propulsion, RpmOrder
from ..submodels.stall import stall_forcing
from .metrics import compute_metrics
from .result import SIGNAL_INDEX, SIGNALS, Event, RunResult


#: A run ends (as an event) when |pitch| exceeds this [rad]: no boat recovers from there, and
#: the psi-theta-phi kinematics become singular at 90 deg.
PITCH_STOP = math.radians(80.0)


def run_stops(x: np.ndarray, sections, stop_on_surface) -> tuple[np.ndarray, np.ndarray]:
    """Whether a run ends at state x (..., 12): (pitch limit, surfaced), boolean (...,).

    Pitch limit: |theta| > PITCH_STOP. Surfaced (where ``stop_on_surface``, a bool or (...,)):
    any part of the hull (``sections`` (x_i, r_i)) at the mean surface, and not the pitch
    limit. The single-run and batched simulators both end runs by this rule.
    """
    pitched = np.abs(x[..., STATE_INDEX["theta"]]) > PITCH_STOP
    surfaced = np.asarray(stop_on_surface) & (hull_top_depth(x, sections) < 0.0) & ~pitched
    return pitched, surfaced


@dataclass(frozen=True)
class Controllers:
    """The controllers of a run (any objects with initial_state() and step(...)); None: off.

    depth: step(state, DepthMeasurement, DepthReference) -> (state, PlaneCommand)
    course: step(state, CourseMeasurement, CourseReference) -> (state, rudder [rad])
    estimator: step(state, DepthSensors, PlaneCommand) -> (state, DepthMeasurement)
    """

    depth: object | None = None
    course: object | None = None
    estimator: object | None = None
    trim: object | None = None          # the TrimPoint the run starts from


@dataclass(frozen=True)
class Sensors:
    gauge: DepthGauge
    imu: InertialUnit
    log: SpeedLog


def seaway_for(scenario) -> Seaway:
    """The scenario's seaway (calm if sea_state is 0 and no hs)."""
    if not scenario.seaway_enabled:
        return Seaway.calm()
    common = dict(heading_deg=math.degrees(scenario.sea_heading), seed=scenario.seed,
                  kind=scenario.spectrum, n_components=scenario.components, spreading=scenario.spreading,
                  boat_heading_deg=math.degrees(scenario.heading))
    if scenario.hs is not None:
        return Seaway.from_spectrum(scenario.hs, scenario.tp or 5.0 * math.sqrt(scenario.hs), **common)
    return Seaway.from_sea_state(scenario.sea_state, **common)


def _rpm_value(order, boat) -> float:
    if isinstance(order, str):
        return {"full-ahead": boat.propulsion.rpm_max, "stop": 0.0,
                "back-emergency": boat.propulsion.rpm_min}[order]
    return float(order)


def _versions() -> dict:
    import importlib.metadata as md

    out = {}
    for pkg in ("subsim-ctrl", "numpy", "scipy", "control", "filterpy", "rerun-sdk", "numba"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def simulate(model, scenario, controllers: Controllers, sensors: Sensors | None = None,
             progress: Callable[[float], None] | None = None, timings: dict | None = None) -> RunResult:
    """Run ``scenario`` on ``model`` with ``controllers``.

    Parameters
    ----------
    model : StandardModel
    scenario : Scenario
    controllers : Controllers
        Their ``trim`` (a TrimPoint) gives the initial state and plane trims.
    sensors : Sensors, optional
        Default: the boat's depth gauge (0.05 m noise, 1 cm steps), inertial unit, speed log.
    progress : callable(fraction), optional
    timings : dict, optional
        Filled with wall seconds per part: plant, forcing, estimator, control, other.

    Raises
    ------
    SimulationError
        If the state goes non-finite; ``partial`` holds the RunResult up to that time.
    """
    boat = model.boat
    if controllers.trim is None:
        raise ScenarioError("controllers.trim (the initial trim point) is required")
    dt = scenario.dt
    n = int(round(scenario.duration / dt))
    per_tick = max(1, int(round(1.0 / (scenario.controller_rate_hz * dt))))
    sea = seaway_for(scenario)
    loads = WaveLoads(sea, boat) if sea.n_components else None
    sensors = sensors or Sensors(DepthGauge(boat), InertialUnit(), SpeedLog())
    rng = np.random.default_rng([scenario.seed, 2])
    tp = controllers.trim
    x = tp.x.copy()
    x[STATE_INDEX["psi"]] = scenario.heading
    specs = actuator_specs(boat)
    angles = tp.u[:3].copy()
    per_rpm = boat.propulsion.u_c_per_rpm
    if not (per_rpm > 0):
        raise ScenarioError(f"{boat.path}: [propulsion] u_c_per_rpm is needed to run scenarios")
    rpm0 = tp.value("u_c") / per_rpm
    rpm = rpm0
    # events: jams, recovery measures, ballast, rpm and surface orders
    jams = tuple(Jam(j["surface"], j["angle"], j["time"]) for j in scenario.jams)
    patterns = [OrderPattern(o["surface"], o["kind"], o["angle"], o["start"], o["stop"], o["period"])
                for o in scenario.surface_orders]
    rpm_orders = [RpmOrder(tm, _rpm_value(v, boat)) for tm, v in scenario.rpm_orders]
    ballast_events = [BallastEvent(b["time"], b["action"], b["tanks"]) for b in scenario.ballast]
    events: list[Event] = [Event(j.time, "jam", f"{j.surface} at {math.degrees(j.angle):.1f} deg") for j in jams]
    if jams and scenario.recovery:
        t_rec = min(j.time for j in jams) + scenario.recovery_delay
        for measure in scenario.recovery:
            events.append(Event(t_rec, "recovery", measure))
            if measure == "back-emergency":
                rpm_orders.append(RpmOrder(t_rec, boat.propulsion.rpm_min))
            elif measure == "blow":
                ballast_events.append(BallastEvent(t_rec, "blow"))
            elif measure == "rudder":
                patterns.append(OrderPattern("delta_r", "hard_over", 1.0, t_rec))
    propulsion = Propulsion(orders=tuple(rpm_orders), **scenario.propulsion)
    tanks = initial_tanks(boat)
    ballast_events = tuple(ballast_events)
    for b in ballast_events:
        events.append(Event(b.time, f"ballast {b.action}", ", ".join(b.tanks) or "all tanks"))

    dep, crs, est = controllers.depth, controllers.course, controllers.estimator
    dep_state = dep.initial_state() if dep else None
    crs_state = crs.initial_state() if crs else None
    est_state = est.initial_state() if est else None
    orders = angles.copy()
    gauge = estimate = None
    data = np.full((n + 1, len(SIGNALS)), np.nan)
    t_arr = np.round(np.arange(n + 1) * dt * 1e9) / 1e9      # whole nanoseconds, as the log stores them
    rk4 = RK4(model)
    x_next = np.empty(12)
    f = np.zeros(N_FORCES)
    f1 = np.zeros((1, N_FORCES))
    f2 = np.zeros((1, N_FORCES))
    x_mid = np.empty((1, N_STATES))
    clock = {"plant": 0.0, "forcing": 0.0, "estimator": 0.0, "control": 0.0, "other": 0.0}
    sections = boat.geometry.sections
    I = SIGNAL_INDEX
    stall_angle = boat.limits.stall_angle
    capacity = float(sum(tk.capacity_m3 for tk in boat.geometry.ballast_tanks))
    last = n
    stop_reason = None

    def record(k, x, u_c):
        row = data[k]
        row[:12] = x
        row[12:15] = angles
        row[15] = u_c
        row[I["delta_s_order"]:I["delta_r_order"] + 1] = orders
        row[I["rpm"]] = rpm
        if gauge is not None:
            row[I["gauge"]] = gauge
        if estimate is not None:
            row[I["depth_estimate"]] = estimate.depth
            row[I["depth_rate_estimate"]] = estimate.depth_rate
            row[I["theta_estimate"]] = estimate.theta
            if hasattr(est, "bias_estimate"):
                row[I["bias_estimate"]] = est.bias_estimate(est_state)
        row[I["depth_order"]] = scenario.depth_order(t_arr[k])
        row[I["heading_order"]] = scenario.heading_order(t_arr[k])
        row[I["wave_Z"]] = f1[0, 2]
        row[I["wave_M"]] = f1[0, 4]
        row[I["suction_Z"]] = f2[0, 2]
        row[I["suction_M"]] = f2[0, 4]
        row[I["ballast_dW"]] = (-boat.rho * boat.g * (capacity - float(tanks.water.sum()))
                                if ballast_events else 0.0)

    progress_every = max(1, n // 50)
    for k in range(n):
        t = k * dt
        c0 = _time.perf_counter()
        if k % per_tick == 0:
            # sensors, estimator, autopilots
            gauge = float(sensors.gauge.read(t, x, sea, rng))
            imu = sensors.imu.read(x, rng)
            speed = float(sensors.log.read(x, rng))
            c1 = _time.perf_counter()
            if est is not None:
                est_state, estimate = est.step(est_state, DepthSensors(gauge, float(imu[1]), float(imu[4]), speed),
                                               PlaneCommand(float(angles[0]), float(angles[1])))
            c2 = _time.perf_counter()
            if dep is not None and estimate is not None:
                dep_state, cmd = dep.step(dep_state, estimate, DepthReference(scenario.depth_order(t)))
                orders[0], orders[1] = cmd.delta_s, cmd.delta_b
            if crs is not None:
                crs_state, rudder = crs.step(crs_state, CourseMeasurement(float(imu[2]), float(imu[5]), 0.0, speed),
                                             CourseReference(scenario.heading_order(t)))
                orders[2] = rudder
            for p in patterns:
                i = SURFACES.index(p.surface)
                value = p.order(t, specs[i].max_angle)
                if value is not None:
                    orders[i] = value
            c3 = _time.perf_counter()
            clock["other"] += c1 - c0
            clock["estimator"] += c2 - c1
            clock["control"] += c3 - c2
            c0 = c3
        angles = actuator_step(angles, orders, specs, dt, t, jams)
        rpm = propulsion.step(rpm, t, dt, rpm0)
        u_c = rpm * per_rpm
        if ballast_events:
            tanks = ballast_step(tanks, boat, x[STATE_INDEX["z"]], t, dt, ballast_events)
        u = np.array([angles[0], angles[1], angles[2], u_c])
        c1 = _time.perf_counter()
        f[:] = 0.0
        if ballast_events:
            f += ballast_forcing(tanks, boat, x)
        if max(abs(angles[0]), abs(angles[1]), abs(angles[2])) > stall_angle:
            f += stall_forcing(boat, x[0], angles)
        if loads is not None:
            midpoint_pose(x.reshape(1, N_STATES), dt, x_mid)
            loads(t + 0.5 * dt, x_mid, f1, f2)   # held over the step, sampled at its midpoint
            f += f1[0] + f2[0]
        c2 = _time.perf_counter()
        record(k, x, u_c)
        rk4.step(t, x, u, dt, f, out=x_next)
        c3 = _time.perf_counter()
        clock["other"] += c1 - c0
        clock["forcing"] += c2 - c1
        clock["plant"] += c3 - c2
        where = first_non_finite(x_next)
        if where is not None:
            partial = _finish(t_arr[:k + 1], data[:k + 1], events, scenario, boat, sea, model, complete=False)
            state = {s: float(v) for s, v in zip(STATES, x)}
            raise SimulationError(
                f"{scenario.name}: the state went non-finite after t = {t:.2f} s: first non-finite "
                f"signal {where[1]!r} (last finite state: "
                + ", ".join(f"{a}={b:.4g}" for a, b in state.items()) + ")",
                time=t, signal=where[1], state=state, partial=partial)
        x, x_next = x_next, x
        pitched, surfaced = run_stops(x, sections, scenario.stop_on_surface)
        if pitched:
            events.append(Event(t + dt, "pitch limit", f"|pitch| beyond {math.degrees(PITCH_STOP):.0f} deg: "
                                "run ended (the Euler-angle kinematics are singular at 90 deg)"))
            last = k + 1
            stop_reason = "pitch limit"
            break
        if surfaced:
            events.append(Event(t + dt, "surfaced", "the hull reached the mean surface; run ended"))
            last = k + 1
            stop_reason = "surfaced"
            break
        if progress is not None and k % progress_every == 0:
            progress(k / n)
    record(last, x, rpm * per_rpm)
    if progress is not None:
        progress(1.0)
    c0 = _time.perf_counter()
    result = _finish(t_arr[:last + 1], data[:last + 1], events, scenario, boat, sea, model,
                     complete=True, stop_reason=stop_reason)
    clock["other"] += _time.perf_counter() - c0
    if timings is not None:
        timings.update(clock)
    return result


def _finish(t, data, events, scenario, boat, sea, model, complete, stop_reason=None) -> RunResult:
    """Post-run signals (surface at the sail, mast and hull), broach events, metadata, metrics."""
    data = data.copy()
    I = SIGNAL_INDEX
    x = data[:, :12]
    geo = boat.geometry
    points = {"sail": geo.sail_top, "mast": geo.mast_head, "hull": geo.hull_top}
    for name, pt in points.items():
        if pt is None:
            continue
        pos = point_position(x, pt.as_array())
        eta = sea.elevation(t, pos[:, 0], pos[:, 1]) if sea.n_components else np.zeros(len(t))
        data[:, I[f"eta_{name}"]] = eta
        col = {"sail": "sail_top_depth", "mast": "mast_head_depth", "hull": "hull_top_depth"}[name]
        data[:, I[col]] = pos[:, 2]
    if geo.mast_head is not None:
        data[:, I["mast_exposure"]] = -data[:, I["mast_head_depth"]] - data[:, I["eta_mast"]]
    events = list(events)
    if geo.sail_top is not None:
        broach = (data[:, I["sail_top_depth"]] + data[:, I["eta_sail"]]) < 0
        starts = np.flatnonzero(np.diff(np.concatenate([[0], broach.astype(int)])) == 1)
        events += [Event(float(t[i]), "broach", "sail top above the local wave surface") for i in starts]
    events.sort(key=lambda e: e.time)
    params = metric_parameters(scenario, boat)
    get = lambda name: data[:, I[name]]  # noqa: E731
    metrics = compute_metrics(t, get, params)
    metadata = {
        "scenario": scenario.name, "description": scenario.description, "boat": boat.name,
        "boat_file": boat.path, "seed": scenario.seed, "duration": scenario.duration, "dt": scenario.dt,
        "controller_rate_hz": scenario.controller_rate_hz, "speed_kn": scenario.speed / KNOT,
        "depth": scenario.depth, "sea": sea.describe() if sea.n_components else "calm",
        "depth_autopilot": scenario.depth_autopilot, "course_autopilot": scenario.course_autopilot,
        "estimator": scenario.estimator, "recovery": list(scenario.recovery),
        "versions": _versions(), "metric_parameters": params, "complete": complete,
        "stop_reason": stop_reason, "scenario_source": scenario.source,
        "boat_length": float(geo.section_x[0] - geo.section_x[-1]) if geo.section_x else boat.L,
        "boat_diameter": geo.diameter,
    }
    return RunResult(t=t, data=data, events=tuple(events), metadata=metadata, metrics=metrics,
                     complete=complete)


def metric_parameters(scenario, boat) -> dict:
    """What the metrics need beyond the signals (stored with the log for the review)."""
    lim = boat.limits
    event_times = [j["time"] for j in scenario.jams] + [b["time"] for b in scenario.ballast]
    return {"warmup": scenario.warmup, "kind": scenario.kind, "lf_cutoff_hz": 0.02,
            "over_exposure_m": 2.0, "delta_s_rate": lim.delta_s_rate, "delta_b_rate": lim.delta_b_rate,
            "delta_r_rate": lim.delta_r_rate,
            "event_time": min(event_times) if event_times else None,
            "safe_depth": scenario.safe_depth if math.isfinite(scenario.safe_depth) else None,
            "max_pitch": scenario.max_pitch}



