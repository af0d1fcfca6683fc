"""Strip-theory wave loads: closed forms, length cancellation, encounter, suction."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from subsim_ctrl.seaway import Seaway
from subsim_ctrl.seaway.loads import StackedSeaways, WaveLoads

L_CYL, R_CYL, DEPTH = 70.2, 3.65, 15.4


@pytest.fixture(scope="module")
def cylinder(generic):
    """A uniform circular cylinder (BB2-like: L 70.2 m, D 7.3 m) without appendages."""
    geo = dataclasses.replace(generic.geometry, section_x=(L_CYL / 2, -L_CYL / 2),
                              section_radius=(R_CYL, R_CYL), stern_planes=None, bow_planes=None,
                              rudder=None, sail=None)
    return dataclasses.replace(generic, geometry=geo)


def amplitude_of(signal):
    return math.sqrt(2 * np.mean((signal - signal.mean()) ** 2))


def loads_over_a_period(sea, boat, x, n=64):
    loads = WaveLoads(sea, boat)
    T = 2 * math.pi / sea.omega[0]
    out = np.array([loads(t, x)[0] for t in np.arange(n) * T / n])
    return out


def still(depth, heading=0.0):
    x = np.zeros(12)
    x[8] = depth
    x[11] = heading
    return x


@pytest.mark.parametrize("n", [1, 2, 3])
def test_uniform_cylinder_has_no_heave_force_at_wavelengths_L_over_n(cylinder, n):
    sea = Seaway.regular(1.0, wavelength=L_CYL / n, heading_deg=180.0)
    F = loads_over_a_period(sea, cylinder, still(DEPTH))
    ref = 2 * cylinder.rho * math.pi * R_CYL ** 2 * sea.omega[0] ** 2 * math.exp(-sea.k[0] * DEPTH) * L_CYL
    assert amplitude_of(F[:, 2]) < 1e-6 * ref


@pytest.mark.parametrize("wavelength", [100.0, 140.9, 300.0])
def test_uniform_cylinder_head_seas_closed_form(cylinder, wavelength):
    """|Z| = 2 rho S w^2 a e^{-kh} 2|sin(kL/2)|/k, |M| = 2 rho S w^2 a e^{-kh} 2|sin(kL/2)/k^2 - L/2 cos(kL/2)/k|
    (seaway-model notes, section 3.1)."""
    sea = Seaway.regular(1.0, wavelength=wavelength, heading_deg=180.0)
    F = loads_over_a_period(sea, cylinder, still(DEPTH))
    k, w = sea.k[0], sea.omega[0]
    c = 2 * cylinder.rho * math.pi * R_CYL ** 2 * w ** 2 * math.exp(-k * DEPTH)
    Z = c * 2 * abs(math.sin(k * L_CYL / 2)) / k
    M = c * 2 * abs(math.sin(k * L_CYL / 2) / k ** 2 - L_CYL / 2 * math.cos(k * L_CYL / 2) / k)
    assert amplitude_of(F[:, 2]) == pytest.approx(Z, rel=0.01)
    assert amplitude_of(F[:, 4]) == pytest.approx(M, rel=0.01)


def test_bb2_like_cylinder_table(cylinder):
    """seaway-model notes, section 3.1 table (derived): Z 847 kN and M 18.8 MN m per m of amplitude at 140.9 m."""
    sea = Seaway.regular(1.0, wavelength=140.9, heading_deg=180.0)
    F = loads_over_a_period(sea, cylinder, still(DEPTH))
    assert amplitude_of(F[:, 2]) / 1e3 == pytest.approx(847, rel=0.01)
    assert amplitude_of(F[:, 4]) / 1e6 == pytest.approx(18.8, rel=0.01)


def test_beam_seas_have_no_length_cancellation(cylinder):
    sea = Seaway.regular(1.0, wavelength=L_CYL, heading_deg=90.0)
    F = loads_over_a_period(sea, cylinder, still(DEPTH))
    k, w = sea.k[0], sea.omega[0]
    Z = 2 * cylinder.rho * math.pi * R_CYL ** 2 * L_CYL * w ** 2 * math.exp(-k * DEPTH)
    assert amplitude_of(F[:, 2]) == pytest.approx(Z, rel=0.01)
    assert amplitude_of(F[:, 1]) == pytest.approx(Z, rel=0.01)     # and the same sway force


def test_force_under_a_crest_points_down(cylinder):
    sea = Seaway.regular(1.0, wavelength=600.0, heading_deg=180.0)
    f1, _ = WaveLoads(sea, cylinder)(0.0, still(DEPTH))            # crest over the midship at t = 0
    assert f1[2] > 0          # z down: the downward orbital acceleration under a crest


def test_encounter_frequency_comes_out_of_the_motion(cylinder):
    sea = Seaway.regular(1.0, wavelength=150.0, heading_deg=180.0)
    U = 5.0
    loads = WaveLoads(sea, cylinder)
    t = np.arange(0.0, 300.0, 0.1)
    x = np.zeros((len(t), 12))
    x[:, 0] = U
    x[:, 6] = U * t
    x[:, 8] = DEPTH
    Z = np.array([loads(ti, xi)[0][2] for ti, xi in zip(t, x)])
    crossings = np.flatnonzero(np.diff(np.sign(Z)) > 0)
    period = np.mean(np.diff(t[crossings]))
    w_e = sea.omega[0] + sea.k[0] * U           # head seas
    assert period == pytest.approx(2 * math.pi / w_e, rel=0.01)


def test_batch_equals_single_to_the_last_bit(generic):
    """A boat's loads do not depend on the batch: the sums run in an order fixed by the code
    (serial kernel for one boat, the all-cores kernel for eight)."""
    sea = Seaway.from_sea_state(5, seed=1)
    loads = WaveLoads(sea, generic)
    rng = np.random.default_rng(0)
    x = np.zeros((8, 12))
    x[:, 0] = rng.uniform(0, 6, 8)
    x[:, 6:8] = rng.normal(0, 100, (8, 2))
    x[:, 8] = rng.uniform(12, 30, 8)
    x[:, 9:12] = rng.normal(0, 0.1, (8, 3))
    f1, f2 = loads(12.3, x)
    assert np.abs(f1).max() > 1e4                 # a real load, not zeros
    for i in range(8):
        g1, g2 = loads(12.3, x[i])
        np.testing.assert_array_equal(f1[i], g1)
        np.testing.assert_array_equal(f2[i], g2)


def test_stacked_seaways_share_identical_seas_and_match_each_boat_alone(generic):
    """Boats in the same realisation share its tables; every boat gets its own sea's loads and
    heads, whichever other boats are in the batch."""
    seas = [Seaway.from_sea_state(ss, seed=seed, heading_deg=h) for ss, seed, h in
            ((4, 1, 180.0), (5, 2, 90.0), (4, 1, 180.0), (4, 1, 0.0), (5, 2, 90.0))]
    seas += [Seaway.from_sea_state(4, seed=1, heading_deg=180.0)] * 5       # batch of 10: all cores
    stacked = StackedSeaways(seas, generic)
    assert len(stacked.amp) == 3                                         # three distinct seas
    assert list(stacked.index[:5]) == [0, 1, 0, 2, 1]
    rng = np.random.default_rng(3)
    x = np.zeros((10, 12))
    x[:, 0] = 3.0
    x[:, 6:8] = rng.normal(0, 200, (10, 2))
    x[:, 8] = rng.uniform(14, 25, 10)
    x[:, 10] = rng.normal(0, 0.05, 10)
    f1, f2 = np.empty((10, 6)), np.empty((10, 6))
    stacked.loads(40.0, x, f1, f2)
    heads = stacked.heads(40.0, x[:, 6], x[:, 7], x[:, 8])
    for b, sea in enumerate(seas):
        g1, g2 = WaveLoads(sea, generic)(40.0, x[b])
        np.testing.assert_array_equal(f1[b], g1)
        np.testing.assert_array_equal(f2[b], g2)
        # the batch sum leaves out components attenuated below 1e-6 (a few nanometres here)
        assert heads[b] == pytest.approx(sea.point_head(40.0, x[b, 6], x[b, 7], x[b, 8]), abs=1e-7)
    assert not np.array_equal(f1[0], f1[3])       # same sea state and seed, other heading: other loads


def test_mean_suction_matches_the_closed_form_and_scales_with_Hs_squared(generic):
    """Time mean of the second-order force against F = 2 rho V g sum k^2 a^2 e^{-2kh} (notes, 3.2)."""
    t = np.arange(0.0, 3 * 3600.0, 2.0)
    results = {}
    for Hs in (2.0, 4.0):
        sea = Seaway.from_spectrum(Hs, 9.7, seed=5)
        loads = WaveLoads(sea, generic)
        up = -np.array([loads(ti, still(18.0))[1][2] for ti in t]).mean()
        results[Hs] = up
        closed = sea.mean_suction(generic.displacement_m3, 18.0, generic.rho)
        assert up > 0
        assert up == pytest.approx(closed, rel=0.06)
    assert results[4.0] / results[2.0] == pytest.approx(4.0, rel=0.01)


def test_suction_falls_with_depth_as_the_notes_say(generic):
    sea = Seaway.from_sea_state(5, seed=5)
    depths = (12.0, 18.0, 25.0, 30.0)
    closed = [sea.mean_suction(generic.displacement_m3, d, generic.rho) for d in depths]
    assert closed[0] > closed[1] > closed[2] > closed[3]
    # seaway-model notes, section 3.2 table (derived, ~60 m 2000 m^3 boat, SS5): 3.7 t at 12 m, 0.5 t at 30 m
    scale = 2000.0 / generic.displacement_m3
    assert closed[0] * scale / (1000 * 9.81) == pytest.approx(3.7, rel=0.1)
    assert closed[3] * scale / (1000 * 9.81) == pytest.approx(0.5, rel=0.15)


def test_sections_above_the_mean_surface_take_no_load(generic):
    """Out of the water the linear field would grow as e^{k|z|}; such strips take nothing."""
    loads = WaveLoads(Seaway.from_sea_state(5, seed=2), generic)
    above = still(-1.0)                       # the axis 1 m above the mean surface
    f1, f2 = loads(30.0, above)
    assert np.array_equal(f1, np.zeros(6)) and np.array_equal(f2, np.zeros(6))
    submerged = np.abs(loads(30.0, still(6.0))[0]).max()
    bow_up = still(6.0)
    bow_up[10] = math.radians(25.0)           # the bow 10+ m out of the water
    g1, g2 = loads(30.0, bow_up)
    assert np.isfinite(g1).all() and np.isfinite(g2).all()
    assert np.abs(g1).max() < 3 * submerged  # the wetted part's load, not an extrapolated blow-up


def test_along_track_is_the_loads_at_each_time_on_the_straight_track(generic):
    """One kernel call for the whole track (a time per row) gives, row by row, the loads of
    the boat on the straight track called at that time alone; and a batch with one time per boat
    gives each boat the loads at its own time (serial and all-cores kernels alike)."""
    sea = Seaway.from_sea_state(5, seed=4, heading_deg=150.0)
    loads = WaveLoads(sea, generic)
    t = np.arange(0.0, 30.0, 0.5)
    speed, depth = 3.0, 17.0
    first, second = loads.along_track(t, speed, depth)
    psi = sea.boat_heading
    for i in (0, 7, len(t) - 1):
        x = still(depth, psi)
        x[0] = speed
        x[6], x[7] = speed * t[i] * math.cos(psi), speed * t[i] * math.sin(psi)
        g1, g2 = loads(t[i], x)
        np.testing.assert_array_equal(first[i], g1)
        np.testing.assert_array_equal(second[i], g2)
    assert np.ptp(first[:, 2]) > 0.0                     # the heave load does change along the track
    stacked = StackedSeaways([sea] * 10, generic)        # 10 boats: the all-cores kernel
    x = np.tile(still(depth, psi), (10, 1))
    times = np.linspace(0.0, 9.0, 10)
    f1, f2 = np.empty((10, 6)), np.empty((10, 6))
    stacked.loads(times, x, f1, f2)
    for b in (0, 9):
        np.testing.assert_array_equal(f1[b], loads(times[b], x[b])[0])


def _strip_loads_by_numpy(sea, boat, t, xb):
    """The strip loads written out in numpy, each station's phasor e^{-k d + i theta} evaluated
    at the station itself (the kernel steps it from station to station, skipping none) and each
    appendage's at its station times e^{k dz}: the same sums and forces as ``_boat_loads``,
    and the same component cut-off, without its recursion or lane order."""
    from subsim_ctrl.seaway.loads import ATTENUATION_CUTOFF, hull_strips

    st = hull_strips(boat)
    a, w, k, chi, ph = sea.amplitude, sea.omega, sea.k, sea.direction, sea.phase
    U, (X0, Y0, Z0) = abs(xb[0]), xb[6:9]
    sph, cph, sth, cth, sps, cps = (f(xb[i]) for i in (9, 10, 11) for f in (math.sin, math.cos))
    R = np.array([[cps * cth, cps * sth * sph - sps * cph, cps * sth * cph + sps * sph],
                  [sps * cth, sps * sth * sph + cps * cph, sps * sth * cph - cps * sph],
                  [-sth, cth * sph, cth * cph]])
    n_st = len(st.S)
    reach = max(abs(st.xi0), abs(st.xi0 + (n_st - 1) * st.dxi)) * abs(sth)
    reach = max([reach] + [-z for z in st.appendages[:, 4]])
    keep = np.ones(len(k), bool) if Z0 - reach <= 0 else k * (Z0 - reach) <= ATTENUATION_CUTOFF
    keep = np.arange(len(k)) < (np.flatnonzero(~keep)[0] if (~keep).any() else len(k))
    a, w, k, chi, ph = a[keep], w[keep], k[keep], chi[keep], ph[keep]
    aw, c, s = a * w, np.cos(chi), np.sin(chi)
    F1, F2 = np.zeros(6), np.zeros(6)
    app_v = np.zeros((len(st.appendages), 3))
    for j in range(n_st):
        xi = st.xi0 + j * st.dxi
        north, east, down = np.array([X0, Y0, Z0]) + R[:, 0] * xi
        p = np.exp(-k * down + 1j * (k * (north * c + east * s) - w * t + ph))
        if down < 0.0:
            continue
        vx, vy, au, gx, gy = (np.sum(q * p.real) for q in (aw * c, aw * s, -aw * w, aw * k * c, aw * k * s))
        wu, ax, ay, gz = (np.sum(q * p.imag) for q in (aw, aw * w * c, aw * w * s, aw * k))
        for n_a, (jj, _, _, x_a, z_a) in enumerate(st.appendages):
            if int(jj) == j and Z0 + R[2, 0] * x_a + R[2, 2] * z_a >= 0.0:
                e = np.exp(k * st.appendage_dz[n_a])
                app_v[n_a] = [np.sum(aw * c * p.real * e), np.sum(aw * s * p.real * e), np.sum(aw * p.imag * e)]
        v_b = R.T @ np.array([vx, vy, -wu])
        a_b = R.T @ np.array([ax, ay, -au])
        mass = st.rho * st.S[j] + st.m_a[j]
        dF = np.array([st.rho * st.S[j] * a_b[0], mass * a_b[1] - U * v_b[1] * st.dm_a[j],
                       mass * a_b[2] - U * v_b[2] * st.dm_a[j]])
        F1[:3] += dF * st.dxi
        F1[4] -= xi * dF[2] * st.dxi
        F1[5] += xi * dF[1] * st.dxi
        conv = R.T @ np.array([0.0, 0.0, -(vx * gx + vy * gy + wu * gz)])
        F2[0] += st.rho * st.S[j] * conv[0] * st.dxi
        F2[1:3] += mass * conv[1:3] * st.dxi
        F2[4] -= xi * mass * conv[2] * st.dxi
        F2[5] += xi * mass * conv[1] * st.dxi
    for (_, kind, gain, x_a, z_a), (vx, vy, wu) in zip(st.appendages, app_v):
        v_b = R.T @ np.array([vx, vy, -wu]) * gain * U
        if kind == 0:
            F1[2] += v_b[2]
            F1[4] -= x_a * v_b[2]
        else:
            F1[1] += v_b[1]
            F1[3] -= z_a * v_b[1]
            F1[5] += x_a * v_b[1]
    return F1, F2


@pytest.mark.parametrize("case", ["level", "bow up, bow out", "stern up, stern out", "heeled and yawed",
                                  "sail out"])
def test_loads_equal_a_station_by_station_numpy_evaluation(generic, case):
    """Catches a phasor stepped wrongly between stations (also past the stations out of the
    water, on either end) and appendages reading another station's phasor."""
    x = still(16.0)
    x[0], x[6], x[7] = 3.0, 40.0, -25.0
    if case == "bow up, bow out":
        x[8], x[10] = 6.0, math.radians(25.0)
    elif case == "stern up, stern out":
        x[8], x[10] = 6.0, math.radians(-25.0)
    elif case == "heeled and yawed":
        x[9], x[10], x[11] = math.radians(12.0), math.radians(-4.0), math.radians(70.0)
    elif case == "sail out":
        x[8] = 5.0
    sea = Seaway.from_sea_state(5, seed=3, heading_deg=150.0, spreading=True) if case == "heeled and yawed" \
        else Seaway.from_sea_state(4, seed=5)
    f1, f2 = WaveLoads(sea, generic)(17.3, x)
    r1, r2 = _strip_loads_by_numpy(sea, generic, 17.3, x)
    scale1, scale2 = np.abs(r1).max(), np.abs(r2).max()
    assert scale1 > 0 and scale2 > 0
    np.testing.assert_allclose(f1, r1, rtol=0, atol=1e-9 * scale1)
    np.testing.assert_allclose(f2, r2, rtol=0, atol=1e-9 * scale2)


def test_loads_need_an_index_and_an_output_row_per_boat(generic):
    tables = StackedSeaways([Seaway.from_sea_state(4, seed=2)], generic)
    x = np.tile(still(16.0), (3, 1))
    out = np.empty((3, 6)), np.empty((3, 6))
    with pytest.raises(ValueError, match="one seaway index per boat"):
        tables.loads(0.0, x, *out)
    with pytest.raises(ValueError, match="one seaway index per boat"):
        tables.loads(0.0, x, *out, index=np.array([0, 1, 0]))
    with pytest.raises(ValueError, match="for the same n boats"):
        tables.loads(0.0, x, np.empty((2, 6)), np.empty((3, 6)), index=np.zeros(3, dtype=np.int64))
    tables.loads(0.0, x, *out, index=np.zeros(3, dtype=np.int64))
    assert np.isfinite(out[0]).all() and np.abs(out[0]).max() > 0
