"""The thesis generator: Algorithm 2.1 (constant-speed sampling) plus spline velocity feed-forward.

Algorithm 2.1 walks the polyline with a fixed horizontal sample spacing ``v / f``; a residual
carries the unsampled distance of one chord into the next, points closer than the spacing are
skipped (the chord from the last used point replaces them, so corners may be cut), and the last
path point is appended. Sample n has time n/f. Velocity is the derivative of a natural cubic
spline through (t_n, p_n) per axis, yaw points along the velocity.

``quirks=True`` reproduces the 2018 code for replay:
  * altitude interpolated as ``z_i + k (z_j - z_i) / N`` (one sample late);
  * yaw from ``atan2(v_y, v_x)`` in ENU, which faces east when stopped;
  * yaw rate filled with the direction of the acceleration ``atan2(a_y, a_x)`` (ENU), not a rate;
  * setpoint 0 never sent (the flight controller's playback starts at index 1).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from bambi_fw.geo import wrap_pi
from bambi_fw.trajectory.types import (
    Trajectory,
    check_path,
    check_positive,
    yaw_from_velocity,
)

FloatArray = NDArray[np.float64]


def sample_constant_speed(
    path_ned: ArrayLike, spacing_m: float, *, altitude_lag: bool = False
) -> FloatArray:
    """Algorithm 2.1: equally spaced samples (horizontal spacing ``spacing_m``) along a polyline.

    Args:
        path_ned: (N, 3) polyline, metres, NED.
        spacing_m: horizontal distance between samples, metres (v_max / f_sp).
        altitude_lag: interpolate altitude one sample late, as the original code did.

    Returns:
        (M, 3) samples, NED, starting with the first and ending with the last path point.
    """
    p = check_path(path_ned)
    step = check_positive("spacing_m", spacing_m)
    n = len(p)
    out = [p[:1]]
    residual = 0.0
    i = 0
    while True:
        j = i
        d = 0.0
        reached_end = False
        while True:
            j += 1
            if j >= n:
                reached_end = True
                break
            d = math.hypot(p[j, 0] - p[i, 0], p[j, 1] - p[i, 1])
            if residual + d >= step:
                break
        if reached_end:
            break
        dist = residual + d
        # A sample that falls exactly on p_j must not be lost to rounding (0.1 + 0.5 = 0.6 is
        # 2.9999999999999996 spacings of 0.2 in binary), so floor with a tiny tolerance.
        s = math.floor(dist / step + 1e-9)
        u = (p[j, :2] - p[i, :2]) / d
        k = np.arange(1, s + 1, dtype=np.float64)
        along = k * step - residual  # horizontal distance of each sample from p_i
        xy = p[i, :2] + along[:, None] * u
        if altitude_lag:
            z = p[i, 2] + (k - 1.0) * (p[j, 2] - p[i, 2]) / s
        else:
            z = p[i, 2] + along / d * (p[j, 2] - p[i, 2])
        out.append(np.column_stack([xy, z]))
        # Distance left over between the last sample and p_j; < step by construction.
        residual = min(max(d - float(along[-1]), 0.0), step)
        i = j
    out.append(p[-1:])
    return np.vstack(out)


def quirk_yaw(vel_ned: FloatArray, acc_ned: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The original's yaw and "yaw rate", converted to NED as mavros did.

    yaw = atan2(v_y, v_x) in ENU (east when stopped); the yaw-rate field held the acceleration
    direction atan2(a_y, a_x) in ENU, and mavros negated it on the way to NED.
    """
    yaw_enu = np.arctan2(vel_ned[:, 0], vel_ned[:, 1])
    return wrap_pi(np.pi / 2.0 - yaw_enu), -np.arctan2(acc_ned[:, 0], acc_ned[:, 1])


def generate_thesis(
    path_ned: ArrayLike,
    speed_m_s: float,
    rate_hz: float = 50.0,
    quirks: bool = False,
) -> Trajectory:
    """Constant-speed trajectory of the thesis (Algorithm 2.1 + cubic-spline feed-forward).

    Args:
        path_ned: (N, 3) polyline, metres, NED.
        speed_m_s: horizontal ground speed, m/s (the original used 4).
        rate_hz: setpoint rate, Hz (the original used 50).
        quirks: reproduce the original's rough edges for replay (see module docstring).

    Returns:
        The trajectory; ``acc_ned`` and ``jerk_ned`` are the spline's 2nd and 3rd derivatives.
    """
    v = check_positive("speed_m_s", speed_m_s)
    f = check_positive("rate_hz", rate_hz)
    spacing = v / f
    pos = sample_constant_speed(path_ned, spacing, altitude_lag=quirks)
    t = np.arange(len(pos), dtype=np.float64) / f
    if len(pos) < 3:
        # Two samples: a straight line at constant velocity (a natural spline is linear too).
        vel = np.repeat(((pos[-1] - pos[0]) / (t[-1] - t[0]))[None, :], len(pos), axis=0)
        acc = np.zeros_like(pos)
        jerk = np.zeros_like(pos)
    else:
        spline = CubicSpline(t, pos, axis=0, bc_type="natural")
        vel = spline(t, 1)
        acc = spline(t, 2)
        # The spline's third derivative is constant per interval; take the interval after t_n.
        jerk = spline(t, 3, extrapolate=True)
    if quirks:
        yaw, yaw_rate = quirk_yaw(vel, acc)
        sl = slice(1, None)
        t, pos, vel, acc, jerk = t[sl] - t[1], pos[sl], vel[sl], acc[sl], jerk[sl]
        yaw, yaw_rate = yaw[sl], yaw_rate[sl]
    else:
        yaw, yaw_rate = yaw_from_velocity(vel, acc)
    return Trajectory(
        t_s=t,
        pos_ned=pos,
        vel_ned=vel,
        acc_ned=acc,
        yaw_rad=yaw,
        yaw_rate_rad_s=yaw_rate,
        rate_hz=f,
        jerk_ned=jerk,
        acc_ff_ned=acc.copy(),
        generator="thesis-quirks" if quirks else "thesis",
        info={"speed_m_s": v, "spacing_m": spacing},
    )
