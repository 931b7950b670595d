"""Independent float64 reference of the avoidance module, written from the equations.

This is the oracle the C core is checked against. It is deliberately written in a
different shape from the C: bearings are summed as angles (b_j + yaw) rather than
as rotated vectors, the thesis2018 direction goes through atan2 / fmod exactly as
the original patch did, the low-pass filter is scipy's Butterworth design run
through ``scipy.signal.lfilter``, and everything is vectorised over a batch.

Conventions (see README "Angles and frames"):
- spec profile: element j at bearing angle_offset + j * inc (deg), clockwise,
  inc = increment_f if != 0 else increment; 0 = north (frames 0, 1) or body
  forward (frame 12, then + yaw). Valid: d != 65535, d <= max, and d >= min or
  d == 0 (touching, counted as 1 cm). Weight w = max/d - 1 (eq. 3.12); obstacle
  direction = weighted mean of the unit vectors (eq. 3.11); thrust magnitude
  K (Dmax / d_f - 1)+ on the filtered nearest distance.
- thesis2018: element i at i * increment (uint8) counter-clockwise from the body
  rear, scan stops at the first 65535, valid iff min < d < max, weight
  floor(max / d) - 1 (integer division), bearing pi/2 - atan2(N, E) + yaw,
  thrust 0.5 (max / d_low - 1), held forever.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import signal

UNUSED = 65535
N = 72
G = 9.80665
FRAMES_SUPPORTED = (0, 1, 12)
MIN_DISTANCE_M = 0.01


@dataclass(frozen=True)
class RefParams:
    """Parameters, same meaning and units as bambi_fw.avoidance.AvoidanceParams."""

    profile: str = "spec"
    gain: float = 1.0
    filter_sample_rate_hz: float = 20.0
    filter_cutoff_hz: float = 0.0
    timeout_s: float = 0.5
    fade_s: float = 0.2
    tilt_max_rad: float = np.pi / 4
    thr_max: float = 1.0
    approach_gain: float = 0.0
    hover_thrust: float = 0.5


@dataclass(frozen=True)
class RefScan:
    """Per-message scan summary (n,) arrays; directions in NED."""

    accepted: npt.NDArray[np.bool_]
    sum_ned: npt.NDArray[np.float64]      # (n, 2) weighted direction sum
    weight_abs_sum: npt.NDArray[np.float64]  # (n,) sum of |w_j| (conditioning of the direction)
    direction_norm: npt.NDArray[np.float64]  # (n,) |sum_j w_j u_j| before any fallback direction
    nearest_m: npt.NDArray[np.float64]     # (n,)
    valid_count: npt.NDArray[np.int64]
    dmax_m: npt.NDArray[np.float64]


@dataclass(frozen=True)
class RefResult:
    """Per-cycle outputs (one row per ingest -> thrust -> apply cycle)."""

    scan: RefScan
    thrust_ne: npt.NDArray[np.float64]      # (n, 2)
    thrust_sp_ned: npt.NDArray[np.float64]  # (n, 3)
    distance_m: npt.NDArray[np.float64]     # (n, 2) raw, filtered (of the last accepted scan)
    magnitude: npt.NDArray[np.float64]      # (n,) |thrust| before fading
    cond: npt.NDArray[np.float64]           # (n,) sum|w| / |sum w| of the scan the direction came from


def accepted_mask(msgs: np.ndarray, profile: str) -> npt.NDArray[np.bool_]:
    """Which messages a receiver must accept (field checks only, no timing)."""
    inc_f = msgs["increment_f_deg"].astype(np.float64)
    off = msgs["angle_offset_deg"].astype(np.float64)
    inc = msgs["increment_deg"].astype(np.int64)
    dmin = msgs["min_distance_cm"].astype(np.int64)
    dmax = msgs["max_distance_cm"].astype(np.int64)
    ok = np.isfinite(inc_f) & np.isfinite(off) & (np.abs(off) <= 1e6)
    ok &= ~((inc_f == 0) & (inc == 0)) & (np.abs(inc_f) <= 360.0)
    ok &= (dmax > 0) & (dmin <= dmax)
    if profile == "spec":
        ok &= np.isin(msgs["frame"], FRAMES_SUPPORTED)
    return ok


def _scan_spec(msgs: np.ndarray, yaw_rad: np.ndarray) -> RefScan:
    d = msgs["distances_cm"].astype(np.float64)
    dmin = msgs["min_distance_cm"].astype(np.float64)[:, None]
    dmax = msgs["max_distance_cm"].astype(np.float64)[:, None]
    inc_f = msgs["increment_f_deg"].astype(np.float64)
    inc = np.where(inc_f != 0.0, inc_f, msgs["increment_deg"].astype(np.float64))
    bearing_deg = msgs["angle_offset_deg"].astype(np.float64)[:, None] + np.arange(N) * inc[:, None]
    body = msgs["frame"] == 12
    bearing = np.radians(bearing_deg) + np.where(body, yaw_rad, 0.0)[:, None]
    valid = (d != UNUSED) & (d <= dmax) & ((d >= dmin) | (d == 0))
    d_eff = np.maximum(d, 1.0)
    w = np.where(valid, dmax / d_eff - 1.0, 0.0)
    sum_ned = np.stack([(w * np.cos(bearing)).sum(1), (w * np.sin(bearing)).sum(1)], axis=1)
    nearest = np.where(valid, d_eff, np.inf).min(axis=1)
    nearest = np.where(np.isfinite(nearest), nearest, dmax[:, 0])
    return RefScan(
        accepted=accepted_mask(msgs, "spec"),
        sum_ned=sum_ned,
        weight_abs_sum=np.abs(w).sum(1),
        direction_norm=np.hypot(sum_ned[:, 0], sum_ned[:, 1]),
        nearest_m=nearest / 100.0,
        valid_count=valid.sum(1),
        dmax_m=dmax[:, 0] / 100.0,
    )


def _scan_thesis2018(msgs: np.ndarray, yaw_rad: np.ndarray) -> RefScan:
    d = msgs["distances_cm"].astype(np.int64)
    dmin = msgs["min_distance_cm"].astype(np.int64)[:, None]
    dmax = msgs["max_distance_cm"].astype(np.int64)[:, None]
    before_end = np.cumprod(d != UNUSED, axis=1).astype(bool)  # `break` at the first 65535
    valid = before_end & (d > dmin) & (d < dmax)
    w = np.where(valid, dmax // np.where(valid, d, 1) - 1, 0).astype(np.float64)
    theta = np.arange(N) * np.radians(msgs["increment_deg"].astype(np.float64))[:, None]
    n_loc = (w * -np.cos(theta)).sum(1)
    e_loc = (w * np.sin(theta)).sum(1)
    beta = np.fmod(yaw_rad + (np.pi / 2 - np.arctan2(n_loc, e_loc)), 2 * np.pi)
    sum_ned = np.stack([np.cos(beta), np.sin(beta)], axis=1) * np.hypot(n_loc, e_loc)[:, None]
    # atan2(0, 0) = 0: the direction exists (pi/2 body) even when every weight is 0
    unit_ned = np.stack([np.cos(beta), np.sin(beta)], axis=1)
    has = valid.any(1)
    nearest = np.where(valid, d, dmax).min(axis=1).astype(np.float64)
    return RefScan(
        accepted=accepted_mask(msgs, "thesis2018"),
        sum_ned=np.where(has[:, None], np.where(np.hypot(n_loc, e_loc)[:, None] > 0, sum_ned, unit_ned), 0.0),
        weight_abs_sum=np.abs(w).sum(1),
        direction_norm=np.hypot(n_loc, e_loc),
        nearest_m=nearest / 100.0,
        valid_count=valid.sum(1),
        dmax_m=dmax[:, 0] / 100.0,
    )


def scan(msgs: np.ndarray, yaw_rad: npt.ArrayLike, profile: str = "spec") -> RefScan:
    """Scan summaries for a batch of OBSTACLE_MSG_DTYPE records (no state involved)."""
    yaw = np.asarray(yaw_rad, dtype=np.float64)
    return _scan_spec(msgs, yaw) if profile == "spec" else _scan_thesis2018(msgs, yaw)


def butterworth(sample_rate_hz: float, cutoff_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """2nd-order digital Butterworth (bilinear transform, prewarped at the cutoff)."""
    b, a = signal.butter(2, cutoff_hz, btype="low", fs=sample_rate_hz)
    return b, a


def lowpass_from_first(x: np.ndarray, sample_rate_hz: float, cutoff_hz: float) -> np.ndarray:
    """Filter a sequence, starting in steady state at its first sample (not at 0)."""
    if cutoff_hz == 0.0 or x.size == 0:
        return x.copy()
    b, a = butterworth(sample_rate_hz, cutoff_hz)
    zi = signal.lfilter_zi(b, a) * x[0]
    y, _ = signal.lfilter(b, a, x, zi=zi)
    return y


def _last_index(mask: np.ndarray) -> np.ndarray:
    """For each k, the largest i <= k with mask[i], or -1."""
    idx = np.where(mask, np.arange(mask.size), -1)
    return np.maximum.accumulate(idx) if mask.size else idx


def saturate(thrust_sp_ned: np.ndarray, avoid_ne: np.ndarray, tilt_max_rad: float,
             thr_max: float) -> np.ndarray:
    """Listing 3.3: add, then clip the NE norm to min(|Tz| tan(tilt), sqrt(THR_MAX^2 - Tz^2))."""
    sp = np.asarray(thrust_sp_ned, dtype=np.float64)
    ne = sp[:, :2] + avoid_ne
    tz = sp[:, 2]
    limit = np.minimum(np.abs(tz) * np.tan(tilt_max_rad), np.sqrt(np.maximum(thr_max**2 - tz**2, 0.0)))
    norm = np.hypot(ne[:, 0], ne[:, 1])
    scale = np.where(norm > limit, limit / np.where(norm > 0, norm, 1.0), 1.0)
    return np.column_stack([ne * scale[:, None], tz])


def run(msgs: np.ndarray, yaw_rad: npt.ArrayLike, now_us: npt.ArrayLike, params: RefParams,
        thrust_sp_ned: npt.ArrayLike | None = None, vel_ned: npt.ArrayLike | None = None) -> RefResult:
    """Simulate n cycles (ingest message k at now_us[k], thrust, apply) from a fresh module.

    Message k is rejected (state untouched) if its fields are invalid or now_us goes
    backwards relative to the last accepted message.
    """
    n = msgs.shape[0]
    yaw = np.asarray(yaw_rad, dtype=np.float64)
    t_us = np.asarray(now_us, dtype=np.uint64).astype(np.float64)
    sc = scan(msgs, yaw, params.profile)
    accepted = sc.accepted & np.isfinite(yaw) & (np.abs(yaw) <= 1e6)
    # reject receive times that go back behind the last accepted scan (sequential rule)
    last_t = -np.inf
    for k in np.flatnonzero(accepted):
        if t_us[k] < last_t:
            accepted[k] = False
        else:
            last_t = t_us[k]
    acc_idx = np.flatnonzero(accepted)
    last = _last_index(accepted)
    have = last >= 0
    li = np.maximum(last, 0)

    d_raw = np.zeros(n)
    d_f = np.zeros(n)
    if acc_idx.size:
        raw = sc.nearest_m[acc_idx]
        cutoff = params.filter_cutoff_hz if params.profile == "spec" else 0.0
        filt = lowpass_from_first(raw, params.filter_sample_rate_hz, cutoff)
        pos = np.searchsorted(acc_idx, li)  # accepted scans are in increasing order
        d_raw = np.where(have, raw[pos], 0.0)
        d_f = np.where(have, filt[pos], 0.0)

    # direction: from the last accepted scan whose weighted sum is non-zero
    s_norm = np.hypot(sc.sum_ned[:, 0], sc.sum_ned[:, 1])
    dir_ok = accepted & (s_norm > 0)
    ld = _last_index(dir_ok)
    have_dir = ld >= 0
    ldi = np.maximum(ld, 0)
    unit = sc.sum_ned[ldi] / np.where(s_norm[ldi] > 0, s_norm[ldi], 1.0)[:, None]
    unit = np.where(have_dir[:, None], unit, 0.0)
    # conditioning of the direction: sum|w| / |sum w u|; infinite when the weighted
    # vectors cancel exactly (the direction is then decided by rounding), 0 when all
    # weights are 0 (thesis2018's fixed atan2(0, 0) direction, exact everywhere)
    wsum = sc.weight_abs_sum[ldi]
    dnorm = sc.direction_norm[ldi]
    with np.errstate(divide="ignore", invalid="ignore"):
        cond = np.where(wsum == 0, 0.0, np.where(dnorm > 0, wsum / dnorm, np.inf))
    cond = np.where(have_dir, cond, 0.0)

    dmax = sc.dmax_m[li]
    if params.profile == "spec":
        mag = params.gain * np.maximum(dmax / np.maximum(d_f, MIN_DISTANCE_M) - 1.0, 0.0)
        if vel_ned is not None and params.approach_gain > 0:
            v = np.asarray(vel_ned, dtype=np.float64)
            closing = np.maximum((v[:, :2] * unit).sum(1), 0.0)
            a_req = closing**2 / (2.0 * np.maximum(d_f, MIN_DISTANCE_M))
            in_range = d_raw < dmax  # nothing within range in the last scan: nothing to brake for
            mag = mag + np.where(in_range, params.approach_gain * a_req * params.hover_thrust / G, 0.0)
        age_s = np.maximum(t_us - t_us[li], 0.0) * 1e-6
        late = age_s - params.timeout_s
        if params.fade_s > 0:
            fade = np.clip(1.0 - late / params.fade_s, 0.0, 1.0)
        else:
            fade = np.zeros(n)
        fade = np.where(late <= 0, 1.0, fade)
    else:
        mag = 0.5 * np.maximum(dmax / np.where(d_raw > 0, d_raw, 1.0) - 1.0, 0.0)
        fade = np.ones(n)
    mag = np.where(have, mag, 0.0)
    thrust = -unit * (mag * fade)[:, None]
    if thrust_sp_ned is None:
        out = np.zeros((n, 3))
    else:
        out = saturate(np.asarray(thrust_sp_ned, dtype=np.float64), thrust,
                       params.tilt_max_rad, params.thr_max)
    return RefResult(scan=sc, thrust_ne=thrust, thrust_sp_ned=out,
                     distance_m=np.column_stack([d_raw, d_f]), magnitude=mag, cond=cond)
