"""Independent float64 reference of the avoidance module, written from the equations.

This is the oracle the C core is checked against. It is deliberately written in a
different shape from the C: bearings are summed as angles (b_j + yaw) rather than
as rotated vectors, the thesis2018 direction goes through atan2 / fmod exactly as
the original patch did, the low-pass filter is scipy's Butterworth design run
through ``scipy.signal.lfilter``, and everything is vectorised over a batch.

Conventions (see README "Angles and frames"):
- spec and eq2018 ingest: element j at bearing angle_offset + j * inc (deg), clockwise,
  inc = increment_f if != 0 else increment; 0 = north (frames 0, 1) or body
  forward (frame 12, then + yaw). Valid: d != 65535, d <= max, and d >= min or
  d == 0 (touching, counted as 1 cm). Weight w = max/d - 1 (eq. 3.12).
- spec: F = -K (Dmax / d_f - 1)+ * S / W with S = sum w_j^2 u_j, W = sum w_j^2 (the
  magnitude of eq. 3.12 scaled by the scan's coherence |S| / W, along -S; no held
  direction), then the braking layer (bambi/bf_brake.h): per closing element
  h = d - d_keep - v tau - v^2 / (2 a), bound A = k a_max, least-norm correction of the
  most violated bound, then of the vertex with the next one; saturation keeps the
  braking direction first. Before that, the hold (_hold): an element's last obstacle
  reading of the last hold_s stands in where the scan returns none, counted down by the
  closing speed, until the vehicle has flown hold_travel_m across the element's ray.
- eq2018: obstacle direction = weighted mean of the unit vectors (eq. 3.11), held when it
  vanishes; thrust magnitude K (Dmax / d_f - 1)+ on the filtered nearest distance.
- thesis2018: element i at i * increment (uint8) counter-clockwise from the body
  rear, scan stops at the first 65535, valid iff min < d < max, weight
  floor(max / d) - 1 (integer division), bearing pi/2 - atan2(N, E) + yaw,
  thrust 0.5 (max / d_low - 1), held forever.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt
from scipy import signal

UNUSED = 65535
N = 72
G = 9.80665
FRAMES_SUPPORTED = (0, 1, 12)
MIN_DISTANCE_M = 0.01
REPULSION_CAP = 4.0  # spec: apply() adds at most this many thr_max of repulsion


@dataclass(frozen=True)
class RefParams:
    """Parameters, same meaning and units as bambi_fw.avoidance.AvoidanceParams."""

    profile: str = "spec"
    gain: float = 0.0
    repulsion_range_m: float = 0.0
    filter_sample_rate_hz: float = 20.0
    filter_cutoff_hz: float = 0.0
    timeout_s: float = 0.5
    fade_s: float = 0.2
    tilt_max_rad: float = np.pi / 4
    thr_max: float = 1.0
    approach_gain: float = 0.0
    hover_thrust: float = 0.5
    d_keep_m: float = 1.0
    delay_s: float = 0.4
    gamma_per_s: float = 1.0
    gamma_clear_per_s: float = 2.5
    brake_accel_frac: float = 0.7
    brake_unseen: bool = True
    dist_tau_s: float = 0.5
    hold_s: float = 3.0
    hold_travel_m: float = 0.5

    @property
    def brake_accel_m_s2(self) -> float:
        """a_brake = frac g min(tan(tilt_max), sqrt(thr_max^2 - hover^2) / hover)."""
        room = self.thr_max**2 - self.hover_thrust**2
        by_thrust = np.sqrt(room) / self.hover_thrust if room > 0 else 0.0
        return float(self.brake_accel_frac * G * min(np.tan(self.tilt_max_rad), by_thrust))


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
    #: spec: sum_j w_j^2 u_j (n, 2) and sum_j w_j^2 (n,); eq2018 / thesis2018: zeros
    sum2_ned: npt.NDArray[np.float64] | None = None
    weight2_sum: npt.NDArray[np.float64] | None = None
    #: spec: element bearings, NED rad (n, 72), and braking distances, m (n, 72; NaN = none);
    #: brake_clear: the element is a "no obstacle" reading put at max_distance (or a reading
    #: at exactly max_distance: the same distance, the same rate)
    bearing_rad: npt.NDArray[np.float64] | None = None
    brake_dist_m: npt.NDArray[np.float64] | None = None
    brake_clear: npt.NDArray[np.bool_] | None = None
    #: spec with hold_s > 0: per message, the elements a held reading stood in for
    held_count: npt.NDArray[np.int64] | None = None


@dataclass(frozen=True)
class RefResult:
    """Per-cycle outputs (one row per ingest -> thrust -> apply cycle)."""

    scan: RefScan
    thrust_ne: npt.NDArray[np.float64]      # (n, 2)
    thrust_sp_ned: npt.NDArray[np.float64]  # (n, 3)
    distance_m: npt.NDArray[np.float64]     # (n, 2) raw, filtered (of the last accepted scan)
    magnitude: npt.NDArray[np.float64]      # (n,) eq. 3.12 magnitude K (Dmax/d_f - 1)+ (+ approach)
    cond: npt.NDArray[np.float64]           # (n,) direction conditioning of the scan it came from
    #: (n, 2) braking correction, NE (zeros where the layer did not act)
    brake_ne: npt.NDArray[np.float64] | None = None
    #: (n,) the braking decision's conditioning: the smallest relative gap between the
    #: chosen elements' violations and the runners-up (near 0: float32 may pick another)
    brake_gap: npt.NDArray[np.float64] | None = None
    #: (n,) True where the braking layer acted
    braked: npt.NDArray[np.bool_] | None = None
    #: (n,) error scale of the braking step (see BrakeResult.scale; 0 where it did not act)
    brake_scale: npt.NDArray[np.float64] | None = None
    #: (n,) True where no thrust met every braking bound (the result is a compromise)
    brake_infeasible: npt.NDArray[np.bool_] | None = None


def accepted_mask(msgs: np.ndarray, profile: str) -> npt.NDArray[np.bool_]:
    """Which messages a receiver must accept (field checks only, no timing).

    spec and eq2018 check the frame; the 2018 patch ignored it."""
    inc_f = msgs["increment_f_deg"].astype(np.float64)
    off = msgs["angle_offset_deg"].astype(np.float64)
    inc = msgs["increment_deg"].astype(np.int64)
    dmin = msgs["min_distance_cm"].astype(np.int64)
    dmax = msgs["max_distance_cm"].astype(np.int64)
    ok = np.isfinite(inc_f) & np.isfinite(off) & (np.abs(off) <= 1e6)
    ok &= ~((inc_f == 0) & (inc == 0)) & (np.abs(inc_f) <= 360.0)
    ok &= (dmax > 0) & (dmin <= dmax)
    if profile != "thesis2018":
        ok &= np.isin(msgs["frame"], FRAMES_SUPPORTED)
    return ok


def _scan_spec(msgs: np.ndarray, yaw_rad: np.ndarray, brake_unseen: bool = True,
               rep_range_m: float = 0.0) -> RefScan:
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
    # spec: weights of range R = min(rep_range, Dmax), max(0, R/d - 1)
    r_cm = np.minimum(rep_range_m * 100.0, dmax) if rep_range_m > 0 else dmax
    w_r = np.where(valid, np.maximum(r_cm / d_eff - 1.0, 0.0), 0.0)
    w2 = w_r * w_r
    sum2 = np.stack([(w2 * np.cos(bearing)).sum(1), (w2 * np.sin(bearing)).sum(1)], axis=1)
    clear = (d > dmax) & (d != UNUSED) & brake_unseen
    brake_d = np.where(valid, d_eff, np.where(clear, dmax, np.nan)) / 100.0
    return RefScan(
        accepted=accepted_mask(msgs, "spec"),
        sum_ned=sum_ned,
        weight_abs_sum=np.abs(w).sum(1),
        direction_norm=np.hypot(sum_ned[:, 0], sum_ned[:, 1]),
        nearest_m=nearest / 100.0,
        valid_count=valid.sum(1),
        dmax_m=dmax[:, 0] / 100.0,
        sum2_ned=sum2,
        weight2_sum=w2.sum(1),
        bearing_rad=bearing,
        brake_dist_m=brake_d,
        brake_clear=np.isfinite(brake_d) & (brake_d >= dmax / 100.0),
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


def scan(msgs: np.ndarray, yaw_rad: npt.ArrayLike, profile: str = "spec",
         brake_unseen: bool = True, rep_range_m: float = 0.0) -> RefScan:
    """Scan summaries for a batch of OBSTACLE_MSG_DTYPE records (no state involved)."""
    yaw = np.asarray(yaw_rad, dtype=np.float64)
    if profile == "thesis2018":
        return _scan_thesis2018(msgs, yaw)
    return _scan_spec(msgs, yaw, brake_unseen, rep_range_m if profile == "spec" else 0.0)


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
             thr_max: float, brake_ne: np.ndarray | None = None,
             keep_ne: np.ndarray | None = None) -> np.ndarray:
    """Listing 3.3: add, then clip the NE norm to min(|Tz| tan(tilt), sqrt(THR_MAX^2 - Tz^2)).

    With a priority direction k (unit rows of keep_ne; zero rows: none), the component of
    the sum along k, if positive, is kept up to the limit and the part across k is cut first.
    """
    sp = np.asarray(thrust_sp_ned, dtype=np.float64)
    ne = sp[:, :2] + avoid_ne
    if brake_ne is not None:
        ne = ne + brake_ne
    tz = sp[:, 2]
    limit = np.minimum(np.abs(tz) * np.tan(tilt_max_rad), np.sqrt(np.maximum(thr_max**2 - tz**2, 0.0)))
    norm = np.hypot(ne[:, 0], ne[:, 1])
    scale = np.where(norm > limit, limit / np.where(norm > 0, norm, 1.0), 1.0)
    out = ne * scale[:, None]
    if keep_ne is not None:
        k = keep_ne
        along = (ne * k).sum(1)
        across = ne - along[:, None] * k
        room = np.sqrt(np.maximum(limit**2 - along**2, 0.0))
        an = np.hypot(across[:, 0], across[:, 1])
        cut = np.where(an > room, room / np.where(an > 0, an, 1.0), 1.0)
        kept = np.where((along >= limit)[:, None], limit[:, None] * k,
                        along[:, None] * k + across * cut[:, None])
        use = (np.abs(k).sum(1) > 0) & (norm > limit) & (along > 0)
        out = np.where(use[:, None], kept, out)
    return np.column_stack([out, tz])


@dataclass(frozen=True)
class BrakeInputs:
    """Per-cycle inputs of the braking layer, NED (only rows with `on` matter)."""

    on: npt.NDArray[np.bool_]       # (n,) spec, velocity given, a scan, not fully faded
    bearing: np.ndarray             # (n, 72) element bearings, rad
    dist_m: np.ndarray              # (n, 72) braking distance, NaN = no constraint
    clear: np.ndarray               # (n, 72) bool: a "no obstacle" reading (at max_distance)
    vel: np.ndarray                 # (n, 2) m/s
    t0: np.ndarray                  # (n, 2) setpoint + repulsion, normalised
    tau_s: np.ndarray               # (n,) delay + scan age, s


def _brake_bounds(p: RefParams, b: BrakeInputs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit vectors (n, 72, 2), closing speeds (n, 72) and thrust bounds A_j (n, 72; +inf
    where an element sets no constraint), from h = d - d_keep - v+ tau - v+^2 / (2 a)."""
    a = p.brake_accel_m_s2
    k = p.hover_thrust / G
    u = np.stack([np.cos(b.bearing), np.sin(b.bearing)], axis=2)
    v = (u * b.vel[:, None, :]).sum(2)
    vp = np.maximum(v, 0.0)
    tau = b.tau_s[:, None]
    h = b.dist_m - p.d_keep_m - vp * tau - vp**2 / (2.0 * a)
    gamma = np.where(b.clear, p.gamma_clear_per_s, p.gamma_per_s)
    num = gamma * h - v
    tau0 = 0.15  # BF_BRAKE_MIN_TAU0_S
    with np.errstate(invalid="ignore"):
        a_max = np.where(num >= 0, num / (tau + vp / a), num / tau0)
    bound = np.where(np.isfinite(b.dist_m), k * a_max, np.inf)
    return u, v, bound


def _pick(viol: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Most violated element per row (first on ties), its violation, and the relative gap
    to the runner-up (how clear the choice is)."""
    j = np.argmax(viol, axis=1)
    rows = np.arange(viol.shape[0])
    best = viol[rows, j]
    rest = viol.copy()
    rest[rows, j] = -np.inf
    second = rest.max(axis=1)
    scale = np.maximum(np.abs(best), 1e-6)
    gap = np.where(np.isfinite(second), (best - second) / scale, np.inf)
    return j, best, gap


@dataclass(frozen=True)
class BrakeResult:
    """What the braking layer does in each cycle (before fading)."""

    correction: np.ndarray   # (n, 2) NE, normalised
    acted: np.ndarray        # (n,) bool
    gap: np.ndarray          # (n,) relative gap of the element choices (inf: cannot flip)
    scale: np.ndarray        # (n,) error scale: (|t0| + |A1| + |A2|) * (1 + 1/|det| at a vertex)
    keep: np.ndarray         # (n, 2) saturation priority -u_j1 where A_j1 < 0, else zeros
    infeasible: np.ndarray   # (n,) bool: no thrust meets every bound


def brake(p: RefParams, b: BrakeInputs) -> BrakeResult:
    """The braking correction (before fading), from the equations of bambi/bf_brake.h."""
    with np.errstate(invalid="ignore", over="ignore"):
        return _brake(p, b)


@dataclass(frozen=True)
class _Line:
    """The least-norm point of the bounds with element j on its line, per row."""

    t: np.ndarray           # (n, 2)
    other: np.ndarray       # (n,) index of the second active bound, -1 = none
    next: np.ndarray        # (n,) on a line with no feasible point: the line to try next, else -1
    infeasible: np.ndarray  # (n,) bool
    amp: np.ndarray         # (n,) error amplification of the step (1 / |t . u_other|)


def _on_line(u: np.ndarray, bound: np.ndarray, j: np.ndarray, t0: np.ndarray,
             tol: np.ndarray) -> _Line:
    rows = np.arange(u.shape[0])
    uj = u[rows, j]
    aj = bound[rows, j]
    t1 = t0 - ((t0 * uj).sum(1) - aj)[:, None] * uj
    line = np.column_stack([-uj[:, 1], uj[:, 0]])
    c = (u * line[:, None, :]).sum(2)
    slack = bound - (u * t1[:, None, :]).sum(2)
    other = np.isfinite(bound) & (np.arange(u.shape[1])[None, :] != j[:, None])
    up = other & (c > 1e-3)
    down = other & (c < -1e-3)
    par = other & ~up & ~down
    s_hi_all = np.where(up, slack / np.where(up, c, 1.0), np.inf)
    s_lo_all = np.where(down, slack / np.where(down, c, 1.0), -np.inf)
    j_hi = np.argmin(s_hi_all, axis=1)
    j_lo = np.argmax(s_lo_all, axis=1)
    hi = s_hi_all[rows, j_hi]
    lo = s_lo_all[rows, j_lo]
    c_hi = np.where(np.isfinite(hi), np.abs(c[rows, j_hi]), 1.0)
    c_lo = np.where(np.isfinite(lo), np.abs(c[rows, j_lo]), 1.0)
    slack_par = np.where(par, slack, np.inf)
    j_par = np.argmin(slack_par, axis=1)
    blocked = slack_par[rows, j_par] < -tol
    u_par = u[rows, j_par]
    same = (u_par * uj).sum(1) > 0
    k_par = np.where(same, 1.0, 0.5) * np.where(blocked, slack_par[rows, j_par], 0.0)
    t_par = t1 + k_par[:, None] * u_par
    # a slack's rounding becomes tol / c in steps: bounds meeting in one point stay feasible
    bad_line = lo > hi + tol / c_lo + tol / c_hi
    clamp_hi = ~bad_line & (hi < 0)
    clamp_lo = ~bad_line & ~clamp_hi & (lo > 0)
    step = np.where(bad_line, 0.5 * (lo + hi), np.where(clamp_hi, hi, np.where(clamp_lo, lo, 0.0)))
    step = np.where(np.isfinite(step), step, 0.0)
    t_line = t1 + step[:, None] * line
    other_j = np.where(clamp_hi, j_hi, np.where(clamp_lo, j_lo, -1))
    # on an empty line: the more violated of the two bounds that close it is the next line
    v_lo = (t0 * u[rows, j_lo]).sum(1) - bound[rows, j_lo]
    v_hi = (t0 * u[rows, j_hi]).sum(1) - bound[rows, j_hi]
    nxt = np.where(~blocked & bad_line, np.where(v_lo > v_hi, j_lo, j_hi), -1)
    c_other = np.where(clamp_hi, c[rows, j_hi], np.where(clamp_lo, c[rows, j_lo], 1.0))
    return _Line(t=np.where(blocked[:, None], t_par, t_line),
                 other=np.where(blocked, j_par, other_j), next=nxt,
                 infeasible=np.where(blocked, ~same, bad_line),
                 amp=np.where(blocked, 1.0, 1.0 / np.maximum(np.abs(c_other), 1e-3)))


def _drop_first(u: np.ndarray, j1: np.ndarray, j2: np.ndarray, t0: np.ndarray,
                t: np.ndarray) -> np.ndarray:
    """Rows whose multiplier of j1 is negative in t0 - t = l1 u1 + l2 u2."""
    rows = np.arange(u.shape[0])
    u1 = u[rows, j1]
    u2 = u[rows, np.maximum(j2, 0)]
    e = t0 - t
    det = u1[:, 0] * u2[:, 1] - u1[:, 1] * u2[:, 0]
    ok = (j2 >= 0) & (np.abs(det) > 1e-3)
    l1 = (e[:, 0] * u2[:, 1] - e[:, 1] * u2[:, 0]) / np.where(ok, det, 1.0)
    return ok & (l1 < 0)


MAX_SWITCHES = 4  # lines tried by the active-set search (BF_BRAKE_MAX_SWITCHES)


def _brake(p: RefParams, b: BrakeInputs) -> BrakeResult:
    n = b.on.shape[0]
    u, _, bound = _brake_bounds(p, b)
    rows = np.arange(n)
    viol1 = (u * b.t0[:, None, :]).sum(2) - bound
    j1, v1, gap1 = _pick(np.where(b.on[:, None], viol1, -np.inf))
    acted = b.on & (v1 > 0)
    tol = 1e-5 * (1.0 + np.abs(b.t0).sum(1) + np.abs(np.where(acted, v1, 0.0)))
    active = j1.copy()
    going = acted.copy()
    res = _on_line(u, bound, active, b.t0, tol)
    t, other, nxt_j, infeasible, amp = res.t, res.other, res.next, res.infeasible, res.amp
    # the last line point that met every bound (used when the search ends on an empty line)
    have_f = ~infeasible
    f_t, f_active, f_other, f_amp = t.copy(), active.copy(), other.copy(), amp.copy()
    for k in range(MAX_SWITCHES - 1):
        to_next = going & (nxt_j >= 0)
        drop = going & (nxt_j < 0) & ~infeasible & (other >= 0) & _drop_first(u, active, other, b.t0, t)
        switch = to_next | drop
        if not switch.any():
            break
        active = np.where(to_next, nxt_j, np.where(drop, other, active))
        line = _on_line(u, bound, active, b.t0, tol)
        t = np.where(switch[:, None], line.t, t)
        other = np.where(switch, line.other, other)
        nxt_j = np.where(switch, line.next, nxt_j)
        infeasible = np.where(switch, line.infeasible, infeasible)
        amp = np.where(switch, line.amp, amp)
        going = switch
        keep_f = switch & ~line.infeasible
        have_f |= keep_f
        f_t = np.where(keep_f[:, None], line.t, f_t)
        f_active = np.where(keep_f, active, f_active)
        f_other = np.where(keep_f, line.other, f_other)
        f_amp = np.where(keep_f, line.amp, f_amp)
    back = infeasible & have_f
    t = np.where(back[:, None], f_t, t)
    active = np.where(back, f_active, active)
    other = np.where(back, f_other, other)
    amp = np.where(back, f_amp, amp)
    infeasible = infeasible & ~back
    corr = np.where(acted[:, None], t - b.t0, 0.0)
    # Everything after the choice of the first line is continuous in the inputs (clamping,
    # min, max); that choice is not: two near-equal violations in different directions can
    # flip in float32. The gap says how clear it was.
    gap = np.where(acted, gap1, np.inf)
    a_act = bound[rows, active]
    a_oth = np.where(other >= 0, bound[rows, np.maximum(other, 0)], 0.0)
    mag = np.abs(b.t0).sum(1) + np.abs(np.where(acted, a_act, 0.0)) + np.abs(np.where(np.isfinite(a_oth), a_oth, 0.0))
    scale = np.where(acted, mag * (1.0 + amp), 0.0)
    # saturation priority: a single active bound asking for a push away
    single_push = acted & (other < 0) & (a_act < 0)
    keep = np.where(single_push[:, None], -u[rows, active], 0.0)
    return BrakeResult(correction=corr, acted=acted, gap=gap, scale=scale, keep=keep,
                       infeasible=acted & infeasible)


def _time_rules(t_us: np.ndarray, fields_ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which ingests and which thrust calls are accepted, cycle by cycle (ingest k then
    thrust k, both at t_k): an ingest needs t_k >= the last accepted scan and thrust call,
    a thrust call t_k >= the last accepted scan and the previous accepted thrust call."""
    n = t_us.shape[0]
    ingest = np.zeros(n, dtype=bool)
    thrust = np.zeros(n, dtype=bool)
    last_scan = last_thrust = -np.inf
    for k in range(n):
        if fields_ok[k] and t_us[k] >= last_scan and t_us[k] >= last_thrust:
            ingest[k] = True
            last_scan = t_us[k]
        if t_us[k] >= last_scan and t_us[k] >= last_thrust:
            thrust[k] = True
            last_thrust = t_us[k]
    return ingest, thrust


OBS_MAX_DT_S = 0.2   # BF_AVOIDANCE_OBS_MAX_DT_US
OBS_MAX_M_S2 = 20.0  # BF_AVOIDANCE_OBS_MAX_M_S2
HOLD_MAX_TURN_RAD = np.radians(2.5)  # BF_BRAKE_HOLD_MAX_TURN_RAD
MAX_SPEED_M_S = 1000.0  # BF_AVOIDANCE_MAX_SPEED_M_S: larger velocity components are refused


def _increment_key(msgs: np.ndarray) -> np.ndarray:
    """(n, 2) the element table's inputs per message, as float32 values: the increment
    (increment_f if != 0, else increment) and angle_offset."""
    inc_f = msgs["increment_f_deg"].astype(np.float32)
    inc = np.where(inc_f != 0, inc_f, msgs["increment_deg"].astype(np.float32))
    return np.column_stack([inc, msgs["angle_offset_deg"].astype(np.float32)]).astype(np.float64)


def _hold(sc: RefScan, msgs: np.ndarray, yaw: np.ndarray, t_us: np.ndarray,
          accepted: np.ndarray, thr_ok: np.ndarray, vel: np.ndarray | None,
          p: RefParams) -> RefScan:
    """The braking layer's hold (bambi/bf_brake.h, bf_brake_hold_t), scan by scan.

    Per element, the last obstacle reading (distance below max_distance) of the last hold_s
    that has moved at most hold_travel_m off the element's ray (|v x u_j| times its age),
    counted down by what the vehicle has closed in since:
        d_held = max(d_seen - max(0, v . u_j) (t - t_seen), 0),
    v the velocity of the last accepted thrust call before the scan. It stands in where the
    scan returns no obstacle in the element (unknown or "no obstacle") and it lies within
    the scan's max_distance (and then counts as an obstacle, not as a "no obstacle"
    reading). One candidate per element: any obstacle reading replaces it; it goes when it
    has expired or is not used. All go when the element table is rebuilt (the increment or
    offset changed) or when the frame has turned by more than 2.5 deg from where they were
    seen (body-frame scans: yaw)."""
    hold_us = round(p.hold_s * 1e6)
    if hold_us <= 0:
        return sc
    dist = sc.brake_dist_m.copy()
    clear = sc.brake_clear.copy()
    count = np.zeros(dist.shape[0], dtype=np.int64)
    key = _increment_key(msgs)
    turn = np.where(msgs["frame"] == 12, yaw, 0.0)
    held = np.full(N, np.nan)         # d_seen, m (NaN: no candidate)
    seen = np.zeros(N)                # t_seen, us
    ref_turn = 0.0
    prev_key = None
    # the velocity known at ingest k: that of the last accepted thrust call before cycle k
    thr_before = np.r_[-1, _last_index(thr_ok)[:-1]]
    for k in np.flatnonzero(accepted):
        last_thr = int(thr_before[k])
        rebuilt = prev_key is None or not np.array_equal(key[k], prev_key)
        prev_key = key[k]
        if rebuilt or np.cos(turn[k] - ref_turn) < np.cos(HOLD_MAX_TURN_RAD):
            held[:] = np.nan
            ref_turn = turn[k]
        d = dist[k]
        obstacle = np.isfinite(d) & ~clear[k]
        age = t_us[k] - seen
        v = vel[last_thr, :2] if (vel is not None and last_thr >= 0) else np.zeros(2)
        u = np.stack([np.cos(sc.bearing_rad[k]), np.sin(sc.bearing_rad[k])], axis=1)
        # across the element: how far the reading has moved off its ray since it was seen
        lateral = np.abs(u[:, 0] * v[1] - u[:, 1] * v[0])
        live = (np.isfinite(held) & (age <= hold_us)
                & (lateral * age * 1e-6 <= p.hold_travel_m))
        counted = np.full(N, np.inf)
        if live.any():
            closing = np.maximum(u @ v, 0.0)
            counted = np.where(live, np.maximum(held - closing * age * 1e-6, 0.0), np.inf)
        use = ~obstacle & (counted < sc.dmax_m[k])
        # an obstacle reading is the element's hold from now on (use excludes obstacles)
        held = np.where(obstacle, d, np.where(use, held, np.nan))
        seen = np.where(obstacle, t_us[k], seen)
        dist[k] = np.where(use, counted, d)
        clear[k] = clear[k] & ~use
        count[k] = int(use.sum())
    return replace(sc, brake_dist_m=dist, brake_clear=clear, held_count=count)


def _row(b: BrakeInputs, k: int, t0: np.ndarray) -> BrakeInputs:
    return BrakeInputs(on=b.on[k:k + 1], bearing=b.bearing[k:k + 1], dist_m=b.dist_m[k:k + 1],
                       clear=b.clear[k:k + 1], vel=b.vel[k:k + 1], t0=t0[None, :],
                       tau_s=b.tau_s[k:k + 1])


def _run_observed(p: RefParams, b: BrakeInputs, sp: np.ndarray, rep: np.ndarray,
                  t_us: np.ndarray, vel: np.ndarray, thr_ok: np.ndarray
                  ) -> tuple[np.ndarray, BrakeResult]:
    """Cycle by cycle, with the disturbance observer: the estimate the braking layer checks
    against depends on the previous cycle's output, so this cannot be vectorised over cycles.

    An accepted thrust call at t_k with velocity v_k updates, if the previous accepted call
    (t_p, v_p) was 0 < t_k - t_p <= 0.2 s before and an apply has put out T_out since,
        d += dt / (tau + dt) * ((v_k - v_p) / dt - (g / hover) T_out),
    each axis clamped to +-20 m/s^2; the braking layer then checks setpoint + repulsion +
    (hover / g) d."""
    n = sp.shape[0]
    k_thrust = p.hover_thrust / G
    d = np.zeros(2)
    prev_v = None
    prev_t = 0.0
    t_out = None
    outs = np.zeros((n, 3))
    rows: list[BrakeResult] = []
    for k in range(n):
        if thr_ok[k]:
            if prev_v is not None and t_out is not None:
                dt = (t_us[k] - prev_t) * 1e-6
                if 0 < dt <= OBS_MAX_DT_S:
                    raw = (vel[k] - prev_v) / dt - t_out / k_thrust
                    d = np.clip(d + dt / (p.dist_tau_s + dt) * (raw - d), -OBS_MAX_M_S2, OBS_MAX_M_S2)
            prev_v, prev_t = vel[k], t_us[k]
        t0 = b.t0[k]
        br = brake(p, _row(b, k, t0 + k_thrust * d))
        rows.append(br)
        o = saturate(sp[k:k + 1], rep[k:k + 1], p.tilt_max_rad, p.thr_max, br.correction, br.keep)
        outs[k] = o[0]
        t_out = o[0, :2]
    cat = BrakeResult(correction=np.concatenate([r.correction for r in rows]),
                      acted=np.concatenate([r.acted for r in rows]),
                      gap=np.concatenate([r.gap for r in rows]),
                      scale=np.concatenate([r.scale for r in rows]),
                      keep=np.concatenate([r.keep for r in rows]),
                      infeasible=np.concatenate([r.infeasible for r in rows]))
    return outs, cat


def run(msgs: np.ndarray, yaw_rad: npt.ArrayLike, now_us: npt.ArrayLike, params: RefParams,
        thrust_sp_ned: npt.ArrayLike | None = None, vel_ned: npt.ArrayLike | None = None) -> RefResult:
    """Simulate n cycles (ingest message k at now_us[k], thrust, apply) from a fresh module.

    Message k is rejected (state untouched) if its fields are invalid or now_us goes
    backwards relative to the last accepted message; a thrust call is rejected if its time
    is before the last accepted scan or the previous thrust call (its output row is then
    0 and apply uses the previous call's thrust, as the C batch does).
    """
    n = msgs.shape[0]
    prof = params.profile
    yaw = np.asarray(yaw_rad, dtype=np.float64)
    t_us = np.asarray(now_us, dtype=np.uint64).astype(np.float64)
    sc = scan(msgs, yaw, prof, params.brake_unseen, params.repulsion_range_m)
    accepted, thr_ok = _time_rules(t_us, sc.accepted & np.isfinite(yaw) & (np.abs(yaw) <= 1e6))
    acc_idx = np.flatnonzero(accepted)
    last = _last_index(accepted)
    have = last >= 0
    li = np.maximum(last, 0)

    d_raw = np.zeros(n)
    d_f = np.zeros(n)
    if acc_idx.size:
        raw = sc.nearest_m[acc_idx]
        cutoff = params.filter_cutoff_hz if prof != "thesis2018" else 0.0
        filt = lowpass_from_first(raw, params.filter_sample_rate_hz, cutoff)
        pos = np.searchsorted(acc_idx, li)  # accepted scans are in increasing order
        d_raw = np.where(have, raw[pos], 0.0)
        d_f = np.where(have, filt[pos], 0.0)

    if prof == "spec":
        # this scan's direction or none: no hold
        s2 = sc.sum2_ned[li]
        s2n = np.hypot(s2[:, 0], s2[:, 1])
        have_dir = have & (s2n > 0)
        unit = np.where(have_dir[:, None], s2 / np.where(s2n > 0, s2n, 1.0)[:, None], 0.0)
        w2 = sc.weight2_sum[li]
        coherence = np.where(have_dir, np.minimum(s2n / np.where(w2 > 0, w2, 1.0), 1.0), 0.0)
        # the direction's conditioning: sum of |w^2 u| against |S|
        w2abs = w2
        with np.errstate(divide="ignore", invalid="ignore"):
            cond = np.where(w2abs == 0, 0.0, np.where(s2n > 0, w2abs / s2n, np.inf))
        cond = np.where(have_dir, cond, 0.0)
    else:
        # direction: from the last accepted scan whose weighted sum is non-zero (held)
        s_norm = np.hypot(sc.sum_ned[:, 0], sc.sum_ned[:, 1])
        dir_ok = accepted & (s_norm > 0)
        ld = _last_index(dir_ok)
        have_dir = ld >= 0
        ldi = np.maximum(ld, 0)
        unit = sc.sum_ned[ldi] / np.where(s_norm[ldi] > 0, s_norm[ldi], 1.0)[:, None]
        unit = np.where(have_dir[:, None], unit, 0.0)
        coherence = np.ones(n)
        # conditioning of the direction: sum|w| / |sum w u|; infinite when the weighted
        # vectors cancel exactly (the direction is then decided by rounding), 0 when all
        # weights are 0 (thesis2018's fixed atan2(0, 0) direction, exact everywhere)
        wsum = sc.weight_abs_sum[ldi]
        dnorm = sc.direction_norm[ldi]
        with np.errstate(divide="ignore", invalid="ignore"):
            cond = np.where(wsum == 0, 0.0, np.where(dnorm > 0, wsum / dnorm, np.inf))
        cond = np.where(have_dir, cond, 0.0)

    dmax = sc.dmax_m[li]
    age_s = np.maximum(t_us - t_us[li], 0.0) * 1e-6
    if prof != "thesis2018":
        r_m = dmax
        if prof == "spec" and params.repulsion_range_m > 0:
            r_m = np.minimum(params.repulsion_range_m, dmax)
        mag = params.gain * np.maximum(r_m / np.maximum(d_f, MIN_DISTANCE_M) - 1.0, 0.0)
        if vel_ned is not None and params.approach_gain > 0:
            v = np.asarray(vel_ned, dtype=np.float64)
            closing = np.maximum((v[:, :2] * unit).sum(1), 0.0)
            a_req = closing**2 / (2.0 * np.maximum(d_f, MIN_DISTANCE_M))
            in_range = d_raw < dmax  # nothing within range in the last scan: nothing to brake for
            mag = mag + np.where(in_range & have_dir, params.approach_gain * a_req * params.hover_thrust / G, 0.0)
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
    fade = np.where(have, fade, 0.0)
    thrust_all = -unit * (mag * coherence * fade)[:, None]
    # a rejected thrust call writes nothing (0 in the batch output) and apply keeps the last
    lt = _last_index(thr_ok)
    lti = np.maximum(lt, 0)
    thrust_out = np.where(thr_ok[:, None], thrust_all, 0.0)
    thrust_used = np.where((lt >= 0)[:, None], thrust_all[lti], 0.0)
    if prof == "spec":
        # apply() adds at most REPULSION_CAP thr_max of it (BF_AVOIDANCE_REPULSION_CAP)
        cap = REPULSION_CAP * params.thr_max
        norm = np.hypot(thrust_used[:, 0], thrust_used[:, 1])
        thrust_used = thrust_used * np.where(norm > cap, cap / np.where(norm > 0, norm, 1.0), 1.0)[:, None]

    brake_ne = np.zeros((n, 2))
    keep = None
    braked = np.zeros(n, dtype=bool)
    infeasible = np.zeros(n, dtype=bool)
    gap = np.full(n, np.inf)
    bscale = np.zeros(n)
    if thrust_sp_ned is None:
        out = np.zeros((n, 3))
    else:
        sp = np.asarray(thrust_sp_ned, dtype=np.float64)
        if prof == "spec" and vel_ned is not None:
            v = np.asarray(vel_ned, dtype=np.float64)[:, :2]
            # the scan is the last accepted one; velocity, delay and fade come from the
            # last accepted thrust call (as the C module keeps them); the braking layer
            # does not fade with stale data
            on = have & (lt >= 0)
            # the hold counts with the velocity the module holds: that of the last thrust call
            # it accepted, and it refuses a velocity out of range (BF_ERR_THRUST_VELOCITY)
            v3 = np.asarray(vel_ned, dtype=np.float64)
            vel_ok = np.all(np.isfinite(v3) & (np.abs(v3) <= MAX_SPEED_M_S), axis=1)
            sc = _hold(sc, msgs, yaw, t_us, accepted, thr_ok & vel_ok, v, params)
            b_in = BrakeInputs(on=on, bearing=sc.bearing_rad[li], dist_m=sc.brake_dist_m[li],
                               clear=sc.brake_clear[li], vel=v[lti], t0=sp[:, :2] + thrust_used,
                               tau_s=params.delay_s + age_s[lti])
            if params.dist_tau_s > 0:
                out, br = _run_observed(params, b_in, sp, thrust_used, t_us, v, thr_ok)
            else:
                br = brake(params, b_in)
                out = saturate(sp, thrust_used, params.tilt_max_rad, params.thr_max,
                               br.correction, br.keep)
            braked, gap, bscale, keep = br.acted, br.gap, br.scale, br.keep
            infeasible = br.infeasible
            brake_ne = br.correction
        else:
            out = saturate(sp, thrust_used, params.tilt_max_rad, params.thr_max)
    return RefResult(scan=sc, thrust_ne=thrust_out, thrust_sp_ned=out,
                     distance_m=np.column_stack([d_raw, d_f]), magnitude=mag, cond=cond,
                     brake_ne=brake_ne, brake_gap=gap, braked=braked, brake_scale=bscale,
                     brake_infeasible=infeasible)
