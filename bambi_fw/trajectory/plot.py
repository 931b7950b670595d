"""PNG plot of a trajectory: top view, speed, |acceleration| and |jerk| over time."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bambi_fw.trajectory.types import Trajectory


def plot_trajectory(
    traj: Trajectory,
    out_png: str | Path,
    limits: tuple[float, float, float] | None = None,
    title: str = "",
) -> Path:
    """Plot ``traj``; ``limits`` = (v_max, a_max, j_max) draws dashed limit lines."""
    fig = Figure(figsize=(11, 7.5), dpi=100)
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(3, 2, width_ratios=[1.2, 1.4])
    top = fig.add_subplot(grid[:, 0])
    speed = np.linalg.norm(traj.vel_ned, axis=1)
    sc = top.scatter(traj.pos_ned[:, 1], traj.pos_ned[:, 0], c=speed, s=1.0, cmap="viridis")
    fig.colorbar(sc, ax=top, label="speed [m/s]", shrink=0.8)
    top.set_aspect("equal")
    top.set_xlabel("east [m]")
    top.set_ylabel("north [m]")
    top.grid(True, alpha=0.3)
    series = [
        ("speed [m/s]", speed),
        ("|acc| [m/s²]", np.linalg.norm(traj.acc_ned, axis=1)),
        ("|jerk| [m/s³]", np.linalg.norm(traj.jerk_ned, axis=1)),
    ]
    axes = [fig.add_subplot(grid[i, 1]) for i in range(3)]
    for i, (ax, (label, y)) in enumerate(zip(axes, series)):
        ax.plot(traj.t_s, y, lw=0.7, color="#1f4e8c")
        if limits is not None:
            ax.axhline(limits[i], color="#c0392b", ls="--", lw=0.8, label="limit")
            ax.legend(loc="upper right", fontsize=8)
            ax.set_ylim(0.0, 1.15 * max(limits[i], float(np.max(y, initial=0.0))))
        elif i > 0 and float(np.max(y, initial=0.0)) > 20.0 * float(np.percentile(y, 90) + 1e-9):
            # Constant-speed corners ask for huge spikes; a log axis keeps the lanes visible.
            ax.set_yscale("symlog", linthresh=1.0)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    s = traj.summary()
    fig.suptitle(
        title
        or f"{traj.generator}: {s['duration_s']:.1f} s, max |v| {s['max_speed_m_s']:.2f} m/s, "
        f"max |a| {s['max_acc_m_s2']:.2f} m/s², max |j| {s['max_jerk_m_s3']:.1f} m/s³",
        fontsize=10,
    )
    fig.tight_layout()
    out = Path(out_png)
    fig.savefig(out)
    return out
