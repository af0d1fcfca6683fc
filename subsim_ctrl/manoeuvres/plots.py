"""The classic plot of each manoeuvre, as PNG (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def save_plot(study, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    name = study.name
    if name == "turning-circle":
        r = study.runs[0]
        fig, ax = plt.subplots(figsize=(6, 6))
        ax.plot(r["y"] - r["y"][0], r["x"] - r["x"][0])
        ax.set_xlabel("transfer, east [m]")
        ax.set_ylabel("advance, north [m]")
        ax.set_aspect("equal")
        ax.set_title(f"turning circle: tactical diameter {study.metrics['tactical_diameter_L']:.2f} L")
    elif name == "spiral":
        d = study.data
        fig, ax = plt.subplots(figsize=(7, 5))
        n = (len(d["rudder_deg"]) + 1) // 2
        ax.plot(d["rudder_deg"][:n], d["yaw_rate_deg_s"][:n], "o-", label="direct, rudder decreasing")
        ax.plot(d["rudder_deg"][n - 1:], d["yaw_rate_deg_s"][n - 1:], "s-", label="direct, rudder increasing")
        ax.plot(d["reverse_rudder_deg"], d["reverse_yaw_rate_deg_s"], "k--", label="reverse (steady-turn trims)")
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
        ax.set_xlabel("rudder [deg]")
        ax.set_ylabel("steady yaw rate r [deg/s]")
        ax.legend()
        ax.set_title(f"spiral: loop width {study.metrics['loop_width_direct_deg']:.1f} deg")
    elif name == "load-supportability":
        d = study.data
        fig, ax = plt.subplots(figsize=(7, 5))
        ax.plot(d["speeds_kn"], d["heavy_t"], "o-", label="heavy")
        ax.plot(d["speeds_kn"], d["light_t"], "s-", label="light")
        ax.set_xlabel("speed [kn]")
        ax.set_ylabel("largest out-of-trim weight [t]")
        ax.legend()
        ax.set_title(f"load supportability ({d['plane_share']})")
    else:
        r = study.runs[0]
        fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        horizontal = name in ("zigzag-horizontal", "pull-out")
        if horizontal:
            axes[0].plot(r.t, np.degrees(np.unwrap(r["psi"])))
            axes[0].set_ylabel("heading [deg]")
            axes[1].plot(r.t, np.degrees(r["delta_r"]))
            axes[1].set_ylabel("rudder [deg]")
        else:
            axes[0].plot(r.t, np.degrees(r["theta"]))
            axes[0].set_ylabel("pitch [deg]")
            axes[1].plot(r.t, np.degrees(r["delta_s"]), label="stern")
            axes[1].plot(r.t, np.degrees(r["delta_b"]), label="sail")
            axes[1].set_ylabel("planes [deg]")
            axes[1].legend()
        axes[2].plot(r.t, r["z"])
        axes[2].set_ylabel("depth [m]")
        axes[2].invert_yaxis()
        axes[2].set_xlabel("time [s]")
        axes[0].set_title(name)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
