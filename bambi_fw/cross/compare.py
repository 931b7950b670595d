"""Comparisons: bit for bit between two runs, and within tolerance against the
float64 numpy reference (bambi_fw.reference)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from bambi_fw._native import lib

from bambi_fw.cross.vectors import (
    FRAMES,
    N_EL,
    NOT_CALLED,
    OPT_NO_VEL,
    OUT_DTYPE,
    PROFILE_THESIS2018,
    RunOutput,
    VectorSet,
    record_to_dict,
)

#: Tolerances of tests/differential/test_avoidance_vs_reference.py (float32 core vs
#: float64 reference): |F_c - F_ref| <= RTOL (|F_ref| + K)(1 + cond) + ATOL.
RTOL_UNFILTERED = 2e-5
RTOL_FILTERED = 2e-4
ATOL = 1e-6
#: Bearings are float32 in the core: element j sits at angle_offset + j * inc rounded to
#: float32, so a bearing b carries up to ~2 ulp(b) = |b| * 2^-23 of error against the
#: float64 reference. Negligible for |b| <= 360 deg (< 1e-6 relative, the differential
#: test's range), it dominates near the accepted |angle_offset| limit of 1e6 deg, where
#: float32 resolves bearings to 0.0625 deg. The tolerance adds this term.
BEARING_REL = 2.0**-23
MIN_DISTANCE_M = float(lib.BF_AVOIDANCE_MIN_DISTANCE_M)
G = 9.80665  # m/s^2, as in the reference
#: ingest statuses that reject a message for its fields (the reference's accepted_mask)
FIELD_ERRORS = [int(lib.BF_ERR_OBSTACLE_INCREMENT), int(lib.BF_ERR_OBSTACLE_RANGE),
                int(lib.BF_ERR_OBSTACLE_FRAME), int(lib.BF_ERR_OBSTACLE_ANGLE)]
YAW_ERROR = int(lib.BF_ERR_INGEST_YAW)


@dataclass
class BitResult:
    """Bit-for-bit comparison of two runs over every output field."""

    a: str
    b: str
    n_cycles: int
    n_mismatch: int
    first: int | None = None
    fields: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.n_mismatch == 0


def _rows(out: np.ndarray) -> npt.NDArray[np.uint32]:
    return np.ascontiguousarray(out).view(np.uint32).reshape(len(out), OUT_DTYPE.itemsize // 4)


def compare_bits(a: RunOutput, b: RunOutput, a_name: str, b_name: str) -> BitResult:
    """Rows whose 96 bytes differ (0 ULP: NaN payloads and signed zeros count)."""
    diff = np.any(_rows(a.out) != _rows(b.out), axis=1)
    bad = np.flatnonzero(diff)
    res = BitResult(a=a_name, b=b_name, n_cycles=len(a.out), n_mismatch=len(bad))
    if len(bad):
        k = int(bad[0])
        res.first = k
        ra, rb = a.out[k : k + 1], b.out[k : k + 1]
        res.fields = [n for n in OUT_DTYPE.names or ()
                      if ra[n].tobytes() != rb[n].tobytes()]
    return res


def describe_outputs(a: RunOutput, b: RunOutput, k: int, names: list[str]) -> dict[str, Any]:
    """The differing fields of row k in both runs (exact floats)."""
    ra, rb = record_to_dict(a.out[k]), record_to_dict(b.out[k])
    return {n: {"a": ra[n], "b": rb[n]} for n in names}


# --------------------------------------------------------------------------- reference


@dataclass
class ReferenceResult:
    """C outputs against the float64 reference, per the differential test's tolerance.

    Attributes:
        n_checked: cycles whose thrust was compared (thrust accepted, valid configuration).
        n_checked_apply: cycles whose braking correction and saturated setpoint were compared.
        n_mismatch: cycles outside tolerance or with a different acceptance decision.
        first: first such cycle (global index), or None.
        reason: what differed there.
        worst_ratio: largest error / tolerance over the thrust comparison.
        worst_ratio_brake: the same over the braking correction.
        n_braked: compared cycles in which the reference's braking layer acted.
        n_brake_ambiguous: compared braked cycles whose reference choice of constraint is
            a near tie (RefResult.brake_gap below max(BRAKE_GAP_MIN, BRAKE_GAP_BEARINGS x
            the bearing error)): float32 may pick the other element there.
        n_brake_flipped: of those, the cycles outside tolerance; they are left out of the
            mismatch count (the others agree although the choice was a near tie).
        n_brake_infeasible: compared cycles the module flags BRAKE_INFEASIBLE (bounds that
            cannot all hold: halfway between the two tightest, a choice among nearly equal
            bounds); compared, but one outside tolerance is counted in
            n_brake_infeasible_outside (not a mismatch; not near ties already counted).
        n_brake_strict: braked cycles held to the tolerance (neither near ties nor
            infeasible): any of them outside is a mismatch.
        n_ill_conditioned: compared cycles whose setpoint tolerance the perturbation term
            widened beyond 1e-3 (the reference itself moves that much on float32-sized
            input changes).
        n_skipped_thrust_dt: cycles of sequences whose thrust runs at its own time (the
            reference has one time per cycle); checked bit for bit and by the time rule only.
        n_skipped_velocity: cycles after a rejected velocity, up to the next accepted thrust
            call (the reference does not reject velocities, so its held state differs).
        n_skipped_no_velocity: spec cycles whose held thrust call had no velocity (C does not
            brake; the reference gets v = 0, and a zero velocity still constrains), left out
            of the braking and setpoint comparison.
        n_skipped_observer: spec cycles with the disturbance observer at or after a missing
            or rejected velocity or a rejected apply (the reference has neither), left out
            of the braking and setpoint comparison.
        n_skipped_bearing: spec cycles whose held scan's bearings carry a float32 error
            beyond BRAKE_BEARING_MAX (angle offsets of tens of thousands of degrees), left out
            of the braking and setpoint comparison.
        n_skipped_before_scan: cycles holding a scan whose last accepted thrust call came
            before the first scan (C holds tau = delay_s from that call, the reference
            delay_s + the time since the sequence's first cycle).
        n_rule_checked: thrust and ingest calls checked against the time rules.
        by_profile: n_checked / n_mismatch per profile name.
    """

    n_checked: int = 0
    n_checked_apply: int = 0
    n_mismatch: int = 0
    first: int | None = None
    reason: str = ""
    worst_ratio: float = 0.0
    worst_ratio_brake: float = 0.0
    n_braked: int = 0
    n_brake_ambiguous: int = 0
    n_brake_flipped: int = 0
    n_brake_infeasible: int = 0
    n_brake_strict: int = 0
    n_brake_infeasible_outside: int = 0
    n_ill_conditioned: int = 0
    n_skipped_thrust_dt: int = 0
    n_skipped_velocity: int = 0
    n_skipped_before_scan: int = 0
    n_skipped_no_velocity: int = 0
    n_skipped_bearing: int = 0
    n_skipped_observer: int = 0
    n_rule_checked: int = 0
    by_profile: dict[str, dict[str, int]] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.n_mismatch == 0

    def _flag(self, where: npt.NDArray[np.bool_], offset: int, reason: str,
              profile: str | None = None) -> None:
        idx = np.flatnonzero(where)
        if len(idx) == 0:
            return
        self.n_mismatch += len(idx)
        if profile is not None:
            self._count(profile, "n_mismatch", len(idx))
        if self.first is None or offset + int(idx[0]) < self.first:
            self.first, self.reason = offset + int(idx[0]), reason

    def _count(self, profile: str, key: str, n: int) -> None:
        d = self.by_profile.setdefault(profile, {"n_checked": 0, "n_mismatch": 0})
        d[key] += n


_PROFILE_OF = {int(lib.BF_PROFILE_SPEC): "spec", int(lib.BF_PROFILE_THESIS2018): "thesis2018",
               int(lib.BF_PROFILE_EQ2018): "eq2018"}
#: Braking decisions with a relative gap (RefResult.brake_gap) below
#: max(BRAKE_GAP_MIN, BRAKE_GAP_BEARINGS * bearing error) are near ties (ReferenceResult):
#: each violation carries float32 rounding and, through T . u_j and v . u_j, the
#: bearing's float32 error (b_max 2^-23 rad), which dominates for large angle offsets.
#: bearing error (rad) beyond which the braking comparison is left out (see its use)
BRAKE_BEARING_MAX = 1e-4
BRAKE_GAP_MIN = 1e-3  # as tests/differential/test_avoidance_vs_reference.py (LOW_GAP)
BRAKE_GAP_BEARINGS = 64.0
#: relative float32 error of the braking correction against the scale of its inputs
RTOL_BRAKE = 2e-5
#: and against the reference's own error scale of the step, RefResult.brake_scale
#: ((|T0| + |A1| + |A2|) (1 + the step's amplification at a vertex))
RTOL_BRAKE_SCALE = 2e-6
#: Conditioning of the braking layer and of the saturation: the reference is run again
#: on inputs moved by about their float32 error (_perturbed_inputs; PERTURB_RUNS runs);
#: the tolerance of the correction and the setpoint adds PERTURB_GAIN times the largest
#: change. This covers what an error model would have to spell out per case: two nearly
#: parallel constraints (the vertex divides by their sine), bounds that depend steeply on
#: the closing speed (short delays), directions of tiny corrections, bearings at large
#: angle offsets.
PERTURB_REL = 2.0**-22
PERTURB_RUNS = 2
PERTURB_GAIN = 8.0
TIME_ERROR = int(lib.BF_ERR_INGEST_TIME)
THRUST_TIME_ERROR = int(lib.BF_ERR_THRUST_TIME)
VELOCITY_ERROR = int(lib.BF_ERR_THRUST_VELOCITY)


def _ref_params(cfg: np.void) -> Any:
    from bambi_fw import reference as ref

    return ref.RefParams(
        profile=_PROFILE_OF[int(cfg["profile"])], gain=float(cfg["gain"]),
        repulsion_range_m=float(cfg["repulsion_range_m"]), dist_tau_s=float(cfg["dist_tau_s"]),
        filter_sample_rate_hz=float(cfg["filter_sample_rate_hz"]),
        filter_cutoff_hz=float(cfg["filter_cutoff_hz"]),
        timeout_s=int(cfg["timeout_us"]) * 1e-6, fade_s=int(cfg["fade_us"]) * 1e-6,
        tilt_max_rad=float(cfg["tilt_max_rad"]), thr_max=float(cfg["thr_max"]),
        approach_gain=float(cfg["approach_gain"]), hover_thrust=float(cfg["hover_thrust"]),
        d_keep_m=float(cfg["d_keep_m"]), delay_s=float(cfg["delay_s"]),
        gamma_per_s=float(cfg["gamma_per_s"]),
        gamma_clear_per_s=float(cfg["gamma_clear_per_s"]),
        brake_accel_frac=float(cfg["brake_accel_frac"]),
        brake_unseen=bool(cfg["brake_unseen"]),
        hold_s=int(cfg["hold_us"]) * 1e-6, hold_travel_m=float(cfg["hold_travel_m"]),
    )


def _scan_bearing_bound(cyc: np.ndarray, profile: str) -> np.ndarray:
    """Largest |bearing| (rad, yaw included) of each cycle's scan."""
    m = cyc["msg"]
    with np.errstate(invalid="ignore", over="ignore"):
        yaw = np.abs(cyc["yaw_rad"].astype(np.float64))
        if profile == "thesis2018":
            return np.radians((N_EL - 1) * m["increment_deg"].astype(np.float64)) + yaw
        inc_f = m["increment_f_deg"].astype(np.float64)
        inc = np.where(inc_f != 0.0, np.abs(inc_f), m["increment_deg"].astype(np.float64))
        b = np.radians(np.abs(m["angle_offset_deg"].astype(np.float64)) + (N_EL - 1) * inc)
        return b + np.where(m["frame"] == FRAMES[2], yaw, 0.0)


def _bearing_bound(cyc: np.ndarray, accepted: npt.NDArray[np.bool_], profile: str) -> float:
    """Largest |bearing| (rad, yaw included) of any accepted scan in a sequence."""
    if not accepted.any():
        return 0.0
    return float(_scan_bearing_bound(cyc[accepted], profile).max())


def _held_bearing_bound(cyc: np.ndarray, accepted: npt.NDArray[np.bool_],
                        profile: str) -> np.ndarray:
    """Per cycle, the bearing bound of the scan the module holds (the last accepted)."""
    last = np.maximum.accumulate(np.where(accepted, np.arange(len(cyc)), -1))
    b = _scan_bearing_bound(cyc, profile)
    return np.where(last >= 0, b[np.maximum(last, 0)], 0.0)


def _filter_cond(out: np.ndarray, d_f_ref: np.ndarray) -> np.ndarray:
    """max(1, D / |d_f|): the float32 filter's error scales with its input D (the
    largest raw distance so far), not with its output, which can swing near 0."""
    d_raw = np.maximum.accumulate(np.abs(out["lowest_distance_m"].astype(np.float64)))
    d_f = np.maximum(np.abs(d_f_ref), MIN_DISTANCE_M)
    return np.maximum(1.0, d_raw / d_f)


def _approach_tol(p: Any, r: Any, vel: np.ndarray, rtol: float) -> np.ndarray:
    """Error bound of the eq. 3.9 term A = k_a h/g v_c^2 / (2 d): the closing speed
    v_c = v . u cancels when v is nearly perpendicular to u, so
    dA <= 2 A rtol (1 + cond) |v_ne| / v_c."""
    if p.profile == "thesis2018" or p.approach_gain == 0.0:
        return np.zeros(len(vel))
    norm = np.hypot(r.thrust_ne[:, 0], r.thrust_ne[:, 1])
    unit = -r.thrust_ne / np.where(norm > 0, norm, 1.0)[:, None]
    closing = np.maximum((vel[:, :2] * unit).sum(1), 0.0)
    d = np.maximum(r.distance_m[:, 1], MIN_DISTANCE_M)
    a = p.approach_gain * p.hover_thrust / G * closing**2 / (2.0 * d)
    speed = np.hypot(vel[:, 0], vel[:, 1])
    ratio = np.where(closing > 0, speed / np.where(closing > 0, closing, 1.0), 0.0)
    return 2.0 * a * rtol * (1.0 + r.cond) * ratio


@dataclass(frozen=True)
class _Rules:
    """What the time rules of bf_avoidance.h say about each call of a sequence, given
    which calls C rejected for other reasons (fields, yaw, velocity)."""

    ingest_time_rejected: npt.NDArray[np.bool_]
    thrust_time_rejected: npt.NDArray[np.bool_]
    #: thrust calls the reference counts (it rejects by time only, not by velocity)
    ref_thrust_ok: npt.NDArray[np.bool_]
    #: C's last accepted thrust differs from the reference's (a rejected velocity since)
    held_differs: npt.NDArray[np.bool_]
    #: a scan is held, but the last accepted thrust call came before the first scan
    held_before_scan: npt.NDArray[np.bool_]
    #: the last accepted thrust call had no velocity (C: no braking; the reference: v = 0)
    held_no_vel: npt.NDArray[np.bool_]
    #: at or after a missing velocity, a rejected velocity or a rejected apply (the
    #: disturbance observer's estimate: the reference cannot follow it there)
    observer_lost: npt.NDArray[np.bool_]


def _time_rules(cyc: np.ndarray, out: np.ndarray) -> _Rules:
    """Ingest: rejected iff earlier than the last accepted scan or thrust call. Thrust: rejected iff
    earlier than the last accepted scan or the previous accepted thrust call (checked
    after the velocity). Written from the header's contract, sequentially."""
    n = len(cyc)
    now = cyc["now_us"].astype(np.uint64)
    t_thr = (now + cyc["thrust_dt_us"].astype(np.int64).astype(np.uint64))  # wraps like C
    st_in, st_thr = out["ingest_status"], out["thrust_status"]
    called = st_in != NOT_CALLED
    ing_rej = np.zeros(n, bool)
    thr_rej = np.zeros(n, bool)
    ref_ok = np.zeros(n, bool)
    held = np.zeros(n, bool)
    before = np.zeros(n, bool)
    c_held_scan = False
    last_scan: int | None = None
    last_thr: int | None = None
    ref_last_thr: int | None = None
    c_held, r_held = -1, -1
    for k in range(n):
        t_in, t_th = int(now[k]), int(t_thr[k])
        other_in = called[k] and st_in[k] < 0 and st_in[k] != TIME_ERROR
        if called[k] and not other_in:
            ing_rej[k] = ((last_scan is not None and t_in < last_scan)
                          or (last_thr is not None and t_in < last_thr))
            if not ing_rej[k]:
                last_scan = t_in
        early = (last_scan is not None and t_th < last_scan)
        thr_rej[k] = st_thr[k] != VELOCITY_ERROR and (
            early or (last_thr is not None and t_th < last_thr))
        ref_ok[k] = not (early or (ref_last_thr is not None and t_th < ref_last_thr))
        if ref_ok[k]:
            ref_last_thr, r_held = t_th, k
        if st_thr[k] >= 0:
            last_thr, c_held = t_th, k
            c_held_scan = last_scan is not None
        held[k] = c_held != r_held
        before[k] = last_scan is not None and c_held >= 0 and not c_held_scan
    no_vel = (cyc["opts"] & OPT_NO_VEL) != 0
    c_lt = np.maximum.accumulate(np.where(st_thr >= 0, np.arange(n), -1))
    held_no_vel = (c_lt >= 0) & no_vel[np.maximum(c_lt, 0)]
    event = ((st_thr >= 0) & no_vel) | (st_thr == VELOCITY_ERROR) | (out["apply_status"] < 0)
    lost = np.maximum.accumulate(event)
    return _Rules(ing_rej, thr_rej, ref_ok, held, before, held_no_vel, lost)


def _perturbed_inputs(rng: np.random.Generator, p: Any, msgs: np.ndarray, yaw: np.ndarray,
                      sp: np.ndarray, vel: np.ndarray) -> tuple[Any, np.ndarray, np.ndarray,
                                                                np.ndarray, np.ndarray]:
    """The reference's inputs moved by about the float32 error the C core carries on
    them: the float32 angle fields by one ulp, yaw, velocity, setpoint and the braking and
    saturation parameters by 2^-22 relative, each in a random direction."""
    m = msgs.copy()
    n = len(m)

    def ulp(x: np.ndarray) -> np.ndarray:
        up = rng.random(n) < 0.5
        return np.where(up, np.nextafter(x, np.float32(np.inf)), np.nextafter(x, np.float32(-np.inf)))

    m["angle_offset_deg"] = ulp(m["angle_offset_deg"])
    inc_f = m["increment_f_deg"]
    m["increment_f_deg"] = np.where(inc_f != 0, ulp(inc_f), inc_f)

    def rel(x: np.ndarray) -> np.ndarray:
        return x * (1.0 + PERTURB_REL * rng.choice([-1.0, 1.0], size=x.shape))

    yaw_p = rel(yaw) + PERTURB_REL * rng.choice([-1.0, 1.0], size=yaw.shape)
    fields = ("d_keep_m", "delay_s", "gamma_per_s", "gamma_clear_per_s", "brake_accel_frac",
              "hover_thrust", "tilt_max_rad", "thr_max", "dist_tau_s")
    p_p = replace(p, **{f: float(rel(np.asarray(getattr(p, f)))) for f in fields})
    return p_p, m, yaw_p, rel(sp), rel(vel)


def _brake_tol(r: Any, sp: np.ndarray) -> np.ndarray:
    """Rounding part of the braking tolerance: float32 error relative to the size of the
    quantities the correction is computed from (setpoint + repulsion, the correction)."""
    t0 = np.hypot(*(sp[:, :2] + r.thrust_ne).T)
    c = np.hypot(*r.brake_ne.T)
    return RTOL_BRAKE * (1.0 + t0 + c) + ATOL


def compare_reference(vs: VectorSet, c: RunOutput) -> ReferenceResult:
    """Check one C run (host or target; they are bit-identical) against the reference.

    A cycle without a scan is given to the reference as a message it must reject
    (max_distance 0): a rejected scan leaves the module untouched, exactly like no
    scan. Times are taken relative to the sequence's earliest (exact in uint64) because
    the reference holds them as float64. The time rules (ingest and thrust) are checked
    on every cycle against _time_rules. Cycles whose thrust call was rejected are left
    out of the thrust comparison, cycles whose apply was rejected out of the setpoint
    comparison. The thrust tolerance is the differential test's, extended by three error
    terms that test does not need for its inputs: float32 bearings beyond 360 deg
    (BEARING_REL), filter outputs swinging far below their inputs (_filter_cond), and
    the closing-speed cancellation of the approach term (_approach_tol). The braking
    correction is compared with the reference's (RefResult.brake_ne), its flag with
    RefResult.braked, and the saturated setpoint with RefResult.thrust_sp_ned, with a
    rounding term plus the perturbation term (PERTURB_*). Where the reference's choice
    of element is a near tie (RefResult.brake_gap), a cycle outside tolerance is a
    possible float32 flip: counted in n_brake_flipped, not in n_mismatch.
    """
    from bambi_fw import reference as ref

    res = ReferenceResult()
    for s, start in enumerate(vs.starts):
        seq = vs.seqs[s]
        n = int(seq["n_cycles"])
        out = c.out[start : start + n]
        if n == 0 or int(out["init_status"][0]) != 0:
            continue
        cyc = vs.cycles[start : start + n]
        p = _ref_params(seq["cfg"])
        rules = _time_rules(cyc, out)
        res.n_rule_checked += int(np.count_nonzero(out["ingest_status"] != NOT_CALLED)) + n
        res._flag((out["ingest_status"] == TIME_ERROR) != rules.ingest_time_rejected,
                  int(start), "ingest time rule differs", p.profile)
        res._flag((out["thrust_status"] == THRUST_TIME_ERROR) != rules.thrust_time_rejected,
                  int(start), "thrust time rule differs", p.profile)
        if np.any(cyc["thrust_dt_us"] != 0):
            res.n_skipped_thrust_dt += n
            continue
        _compare_sequence(ref, res, p, cyc, out, rules, int(start))
    return res


def _compare_sequence(ref: Any, res: ReferenceResult, p: Any, cyc: np.ndarray, out: np.ndarray,
                      rules: _Rules, start: int) -> None:
    msgs = cyc["msg"].copy()
    called = out["ingest_status"] != NOT_CALLED
    msgs["max_distance_cm"] = np.where(called, msgs["max_distance_cm"], 0)
    t_rel = cyc["now_us"] - cyc["now_us"].min()
    vel = np.where((cyc["opts"] & OPT_NO_VEL)[:, None] != 0, 0.0,
                   cyc["vel_ned"].astype(np.float64))
    sp = cyc["thrust_sp_ned"].astype(np.float64)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        r = ref.run(msgs, cyc["yaw_rad"].astype(np.float64), t_rel, p, sp, vel)
    ok_thr = out["thrust_status"] >= 0
    # the held braking delay of a thrust call made before any scan: C took the scan age as
    # 0 then, the reference measures it from the sequence's first cycle
    before = rules.held_before_scan & ~rules.held_differs
    comparable = ~rules.held_differs & ~before
    res.n_skipped_velocity += int(np.count_nonzero(rules.held_differs))
    res.n_skipped_before_scan += int(np.count_nonzero(before))
    res.n_checked += int(np.count_nonzero(ok_thr & comparable))
    res._count(p.profile, "n_checked", int(np.count_nonzero(ok_thr & comparable)))
    st_in = out["ingest_status"]
    acc_c = called & (st_in >= 0)
    # C checks the message fields, then yaw, then time; the reference's scan
    # acceptance is the field check alone, and it applies yaw and time itself.
    field_rej = np.isin(st_in, FIELD_ERRORS)
    res._flag(called & (field_rej == r.scan.accepted), start, "message field acceptance differs",
              p.profile)
    yaw = cyc["yaw_rad"].astype(np.float64)
    with np.errstate(invalid="ignore"):
        yaw_bad = ~(np.abs(yaw) <= 1e6)
    res._flag(called & r.scan.accepted & ((st_in == YAW_ERROR) != yaw_bad), start,
              "yaw acceptance differs", p.profile)
    res._flag(acc_c & ((st_in == 1) != (r.scan.valid_count == 0)), start,
              "BF_INFO_NO_VALID differs", p.profile)
    b_max = _bearing_bound(cyc, acc_c, p.profile)
    k_gain = 0.5 if p.profile == "thesis2018" else p.gain
    filtered = p.profile != "thesis2018" and p.filter_cutoff_hz > 0
    rtol = RTOL_FILTERED if filtered else RTOL_UNFILTERED
    with np.errstate(invalid="ignore", divide="ignore"):
        cond_f = _filter_cond(out, r.distance_m[:, 1]) if filtered else 1.0
        tol = (rtol * cond_f + b_max * BEARING_REL) * (r.magnitude + k_gain) \
            * (1.0 + r.cond) + ATOL
        # the closing speed v . u carries the direction's error: rounding and the bearings'
        tol = tol + _approach_tol(p, r, vel, rtol + b_max * BEARING_REL)
        err = np.hypot(*(out["thrust_ne"].astype(np.float64) - r.thrust_ne).T)
        ratio = np.where(ok_thr & comparable, err / tol, 0.0)
    res.worst_ratio = max(res.worst_ratio, float(np.nanmax(ratio, initial=0.0)))
    res._flag(ok_thr & comparable & ~(err <= tol), start, "avoidance thrust outside tolerance",
              p.profile)
    d_c = np.column_stack([out["lowest_distance_m"], out["lowest_distance_filtered_m"]])
    d_tol = 1e-6 + (rtol * 10) * np.abs(r.distance_m)
    if filtered:
        d_tol[:, 1] = 1e-6 + rtol * 10 * np.abs(r.distance_m[:, 1]) * cond_f
    res._flag(ok_thr & comparable & ~np.all(np.abs(d_c - r.distance_m) <= d_tol, axis=1), start,
              "distance outside tolerance", p.profile)
    # apply: the held thrust (the last accepted thrust call's), braking, saturation. Not
    # comparable: a held thrust call without a velocity (C does not brake then; the
    # reference, given v = 0, may: every element constrains), and with the disturbance
    # observer everything after a missing or rejected velocity or a rejected apply.
    lost = rules.observer_lost if p.profile == "spec" and p.dist_tau_s > 0 else \
        np.zeros(len(out), bool)
    no_vel = rules.held_no_vel & (p.profile == "spec")
    res.n_skipped_no_velocity += int(np.count_nonzero(comparable & no_vel & ~lost))
    res.n_skipped_observer += int(np.count_nonzero(comparable & lost))
    # bearings of huge angle offsets are known to b 2^-23 only; beyond BRAKE_BEARING_MAX
    # rad that error reaches the scale at which the layer tells (anti)parallel bounds from
    # a vertex (BF_BRAKE_PARALLEL_SIN), so its result is not determined by the message
    coarse = (_held_bearing_bound(cyc, acc_c, p.profile) * BEARING_REL > BRAKE_BEARING_MAX) \
        & (p.profile == "spec")
    res.n_skipped_bearing += int(np.count_nonzero(comparable & ~no_vel & ~lost & coarse))
    ok_app = (out["apply_status"] >= 0) & comparable & ~no_vel & ~lost & ~coarse
    lt = np.maximum.accumulate(np.where(ok_thr, np.arange(len(out)), -1))
    held_tol = np.where(lt >= 0, tol[np.maximum(lt, 0)], ATOL)
    braked_ref = np.asarray(r.braked, bool)
    braked_c = (out["flags"] & int(lib.BF_AVOIDANCE_FLAG_BRAKING)) != 0
    sens_b, sens_sp = _sensitivity(ref, p, r, msgs, cyc["yaw_rad"].astype(np.float64), t_rel,
                                   sp, vel, start)
    gap = np.asarray(r.brake_gap, dtype=np.float64)
    gap_min = np.maximum(BRAKE_GAP_MIN, BRAKE_GAP_BEARINGS * BEARING_REL
                         * _held_bearing_bound(cyc, acc_c, p.profile))
    ambiguous = ok_app & braked_ref & (gap < gap_min)
    # bounds that cannot all hold: the layer goes halfway between the two tightest, a
    # choice among nearly equal bounds (a wall's elements) that is not continuous either
    infeasible = ok_app & ((out["flags"] & int(lib.BF_AVOIDANCE_FLAG_BRAKE_INFEASIBLE)) != 0)
    res.n_brake_infeasible += int(np.count_nonzero(infeasible))
    res.n_checked_apply += int(np.count_nonzero(ok_app))
    res.n_braked += int(np.count_nonzero(ok_app & braked_ref))
    with np.errstate(invalid="ignore", divide="ignore"):
        b_tol = _brake_tol(r, sp) + held_tol + PERTURB_GAIN * sens_b \
            + RTOL_BRAKE_SCALE * np.asarray(r.brake_scale, dtype=np.float64)
        b_err = np.hypot(*(out["brake_thrust_ne"].astype(np.float64) - r.brake_ne).T)
        b_bad = ~(b_err <= b_tol)
        # the flag may differ only where the correction is within tolerance of zero
        tiny = np.hypot(*r.brake_ne.T) <= b_tol
        flag_bad = (braked_c != braked_ref) & ~tiny
        sat_err = np.abs(out["thrust_sp_out_ned"].astype(np.float64)
                         - r.thrust_sp_ned).max(axis=1)
        sat_tol = held_tol + b_tol + PERTURB_GAIN * sens_sp \
            + 1e-6 * (1 + np.abs(r.thrust_sp_ned).max(axis=1))
        sat_bad = ~(sat_err <= sat_tol)
        ratio = np.where(ok_app & ~ambiguous & ~infeasible, b_err / b_tol, 0.0)
    res.worst_ratio_brake = max(res.worst_ratio_brake, float(np.nanmax(ratio, initial=0.0)))
    res.n_brake_ambiguous += int(np.count_nonzero(ambiguous))
    res.n_brake_flipped += int(np.count_nonzero(ambiguous & (b_bad | flag_bad | sat_bad)))
    res.n_brake_infeasible_outside += int(np.count_nonzero(
        infeasible & ~ambiguous & (b_bad | flag_bad | sat_bad)))
    use = ok_app & ~ambiguous & ~infeasible
    res.n_brake_strict += int(np.count_nonzero(use & braked_ref))
    res._flag(use & b_bad, start, "braking correction outside tolerance", p.profile)
    res._flag(use & flag_bad, start, "BRAKING flag differs", p.profile)
    res._flag(use & sat_bad, start, "saturated setpoint outside tolerance", p.profile)
    res.n_ill_conditioned += int(np.count_nonzero(
        ok_app & (PERTURB_GAIN * sens_sp > 1e-3 * (1 + np.abs(r.thrust_sp_ned).max(axis=1)))))


def _sensitivity(ref: Any, p: Any, r: Any, msgs: np.ndarray, yaw: np.ndarray, t_rel: np.ndarray,
                 sp: np.ndarray, vel: np.ndarray, start: int) -> tuple[np.ndarray, np.ndarray]:
    """Largest change of the braking correction and of the setpoint over PERTURB_RUNS
    reference runs on perturbed inputs (zeros for profiles without braking, whose
    saturation the existing terms cover)."""
    n = len(msgs)
    if p.profile != "spec":
        return np.zeros(n), np.zeros(n)
    rng = np.random.default_rng(start)
    sens_b, sens_sp = np.zeros(n), np.zeros(n)
    for _ in range(PERTURB_RUNS):
        p_p, m_p, yaw_p, sp_p, vel_p = _perturbed_inputs(rng, p, msgs, yaw, sp, vel)
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            rp = ref.run(m_p, yaw_p, t_rel, p_p, sp_p, vel_p)
            sens_b = np.fmax(sens_b, np.hypot(*(rp.brake_ne - r.brake_ne).T))
            sens_sp = np.fmax(sens_sp, np.abs(rp.thrust_sp_ned - r.thrust_sp_ned).max(axis=1))
    return sens_b, sens_sp
