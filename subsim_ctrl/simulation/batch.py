"""The batched closed-loop simulator: many cases of one boat and controller structure at once.

Every per-boat quantity is an array over the batch: the plant (one compiled RK4 call), the
wave loads (each case its own seaway, all cores), the sensors, and the controllers, whose
step functions take stacked designs (gains per case). Sensor noise comes from each case's own
generator, drawn in blocks, so a case's result does not depend on the batch it ran in.

Supported per case: sea state, spectrum and heading, speed, depth, seed and the designs that
follow from them. Jams, ballast events and manual orders belong to single runs
(:func:`subsim_ctrl.simulation.simulator.simulate`).

The surface elevation at the sail, the mast and the hull top is sampled at 1 Hz (broach and
exposure metrics), the rest at every plant step.

A case ends early as the single-run simulator ends it: its pitch passing 80 deg, or any part of
its hull reaching the mean surface (when the scenario stops there). Its status says so ("surfaced",
"pitch limit"), its metrics cover the run up to that step, and the batch goes on without it.
A non-finite case is "failed", with the time and the first non-finite state.
"""

from __future__ import annotations

import numpy as np

from ..errors import ScenarioError
from ..layout import STATE_INDEX, STATES
from ..model.outputs import point_position
from ..model.rhs import midpoint_pose
from ..seaway.loads import StackedSeaways
from ..sensors import DepthGauge, InertialUnit, SpeedLog
from ..signals import CourseMeasurement, CourseReference, DepthReference, DepthSensors, PlaneCommand
from ..submodels.actuators import actuator_specs, actuator_step
from .metrics import compute_metrics
from .simulator import PITCH_STOP, metric_parameters, run_stops, seaway_for

RECORDED = ("z", "theta", "psi", "delta_s", "delta_b", "delta_r")
NOISE_BLOCK = 200          # controller ticks of sensor noise drawn at a time per case
_IMU = [STATE_INDEX[n] for n in ("phi", "theta", "psi", "p", "q", "r")]


def _sample_surface(row: np.ndarray, seas, points, x: np.ndarray, t: float) -> None:
    """Depth of each point and the surface elevation above it, (6, n) into ``row``."""
    for p_i, (_, pt) in enumerate(points):
        pp = point_position(x, pt)
        row[2 * p_i] = pp[:, 2]
        row[2 * p_i + 1] = seas.heads(t, pp[:, 0], pp[:, 1], np.zeros(x.shape[0]))


def simulate_batch(model, scenarios, controllers, progress=None) -> list[dict]:
    """Run the cases; returns one dict per case: ``status`` ("ok", "surfaced", "pitch limit" or
    "failed"), ``reason``, and the metrics (of the run up to its end; none for "failed").

    Parameters
    ----------
    scenarios : list of Scenario (same boat, dt, duration, controller rate)
    controllers : Controllers
        Stacked designs (see ``controllers.stacking.stack``) and ``trim`` a list of TrimPoints.
    """
    n = len(scenarios)
    s0 = scenarios[0]
    for s in scenarios:
        if (s.dt, s.duration, s.controller_rate_hz) != (s0.dt, s0.duration, s0.controller_rate_hz):
            raise ScenarioError("cases in one batch need the same dt, duration and controller rate")
    boat = model.boat
    dt = s0.dt
    steps = int(round(s0.duration / dt))
    per_tick = max(1, int(round(1.0 / (s0.controller_rate_hz * dt))))
    per_second = max(1, int(round(1.0 / dt)))
    seas = StackedSeaways([seaway_for(s) for s in scenarios], boat)
    gauge_sensor, imu_sensor, log_sensor = DepthGauge(boat), InertialUnit(), SpeedLog()
    gauge_pos = boat.geometry.depth_gauge.as_array()
    rngs = [np.random.default_rng([s.seed, 2]) for s in scenarios]
    x = np.stack([tp.x for tp in controllers.trim])
    x[:, STATE_INDEX["psi"]] = [s.heading for s in scenarios]
    angles = np.stack([tp.u[:3] for tp in controllers.trim])
    u_c = np.array([tp.value("u_c") for tp in controllers.trim])
    specs = actuator_specs(boat)
    depth_order = np.array([s.depth for s in scenarios])
    heading_order = np.array([s.heading for s in scenarios])
    dep, crs, est = controllers.depth, controllers.course, controllers.estimator
    dep_state = dep.initial_state() if dep else None
    crs_state = crs.initial_state() if crs else None
    est_state = est.initial_state()
    orders = angles.copy()
    rec = np.full((steps + 1, len(RECORDED), n), np.nan)
    n_slow = steps // per_second + 1
    slow = np.full((n_slow, 6, n), np.nan)       # sail/mast/hull top depth and eta, 1 Hz
    f1 = np.zeros((n, 6))
    f2 = np.zeros((n, 6))
    x_next = np.empty_like(x)
    x_mid = np.empty_like(x)
    failed = np.zeros(n, dtype=bool)          # frozen: failed or ended early
    status = ["ok"] * n
    reasons = [""] * n
    last = np.full(n, steps)                   # last recorded step of each case
    stop_on_surface = np.array([s.stop_on_surface for s in scenarios])
    sections = boat.geometry.sections
    noise = None
    points = [(name, p.as_array()) for name, p in (("sail", boat.geometry.sail_top), ("mast", boat.geometry.mast_head),
                                                  ("hull", boat.geometry.hull_top)) if p is not None]
    idx = [STATE_INDEX[s] for s in RECORDED[:3]]
    progress_every = max(1, steps // 50)
    for k in range(steps):
        t = k * dt
        if k % per_tick == 0:
            tick = k // per_tick
            if tick % NOISE_BLOCK == 0:
                noise = np.stack([r.standard_normal((NOISE_BLOCK, 8)) for r in rngs], axis=1)   # (B, n, 8)
            e = noise[tick % NOISE_BLOCK]
            pos = point_position(x, gauge_pos)
            gauge = (pos[:, 2] + seas.heads(t, pos[:, 0], pos[:, 1], pos[:, 2], gauge_sensor.second_order)
                     + gauge_sensor.bias_m + gauge_sensor.noise_m * e[:, 0])
            q_step = gauge_sensor.quantisation_m
            gauge = np.round(gauge / q_step) * q_step if q_step > 0 else gauge
            imu = x[:, _IMU] + e[:, 1:7] * imu_sensor._scale
            speed = x[:, 0] + log_sensor.noise_m_s * e[:, 7]
            est_state, estimate = est.step(est_state, DepthSensors(gauge, imu[:, 1], imu[:, 4], speed),
                                           PlaneCommand(angles[:, 0], angles[:, 1]))
            if dep is not None:
                dep_state, cmd = dep.step(dep_state, estimate, DepthReference(depth_order))
                orders[:, 0], orders[:, 1] = cmd.delta_s, cmd.delta_b
            if crs is not None:
                crs_state, rudder = crs.step(crs_state, CourseMeasurement(imu[:, 2], imu[:, 5], 0.0, speed),
                                             CourseReference(heading_order))
                orders[:, 2] = rudder
        angles = actuator_step(angles, orders, specs, dt, t)
        u = np.column_stack([angles, u_c])
        midpoint_pose(x, dt, x_mid)
        seas.loads(t + 0.5 * dt, x_mid, f1, f2)  # held over the step, sampled at its midpoint
        if k % per_second == 0:
            _sample_surface(slow[k // per_second], seas, points, x, t)
        rec[k, 0:3] = x[:, idx].T
        rec[k, 3:6] = angles.T
        model.rk4_step(x, u, f1 + f2, dt, x_next)
        bad = ~np.isfinite(x_next).all(axis=1) & ~failed
        if bad.any():
            for i in np.flatnonzero(bad):
                first = STATES[int(np.argmax(~np.isfinite(x_next[i])))]
                status[i], reasons[i] = "failed", f"non-finite {first!r} after t = {t:.2f} s"
                last[i] = k
            failed |= bad
        x_next[failed] = x[failed]                  # freeze failed cases at their last finite state
        pitched, surfaced = run_stops(x_next, sections, stop_on_surface)
        pitched &= ~failed
        surfaced &= ~failed
        for i in np.flatnonzero(surfaced | pitched):   # recorded at k + 1, frozen from then on
            status[i] = "surfaced" if surfaced[i] else "pitch limit"
            reasons[i] = (f"the hull reached the mean surface at t = {t + dt:.2f} s" if surfaced[i] else
                          f"|pitch| beyond {np.degrees(PITCH_STOP):.0f} deg at t = {t + dt:.2f} s")
            last[i] = k + 1
        failed |= surfaced | pitched
        x, x_next = x_next, x
        if progress is not None and k % progress_every == 0:
            progress(k / steps)
    rec[steps, 0:3] = x[:, idx].T
    rec[steps, 3:6] = angles.T
    if steps % per_second == 0:
        _sample_surface(slow[steps // per_second], seas, points, x, steps * dt)
    if progress is not None:
        progress(1.0)
    t_arr = np.round(np.arange(steps + 1) * dt * 1e9) / 1e9
    hold = np.minimum(np.arange(steps + 1) // per_second, n_slow - 1)
    rows = []
    for i, s in enumerate(scenarios):
        row = {"status": status[i], "reason": reasons[i]}
        if status[i] != "failed":
            end = last[i] + 1
            sig = {name: rec[:end, c, i] for c, name in enumerate(RECORDED)}
            sig["depth_order"] = np.full(end, depth_order[i])
            sig["heading_order"] = np.full(end, heading_order[i])
            for p_i, (name, _) in enumerate(points):
                col = {"sail": "sail_top_depth", "mast": "mast_head_depth", "hull": "hull_top_depth"}[name]
                sig[col] = slow[hold[:end], 2 * p_i, i]
                sig[f"eta_{name}"] = slow[hold[:end], 2 * p_i + 1, i]
            if "mast_head_depth" in sig:
                sig["mast_exposure"] = -sig["mast_head_depth"] - sig["eta_mast"]
            for col in ("sail_top_depth", "eta_sail", "hull_top_depth", "eta_hull", "mast_exposure"):
                sig.setdefault(col, np.full(end, np.nan))
            row.update(compute_metrics(t_arr[:end], sig.__getitem__, metric_parameters(s, boat)))
        rows.append(row)
    return rows
