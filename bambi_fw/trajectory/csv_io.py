"""CSV export in the original's layout (``trajectory-<time>.csv``, ';'-separated).

Columns: ``t[s];x(t)[m];y(t)[m];z(t)[m];yaw(t)[deg];v_x(t)[m/s];v_y(t)[m/s];v_z(t)[m/s];
yawrate(t)[deg/s]``, and with ``acceleration=True`` three more:
``a_x(t)[m/s^2];a_y(t)[m/s^2];a_z(t)[m/s^2]`` (the acceleration feed-forward, drag included).
As in the original, x/y/z are local ENU (x east, y north, z up), yaw is the ENU yaw
(counter-clockwise from east) and the yaw rate is its rate; a Trajectory is NED inside, so the
writer converts and the reader converts back.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bambi_fw.geo import wrap_pi
from bambi_fw.trajectory.errors import TrajectoryInputError
from bambi_fw.trajectory.types import Trajectory

CSV_HEADER = (
    "t[s];x(t)[m];y(t)[m];z(t)[m];yaw(t)[deg];v_x(t)[m/s];v_y(t)[m/s];v_z(t)[m/s];yawrate(t)[deg/s]"
)
CSV_ACC_COLUMNS = ";a_x(t)[m/s^2];a_y(t)[m/s^2];a_z(t)[m/s^2]"


def write_csv(traj: Trajectory, path: str | Path, acceleration: bool = False) -> None:
    """Write ``traj`` in the original's CSV layout (ENU, degrees), optionally with acceleration."""
    p, v, a = traj.pos_ned, traj.vel_ned, traj.acc_ff_ned
    cols = [
        np.column_stack(
        [
            traj.t_s,
            p[:, 1],
            p[:, 0],
            -p[:, 2],
            np.degrees(wrap_pi(np.pi / 2.0 - traj.yaw_rad)),
            v[:, 1],
            v[:, 0],
            -v[:, 2],
            np.degrees(-traj.yaw_rate_rad_s),
        ]
        )
    ]
    if acceleration:
        cols.append(np.column_stack([a[:, 1], a[:, 0], -a[:, 2]]))
    header = CSV_HEADER + (CSV_ACC_COLUMNS if acceleration else "")
    np.savetxt(path, np.hstack(cols), delimiter=";", header=header, comments="", fmt="%.9g")


def read_csv(path: str | Path, rate_hz: float | None = None) -> Trajectory:
    """Read a CSV in the original's layout back into a (NED) Trajectory.

    Acceleration (feed-forward) comes from the three extra columns when present; jerk is not in
    the file and is filled with zeros.
    """
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip()
    if header not in (CSV_HEADER, CSV_HEADER + CSV_ACC_COLUMNS):
        raise TrajectoryInputError(
            f"{path}: header {header!r} is not the original layout; expected {CSV_HEADER!r} "
            f"(optionally followed by {CSV_ACC_COLUMNS!r})"
        )
    ncol = 12 if header.endswith(CSV_ACC_COLUMNS) else 9
    d = np.loadtxt(path, delimiter=";", skiprows=1, ndmin=2)
    if d.shape[1] != ncol:
        raise TrajectoryInputError(f"{path}: expected {ncol} columns, got {d.shape[1]}")
    t = d[:, 0]
    if rate_hz is None:
        rate_hz = float(1.0 / np.median(np.diff(t))) if len(t) > 1 else 50.0
    pos = np.column_stack([d[:, 2], d[:, 1], -d[:, 3]])
    vel = np.column_stack([d[:, 6], d[:, 5], -d[:, 7]])
    zeros = np.zeros_like(pos)
    acc = np.column_stack([d[:, 10], d[:, 9], -d[:, 11]]) if ncol == 12 else zeros
    return Trajectory(
        t_s=t,
        pos_ned=pos,
        vel_ned=vel,
        acc_ned=acc.copy(),
        yaw_rad=wrap_pi(np.pi / 2.0 - np.radians(d[:, 4])),
        yaw_rate_rad_s=-np.radians(d[:, 8]),
        rate_hz=float(rate_hz),
        jerk_ned=zeros.copy(),
        acc_ff_ned=acc.copy(),
        generator="csv",
    )
