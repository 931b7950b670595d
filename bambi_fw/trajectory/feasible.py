"""The feasible generator: curvature-continuous geometry + a jerk-limited profile along it.

1. The polyline becomes lines, clothoid-pair corner blends and stop points
   (:mod:`bambi_fw.trajectory.geometry`). A blend is sized so that it can be flown at
   ``v_max`` when the segments are long enough, and shortened to fit otherwise.
2. Each blend gets the constant speed at which its lateral acceleration v^2 kappa and jerk
   v^3 sqrt(kappa'^2 + kappa^4) stay within the limits; lines are capped at ``v_max``.
3. A 1-DoF jerk-limited profile s(t) is planned through those caps
   (:mod:`bambi_fw.trajectory.profile`); speed changes happen on lines only, with the full
   a/j limits, so that |a| and |jerk| of the 3-D trajectory never exceed the limits.
4. Position, velocity, acceleration and jerk come from the same s(t):
   v = s' t, a = s'' t + s'^2 kappa n, j = s''' t + 3 s' s'' kappa n + s'^3 d(kappa n)/ds.
   The acceleration feed-forward can add linear drag compensation ``drag_coeff_per_s * v``.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bambi_fw.geo import wrap_pi
from bambi_fw.trajectory.errors import TrajectoryInputError
from bambi_fw.trajectory.geometry import KIND_BLEND, KIND_LINE, KIND_STOP, Pieces, build_pieces, is_vertical
from bambi_fw.trajectory.profile import Zones, build_profile, plateau_speeds
from bambi_fw.trajectory.types import Trajectory, check_path, check_positive

FloatArray = NDArray[np.float64]
YawMode = Literal["travel", "constant"]

# Caps are set a hair below the analytic limit so rounding never puts a sample above it.
_CAP_MARGIN = 1.0 - 1e-9


def generate_feasible(
    path_ned: ArrayLike,
    v_max_m_s: float,
    a_max_m_s2: float,
    j_max_m_s3: float,
    rate_hz: float = 50.0,
    drag_coeff_per_s: float = 0.0,
    *,
    stop_angle_deg: float = 120.0,
    yaw_mode: YawMode = "travel",
    yaw_constant_rad: float = 0.0,
    yaw_rate_max_rad_s: float = math.radians(60.0),
) -> Trajectory:
    """A trajectory along ``path_ned`` that respects speed, acceleration and jerk limits.

    Args:
        path_ned: (N, 3) polyline, metres, NED.
        v_max_m_s: speed limit (3-D), m/s.
        a_max_m_s2: acceleration limit (3-D magnitude), m/s^2.
        j_max_m_s3: jerk limit (3-D magnitude), m/s^3.
        rate_hz: sample rate, Hz.
        drag_coeff_per_s: linear drag coefficient, 1/s; ``acc_ff_ned = acc_ned + c * vel_ned``.
        stop_angle_deg: corners turning by at least this angle are flown as stops, degrees.
        yaw_mode: "travel" (yaw along the path tangent, held through stops) or "constant".
        yaw_constant_rad: NED yaw for ``yaw_mode="constant"``, radians.
        yaw_rate_max_rad_s: yaw-rate limit, rad/s: blends are slowed so that v * kappa stays
            below it, and at a stop the vehicle rests while its yaw turns to the next leg
            (smoothstep, peak rate at the limit) instead of jumping.

    Returns:
        The trajectory; it starts and ends at rest on the first and last path point.
    """
    path = check_path(path_ned)
    v_max = check_positive("v_max_m_s", v_max_m_s)
    a_max = check_positive("a_max_m_s2", a_max_m_s2)
    j_max = check_positive("j_max_m_s3", j_max_m_s3)
    f = check_positive("rate_hz", rate_hz)
    drag = float(drag_coeff_per_s)
    if not (math.isfinite(drag) and drag >= 0.0):
        raise TrajectoryInputError(f"drag_coeff_per_s={drag_coeff_per_s!r} must be finite and >= 0")
    if not (math.isfinite(stop_angle_deg) and 0.0 < stop_angle_deg <= 180.0):
        raise TrajectoryInputError(f"stop_angle_deg={stop_angle_deg!r} must be in (0, 180] degrees")
    yaw_rate_max = check_positive("yaw_rate_max_rad_s", yaw_rate_max_rad_s)
    if yaw_mode not in ("travel", "constant"):
        raise TrajectoryInputError(f"yaw_mode={yaw_mode!r} is unknown; use 'travel' or 'constant'")

    def blend_length(theta: float) -> float:
        # Shortest clothoid pair that can be flown at v_max: lateral acceleration
        # v^2 * 2 theta / L <= a and jerk v^3 * 4 theta sqrt(1 + theta^2) / L^2 <= j.
        by_acc = 2.0 * theta * v_max**2 / a_max
        by_jerk = math.sqrt(4.0 * v_max**3 * theta * math.sqrt(1.0 + theta**2) / j_max)
        return 1.01 * max(by_acc, by_jerk)

    pieces = build_pieces(path, math.radians(stop_angle_deg), blend_length,
                          stop_next_to_vertical=yaw_mode == "travel")
    kind = pieces.kind
    blend = kind == KIND_BLEND
    cap = np.where(kind == KIND_STOP, 0.0, v_max)
    with np.errstate(divide="ignore"):
        kap = pieces.kappa_max
        v_acc = np.where(blend, np.sqrt(a_max / np.where(blend, kap, 1.0)), np.inf)
        jerk_geom = np.sqrt(pieces.k1**2 + kap**4)
        v_jerk = np.where(blend, np.cbrt(j_max / np.where(blend, jerk_geom, 1.0)), np.inf)
        v_yaw = np.where(blend & (yaw_mode == "travel"), yaw_rate_max / np.where(blend, kap, 1.0), np.inf)
    cap = np.where(blend, np.minimum(np.minimum(cap, v_yaw), np.minimum(v_acc, v_jerk)) * _CAP_MARGIN, cap * _CAP_MARGIN)
    # Yaw turn at each interior stop: from the incoming to the outgoing leg direction.
    stop_idx = np.nonzero(kind == KIND_STOP)[0]
    dwell = np.zeros(len(kind))
    turn_at: dict[int, tuple[float, float]] = {}
    if yaw_mode == "travel":
        for k in stop_idx[1:-1] if len(stop_idx) > 2 else []:
            # after a vertical leg the yaw still holds the last horizontal heading: turn from it
            psi_in = _arrival_heading(pieces, int(k))
            psi_out = _heading(pieces.e1[k])
            if psi_in is None or psi_out is None:
                continue
            d = float(wrap_pi(psi_out - psi_in))
            if abs(d) > 1e-6:
                dwell[k] = 1.5 * abs(d) / yaw_rate_max  # smoothstep peak rate = 1.5 d / T
                turn_at[int(k)] = (psi_in, d)
    host = np.where(kind == KIND_LINE, pieces.length, 0.0)
    zones = Zones(
        length_m=pieces.length,
        host_m=host,
        cap_m_s=cap,
        acc_m_s2=np.full(len(kind), a_max * _CAP_MARGIN),
        jerk_m_s3=np.full(len(kind), j_max * _CAP_MARGIN),
    )
    w = plateau_speeds(zones)
    prof = build_profile(zones, pieces.s0, w, dwell)

    crawl = 100.0 * pieces.total_length_m / v_max + 600.0
    if prof.duration_s > crawl:
        # Curved chains cannot change speed, so a tiny segment next to a stop can make a long
        # chain crawl; refuse rather than emit millions of samples.
        raise TrajectoryInputError(
            f"path_ned needs {prof.duration_s:.0f} s for {pieces.total_length_m:.0f} m: a very short "
            "segment next to a sharp corner forces a crawl; simplify the path (drop points closer "
            "than a few cm) or raise stop_angle_deg"
        )
    n = int(math.ceil(prof.duration_s * f - 1e-9)) + 1
    t = np.arange(n, dtype=np.float64) / f
    s, sd, sdd, sddd, zone = prof.evaluate(t)
    pos, tan, curv, dcurv = pieces.evaluate(s, zone)
    vel = sd[:, None] * tan
    acc = sdd[:, None] * tan + (sd**2)[:, None] * curv
    jerk = sddd[:, None] * tan + (3.0 * sd * sdd)[:, None] * curv + (sd**3)[:, None] * dcurv

    if yaw_mode == "constant":
        yaw = np.full(n, float(wrap_pi(yaw_constant_rad)))
        yaw_rate = np.zeros(n)
    else:
        yaw, yaw_rate = _yaw_along_tangent(tan, curv, sd)
        for row in np.nonzero((prof.dur_s > 0) & (prof.v0_m_s == 0) & (prof.jerk_m_s3 == 0))[0]:
            k = int(prof.zone[row])
            if k not in turn_at:
                continue
            psi_in, d = turn_at[k]
            t0, dur = float(prof.t0_s[row]), float(prof.dur_s[row])
            inside = (t >= t0) & (t <= t0 + dur)
            x = (t[inside] - t0) / dur
            yaw[inside] = wrap_pi(psi_in + d * (3 * x**2 - 2 * x**3))
            yaw_rate[inside] = d * (6 * x - 6 * x**2) / dur
            # before the rest the vehicle brakes on the incoming line, whose tangent already
            # gives psi_in: a stop's zone holds only this rest, so nothing else to set here
    return Trajectory(
        t_s=t,
        pos_ned=pos,
        vel_ned=vel,
        acc_ned=acc,
        yaw_rad=yaw,
        yaw_rate_rad_s=yaw_rate,
        rate_hz=f,
        jerk_ned=jerk,
        acc_ff_ned=acc + drag * vel,
        generator="feasible",
        info={
            "v_max_m_s": v_max,
            "a_max_m_s2": a_max,
            "j_max_m_s3": j_max,
            "drag_coeff_per_s": drag,
            "stops": int(np.sum(kind == KIND_STOP)) - 2,
            "blends": int(np.sum(blend)),
            "path_length_m": pieces.total_length_m,
            "profile_duration_s": prof.duration_s,
        },
    )


def _heading(v: FloatArray) -> float | None:
    """NED heading of a direction, radians clockwise from north; None when it is vertical."""
    if is_vertical(v):
        return None
    return math.atan2(float(v[1]), float(v[0]))


def _arrival_heading(pieces: Pieces, k: int) -> float | None:
    """The heading held on arriving at piece ``k``: that of the last line before it that has
    one (a blend ends on its outgoing line's heading; a vertical line has none)."""
    for i in range(k - 1, -1, -1):
        if pieces.kind[i] == KIND_LINE:
            h = _heading(pieces.e1[i])
            if h is not None:
                return h
    return None


def _yaw_along_tangent(tan: FloatArray, curv: FloatArray, sd: FloatArray) -> tuple[FloatArray, FloatArray]:
    tn, te = tan[:, 0], tan[:, 1]
    h2 = tn * tn + te * te
    ok = h2 > 1e-12
    yaw = np.arctan2(te, tn)
    # Vertical tangents have no heading: hold the last one (or the first defined one).
    if np.any(ok) and not np.all(ok):
        idx = np.where(ok, np.arange(len(yaw)), 0)
        np.maximum.accumulate(idx, out=idx)
        first = int(np.argmax(ok))
        idx = np.where(np.arange(len(yaw)) < first, first, idx)
        yaw = yaw[idx]
    elif not np.any(ok):
        yaw = np.zeros_like(yaw)
    dpsi_ds = np.where(ok, (tn * curv[:, 1] - te * curv[:, 0]) / np.where(ok, h2, 1.0), 0.0)
    return yaw, sd * dpsi_ds
