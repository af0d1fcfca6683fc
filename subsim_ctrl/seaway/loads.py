"""Wave loads on the hull by strip theory: first order and the second-order suction.

What is included, per unit length at body station xi (sectional area S, 2-D
added mass m_a = rho S for circular sections, the undisturbed Airy field
evaluated at the section's earth position at time t, so the encounter
frequency comes out of the motion):

* Froude-Krylov plus G. I. Taylor diffraction: (rho S + m_a) a_wave across the
  hull, rho S a_wave along it;
* the slender-body end term -U v_wave dm_a/dxi (it acts only where the section
  changes, i.e. on the tapered ends: Munk-type wave lift and moment);
* wave-induced incidence on the planes, rudder and sail: lift
  (rho/2) U S a_L v_wave, with v_wave the wave velocity across the surface;
* second order (suction): (rho S + m_a) (u . grad) w of the summed linear field,
  giving the mean, the slowly varying (wave-group) and the sum-frequency
  vertical force and its pitch moment.

What is not included, because the manoeuvring coefficients already carry it:
radiation (the -m_a w_body added-mass and damping terms of the body's own
motion: Z_wdot, Z_w, M_q, ...). The hull's viscous cross-flow response to wave
velocity and any calm-water free-surface (depth-dependent) force are also left
out; the latter belongs in depth-dependent coefficients.

Stations are resampled to ``N_STATIONS`` equal strips from stern to bow; along
them the complex phasor e^{-k d + i theta} of each component is a geometric
sequence, so each component costs two complex exponentials per boat and then
one complex multiply per station.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from ..layout import N_FORCES, N_STATES
from .trig import exp, sincos

N_STATIONS = 16
#: Components attenuated below e^-ATTENUATION_CUTOFF (1e-6 of their amplitude) at the hull are left out.
ATTENUATION_CUTOFF = 14.0
#: Appendage kinds: 0 = horizontal surface (lift along body z), 1 = vertical (along body y).
_HORIZONTAL, _VERTICAL = 0, 1


@dataclass(frozen=True, eq=False)
class HullStrips:
    """Equal strips of the hull for the wave loads (SI).

    xi0 [m] first station (stern), dxi [m] spacing, S (n,) area [m^2], m_a (n,) added mass
    per length [kg/m], dm_a (n,) its derivative along xi [kg/m^2]. Appendages: (n_app, 5)
    rows (station index, kind, 0.5 rho S a_L [kg/m], x [m], z [m]).
    """

    xi0: float
    dxi: float
    S: np.ndarray
    m_a: np.ndarray
    dm_a: np.ndarray
    rho: float
    appendages: np.ndarray
    appendage_dz: np.ndarray   # (n_app,) height of each appendage above the axis [m] (-z)


def hull_strips(boat, n_stations: int = N_STATIONS) -> HullStrips:
    """Resample the boat's sections to equal strips and tabulate its appendages."""
    x, r = boat.geometry.sections
    order = np.argsort(x)
    xs, area = x[order], math.pi * r[order] ** 2
    lo, hi = float(xs[0]), float(xs[-1])
    dxi = (hi - lo) / n_stations
    xi = lo + (np.arange(n_stations) + 0.5) * dxi
    S = np.interp(xi, xs, area)
    m_a = boat.rho * S                                   # circular sections: C_a = 1
    dm_a = np.gradient(m_a, dxi)
    rows, dz = [], []
    geo = boat.geometry
    for part, kind in ((geo.stern_planes, _HORIZONTAL), (geo.bow_planes, _HORIZONTAL),
                       (geo.rudder, _VERTICAL), (geo.sail, _VERTICAL)):
        if part is None or part.area <= 0:
            continue
        j = int(np.clip(round((part.x - lo) / dxi - 0.5), 0, n_stations - 1))
        rows.append((j, kind, 0.5 * boat.rho * part.area * part.lift_slope, part.x, part.z))
        dz.append(-part.z)
    apps = np.array(rows, dtype=float).reshape(-1, 5)
    return HullStrips(xi0=float(xi[0]), dxi=dxi, S=S, m_a=m_a, dm_a=dm_a, rho=boat.rho,
                      appendages=apps, appendage_dz=np.array(dz, dtype=float))


_FASTMATH = {"contract", "nsz"}     # no "reassoc": see _boat_loads



@numba.njit(cache=True, fastmath=_FASTMATH)
def _boat_loads(t, xb, amp, omega, k, cosd, sind, phase, xi0, dxi, S, m_a, dm_a, rho,
                apps, app_fac, aw, awc, aws, aw2c, aw2s, aw2, awkc, awks, awk, out1, out2):
    """Strip-theory wave loads of one boat in state xb (12,); writes out1, out2 (6,).

    Component arrays (m,) and their products (aw = a w, awc = a w cos(chi), ...); S, m_a,
    dm_a (n_st,); apps (n_app, 5); app_fac (n_app, m) = e^{k dz} for each appendage height.
    Sums run in component order (fastmath allows FMA contraction but not reassociation), so a
    boat's loads are bit-identical whether the kernel was compiled in this process or loaded
    from numba's cache: with reassociated (vectorised) sums the last bits differed between the
    two, and a campaign case gave a different number on a Dask worker. NaN and infinity
    propagate to the simulator's finiteness check.
    """
    n_st = S.shape[0]
    n_app = apps.shape[0]
    U = abs(xb[0])
    X0 = xb[6]
    Y0 = xb[7]
    Z0 = xb[8]
    sph, cph = math.sin(xb[9]), math.cos(xb[9])
    sth, cth = math.sin(xb[10]), math.cos(xb[10])
    sps, cps = math.sin(xb[11]), math.cos(xb[11])
    # body -> earth rotation, rows = earth axes
    R00 = cps * cth
    R01 = cps * sth * sph - sps * cph
    R02 = cps * sth * cph + sps * sph
    R10 = sps * cth
    R11 = sps * sth * sph + cps * cph
    R12 = sps * sth * cph - cps * sph
    R20 = -sth
    R21 = cth * sph
    R22 = cth * cph
    # Components are in ascending frequency (and wavenumber). Those whose attenuation at the
    # shallowest point of the hull and appendages is below e^-ATTENUATION_CUTOFF add nothing:
    # stop the sums there.
    reach = max(abs(xi0), abs(xi0 + (n_st - 1) * dxi)) * abs(sth)
    for a in range(n_app):
        reach = max(reach, -apps[a, 4])
    shallowest = Z0 - reach
    m = amp.shape[0]
    if shallowest > 0.0:
        while m > 0 and k[m - 1] * shallowest > ATTENUATION_CUTOFF:
            m -= 1
    # phasor e^{-k d + i theta} at the first station and its ratio between stations
    pr = np.empty(m)
    pi = np.empty(m)
    sr = np.empty(m)
    si = np.empty(m)
    for i in range(m):
        ki = k[i]
        horiz = cosd[i] * R00 + sind[i] * R10       # wave direction . body x axis
        rate_re = -ki * R20                         # d(-k depth)/d xi = k sin(theta)
        rate_im = ki * horiz
        mag = exp(-ki * Z0 + xi0 * rate_re)
        arg = ki * (X0 * cosd[i] + Y0 * sind[i]) - omega[i] * t + phase[i] + xi0 * rate_im
        sa, ca = sincos(arg)
        pr[i] = mag * ca
        pi[i] = mag * sa
        smag = exp(dxi * rate_re)
        ss, cs = sincos(dxi * rate_im)
        sr[i] = smag * cs
        si[i] = smag * ss
    F1 = np.zeros(6)
    F2 = np.zeros(6)
    app_v = np.zeros((n_app, 3))  # earth vx vy w_up at each appendage
    for j in range(n_st):
        vx = 0.0
        vy = 0.0
        wu = 0.0
        ax = 0.0
        ay = 0.0
        au = 0.0
        gx = 0.0
        gy = 0.0
        gz = 0.0
        for i in range(m):
            c = pr[i]
            s = pi[i]
            vx += awc[i] * c
            vy += aws[i] * c
            wu += aw[i] * s
            ax += aw2c[i] * s
            ay += aw2s[i] * s
            au -= aw2[i] * c
            gx += awkc[i] * c
            gy += awks[i] * c
            gz += awk[i] * s
        for a in range(n_app):
            if int(apps[a, 0]) == j:
                for i in range(m):
                    f = app_fac[a, i]
                    app_v[a, 0] += awc[i] * pr[i] * f
                    app_v[a, 1] += aws[i] * pr[i] * f
                    app_v[a, 2] += aw[i] * pi[i] * f
        for i in range(m):
            c = pr[i] * sr[i] - pi[i] * si[i]
            pi[i] = pr[i] * si[i] + pi[i] * sr[i]
            pr[i] = c
        xi = xi0 + j * dxi
        # earth vectors (down positive) -> body: v_b = R^T v_e
        vz = -wu
        az = -au
        vby = R01 * vx + R11 * vy + R21 * vz
        vbz = R02 * vx + R12 * vy + R22 * vz
        abx = R00 * ax + R10 * ay + R20 * az
        aby = R01 * ax + R11 * ay + R21 * az
        abz = R02 * ax + R12 * ay + R22 * az
        mass = rho * S[j] + m_a[j]
        dFx = rho * S[j] * abx
        dFy = mass * aby - U * vby * dm_a[j]
        dFz = mass * abz - U * vbz * dm_a[j]
        F1[0] += dFx * dxi
        F1[1] += dFy * dxi
        F1[2] += dFz * dxi
        F1[4] -= xi * dFz * dxi
        F1[5] += xi * dFy * dxi
        conv_up = vx * gx + vy * gy + wu * gz          # (u . grad) w_up
        # earth (0, 0, -conv_up) in body axes
        c2y = -conv_up * R21
        c2z = -conv_up * R22
        F2[0] += rho * S[j] * (-conv_up * R20) * dxi
        F2[1] += mass * c2y * dxi
        F2[2] += mass * c2z * dxi
        F2[4] -= xi * mass * c2z * dxi
        F2[5] += xi * mass * c2y * dxi
    for a in range(n_app):
        vx, vy, vz = app_v[a, 0], app_v[a, 1], -app_v[a, 2]
        gain = apps[a, 2] * U
        xa = apps[a, 3]
        za = apps[a, 4]
        if apps[a, 1] == 0:          # horizontal surface: lift along body z
            dZ = gain * (R02 * vx + R12 * vy + R22 * vz)
            F1[2] += dZ
            F1[4] -= xa * dZ
        else:                        # vertical surface: lift along body y
            dY = gain * (R01 * vx + R11 * vy + R21 * vz)
            F1[1] += dY
            F1[3] -= za * dY
            F1[5] += xa * dY
    for c in range(6):
        out1[c] = F1[c]
        out2[c] = F2[c]


def _products(amp, omega, k, cosd, sind):
    aw = amp * omega
    awc = aw * cosd
    aws = aw * sind
    return (aw, awc, aws, awc * omega, aws * omega, aw * omega, awc * k, aws * k, aw * k)


@numba.njit(cache=True)
def _wave_loads_serial(t, x, amp, omega, k, cosd, sind, phase, xi0, dxi, S, m_a, dm_a, rho,
                       apps, app_fac, prods, out1, out2):
    """One boat after another (no thread start-up cost: the single-boat path)."""
    aw, awc, aws, aw2c, aw2s, aw2, awkc, awks, awk = prods
    for b in range(x.shape[0]):
        _boat_loads(t, x[b], amp, omega, k, cosd, sind, phase, xi0, dxi, S, m_a, dm_a, rho, apps,
                    app_fac, aw, awc, aws, aw2c, aw2s, aw2, awkc, awks, awk, out1[b], out2[b])


@numba.njit(parallel=True, cache=True)
def _wave_loads_parallel(t, x, amp, omega, k, cosd, sind, phase, xi0, dxi, S, m_a, dm_a, rho,
                         apps, app_fac, prods, out1, out2):
    """The batch over all cores."""
    aw, awc, aws, aw2c, aw2s, aw2, awkc, awks, awk = prods
    for b in numba.prange(x.shape[0]):
        _boat_loads(t, x[b], amp, omega, k, cosd, sind, phase, xi0, dxi, S, m_a, dm_a, rho, apps,
                    app_fac, aw, awc, aws, aw2c, aw2s, aw2, awkc, awks, awk, out1[b], out2[b])


#: Batches at least this large use all cores.
PARALLEL_BATCH = 8


class WaveLoads:
    """Wave loads of one seaway on one boat, with the strip tables built once.

    Call with (t, x) for states x (..., 12); returns (first_order, second_order), each
    (..., 6) [N, N m] in body axes about the reference point.
    """

    def __init__(self, seaway, boat, n_stations: int = N_STATIONS):
        self.seaway = seaway
        self.strips = hull_strips(boat, n_stations)
        sw = seaway
        self._comp = (np.ascontiguousarray(sw.amplitude), np.ascontiguousarray(sw.omega),
                      np.ascontiguousarray(sw.k), np.cos(sw.direction), np.sin(sw.direction),
                      np.ascontiguousarray(sw.phase))
        self._app_fac = np.exp(np.outer(self.strips.appendage_dz, sw.k)).reshape(
            len(self.strips.appendage_dz), len(sw.k))
        self._prods = _products(*self._comp[:5])

    def along_track(self, t: np.ndarray, speed: float, depth: float) -> tuple[np.ndarray, np.ndarray]:
        """(first order, second order) loads (n, 6) at times t (n,) [s] on a boat running straight
        at ``speed`` [m/s] and ``depth`` [m] on the seaway's boat heading, from the origin."""
        psi = self.seaway.boat_heading
        x = np.zeros((len(t), N_STATES))
        x[:, 0] = speed
        x[:, 6] = speed * t * math.cos(psi)
        x[:, 7] = speed * t * math.sin(psi)
        x[:, 8] = depth
        x[:, 11] = psi
        first = np.empty((len(t), N_FORCES))
        second = np.empty((len(t), N_FORCES))
        for i, ti in enumerate(t):
            self(ti, x[i], first[i:i + 1], second[i:i + 1])
        return first, second

    def __call__(self, t: float, x, out1: np.ndarray | None = None, out2: np.ndarray | None = None):
        x = np.asarray(x, dtype=float)
        shape = x.shape[:-1]
        n = math.prod(shape)
        xb = np.ascontiguousarray(x.reshape(n, N_STATES))
        out1 = np.empty((n, N_FORCES)) if out1 is None else out1
        out2 = np.empty((n, N_FORCES)) if out2 is None else out2
        st = self.strips
        kernel = _wave_loads_parallel if n >= PARALLEL_BATCH else _wave_loads_serial
        kernel(float(t), xb, *self._comp, st.xi0, st.dxi, st.S, st.m_a, st.dm_a, st.rho,
               st.appendages, self._app_fac, self._prods, out1, out2)
        return out1.reshape(shape + (N_FORCES,)), out2.reshape(shape + (N_FORCES,))


@numba.njit(parallel=True, cache=True)
def _wave_loads_stacked(t, x, amp, omega, k, cosd, sind, phase, xi0, dxi, S, m_a, dm_a, rho,
                        apps, app_fac, aw, awc, aws, aw2c, aw2s, aw2, awkc, awks, awk, out1, out2):
    """Each boat in its own seaway: component arrays (n, m), app_fac (n, n_app, m)."""
    for b in numba.prange(x.shape[0]):
        _boat_loads(t, x[b], amp[b], omega[b], k[b], cosd[b], sind[b], phase[b], xi0, dxi, S, m_a, dm_a,
                    rho, apps, app_fac[b], aw[b], awc[b], aws[b], aw2c[b], aw2s[b], aw2[b], awkc[b], awks[b],
                    awk[b], out1[b], out2[b])


@numba.njit(parallel=True, cache=True, fastmath=_FASTMATH)
def _heads_stacked(t, x, y, d, amp, k, kx, ky, omega, phase, second_order, out):
    """Pressure head at one point per boat (x, y, d (n,)), each boat its own components (n, m).

    With d = 0 and second_order False this is the surface elevation."""
    for b in numba.prange(x.shape[0]):
        s = 0.0
        db = max(d[b], 0.0)
        for i in range(amp.shape[1]):
            if k[b, i] * db > ATTENUATION_CUTOFF:      # ascending wavenumbers: the rest add nothing
                break
            e = exp(-k[b, i] * db) if db > 0.0 else 1.0
            s += amp[b, i] * e * sincos(kx[b, i] * x[b] + ky[b, i] * y[b] - omega[b, i] * t + phase[b, i])[1]
            if second_order:
                s -= 0.5 * amp[b, i] * amp[b, i] * k[b, i] * e * e
        out[b] = s


class StackedSeaways:
    """One seaway per boat of a batch (same component count): wave loads and point heads.

    All seaways must have the same number of components; calm members have zero amplitudes.
    """

    def __init__(self, seaways, boat, n_stations: int = N_STATIONS):
        m = max(s.n_components for s in seaways)
        if any(s.n_components not in (0, m) for s in seaways):
            raise ValueError("stacked seaways need the same number of components (or calm)")

        def col(attr):
            return np.ascontiguousarray(np.stack([getattr(s, attr) if s.n_components else np.zeros(m)
                                                  for s in seaways]))

        self.n = len(seaways)
        self.amp, self.omega, self.k, self.phase = col("amplitude"), col("omega"), col("k"), col("phase")
        direction = col("direction")
        self.cosd, self.sind = np.cos(direction), np.sin(direction)
        self.kx, self.ky = self.k * self.cosd, self.k * self.sind
        self.strips = hull_strips(boat, n_stations)
        self.app_fac = np.ascontiguousarray(np.exp(self.strips.appendage_dz[None, :, None] * self.k[:, None, :]))
        self.prods = _products(self.amp, self.omega, self.k, self.cosd, self.sind)

    def loads(self, t: float, x: np.ndarray, out1: np.ndarray, out2: np.ndarray) -> None:
        """First-order loads and suction (n, 6) for states x (n, 12)."""
        st = self.strips
        _wave_loads_stacked(float(t), x, self.amp, self.omega, self.k, self.cosd, self.sind, self.phase,
                            st.xi0, st.dxi, st.S, st.m_a, st.dm_a, st.rho, st.appendages, self.app_fac,
                            *self.prods, out1, out2)

    def heads(self, t: float, north, east, depth, second_order: bool = False) -> np.ndarray:
        """Pressure head (or, at depth 0, elevation) [m] at one point per boat (n,)."""
        out = np.empty(self.n)
        _heads_stacked(float(t), np.ascontiguousarray(north, dtype=float), np.ascontiguousarray(east, dtype=float),
                       np.ascontiguousarray(depth, dtype=float), self.amp, self.k, self.kx, self.ky, self.omega,
                       self.phase, bool(second_order), out)
        return out
