"""Design reports from python-control: loop margins, closed-loop poles, step info, sensitivity.

Every autopilot here is, in its unsaturated linear form, a state feedback
u = -K [x; xi] on the plant states x plus integrator states xi (xi' = the
tracked error). So a loop broken at plant input i has the return ratio

    L_i(s) = K_i (s I - A_aug + B_-i K_-i)^-1 B_i

with the other inputs' loops closed; its margins are what the report shows.

python-control is imported inside the functions that need it (margins, step responses), so
the autopilots, which share :class:`StateFeedbackLoops`, import without it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class LoopMargins:
    """Margins of one loop broken at a plant input."""

    input_name: str
    gain_margin_db: float       # upward gain margin [dB], inf if no phase crossover limits it
    phase_margin_deg: float
    lower_gain_margin_db: float  # downward margin [dB, <= 0] of a conditionally stable loop, -inf if none
    crossover_rad_s: float      # gain crossover
    sensitivity_peak: float     # max |1 / (1 + L(jw))|


class StateFeedbackLoops:
    """Linear analysis shared by the autopilots: the design's plant (A, B), the states it
    tracks with an integrator (``_tracked`` state index and ``_input_names``), and its linear
    gain ``linear_gain()`` on [x, xi]."""

    def _augmented(self):
        C_int = np.zeros((1, np.asarray(self.A).shape[0]))
        C_int[0, self._tracked] = 1.0
        return augmented(np.asarray(self.A), np.asarray(self.B), C_int)

    def margins(self) -> list["LoopMargins"]:
        """Gain and phase margins with the loop broken at each plant input in turn."""
        A_aug, B_aug = self._augmented()
        return loop_margins(A_aug, B_aug, self.linear_gain(), self._input_names)

    def closed_loop_poles(self) -> np.ndarray:
        A_aug, B_aug = self._augmented()
        return closed_loop_poles(A_aug, B_aug, self.linear_gain())


def controller_ss(A_k, B_k, C_k, D_k, states, inputs, outputs, dt: float, discrete: bool, name: str):
    """A controller (A_k, B_k, C_k, D_k) as a python-control ``StateSpace`` with named signals:
    continuous, or discretised by zero-order hold at ``dt`` [s] (what the engine runs)."""
    import control as ct

    K = ct.ss(A_k, B_k, C_k, D_k, states=list(states), inputs=list(inputs), outputs=list(outputs), name=name)
    return ct.c2d(K, dt, "zoh") if discrete else K


def augmented(A, B, C_int):
    """Plant (A, B) with integrators xi' = C_int x appended: (A_aug, B_aug)."""
    n, m = B.shape
    k = C_int.shape[0]
    A_aug = np.zeros((n + k, n + k))
    A_aug[:n, :n] = A
    A_aug[n:, :n] = C_int
    B_aug = np.zeros((n + k, m))
    B_aug[:n] = B
    return A_aug, B_aug


def loop_margins(A_aug, B_aug, K, input_names, omega=None) -> list[LoopMargins]:
    """Margins of u = -K x_aug broken at each plant input in turn."""
    import control as ct

    omega = np.logspace(-4, 1.5, 2000) if omega is None else omega
    out = []
    m = B_aug.shape[1]
    for i in range(m):
        if not np.any(K[i]):
            continue
        others = [j for j in range(m) if j != i]
        A_cl = A_aug - B_aug[:, others] @ K[others]
        L = ct.ss(A_cl, B_aug[:, [i]], K[[i]], np.zeros((1, 1)))
        up, down, pm, wc = _margins(L)
        resp = L(1j * omega)
        Ms = float(np.max(np.abs(1.0 / (1.0 + np.asarray(resp).reshape(-1)))))
        out.append(LoopMargins(input_names[i], up, pm, down, wc, Ms))
    return out


def dynamic_loop_margins(A, B, A_k, B_k, C_k, D_k, input_names, omega=None) -> list[LoopMargins]:
    """Margins of the plant (A, B) under a dynamic controller on its states, broken at each
    plant input in turn (the others closed).

    The controller is xk' = A_k xk + B_k x, u = C_k xk + D_k x (u the plant inputs themselves);
    with input i driven by v and the others closed, the return ratio is L = -u_i / v.
    """
    import control as ct

    omega = np.logspace(-4, 1.5, 2000) if omega is None else omega
    nk, m = A_k.shape[0], B.shape[1]
    out = []
    for i in range(m):
        if not (np.any(C_k[i]) or np.any(D_k[i])):
            continue
        o = [j for j in range(m) if j != i]
        A_o = np.block([[A + B[:, o] @ D_k[o], B[:, o] @ C_k[o]], [B_k, A_k]]) if nk else A + B[:, o] @ D_k[o]
        B_o = np.vstack([B[:, [i]], np.zeros((nk, 1))])
        C_o = -np.hstack([D_k[[i]], C_k[[i]]])
        L = ct.ss(A_o, B_o, C_o, np.zeros((1, 1)))
        up, down, pm, wc = _margins(L)
        resp = np.asarray(L(1j * omega)).reshape(-1)
        out.append(LoopMargins(input_names[i], up, pm, down, wc, float(np.max(np.abs(1.0 / (1.0 + resp))))))
    return out


def _margins(L):
    """(upward GM dB, downward GM dB, PM deg, gain crossover rad/s).

    The upward and downward gain margins come from every phase crossover (a conditionally
    stable loop has both); the phase margin is python-control's smallest one.
    """
    import control as ct

    with warnings.catch_warnings():      # python-control compares NaN responses internally
        warnings.simplefilter("ignore", RuntimeWarning)
        gm_all = ct.stability_margins(L, returnall=True)[0]
        _, pm, _, _, wgc, _ = ct.stability_margins(L)
    gm = np.atleast_1d(np.asarray(gm_all, dtype=float))
    gm = gm[np.isfinite(gm) & (gm > 0)]
    up = 20 * math.log10(gm[gm > 1].min()) if np.any(gm > 1) else math.inf
    down = 20 * math.log10(gm[gm < 1].max()) if np.any(gm < 1) else -math.inf
    pm = float(pm) if pm is not None and np.isfinite(pm) else math.inf
    wgc = float(wgc) if wgc is not None and np.isfinite(wgc) else math.nan
    return up, down, pm, wgc


@dataclass(frozen=True)
class StepSummary:
    """Closed-loop response to a reference step of ``size`` in the tracked output (linear, unsaturated)."""

    size: float
    rise_time: float
    settling_time: float
    overshoot_percent: float
    peak_commands: dict          # input name -> peak |order deviation| [rad]
    peak_rates: dict             # input name -> peak |rate| [rad/s]
    t: np.ndarray = field(default=None, repr=False)        # (n,) [s]
    y: np.ndarray = field(default=None, repr=False)        # (n,) tracked output
    u: np.ndarray = field(default=None, repr=False)        # (m, n) order deviations [rad]


def reference_step(A_aug, B_aug, K, output_row: np.ndarray, ref_row: np.ndarray, size: float,
                   input_names, t_end: float) -> StepSummary:
    """Step the reference of the tracked output by ``size``.

    The closed loop is x_aug' = (A_aug - B_aug K) x_aug + ref_row r, where ``ref_row`` is how
    the reference enters (the integrator and any proportional error terms). Output y = output_row x_aug.
    """
    import control as ct

    A_cl = A_aug - B_aug @ K
    n = A_cl.shape[0]
    C = np.vstack([output_row, -K])
    sys = ct.ss(A_cl, ref_row.reshape(n, 1), C, np.zeros((C.shape[0], 1)))
    t = np.linspace(0, t_end, 4001)
    resp = ct.step_response(sys, t)
    y = np.asarray(resp.outputs)[0].reshape(-1) * size
    info = ct.step_info(y, t, yfinal=size)
    u = np.asarray(resp.outputs)[1:].reshape(len(input_names), -1) * size
    du = np.gradient(u, t, axis=1)
    return StepSummary(size=size, rise_time=float(info["RiseTime"]),
                       settling_time=float(info["SettlingTime"]),
                       overshoot_percent=float(info["Overshoot"]),
                       peak_commands={n: float(np.abs(u[i]).max()) for i, n in enumerate(input_names)},
                       peak_rates={n: float(np.abs(du[i]).max()) for i, n in enumerate(input_names)},
                       t=t, y=y, u=u)


def closed_loop_poles(A_aug, B_aug, K) -> np.ndarray:
    return np.linalg.eigvals(A_aug - B_aug @ K)


def format_margins(margins: list[LoopMargins]) -> list[str]:
    return [f"  loop at {m.input_name:<8} gain margin {m.gain_margin_db:6.1f} dB"
            + (f" ({m.lower_gain_margin_db:.1f} dB downward)" if np.isfinite(m.lower_gain_margin_db) else "")
            + f"  phase margin {m.phase_margin_deg:6.1f} deg  crossover {m.crossover_rad_s:.4f} rad/s  "
            f"sensitivity peak {m.sensitivity_peak:.2f}" for m in margins]


def format_poles(poles) -> list[str]:
    lines = []
    for p in sorted(poles, key=lambda z: (z.real, z.imag)):
        if p.imag < -1e-12:
            continue
        wn = abs(p)
        zeta = -p.real / wn if wn > 0 else 0.0
        lines.append(f"  {p.real:+.4f}{p.imag:+.4f}j  wn {wn:.4f} rad/s  zeta {zeta:.2f}")
    return lines
