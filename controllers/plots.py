"""Report figures for the designs: Bode plots of the loops and the reference step (PNG)."""

from __future__ import annotations

from pathlib import Path

import control as ct
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _loop(A_aug, B_aug, K, i):
    others = [j for j in range(B_aug.shape[1]) if j != i]
    A_cl = A_aug - B_aug[:, others] @ K[others]
    return ct.ss(A_cl, B_aug[:, [i]], K[[i]], np.zeros((1, 1)))


def save_design_plots(autopilot, inputs, folder: Path, stem: str) -> list[Path]:
    """Bode plot of each loop broken at the plant input, and the linear reference step."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    A_aug, B_aug = autopilot._augmented()
    K = autopilot.linear_gain()
    omega = np.logspace(-4, 1, 800)
    paths = []
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for i, name in enumerate(inputs):
        if not np.any(K[i]):
            continue
        resp = np.asarray(_loop(A_aug, B_aug, K, i)(1j * omega)).reshape(-1)
        axes[0].semilogx(omega, 20 * np.log10(np.abs(resp)), label=f"L at {name}")
        axes[1].semilogx(omega, np.degrees(np.unwrap(np.angle(resp))), label=f"L at {name}")
    axes[0].axhline(0, color="k", lw=0.5)
    axes[1].axhline(-180, color="k", lw=0.5)
    axes[0].set_ylabel("gain [dB]")
    axes[1].set_ylabel("phase [deg]")
    axes[1].set_xlabel("frequency [rad/s]")
    axes[0].legend()
    axes[0].set_title(f"{stem}: loops broken at the plant input")
    paths.append(_save(fig, folder / f"{stem}-bode.png"))
    return paths


def save_step_plot(step, labels, folder: Path, stem: str, ylabel: str) -> Path:
    """The linear reference step of a StepSummary: output and orders."""
    folder = Path(folder)
    t, y, u = step.t, step.y, step.u
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    axes[0].plot(t, y)
    axes[0].set_ylabel(ylabel)
    for row, name in zip(u, labels):
        axes[1].plot(t, np.degrees(row), label=name)
    axes[1].set_ylabel("order [deg]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend()
    axes[0].set_title(f"{stem}: linear reference step")
    return _save(fig, folder / f"{stem}-step.png")


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
