"""PNG figures of a run in the manner of the paper's Figs. 13-16 (matplotlib, Agg backend).

The desired 3-D trajectory (Fig. 13) is the path the vehicle would trace if it held the yaw and
depth references exactly at its own measured horizontal speed: x_d, y_d integrate
U_h (cos psi_ref, sin psi_ref) from the start position, z_d = depth reference.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_score.bagdata import RunData
from auv_score.fitness import yaw_error


def desired_path(run: RunData) -> np.ndarray:
    """(N, 3) NED positions of the reference helix at the vehicle's horizontal speed [m]."""
    s, t = run.state, run.t
    if len(t) < 2:
        return s[:, 0:3].copy()
    u_h = np.hypot(np.gradient(s[:, 0], t), np.gradient(s[:, 1], t))
    dt = np.diff(t, prepend=t[0])
    x = s[0, 0] + np.cumsum(u_h * np.cos(run.yaw_ref) * dt)
    y = s[0, 1] + np.cumsum(u_h * np.sin(run.yaw_ref) * dt)
    return np.column_stack([x, y, run.depth_ref])


def plot_trajectory(run: RunData, path: Path, title: str) -> Path:
    """Fig. 13: actual against desired 3-D trajectory (depth axis pointing down)."""
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    d = desired_path(run)
    ax.plot(d[:, 1], d[:, 0], d[:, 2], "r--", lw=1.2, label="desired")
    ax.plot(run.state[:, 1], run.state[:, 0], run.state[:, 2], "b-", lw=1.0, label="actual")
    ax.set_xlabel("east y [m]")
    ax.set_ylabel("north x [m]")
    ax.set_zlabel("depth z [m]")
    ax.invert_zaxis()
    ax.set_title(title)
    ax.legend()
    return _save(fig, path)


def plot_states(run: RunData, path: Path, title: str) -> Path:
    """Fig. 14: depth, yaw, pitch, roll and speed against time."""
    t, s = run.t, run.state
    fig, axes = plt.subplots(5, 1, figsize=(8, 10), sharex=True)
    axes[0].plot(t, run.depth_ref, "r--", label="reference")
    axes[0].plot(t, s[:, 2], "b-", label="actual")
    axes[0].set_ylabel("depth [m]")
    axes[0].invert_yaxis()
    axes[1].plot(t, np.degrees(run.yaw_ref), "r--", label="reference")
    axes[1].plot(t, np.degrees(s[:, 5]), "b-", label="actual")
    axes[1].set_ylabel("yaw [deg]")
    axes[2].plot(t, np.degrees(s[:, 4]), "b-")
    axes[2].set_ylabel("pitch [deg]")
    axes[3].plot(t, np.degrees(s[:, 3]), "b-")
    axes[3].set_ylabel("roll [deg]")
    axes[4].plot(t, run.speed, "b-", label="|v|")
    axes[4].plot(t, s[:, 6], "g:", label="u")
    axes[4].set_ylabel("speed [m/s]")
    axes[4].set_xlabel("t [s]")
    for ax in axes[[0, 1, 4]]:
        ax.legend(loc="best", fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    return _save(fig, path)


def plot_rates(run: RunData, path: Path, title: str) -> Path:
    """Figs. 15-16: body angular velocities p, q, r."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for ax, idx, name in zip(axes, (9, 10, 11), ("p", "q", "r"), strict=True):
        ax.plot(run.t, np.degrees(run.state[:, idx]), "b-", lw=0.8)
        ax.set_ylabel(f"{name} [deg/s]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(title)
    return _save(fig, path)


def plot_fins(run: RunData, path: Path, title: str, limit: float = FIN_LIMIT_DEFAULT) -> Path:
    """Applied rudder and stern-plane angles with the saturation limits."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    lim = math.degrees(limit)
    for ax, values, name in ((axes[0], run.rudder, "rudder"), (axes[1], run.stern, "stern plane")):
        ax.step(run.t, np.degrees(values), "b-", where="post", lw=0.8)
        ax.axhline(lim, color="k", ls=":", lw=0.8)
        ax.axhline(-lim, color="k", ls=":", lw=0.8)
        ax.set_ylabel(f"{name} [deg]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(title)
    return _save(fig, path)


def plot_errors(run: RunData, path: Path, title: str) -> Path:
    """Depth error ``z_ref - z`` [m] and yaw error ``psi_ref - psi`` [deg] (continuous, as the run
    summary computes it) against time: centimetres of depth error are invisible on the 30 m axis
    of the states figure."""
    e_z = run.depth_ref - run.state[:, 2]
    e_psi = np.degrees(yaw_error(run.yaw_ref, run.state[:, 5]))
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for ax, values, label, unit in (
        (axes[0], e_z, "depth error z_ref - z", "m"),
        (axes[1], e_psi, "yaw error psi_ref - psi", "deg"),
    ):
        ax.plot(run.t, values, "b-", lw=0.8)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel(f"{label} [{unit}]", fontsize=9)
        if len(values):
            ax.annotate(
                f"final {values[-1]:+.3f} {unit}", xy=(0.99, 0.92), xycoords="axes fraction",
                ha="right", va="top", fontsize=8,
            )  # fmt: skip
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(title)
    return _save(fig, path)


def write_plots(run: RunData, folder: Path, *, stem: str, title: str) -> list[Path]:
    """All figures of a run as ``<stem>_<figure>.png`` in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    return [
        plot_trajectory(run, folder / f"{stem}_trajectory.png", title),
        plot_states(run, folder / f"{stem}_states.png", title),
        plot_rates(run, folder / f"{stem}_rates.png", title),
        plot_fins(run, folder / f"{stem}_fins.png", title),
        plot_errors(run, folder / f"{stem}_errors.png", title),
    ]


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
