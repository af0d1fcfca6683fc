"""The compiled metric reductions against the definitions written in numpy."""

import math

import numpy as np
import scipy.signal

from subsim_ctrl.simulation.metrics import RATE_LIMIT_SHARE, compute_metrics


def _signals(n, dt, rng):
    t = np.arange(n) * dt
    sig = {name: rng.normal(scale=0.05, size=n).cumsum() for name in
           ("z", "theta", "delta_s", "delta_b", "delta_r")}
    sig["z"] += 16.0
    sig["depth_order"] = np.full(n, 16.0)
    sig["psi"] = np.linspace(-3.0, 9.0, n)             # passes +-pi several times
    sig["heading_order"] = np.full(n, 3.1)
    sig["sail_top_depth"] = 0.5 + rng.normal(scale=0.4, size=n)
    sig["eta_sail"] = rng.normal(scale=0.3, size=n)
    sig["hull_top_depth"] = 8.0 + rng.normal(size=n)
    sig["eta_hull"] = rng.normal(size=n)
    sig["mast_exposure"] = 1.5 + rng.normal(size=n)
    return t, sig


def test_metrics_equal_their_numpy_definitions():
    dt = 0.2
    rng = np.random.default_rng(3)
    t, sig = _signals(1500, dt, rng)
    limits = {"delta_s": 0.01, "delta_b": 0.02, "delta_r": 0.0}
    params = {"warmup": 60.0, "lf_cutoff_hz": 0.02, "over_exposure_m": 2.0,
              **{f"{k}_rate": v for k, v in limits.items()}}
    m = compute_metrics(t, sig.__getitem__, params)
    warm = t >= 60.0
    err = sig["z"] - sig["depth_order"]
    lf = scipy.signal.filtfilt(*scipy.signal.butter(2, 0.02, fs=1 / dt), err)

    def rms(x):
        return math.sqrt(np.mean(x[warm] ** 2))

    expected = {"depth_error_rms_m": rms(err), "depth_error_max_m": np.abs(err[warm]).max(),
                "depth_error_lf_rms_m": rms(lf), "depth_error_lf_max_m": np.abs(lf[warm]).max(),
                "pitch_rms_deg": rms(np.degrees(sig["theta"])),
                "pitch_max_deg": np.abs(np.degrees(sig["theta"][warm])).max()}
    for name, limit in limits.items():
        rate = np.gradient(sig[name], dt)
        expected[f"{name}_rms_deg"] = math.degrees(rms(sig[name]))
        expected[f"{name}_rate_rms_deg_s"] = math.degrees(rms(rate))
        share = np.mean(np.abs(rate[warm]) >= RATE_LIMIT_SHARE * limit) if limit > 0 else 0.0
        expected[f"{name}_at_rate_limit_percent"] = 100.0 * share
    wrapped = np.angle(np.exp(1j * (sig["psi"] - sig["heading_order"])))
    expected["heading_error_rms_deg"] = math.degrees(rms(wrapped))
    e = sig["mast_exposure"][warm]
    expected.update(mast_exposure_mean_m=e.mean(), mast_exposure_max_m=e.max(),
                    mast_exposed_percent=100.0 * np.mean(e > 0), mast_over_exposed_percent=100.0 * np.mean(e > 2.0))
    for name, value in expected.items():
        assert math.isclose(m[name], value, rel_tol=1e-12, abs_tol=1e-12), name
    assert 0.0 < m["delta_s_at_rate_limit_percent"] < 100.0      # the limits above are met some of the time
    broach = (sig["sail_top_depth"] + sig["eta_sail"]) < 0
    assert m["broach_events"] == int(np.sum(np.diff(broach.astype(int)) == 1) + broach[0])


def test_warmup_beyond_the_run_uses_every_sample():
    dt = 0.2
    t, sig = _signals(50, dt, np.random.default_rng(1))
    m = compute_metrics(t, sig.__getitem__, {"warmup": 1e6})
    err = sig["z"] - sig["depth_order"]
    assert math.isclose(m["depth_error_rms_m"], math.sqrt(np.mean(err ** 2)), rel_tol=1e-12)
