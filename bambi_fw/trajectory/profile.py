"""A 1-DoF jerk-limited speed profile along arc length through zones with speed caps.

The path is cut into zones, each with a speed cap. Inside a zone the vehicle either cruises at
one plateau speed or changes speed with a time-optimal S-curve (constant jerk +j, constant
acceleration, constant jerk -j; acceleration is zero at both ends), using that zone's a/j
limits. The change between two neighbouring plateaus happens inside the faster zone, so the
slower zone's cap is never exceeded. Zones that may not host a change (curved blends, where the
acceleration budget is spent on the turn) get host length zero and fly at a single speed.
Plateau speeds are found by a fixed-point iteration that only lowers speeds: a zone keeps the
highest speed whose entry and exit S-curves still fit in its host length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def scurve_time_s(dv: float, a: float, j: float) -> float:
    """Duration of a rest-to-rest-acceleration speed change of |dv|, seconds."""
    dv = abs(dv)
    if dv <= 0.0:
        return 0.0
    if dv >= a * a / j:
        return dv / a + a / j
    return 2.0 * math.sqrt(dv / j)


def scurve_distance_m(v0: float, v1: float, a: float, j: float) -> float:
    """Distance covered by the S-curve from v0 to v1 (the acceleration is symmetric in time)."""
    return 0.5 * (v0 + v1) * scurve_time_s(v1 - v0, a, j)


def _scurve_phases(v0: float, v1: float, a: float, j: float) -> list[tuple[float, float]]:
    """(duration_s, jerk) phases of the S-curve from v0 to v1."""
    dv = v1 - v0
    sign = 1.0 if dv > 0 else -1.0
    dv = abs(dv)
    if dv <= 0.0:
        return []
    if dv >= a * a / j:
        t1 = a / j
        return [(t1, sign * j), (dv / a - t1, 0.0), (t1, -sign * j)]
    t1 = math.sqrt(dv / j)
    return [(t1, sign * j), (t1, -sign * j)]


@dataclass(frozen=True)
class Zones:
    """Per-zone inputs: ``length_m``, ``host_m`` (length usable for speed changes), ``cap_m_s``,
    ``acc_m_s2`` and ``jerk_m_s3`` (tangential limits for changes hosted in the zone)."""

    length_m: FloatArray
    host_m: FloatArray
    cap_m_s: FloatArray
    acc_m_s2: FloatArray
    jerk_m_s3: FloatArray


def _need(z: Zones, k: int, w: float, prev: float, nxt: float) -> float:
    a, j = float(z.acc_m_s2[k]), float(z.jerk_m_s3[k])
    need = 0.0
    if w > prev:
        need += scurve_distance_m(prev, w, a, j)
    if w > nxt:
        need += scurve_distance_m(w, nxt, a, j)
    return need


def _best(z: Zones, k: int, prev: float, nxt: float) -> float:
    cap = float(z.cap_m_s[k])
    host = float(z.host_m[k])
    lo = min(cap, prev, nxt)
    if host <= 0.0 or cap <= lo:
        return lo
    if _need(z, k, cap, prev, nxt) <= host:
        return cap
    hi = cap
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _need(z, k, mid, prev, nxt) <= host:
            lo = mid
        else:
            hi = mid
    return lo


def plateau_speeds(z: Zones, max_sweeps: int = 1000) -> FloatArray:
    """Highest plateau speed per zone such that every speed change fits; starts and ends at rest."""
    n = len(z.length_m)
    w = np.minimum(z.cap_m_s.astype(np.float64), np.inf)

    def nb(k: int) -> tuple[float, float]:
        return (float(w[k - 1]) if k > 0 else 0.0, float(w[k + 1]) if k + 1 < n else 0.0)

    for _ in range(max_sweeps):
        largest = 0.0
        for order in (range(n), range(n - 1, -1, -1)):
            for k in order:
                prev, nxt = nb(k)
                new = _best(z, k, prev, nxt)
                if new < w[k]:
                    largest = max(largest, float(w[k] - new))
                    w[k] = new
        # Speeds only ever decrease and the constraints are continuous, so the sweeps converge
        # to a feasible assignment; stop once nothing moves by more than a nanometre per second.
        if largest < 1e-9:
            break
    return w


@dataclass(frozen=True)
class Profile:
    """Constant-jerk phases: start time, duration, start s, speed, acceleration, jerk, and the
    zone each phase belongs to."""

    t0_s: FloatArray
    dur_s: FloatArray
    s0_m: FloatArray
    v0_m_s: FloatArray
    a0_m_s2: FloatArray
    jerk_m_s3: FloatArray
    zone: NDArray[np.int64]

    @property
    def duration_s(self) -> float:
        return float(self.t0_s[-1] + self.dur_s[-1]) if len(self.t0_s) else 0.0

    def evaluate(
        self, t_s: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.int64]]:
        """s, ds/dt, d2s/dt2, d3s/dt3 and the zone index at times t_s (clamped to the profile)."""
        t = np.clip(np.asarray(t_s, dtype=np.float64), 0.0, self.duration_s)
        idx = np.clip(np.searchsorted(self.t0_s, t, side="right") - 1, 0, len(self.t0_s) - 1)
        tau = np.clip(t - self.t0_s[idx], 0.0, self.dur_s[idx])
        j = self.jerk_m_s3[idx]
        a0 = self.a0_m_s2[idx]
        v0 = self.v0_m_s[idx]
        s = self.s0_m[idx] + v0 * tau + a0 * tau**2 / 2.0 + j * tau**3 / 6.0
        v = v0 + a0 * tau + j * tau**2 / 2.0
        a = a0 + j * tau
        # At the very end the vehicle is at rest; report zero jerk there, not the last phase's.
        jerk = np.where(t >= self.duration_s, 0.0, j)
        return s, np.maximum(v, 0.0), a, jerk, self.zone[idx]


def build_profile(z: Zones, s_start_m: FloatArray, w: FloatArray, dwell_s: FloatArray | None = None) -> Profile:
    """Phases for plateau speeds ``w``; each zone is re-anchored at its exact start ``s_start_m``.

    ``dwell_s`` gives a rest time per zone (used at stops, where the vehicle turns its yaw).
    """
    rows: list[tuple[float, float, float, float, float, float, int]] = []
    t = 0.0
    n = len(w)

    def run(phases: list[tuple[float, float]], s: float, v: float, zone: int) -> tuple[float, float]:
        nonlocal t
        acc = 0.0
        for dur, jerk in phases:
            if dur <= 0.0:
                continue
            rows.append((t, dur, s, v, acc, jerk, zone))
            s += v * dur + acc * dur**2 / 2.0 + jerk * dur**3 / 6.0
            v += acc * dur + jerk * dur**2 / 2.0
            acc += jerk * dur
            t += dur
        return s, v

    for k in range(n):
        wk = float(w[k])
        prev = float(w[k - 1]) if k > 0 else 0.0
        nxt = float(w[k + 1]) if k + 1 < n else 0.0
        a, j = float(z.acc_m_s2[k]), float(z.jerk_m_s3[k])
        s = float(s_start_m[k])
        s_end = s + float(z.length_m[k])
        if wk > prev:
            s, _ = run(_scurve_phases(prev, wk, a, j), s, prev, k)
        decel = scurve_distance_m(wk, nxt, a, j) if wk > nxt else 0.0
        plateau = s_end - decel - s
        if wk <= 0.0 and float(z.length_m[k]) > 0.0:
            raise RuntimeError(f"zone {k} of length {float(z.length_m[k])} m got zero speed")
        # A plateau of -1e-12 m is the sweeps' convergence tolerance, not a real overlap.
        if plateau > 0.0 and wk > 0.0:
            rows.append((t, plateau / wk, s, wk, 0.0, 0.0, k))
            t += plateau / wk
        if wk > nxt:
            run(_scurve_phases(wk, nxt, a, j), s_end - decel, wk, k)
        if dwell_s is not None and wk <= 0.0 and float(dwell_s[k]) > 0.0:
            rows.append((t, float(dwell_s[k]), s_end, 0.0, 0.0, 0.0, k))
            t += float(dwell_s[k])
    if not rows:
        rows.append((0.0, 0.0, float(s_start_m[0]), 0.0, 0.0, 0.0, 0))
    arr = np.asarray(rows, dtype=np.float64)
    return Profile(
        arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3], arr[:, 4], arr[:, 5], arr[:, 6].astype(np.int64)
    )
