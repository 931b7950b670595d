"""Comparisons: bit for bit between two runs, and within tolerance against the
float64 numpy reference (bambi_fw.reference)."""

from __future__ import annotations

from dataclasses import dataclass, field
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
        n_checked: cycles compared (thrust and apply accepted, valid configuration).
        n_mismatch: cycles outside tolerance or with a different acceptance decision.
        first: first such cycle (global index), or None.
        reason: what differed there.
        worst_ratio: largest error / tolerance over the thrust comparison.
    """

    n_checked: int = 0
    n_mismatch: int = 0
    first: int | None = None
    reason: str = ""
    worst_ratio: float = 0.0

    @property
    def ok(self) -> bool:
        return self.n_mismatch == 0

    def _flag(self, where: npt.NDArray[np.bool_], offset: int, reason: str) -> None:
        idx = np.flatnonzero(where)
        if len(idx) == 0:
            return
        self.n_mismatch += len(idx)
        if self.first is None or offset + int(idx[0]) < self.first:
            self.first, self.reason = offset + int(idx[0]), reason


def _ref_params(cfg: np.void) -> Any:
    from bambi_fw import reference as ref

    profile = "thesis2018" if int(cfg["profile"]) == PROFILE_THESIS2018 else "spec"
    return ref.RefParams(
        profile=profile, gain=float(cfg["gain"]),
        filter_sample_rate_hz=float(cfg["filter_sample_rate_hz"]),
        filter_cutoff_hz=float(cfg["filter_cutoff_hz"]),
        timeout_s=int(cfg["timeout_us"]) * 1e-6, fade_s=int(cfg["fade_us"]) * 1e-6,
        tilt_max_rad=float(cfg["tilt_max_rad"]), thr_max=float(cfg["thr_max"]),
        approach_gain=float(cfg["approach_gain"]), hover_thrust=float(cfg["hover_thrust"]),
    )


def _bearing_bound(cyc: np.ndarray, accepted: npt.NDArray[np.bool_], profile: str) -> float:
    """Largest |bearing| (rad, yaw included) of any accepted scan in a sequence."""
    if not accepted.any():
        return 0.0
    m = cyc["msg"][accepted]
    yaw = np.abs(cyc["yaw_rad"][accepted].astype(np.float64))
    if profile == "thesis2018":
        b = np.radians((N_EL - 1) * m["increment_deg"].astype(np.float64)) + yaw
    else:
        inc_f = m["increment_f_deg"].astype(np.float64)
        inc = np.where(inc_f != 0.0, np.abs(inc_f), m["increment_deg"].astype(np.float64))
        b = np.radians(np.abs(m["angle_offset_deg"].astype(np.float64)) + (N_EL - 1) * inc)
        b = b + np.where(m["frame"] == FRAMES[2], yaw, 0.0)
    return float(b.max())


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
    if p.profile != "spec" or p.approach_gain == 0.0:
        return np.zeros(len(vel))
    norm = np.hypot(r.thrust_ne[:, 0], r.thrust_ne[:, 1])
    unit = -r.thrust_ne / np.where(norm > 0, norm, 1.0)[:, None]
    closing = np.maximum((vel[:, :2] * unit).sum(1), 0.0)
    d = np.maximum(r.distance_m[:, 1], MIN_DISTANCE_M)
    a = p.approach_gain * p.hover_thrust / G * closing**2 / (2.0 * d)
    speed = np.hypot(vel[:, 0], vel[:, 1])
    ratio = np.where(closing > 0, speed / np.where(closing > 0, closing, 1.0), 0.0)
    return 2.0 * a * rtol * (1.0 + r.cond) * ratio


def compare_reference(vs: VectorSet, c: RunOutput) -> ReferenceResult:
    """Check one C run (host or target; they are bit-identical) against the reference.

    A cycle without a scan is given to the reference as a message it must reject
    (max_distance 0): a rejected scan leaves the module untouched, exactly like no
    scan. Times are taken relative to the sequence's earliest (exact in uint64) because
    the reference holds them as float64. Cycles whose thrust or apply call was
    rejected are left out (the reference has no rejection there). The thrust
    tolerance is the differential test's, extended by three error terms that test
    does not need for its inputs: float32 bearings beyond 360 deg (BEARING_REL),
    filter outputs swinging far below their inputs (_filter_cond), and the
    closing-speed cancellation of the approach term (_approach_tol).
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
        cfg = seq["cfg"]
        p = _ref_params(cfg)
        msgs = cyc["msg"].copy()
        called = out["ingest_status"] != NOT_CALLED
        msgs["max_distance_cm"] = np.where(called, msgs["max_distance_cm"], 0)
        t_rel = cyc["now_us"] - cyc["now_us"].min()
        vel = np.where((cyc["opts"] & OPT_NO_VEL)[:, None] != 0, 0.0,
                       cyc["vel_ned"].astype(np.float64))
        with np.errstate(invalid="ignore", over="ignore"):
            r = ref.run(msgs, cyc["yaw_rad"].astype(np.float64), t_rel, p,
                        cyc["thrust_sp_ned"].astype(np.float64), vel)
        ok_thr = out["thrust_status"] >= 0
        ok_app = ok_thr & (out["apply_status"] >= 0)
        res.n_checked += int(ok_app.sum())
        st_in = out["ingest_status"]
        acc_c = called & (st_in >= 0)
        # C checks the message fields, then yaw, then time; the reference's scan
        # acceptance is the field check alone, and it applies yaw and time itself.
        field_rej = np.isin(st_in, FIELD_ERRORS)
        res._flag(called & (field_rej == r.scan.accepted), int(start),
                  "message field acceptance differs")
        yaw = cyc["yaw_rad"].astype(np.float64)
        with np.errstate(invalid="ignore"):
            yaw_bad = ~(np.abs(yaw) <= 1e6)
        res._flag(called & r.scan.accepted & ((st_in == YAW_ERROR) != yaw_bad), int(start),
                  "yaw acceptance differs")
        nv = st_in == 1
        res._flag(acc_c & (nv != (r.scan.valid_count == 0)), int(start),
                  "BF_INFO_NO_VALID differs")
        b_max = _bearing_bound(cyc, acc_c, p.profile)
        k_gain = 0.5 if p.profile == "thesis2018" else p.gain
        rtol = RTOL_FILTERED if (p.profile == "spec" and p.filter_cutoff_hz > 0) else \
            RTOL_UNFILTERED
        with np.errstate(invalid="ignore", divide="ignore"):
            cond_f = _filter_cond(out, r.distance_m[:, 1]) if rtol == RTOL_FILTERED else 1.0
            tol = (rtol * cond_f + b_max * BEARING_REL) * (r.magnitude + k_gain) \
                * (1.0 + r.cond) + ATOL
            tol = tol + _approach_tol(p, r, vel, rtol)
            err = np.hypot(*(out["thrust_ne"].astype(np.float64) - r.thrust_ne).T)
            ratio = np.where(ok_thr, err / tol, 0.0)
        res.worst_ratio = max(res.worst_ratio, float(np.nanmax(ratio, initial=0.0)))
        res._flag(ok_thr & ~(err <= tol), int(start), "avoidance thrust outside tolerance")
        sp_ref = r.thrust_sp_ned
        with np.errstate(invalid="ignore"):
            sat_err = np.abs(out["thrust_sp_out_ned"].astype(np.float64) - sp_ref).max(axis=1)
            sat_tol = tol + 1e-6 * (1 + np.abs(sp_ref).max(axis=1))
        res._flag(ok_app & ~(sat_err <= sat_tol), int(start), "saturated setpoint outside tolerance")
        d_c = np.column_stack([out["lowest_distance_m"], out["lowest_distance_filtered_m"]])
        d_tol = 1e-6 + (rtol * 10) * np.abs(r.distance_m)
        if rtol == RTOL_FILTERED:
            d_tol[:, 1] = 1e-6 + rtol * 10 * np.abs(r.distance_m[:, 1]) * cond_f
        res._flag(ok_thr & ~np.all(np.abs(d_c - r.distance_m) <= d_tol, axis=1), int(start),
                  "distance outside tolerance")
    return res
