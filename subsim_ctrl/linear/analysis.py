"""Stability analysis a designer expects: modes, stability indices, neutral point,
critical speed, controllability and observability of the depth loop (numpy only; either
form of a linear model, ``LinearMatrices`` or ``LinearModel``).

Definitions (primes: nondimensional on L and u; Gertler & Hagen axes):

* vertical-plane stability index  G_v = 1 - M_w (Z_q + m') / (Z_w M_q)
* horizontal-plane stability index G_h = 1 - N_v (Y_r - m') / (Y_v N_r)
  (dynamically stable, without hydrostatics, when G > 0)
* neutral point  x_n' = -M_w / Z_w  (where the w-force acts; -N_v / Y_v horizontally)
* critical point x_c' = M_q / (Z_q + m')... written so that G_v = 1 - x_n' / x_c'
* critical speed: below it the stern planes' effect on the steady depth rate reverses.
  With q = 0 in the steady state, heave and pitch balance give
  dz'/d delta_s = -u Z_ds/Z_w - u^3 (M_ds - M_w Z_ds / Z_w) r3 / (W BG) (dimensional r2, r3
  factors folded in), which changes sign at
  u_crit^2 = -(Z_ds' / Z_w') W BG / ((rho/2) L^3 (M_ds' - M_w' Z_ds' / Z_w')).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Mode:
    """One eigenvalue with its time constant, natural frequency, damping and main states."""

    eigenvalue: complex
    time_constant: float     # s, 1 / |Re|  (inf for a zero eigenvalue)
    natural_frequency: float # rad/s, |lambda|
    damping: float           # -Re / |lambda|
    states: tuple[str, ...]  # the states with the largest (scaled) eigenvector entries

    @property
    def stable(self) -> bool:
        return self.eigenvalue.real < 0

    @property
    def verdict(self) -> str:
        """'stable', 'neutral' (zero real part, e.g. position states) or 'UNSTABLE'."""
        if math.isinf(self.time_constant):
            return "neutral"
        return "stable" if self.stable else "UNSTABLE"

    def describe(self) -> str:
        lam = self.eigenvalue
        part = f"{lam.real:+.4f}" + (f" {lam.imag:+.4f}j" if abs(lam.imag) > 1e-12 else "")
        tc = "inf" if math.isinf(self.time_constant) else f"{self.time_constant:.1f}"
        return (f"{part:>24}  T {tc:>7} s  wn {self.natural_frequency:.4f} rad/s  "
                f"zeta {self.damping:+.3f}  {self.verdict:<8}  "
                f"({', '.join(self.states)})")


def modes(lin, scales: dict | None = None, tol: float = 1e-9) -> list[Mode]:
    """Modes of a LinearModel, one per eigenvalue (conjugate pairs listed once).

    ``scales`` (state name -> typical size) normalises the eigenvectors before naming the
    dominant states; by default velocities 1 m/s, rates 0.01 rad/s, angles 0.1 rad, depth 10 m
    (x and y, which only integrate the motion, get 10 km so they name only their own modes).
    """
    default = {"u": 1.0, "v": 1.0, "w": 1.0, "p": 0.01, "q": 0.01, "r": 0.01, "x": 1e4, "y": 1e4,
               "z": 10.0, "phi": 0.1, "theta": 0.1, "psi": 0.1}   # x, y only integrate: name them last
    scales = {**default, **(scales or {})}
    names = lin.states
    w, V = np.linalg.eig(np.asarray(lin.A))
    out = []
    for k in np.argsort(w.real):
        lam = complex(w[k])
        if lam.imag < -tol:
            continue
        mag = abs(lam)
        vec = np.abs(V[:, k]) / np.array([scales[n] for n in names])
        main = tuple(names[i] for i in np.argsort(-vec)[:2] if vec[i] > 0.2 * vec.max())
        out.append(Mode(eigenvalue=lam, time_constant=math.inf if abs(lam.real) < tol else 1 / abs(lam.real),
                        natural_frequency=mag, damping=(-lam.real / mag) if mag > tol else 0.0, states=main))
    return out


@dataclass(frozen=True)
class StabilityIndices:
    """Stability indices and neutral points (primed; positions as fractions of L, forward +)."""

    G_v: float
    G_h: float
    neutral_point_vertical: float
    neutral_point_horizontal: float
    critical_point_vertical: float
    critical_point_horizontal: float


def stability_indices(boat) -> StabilityIndices:
    """G_v, G_h and the neutral and critical points from the boat's primed coefficients."""
    c = boat.coefficients
    mp = boat.m_prime

    def ratio(a, b):
        return a / b if b != 0 else math.nan

    G_v = 1 - ratio(c["M_w"] * (c["Z_q"] + mp), c["Z_w"] * c["M_q"])
    G_h = 1 - ratio(c["N_v"] * (c["Y_r"] - mp), c["Y_v"] * c["N_r"])
    return StabilityIndices(
        G_v=G_v, G_h=G_h,
        neutral_point_vertical=-ratio(c["M_w"], c["Z_w"]),
        neutral_point_horizontal=ratio(c["N_v"], c["Y_v"]),
        critical_point_vertical=-ratio(c["M_q"], c["Z_q"] + mp),
        critical_point_horizontal=ratio(c["N_r"], c["Y_r"] - mp),
    )


def critical_speed(boat, plane: str = "delta_s") -> float:
    """Speed [m/s] below which a plane's effect on the steady depth rate reverses.

    ``plane`` is 'delta_s' (stern planes) or 'delta_b' (bow/sail planes). Returns nan when
    there is no reversal (no BG, or no such plane), and 0 if the effect never reverses.
    """
    c = boat.coefficients
    key = {"delta_s": "ds", "delta_b": "db"}[plane]
    Zd, Md = c[f"Z_{key}"], c[f"M_{key}"]
    WBG = boat.mass.W * boat.mass.z_G - boat.mass.B * boat.mass.z_B
    if Zd == 0 or c["Z_w"] == 0 or WBG <= 0:
        return math.nan
    r3 = 0.5 * boat.rho * boat.L ** 3
    denom = r3 * (Md - c["M_w"] * Zd / c["Z_w"])
    u2 = -(Zd / c["Z_w"]) * WBG / denom if denom != 0 else math.nan
    return math.sqrt(u2) if u2 > 0 else 0.0


def steady_depth_rate_gain(lin, plane: str = "delta_s") -> float:
    """Steady-state depth rate [m/s per rad] of a plane step, from the vertical linear model.

    Solves the steady state of (w, q, theta) with q = 0 allowed to settle and returns
    dz/dt = w cos(theta0) - u sin(theta0) linearised, i.e. C_zdot x_ss.
    """
    vert = lin.vertical()
    S = vert.states
    keep = [S.index(n) for n in ("w", "q", "theta")]
    A = np.asarray(vert.A)[np.ix_(keep, keep)]
    B = np.asarray(vert.B)[keep, vert.inputs.index(plane)]
    x_ss = np.linalg.solve(A, -B)
    zdot_row = np.asarray(vert.A)[S.index("z"), keep]
    return float(zdot_row @ x_ss)


def controllability_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """[B, A B, ..., A^(n-1) B], (n, n m), built by repeated products (as ``control.ctrb``)."""
    blocks = [np.asarray(B, dtype=float)]
    for _ in range(A.shape[0] - 1):
        blocks.append(A @ blocks[-1])
    return np.hstack(blocks)


def observability_matrix(A: np.ndarray, C: np.ndarray) -> np.ndarray:
    """[C; C A; ...; C A^(n-1)], (n p, n), built by repeated products (as ``control.obsv``)."""
    blocks = [np.asarray(C, dtype=float)]
    for _ in range(A.shape[0] - 1):
        blocks.append(blocks[-1] @ A)
    return np.vstack(blocks)


@dataclass(frozen=True)
class DepthLoopStructure:
    """Controllability from the planes and observability from the sensors (vertical plane)."""

    controllable_rank: int
    observable_rank: int
    n_states: int
    sensors: tuple[str, ...]
    inputs: tuple[str, ...]
    controllability_sv_min: float   # smallest singular value of the scaled controllability matrix
    observability_sv_min: float


def depth_loop_structure(lin, sensors=("depth_gauge", "pitch", "q"),
                         inputs=("delta_s", "delta_b")) -> DepthLoopStructure:
    """Ranks of the vertical-plane controllability (planes) and observability (sensors) matrices."""
    vert = lin.vertical()
    S, I, O = vert.states, vert.inputs, vert.outputs
    A = np.asarray(vert.A)
    B = np.asarray(vert.B)[:, [I.index(n) for n in inputs]]
    C = np.asarray(vert.C)[[O.index(n) for n in sensors], :]
    Wc = controllability_matrix(A, B)
    Wo = observability_matrix(A, C)
    n = len(S)

    def rank_and_sv(M):
        sv = np.linalg.svd(M / np.abs(M).max(), compute_uv=False)
        return int(np.sum(sv > 1e-10)), float(sv[n - 1]) if len(sv) >= n else 0.0

    rc, svc = rank_and_sv(Wc)
    ro, svo = rank_and_sv(Wo)
    return DepthLoopStructure(controllable_rank=rc, observable_rank=ro, n_states=n,
                              sensors=tuple(sensors), inputs=tuple(inputs),
                              controllability_sv_min=svc, observability_sv_min=svo)
