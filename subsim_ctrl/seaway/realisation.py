"""A realised random seaway: the sum of Airy components, and its kinematics.

Deep-water linear (Airy) waves, earth axes x north, y east, z down (depth d >= 0):

    eta(x, y, t) = sum_i a_i cos(theta_i),  theta_i = k_i (x cos chi_i + y sin chi_i) - w_i t + phi_i
    horizontal velocity (along chi_i)  a_i w_i e^{-k_i d} cos(theta_i)
    vertical velocity (up)             a_i w_i e^{-k_i d} sin(theta_i)
    dynamic pressure head p_d / rho g  a_i e^{-k_i d} cos(theta_i)

with k_i = w_i^2 / g, a_i = sqrt(2 S(w_i) dw), phases uniform on [0, 2 pi) and one
random frequency inside each of the equal bins, so the record never repeats.
chi_i is the direction the component travels toward, clockwise from north.

Encounter headings: ``heading_deg`` beta is relative to the boat's heading psi0:
chi = psi0 + beta, so 180 is head seas, 0 following seas and 90 waves travelling
toward the boat's starboard side (coming from port).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from ..errors import ScenarioError
from . import spectra
from .seastates import sea_state
from .loads import LANES, lane_row_total
from .trig import exp, sincos

DEFAULT_COMPONENTS = 300
#: Frequency band as multiples of the peak frequency.
DEFAULT_BAND = (0.5, 5.0)
#: Record length [s] that DEFAULT_COMPONENTS equal bins cover without quasi-repetition: a
#: longer ``duration`` scales the component count in proportion. With 300 components
#: (sea state 5) the sample autocorrelation of a 3 h record reaches 0.21-0.27 at lags of
#: 10-60 min; scaled to 1,500 it stays at 0.09-0.10, the level of the Gaussian process
#: itself over 3 h (tests/seaway/test_realisation.py).
SECONDS_PER_DEFAULT_COMPONENTS = 2160.0
MAX_COMPONENTS = 5000


def components_for_duration(duration: float, n_components: int = DEFAULT_COMPONENTS) -> int:
    """Component count for a record of ``duration`` [s]: n_components up to
    SECONDS_PER_DEFAULT_COMPONENTS, then in proportion (at most MAX_COMPONENTS)."""
    scaled = math.ceil(n_components * duration / SECONDS_PER_DEFAULT_COMPONENTS)
    return int(min(max(n_components, scaled), MAX_COMPONENTS))


def _read_only(a) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.flags.writeable = False
    return a


@numba.njit(cache=True, fastmath={"contract", "nsz"})
def _point_head(t, x, y, d, amp, k, kx, ky, omega, phase, second_order):
    """Pressure head [m] at one point: first order, plus the mean second order if asked."""
    s = 0.0
    d = max(d, 0.0)
    for i in range(amp.shape[0]):
        e = math.exp(-k[i] * d)
        s += amp[i] * e * sincos(kx[i] * x + ky[i] * y - omega[i] * t + phase[i])[1]
        if second_order:
            s -= 0.5 * amp[i] * amp[i] * k[i] * e * e
    return s


@numba.njit(cache=True, fastmath={"contract", "nsz"})
def _series(t, x, y, d, weights, kx, ky, k, omega, phase, use_sin, out):
    """out[j] = sum_i weights_i e^{-k_i d_j} f(theta_ij), f = cos or sin, at points j (flat arrays).

    The components are summed in the wave loads' fixed lane order (``loads.LANES`` partial sums,
    each in component order, added in lane order; the last m mod LANES components one by one
    after them), so the vectorised sine, cosine and exponential of ``trig`` take several
    components at a time and the result does not depend on how the loop was compiled.
    """
    m = weights.shape[0]
    whole = m - m % LANES
    lanes = np.empty(LANES)
    for j in range(x.shape[0]):
        xj, yj, tj = x[j], y[j], t[j]
        dj = max(d[j], 0.0)
        for ln in range(LANES):
            lanes[ln] = 0.0
        for ib in range(0, whole, LANES):
            for ln in range(LANES):
                i = ib + ln
                sn, cs = sincos(kx[i] * xj + ky[i] * yj - omega[i] * tj + phase[i])
                lanes[ln] += weights[i] * exp(-k[i] * dj) * (sn if use_sin else cs)
        s = lane_row_total(lanes, 0)
        for i in range(whole, m):
            sn, cs = sincos(kx[i] * xj + ky[i] * yj - omega[i] * tj + phase[i])
            s += weights[i] * exp(-k[i] * dj) * (sn if use_sin else cs)
        out[j] = s


def _cos2_directions(rng: np.random.Generator, n: int) -> np.ndarray:
    """n directions from the cos^2 spreading function M(mu) = (2/pi) cos^2(mu), |mu| <= pi/2."""
    mu = np.linspace(-math.pi / 2, math.pi / 2, 2001)
    cdf = (mu + math.pi / 2 + 0.5 * np.sin(2 * mu)) / math.pi
    return np.interp(rng.uniform(0.0, 1.0, n), cdf, mu)


@dataclass(frozen=True, eq=False)
class Seaway:
    """A realised seaway (parameters only: evaluate it at any t and position).

    Attributes
    ----------
    amplitude, omega, k, direction, phase : (n,) ndarrays
        Component amplitude [m], frequency [rad/s], wavenumber [1/m], travel direction
        chi [rad, clockwise from north] and phase [rad].
    Hs, Tp : float
        Target significant height [m] and peak period [s].
    kind : str
        Spectrum name.
    seed : int or None
        Seed of the generator that drew frequencies, phases and directions.
    heading : float
        Encounter heading beta [rad] relative to ``boat_heading``.
    """

    amplitude: np.ndarray = field(repr=False)
    omega: np.ndarray = field(repr=False)
    k: np.ndarray = field(repr=False)
    direction: np.ndarray = field(repr=False)
    phase: np.ndarray = field(repr=False)
    Hs: float = 0.0
    Tp: float = 0.0
    kind: str = "bretschneider"
    gamma: float | None = None
    seed: int | None = None
    heading: float = math.pi
    boat_heading: float = 0.0
    spreading: bool = False
    sea_state_number: int | None = None
    g: float = spectra.G

    # --- constructors ---------------------------------------------------------------------
    @classmethod
    def from_spectrum(cls, Hs: float, Tp: float, kind: str = "bretschneider", gamma: float | None = None,
                      heading_deg: float = 180.0, seed: int | None = 0,
                      n_components: int = DEFAULT_COMPONENTS, spreading: bool = False,
                      boat_heading_deg: float = 0.0, band: tuple[float, float] = DEFAULT_BAND,
                      period: str = "modal", sea_state_number: int | None = None,
                      duration: float | None = None) -> "Seaway":
        """Realise a spectrum given Hs [m] and Tp [s] (see :mod:`.spectra` for ``kind``).

        ``period`` applies to the ITTC form (Tp is then the modal, mean or zero-crossing period).
        ``duration`` [s], when given, is the record length the realisation must cover without
        quasi-repetition: the component count rises with it (:func:`components_for_duration`);
        None keeps ``n_components`` (the same realisation as before for the same seed).
        """
        if duration is not None:
            if not (math.isfinite(duration) and duration > 0):
                raise ScenarioError(f"duration must be a positive number of seconds, got {duration!r}")
            n_components = components_for_duration(duration, n_components)
        if not (Hs >= 0 and Tp > 0):
            raise ScenarioError(f"need Hs >= 0 and Tp > 0, got Hs={Hs}, Tp={Tp}")
        if not 1 <= n_components <= MAX_COMPONENTS:
            raise ScenarioError(f"n_components must be 1 to {MAX_COMPONENTS}, got {n_components}")
        rng = np.random.default_rng(seed)
        wp = 2 * math.pi / Tp
        lo, hi = band[0] * wp, band[1] * wp
        dw = (hi - lo) / n_components
        omega = lo + (np.arange(n_components) + rng.uniform(0.0, 1.0, n_components)) * dw
        S = spectra.spectrum(kind, omega, Hs, Tp, gamma, period)
        amplitude = np.sqrt(2.0 * S * dw)
        phase = rng.uniform(0.0, 2 * math.pi, n_components)
        beta = math.radians(heading_deg)
        mean_dir = math.radians(boat_heading_deg) + beta
        spread = _cos2_directions(rng, n_components) if spreading else np.zeros(n_components)
        g = spectra.G
        return cls(amplitude=_read_only(amplitude), omega=_read_only(omega),
                   k=_read_only(omega ** 2 / g), direction=_read_only(mean_dir + spread),
                   phase=_read_only(phase), Hs=Hs, Tp=Tp, kind=kind, gamma=gamma, seed=seed,
                   heading=beta, boat_heading=math.radians(boat_heading_deg), spreading=spreading,
                   sea_state_number=sea_state_number)

    @classmethod
    def from_sea_state(cls, number: int, heading_deg: float = 180.0, seed: int | None = 0,
                       kind: str = "bretschneider", ocean: str = "north_atlantic", **kwargs) -> "Seaway":
        """Realise the NATO / Bales sea state ``number`` (mean Hs, most probable Tp)."""
        row = sea_state(number, ocean)
        return cls.from_spectrum(row.Hs, row.Tp, kind=kind, heading_deg=heading_deg, seed=seed,
                                 sea_state_number=number, **kwargs)

    @classmethod
    def regular(cls, amplitude: float, period: float | None = None, wavelength: float | None = None,
                heading_deg: float = 180.0, phase: float = 0.0, boat_heading_deg: float = 0.0) -> "Seaway":
        """A single regular wave of ``amplitude`` [m] and ``period`` [s] or ``wavelength`` [m]."""
        if (period is None) == (wavelength is None):
            raise ScenarioError("give exactly one of period and wavelength")
        g = spectra.G
        k = 2 * math.pi / wavelength if wavelength is not None else (2 * math.pi / period) ** 2 / g
        omega = math.sqrt(g * k)
        chi = math.radians(boat_heading_deg + heading_deg)
        return cls(amplitude=_read_only([amplitude]), omega=_read_only([omega]), k=_read_only([k]),
                   direction=_read_only([chi]), phase=_read_only([phase]), Hs=4 * amplitude / math.sqrt(2),
                   Tp=2 * math.pi / omega, kind="regular", seed=None, heading=math.radians(heading_deg),
                   boat_heading=math.radians(boat_heading_deg))

    @classmethod
    def calm(cls) -> "Seaway":
        """No waves."""
        empty = _read_only(np.zeros(0))
        return cls(amplitude=empty, omega=empty, k=empty, direction=empty, phase=empty, kind="calm")

    # --- evaluation ----------------------------------------------------------------------
    @property
    def n_components(self) -> int:
        return len(self.omega)

    def _sum(self, weights, t, x, y, depth=None, fn=np.cos):
        """sum_i weights_i e^{-k_i d} fn(theta_i) at the broadcast points (compiled loop)."""
        arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in
                                       ((t, x, y, 0.0) if depth is None else (t, x, y, depth))))
        shape = arrays[0].shape
        flat = [np.array(a).reshape(-1) for a in arrays]      # fresh writable copies: one kernel signature
        out = np.empty(flat[0].size)
        kx, ky = self._kxy
        _series(flat[0], flat[1], flat[2], flat[3], np.ascontiguousarray(weights, dtype=float), kx, ky,
                self.k, self.omega, self.phase, fn is np.sin, out)
        return out.reshape(shape)

    def elevation(self, t, x, y) -> np.ndarray:
        """Surface elevation eta [m, up positive] at times t [s] and earth points (x north, y east) [m].

        t, x and y broadcast against each other.
        """
        return self._sum(self.amplitude, t, x, y)

    def pressure_head(self, t, x, y, depth) -> np.ndarray:
        """First-order dynamic pressure head p_d / (rho g) [m] at ``depth`` [m, down positive]."""
        return self._sum(self.amplitude, t, x, y, np.maximum(depth, 0.0))

    def point_head(self, t: float, x: float, y: float, depth: float, second_order: bool = False) -> float:
        """Pressure head [m] at one earth point: first order (plus the mean second order)."""
        if not self.n_components:
            return 0.0
        kx, ky = self._kxy
        return _point_head(float(t), float(x), float(y), float(depth), self.amplitude, self.k, kx, ky,
                           self.omega, self.phase, bool(second_order))

    @property
    def _kxy(self) -> tuple[np.ndarray, np.ndarray]:
        cached = self.__dict__.get("_kxy_cache")
        if cached is None:
            cached = (self.k * np.cos(self.direction), self.k * np.sin(self.direction))
            object.__setattr__(self, "_kxy_cache", cached)
        return cached

    def mean_second_order_head(self, depth) -> np.ndarray:
        """Mean second-order pressure head -sum a^2 k e^{-2kd} / 2 [m] (reads shallower)."""
        d = np.maximum(np.asarray(depth, dtype=float), 0.0)
        return -(0.5 * self.amplitude ** 2 * self.k * np.exp(-2 * np.multiply.outer(d, self.k))).sum(-1)

    def velocity(self, t, x, y, depth) -> np.ndarray:
        """Orbital velocity (..., 3) [m/s] in earth axes (north, east, down)."""
        aw = self.amplitude * self.omega
        d = np.maximum(depth, 0.0)
        hx = self._sum(aw * np.cos(self.direction), t, x, y, d)
        hy = self._sum(aw * np.sin(self.direction), t, x, y, d)
        w_up = self._sum(aw, t, x, y, d, fn=np.sin)
        return np.stack([hx, hy, -w_up], axis=-1)

    def acceleration(self, t, x, y, depth) -> np.ndarray:
        """Local (Eulerian) orbital acceleration (..., 3) [m/s^2], earth axes (north, east, down)."""
        aw2 = self.amplitude * self.omega ** 2
        d = np.maximum(depth, 0.0)
        ax = self._sum(aw2 * np.cos(self.direction), t, x, y, d, fn=np.sin)
        ay = self._sum(aw2 * np.sin(self.direction), t, x, y, d, fn=np.sin)
        a_up = -self._sum(aw2, t, x, y, d)
        return np.stack([ax, ay, -a_up], axis=-1)

    # --- spectral expectations -----------------------------------------------------------
    def attenuation_at_peak(self, depth: float) -> float:
        """e^{-k_p d} for the peak wave (k_p = wp^2 / g)."""
        if self.Tp <= 0:
            return 0.0
        kp = (2 * math.pi / self.Tp) ** 2 / self.g
        return math.exp(-kp * depth)

    def expected_pressure_head_rms(self, depth: float) -> float:
        """RMS of the first-order pressure head at ``depth`` [m]: sqrt(sum a^2 e^{-2kd} / 2)."""
        return float(np.sqrt(0.5 * np.sum(self.amplitude ** 2 * np.exp(-2 * self.k * depth))))

    def mean_suction(self, volume: float, depth: float, rho: float = 1025.0, added_mass_coefficient: float = 1.0) -> float:
        """Closed-form mean vertical force toward the surface [N] on a slender body of ``volume``.

        F = (1 + C_a) rho V g sum k^2 a^2 e^{-2 k h} (seaway-model notes, section 3.2; the
        leading term of Ogilvie 1963 for a circular cylinder). Positive means upward.
        """
        return float((1 + added_mass_coefficient) * rho * volume * self.g *
                     np.sum(self.k ** 2 * self.amplitude ** 2 * np.exp(-2 * self.k * depth)))

    def forcing(self, t: float, x, boat) -> np.ndarray:
        """Wave loads (..., 6) [N, N m] on ``boat`` in state(s) x (..., 12): first order plus suction.

        Convenience path; a simulator builds :class:`~subsim_ctrl.seaway.loads.WaveLoads` once.
        """
        from .loads import WaveLoads

        first, second = WaveLoads(self, boat)(t, x)
        return first + second

    def describe(self) -> str:
        ss = f"sea state {self.sea_state_number}, " if self.sea_state_number is not None else ""
        return (f"{ss}{self.kind}, Hs {self.Hs:.2f} m, Tp {self.Tp:.1f} s, {self.n_components} components, "
                f"heading {math.degrees(self.heading):.0f} deg, seed {self.seed}"
                + (", cos^2 spreading" if self.spreading else ", long-crested"))
