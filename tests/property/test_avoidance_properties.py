"""Hypothesis invariants of the spec profile's repulsion and braking layer, of the
saturation, of every profile's input handling, and the thesis2018 direction defect.

Monotonicity, as the law can have it. No law that cancels a mirror-symmetric scan can
have |F| non-increasing under *every* "all readings grow": a pair of equal readings on
opposite sides gives F = 0, and moving one of them farther gives a single-obstacle push.
What spec guarantees instead, and what is tested here:
- |F| <= K (Dmax/d_f - 1) (eq. 3.12's magnitude, itself non-increasing in every reading);
- |F| is non-increasing under every uniform retreat w_j -> lambda w_j (each obstacle the
  same share of the way towards the range limit, in inverse distance);
- with one obstacle, or several on one bearing, |F| is non-increasing in every reading.
Continuity: for a change of one reading from a to b metres (both valid, filter off),
|dF| <= 5 K Dmax |1/a - 1/b|  (derivation: F = -K w_max c, c = S / W with |c| <= 1 and
|dc/dw_j| <= 4 w_j / W <= 4 / w_max, so |dF/dw_j| <= 5 K, and dw_j = Dmax d(1/d_j)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from bambi_fw.avoidance import (
    MAV_FRAME_BODY_FRD,
    MAV_FRAME_GLOBAL,
    MAV_FRAME_LOCAL_NED,
    UNUSED,
    Avoidance,
    AvoidanceParams,
    ObstacleDistance,
)
from bambi_fw.errors import BambiValueError

# derandomize comes from the profile in tests/conftest.py (CI: derandomized)
SETTINGS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
G = 9.80665

dmax_st = st.integers(100, 3000)
frames = st.sampled_from([MAV_FRAME_GLOBAL, MAV_FRAME_LOCAL_NED, MAV_FRAME_BODY_FRD])
yaws = st.floats(-math.pi, math.pi, allow_nan=False)


def _msg(like: ObstacleDistance, d: np.ndarray, **over) -> ObstacleDistance:
    kw = dict(distances_cm=d, increment_deg=like.increment_deg, min_distance_cm=like.min_distance_cm,
              max_distance_cm=like.max_distance_cm, increment_f_deg=like.increment_f_deg,
              angle_offset_deg=like.angle_offset_deg, frame=like.frame)
    kw.update(over)
    return ObstacleDistance(**kw)


REPULSION = AvoidanceParams(gain=1.0)  # spec's repulsion at unit gain (the default gain is 0)


def _thrust(msg: ObstacleDistance, yaw: float, params: AvoidanceParams | None = None) -> np.ndarray:
    av = Avoidance(params or REPULSION)
    av.ingest(msg, yaw, 1_000_000)
    return av.thrust(1_000_000).astype(np.float64)


def _inc(msg: ObstacleDistance) -> float:
    return msg.increment_f_deg if msg.increment_f_deg != 0 else float(msg.increment_deg)


def _bearing_ned(msg: ObstacleDistance, j: int, yaw: float) -> float:
    b = math.radians(msg.angle_offset_deg + j * _inc(msg))
    return b + (yaw if msg.frame == MAV_FRAME_BODY_FRD else 0.0)


def _valid(msg: ObstacleDistance) -> np.ndarray:
    d = msg.distances_cm.astype(np.int64)
    return (d != UNUSED) & (d <= msg.max_distance_cm) & ((d >= msg.min_distance_cm) | (d == 0))


def _eq312(msg: ObstacleDistance, gain: float = 1.0) -> float:
    """K (Dmax / d_min - 1)+ over the valid readings (touching = 1 cm), from the equations."""
    d = msg.distances_cm.astype(np.float64)
    v = _valid(msg)
    if not v.any():
        return 0.0
    dmin = max(float(d[v].min()), 1.0)
    return gain * max(msg.max_distance_cm / dmin - 1.0, 0.0)


@st.composite
def single_obstacle(draw):
    dmax = draw(dmax_st)
    dmin = draw(st.integers(0, dmax // 4))
    d = np.full(72, UNUSED, dtype=np.int64)
    n_used = draw(st.integers(8, 72))
    d[:n_used] = dmax + 1  # free space
    j = draw(st.integers(0, n_used - 1))
    d[j] = draw(st.integers(max(dmin, 1), dmax - 1))
    inc_f = draw(st.one_of(st.just(0.0), st.floats(-10, 10).filter(lambda x: abs(x) > 0.5)))
    return ObstacleDistance(
        distances_cm=d, increment_deg=draw(st.integers(1, 10)), min_distance_cm=dmin,
        max_distance_cm=dmax, increment_f_deg=inc_f,
        angle_offset_deg=draw(st.floats(-360, 360)), frame=draw(frames)), j


@SETTINGS
@given(single_obstacle(), yaws)
def test_single_obstacle_gets_eq_3_12_exactly_along_its_bearing(case, yaw) -> None:
    msg, j = case
    f = _thrust(msg, yaw)
    m = _eq312(msg)
    assert abs(np.hypot(*f) - m) <= 2e-6 * (1 + m)
    b = _bearing_ned(msg, j, yaw)
    away = np.array([-math.cos(b), -math.sin(b)])
    # the element's own bearing, to the table's rounding (not an element width)
    assert np.hypot(*(f - m * away)) <= 2e-5 * (1 + m)


@st.composite
def scans(draw, frame=None, below_min=False):
    dmax = draw(dmax_st)
    dmin = draw(st.integers(0, dmax // 4))
    reading = st.one_of(st.integers(0, dmax + 1), st.just(UNUSED))
    if below_min:
        reading = st.one_of(reading, st.integers(1, max(dmin - 1, 1)))
    d = draw(st.lists(reading, min_size=72, max_size=72))
    return ObstacleDistance(
        distances_cm=np.array(d), increment_deg=draw(st.integers(1, 10)), min_distance_cm=dmin,
        max_distance_cm=dmax, increment_f_deg=draw(st.floats(-10, 10)),
        angle_offset_deg=draw(st.floats(-360, 360)),
        frame=draw(frames) if frame is None else frame)


@st.composite
def mirrored_scans(draw):
    """A scan symmetric about an axis: n elements covering 360 deg, d[j] = d[(m - j) mod n];
    the axis is at offset + m inc / 2."""
    n = draw(st.sampled_from([72, 40, 36, 24, 18]))
    inc = 360.0 / n
    dmax = draw(dmax_st)
    dmin = draw(st.integers(0, dmax // 4))
    half = draw(st.lists(st.one_of(st.integers(0, dmax + 1), st.just(UNUSED)),
                         min_size=n, max_size=n))
    m = draw(st.integers(0, n - 1))
    d = np.full(72, UNUSED, dtype=np.int64)
    for j in range(n):
        k = (m - j) % n
        d[j] = half[min(j, k)]
    off = draw(st.floats(-180, 180))
    return ObstacleDistance(distances_cm=d, increment_f_deg=inc, min_distance_cm=dmin,
                            max_distance_cm=dmax, angle_offset_deg=off,
                            frame=draw(frames)), math.radians(off + m * inc / 2)


@SETTINGS
@given(mirrored_scans(), yaws)
def test_mirror_symmetric_scan_pushes_along_its_axis(case, yaw) -> None:
    msg, axis = case
    if msg.frame == MAV_FRAME_BODY_FRD:
        axis += yaw
    f = _thrust(msg, yaw)
    lateral = -f[0] * math.sin(axis) + f[1] * math.cos(axis)
    assert abs(lateral) <= 1e-5 * (1 + _eq312(msg))


@SETTINGS
@given(mirrored_scans(), yaws, st.floats(0.0, 6.0), st.floats(-0.4, 0.4), st.floats(-0.9, -0.3))
def test_mirror_symmetric_braking_keeps_the_axis(case, yaw, speed, push, tz) -> None:
    msg, axis = case
    if msg.frame == MAV_FRAME_BODY_FRD:
        axis += yaw
    u = np.array([math.cos(axis), math.sin(axis)])
    av = Avoidance(AvoidanceParams(gain=0.0))
    av.ingest(msg, yaw, 1_000)
    av.thrust(1_000, [speed * u[0], speed * u[1], 0.0])
    out = av.apply([push * u[0], push * u[1], tz]).astype(np.float64)
    # boxed in (no thrust meets every bound) the layer's compromise is not claimed symmetric
    assume(not av.report.brake_infeasible)
    lateral = -out[0] * math.sin(axis) + out[1] * math.cos(axis)
    assert abs(lateral) <= 2e-5 * (1 + abs(push) + speed)


@SETTINGS
@given(scans(), yaws, st.integers(0, 71), st.integers(1, 3000))
def test_one_reading_changes_the_thrust_by_at_most_the_stated_bound(msg, yaw, j, to_cm) -> None:
    d = msg.distances_cm.astype(np.int64)
    lo = max(msg.min_distance_cm, 1)
    assume(_valid(msg)[j] and d[j] >= lo)
    b_cm = lo + to_cm % (msg.max_distance_cm - lo + 1)
    d2 = d.copy()
    d2[j] = b_cm
    f1, f2 = _thrust(msg, yaw), _thrust(_msg(msg, d2), yaw)
    a, b = d[j] / 100.0, b_cm / 100.0
    dmax = msg.max_distance_cm / 100.0
    bound = 5.0 * dmax * abs(1.0 / a - 1.0 / b)
    scale = 1 + max(_eq312(msg), _eq312(_msg(msg, d2)))
    assert np.hypot(*(f2 - f1)) <= bound + 2e-5 * scale


@SETTINGS
@given(scans(below_min=True), yaws)
def test_thrust_never_exceeds_eq_3_12(msg, yaw) -> None:
    assert np.hypot(*_thrust(msg, yaw)) <= _eq312(msg) * (1 + 2e-6) + 1e-6


@SETTINGS
@given(scans(), yaws, st.floats(0.0, 1.0))
def test_uniform_retreat_never_increases_the_thrust(msg, yaw, lam) -> None:
    d = msg.distances_cm.astype(np.float64)
    v = _valid(msg)
    d = np.where(v, np.maximum(d, 1.0), d)  # touching counts as 1 cm
    dmax = float(msg.max_distance_cm)
    w = np.where(v, dmax / d - 1.0, 0.0)
    # w' = lam w: 1/d' = (1 + lam (Dmax/d - 1)) / Dmax, rounded to whole centimetres
    d_new = np.where(v, np.round(dmax / (1.0 + lam * w)), d)
    d_new = np.where(v, np.clip(d_new, max(msg.min_distance_cm, 1), dmax), d_new)
    msg2 = _msg(msg, d_new.astype(np.int64))
    f1, f2 = np.hypot(*_thrust(msg, yaw)), np.hypot(*_thrust(msg2, yaw))
    # rounding to centimetres moves each w'_j off lam w_j; each costs at most 5 K |dw|
    w2 = np.where(v, dmax / np.maximum(d_new, 1.0) - 1.0, 0.0)
    slack = 5.0 * np.abs(w2 - lam * w).sum()
    assert f2 <= lam * f1 + slack + 2e-5 * (1 + _eq312(msg))


@SETTINGS
@given(single_obstacle(), yaws, st.integers(1, 500))
def test_single_obstacle_pushes_less_when_farther(case, yaw, grow_cm) -> None:
    msg, j = case
    d = msg.distances_cm.astype(np.int64)
    far = d.copy()
    far[j] = min(d[j] + grow_cm, msg.max_distance_cm)
    assert np.hypot(*_thrust(_msg(msg, far), yaw)) <= np.hypot(*_thrust(msg, yaw)) * (
        1 + 1e-6) + 1e-7


@SETTINGS
@given(scans(), scans(), yaws, yaws)
def test_no_history_without_the_filter(prior, msg, yaw0, yaw) -> None:
    fresh = _thrust(msg, yaw)
    av = Avoidance(REPULSION)
    av.ingest(prior, yaw0, 500_000)
    av.thrust(500_000)
    av.ingest(msg, yaw, 1_000_000)
    assert np.array_equal(av.thrust(1_000_000).astype(np.float64), fresh)


@SETTINGS
@given(scans(frame=MAV_FRAME_BODY_FRD), yaws, st.floats(-180, 180))
def test_rotating_scan_and_yaw_together_leaves_ned_thrust_unchanged(msg, yaw, rot_deg) -> None:
    assume(_inc(msg) != 0)
    f0 = _thrust(msg, yaw)
    # the body turns by +rot: body bearings of the world-fixed obstacles drop by rot
    turned = _msg(msg, msg.distances_cm, angle_offset_deg=msg.angle_offset_deg - rot_deg)
    f1 = _thrust(turned, yaw + math.radians(rot_deg))
    assert np.allclose(f0, f1, atol=5e-5 * (1 + _eq312(msg)))


@st.composite
def invalid_scans(draw):
    """Scans with no valid reading, at least one of them below min_distance (and not 0, which
    is "touching", a valid reading): the rest unused or beyond max_distance."""
    dmax = draw(dmax_st)
    dmin = draw(st.integers(2, dmax // 4))
    reading = st.one_of(st.just(UNUSED), st.integers(dmax + 1, UNUSED - 1), st.integers(1, dmin - 1))
    d = np.array(draw(st.lists(reading, min_size=72, max_size=72)), dtype=np.int64)
    d[draw(st.integers(0, 71))] = draw(st.integers(1, dmin - 1))
    return ObstacleDistance(
        distances_cm=d, increment_deg=draw(st.integers(1, 10)), min_distance_cm=dmin,
        max_distance_cm=dmax,
        # 0 (whole degrees) or a float increment float32 keeps (C reads it as float)
        increment_f_deg=draw(st.one_of(st.just(0.0), st.floats(-10, 10).filter(lambda x: abs(x) > 0.5))),
        angle_offset_deg=draw(st.floats(-360, 360)), frame=draw(frames))


@SETTINGS
@given(invalid_scans(), yaws)
def test_nothing_valid_gives_zero_thrust(msg, yaw) -> None:
    d = msg.distances_cm.astype(np.int64)
    assert ((d > 0) & (d < msg.min_distance_cm)).any() and not _valid(msg).any()
    av = Avoidance(REPULSION)
    assert int(av.ingest(msg, yaw, 10)) == 1  # BF_INFO_NO_VALID
    assert np.array_equal(av.thrust(10), [0.0, 0.0])


@SETTINGS
@given(invalid_scans(), yaws, st.integers(0, 71), st.integers(0, 65534))
def test_a_reading_below_min_is_not_an_obstacle(msg, yaw, j, valid_cm) -> None:
    # GIVEN a scan with one valid reading among below-min/beyond-max/unused ones
    d = msg.distances_cm.astype(np.int64).copy()
    valid_cm = msg.min_distance_cm + valid_cm % (msg.max_distance_cm - msg.min_distance_cm + 1)
    d[j] = valid_cm
    one = _msg(msg, d)
    # THEN the thrust is that of the valid reading alone: eq. 3.12 along its bearing
    f = _thrust(one, yaw)
    m = _eq312(one)
    assert m == pytest.approx(max(msg.max_distance_cm / max(valid_cm, 1) - 1.0, 0.0))
    b = _bearing_ned(one, j, yaw)
    assert np.hypot(*(f - m * np.array([-math.cos(b), -math.sin(b)]))) <= 2e-5 * (1 + m)


# ---- braking layer -------------------------------------------------------------------

@st.composite
def braking_case(draw):
    """One obstacle north at d, velocity and setpoint in the plane."""
    d_cm = draw(st.integers(20, 1500))
    msg = ObstacleDistance(distances_cm=np.where(np.arange(72) == 0, d_cm, UNUSED),
                           increment_f_deg=5.0, min_distance_cm=10, max_distance_cm=1500)
    vel = (draw(st.floats(-8, 8)), draw(st.floats(-8, 8)), 0.0)
    sp = (draw(st.floats(-0.6, 0.6)), draw(st.floats(-0.6, 0.6)), draw(st.floats(-0.9, -0.3)))
    return msg, vel, sp


def _brake(msg, vel, sp, **kw) -> tuple[np.ndarray, np.ndarray]:
    av = Avoidance(AvoidanceParams(gain=kw.pop("gain", 0.0), brake_unseen=False, **kw))
    av.ingest(msg, 0.0, 1_000)
    av.thrust(1_000, vel)
    out = av.apply(sp).astype(np.float64)
    return np.array(av.report.brake_thrust_ne), out


@SETTINGS
@given(braking_case(), st.floats(0.0, 3.0))
def test_braking_never_pushes_towards_the_obstacle(case, gain) -> None:
    msg, vel, sp = case
    corr, _ = _brake(msg, vel, sp, gain=gain)
    assert corr[0] <= 1e-7  # the obstacle is north: the correction never points north


@SETTINGS
@given(braking_case())
def test_braking_does_nothing_when_not_pushing_towards_the_obstacle(case) -> None:
    """Outside d_keep, moving away or sideways, a setpoint that does not push towards the
    obstacle is never changed."""
    msg, vel, sp = case
    assume(msg.distances_cm[0] >= 100)  # outside d_keep = 1 m
    away = (-abs(vel[0]), vel[1], 0.0)
    corr, out = _brake(msg, away, (-abs(sp[0]), sp[1], sp[2]))
    assert np.array_equal(corr, [0.0, 0.0])


@SETTINGS
@given(braking_case(), st.floats(0.0, 4.0), st.integers(0, 300))
def test_braking_is_monotone_in_closing_speed_and_distance(case, more_speed, more_cm) -> None:
    msg, vel, sp = case
    v = (abs(vel[0]), 0.0, 0.0)
    faster = (abs(vel[0]) + more_speed, 0.0, 0.0)
    sp_n = (abs(sp[0]), 0.0, sp[2])
    c0, _ = _brake(msg, v, sp_n)
    c1, _ = _brake(msg, faster, sp_n)
    assert -c1[0] >= -c0[0] - 1e-6 * (1 + abs(c0[0]))
    d = msg.distances_cm.copy()
    d[0] = min(int(d[0]) + more_cm, 1500)
    c2, _ = _brake(_msg(msg, d), v, sp_n)
    assert -c2[0] <= -c0[0] + 1e-6 * (1 + abs(c0[0]))


@SETTINGS
@given(braking_case())
def test_braked_setpoint_meets_the_barrier_bound(case) -> None:
    msg, vel, sp = case
    vn = float(np.float32(abs(vel[0])))  # what the module sees
    corr, out = _brake(msg, (vn, 0.0, 0.0), (abs(sp[0]), 0.0, sp[2]))
    # the bound from the equations (bambi/bf_brake.h), in float64
    p = AvoidanceParams()
    a = p.brake_accel_frac * G * min(math.tan(p.tilt_max_rad),
                                     math.sqrt(p.thr_max**2 - p.hover_thrust**2) / p.hover_thrust)
    d = msg.distances_cm[0] / 100.0
    h = d - p.d_keep_m - vn * p.delay_s - vn * vn / (2 * a)
    gamma = p.gamma_clear_per_s if msg.distances_cm[0] >= msg.max_distance_cm else p.gamma_per_s
    num = gamma * h - vn
    a_max = num / (p.delay_s + vn / a) if num >= 0 else num / 0.15  # tau0
    bound = p.hover_thrust / G * a_max
    before = float(np.float32(abs(sp[0])))
    after = before + corr[0]
    if before > bound:
        assert abs(after - bound) <= 1e-5 * (1 + abs(bound) + before)
    else:
        assert corr[0] == 0.0


thrust_sp = st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-1.5, 0.5))


@SETTINGS
@given(scans(), yaws, thrust_sp, st.floats(0.05, 1.5), st.floats(0.05, 1.0),
       st.tuples(st.floats(-8, 8), st.floats(-8, 8), st.floats(-2, 2)),
       st.sampled_from(["spec", "eq2018"]))
def test_saturated_output_respects_tilt_and_thr_max_and_keeps_tz(msg, yaw, sp, tilt, thr, vel,
                                                                  prof) -> None:
    hover = min(0.5, 0.9 * thr)
    av = Avoidance(AvoidanceParams(profile=prof, tilt_max_rad=tilt, thr_max=thr,
                                   hover_thrust=hover))
    av.ingest(msg, yaw, 5)
    av.thrust(5, vel)
    out = av.apply(sp).astype(np.float64)
    tz = float(np.float32(sp[2]))
    assert out[2] == tz
    # the limit as the module computes it, in float32: near |Tz| = thr_max the room
    # thr_max^2 - Tz^2 cancels, and float64 inputs would move it by more than any ulp
    f = np.float32
    room = f(f(thr) * f(thr)) - f(f(tz) * f(tz))
    limit = min(abs(tz) * math.tan(f(tilt)), float(np.sqrt(max(room, f(0)))))
    assert math.hypot(out[0], out[1]) <= limit * (1 + 4e-6) + 1e-7


finite_or_not = st.floats(allow_nan=True, allow_infinity=True, width=32)


@SETTINGS
@given(
    st.lists(st.integers(0, 65535), min_size=72, max_size=72),
    st.integers(0, 255), st.integers(0, 65535), st.integers(0, 65535),
    finite_or_not, finite_or_not, st.integers(0, 255), finite_or_not,
    st.tuples(finite_or_not, finite_or_not, finite_or_not),
    st.tuples(finite_or_not, finite_or_not, finite_or_not),
    st.sampled_from(["spec", "eq2018", "thesis2018"]),
)
def test_no_nan_or_inf_for_any_input(d, inc, dmin, dmax, inc_f, off, frame, yaw, sp, vel,
                                     prof) -> None:
    """Every input, NaN and inf included, is either rejected (state untouched) or gives
    finite outputs."""
    av = Avoidance(AvoidanceParams(profile=prof, filter_cutoff_hz=4.0, approach_gain=1.0))
    av.ingest(ObstacleDistance(distances_cm=np.full(72, 300), increment_deg=5,
                               max_distance_cm=600), 0.0, 50)
    try:
        msg = ObstacleDistance(distances_cm=np.array(d), increment_deg=inc, min_distance_cm=dmin,
                               max_distance_cm=dmax, increment_f_deg=inc_f,
                               angle_offset_deg=off, frame=frame)
    except BambiValueError:
        msg = None
    for step in ("ingest", "thrust", "apply"):
        before = av.state_bytes()
        try:
            if step == "ingest" and msg is not None:
                av.ingest(msg, yaw, 100)
            elif step == "thrust":
                f = av.thrust(100, vel)
                assert np.all(np.isfinite(f))
            elif step == "apply":
                out = av.apply(sp)
                assert np.all(np.isfinite(out))
        except BambiValueError:
            assert av.state_bytes() == before, f"a rejected {step} changed the state"
    r = av.report
    assert np.isfinite(r.lowest_distance_m) and np.isfinite(r.lowest_distance_filtered_m)
    assert np.all(np.isfinite(r.brake_thrust_ne)) and np.isfinite(r.brake_margin_m)


@SETTINGS
@given(single_obstacle(), yaws, st.floats(0.05, 2.0), st.floats(0.0, 1.0))
def test_stale_scan_stops_acting_after_timeout(case, yaw, timeout_s, fade_s) -> None:
    msg, _ = case
    av = Avoidance(AvoidanceParams(timeout_s=timeout_s, fade_s=fade_s, gain=1.0))
    t0 = 1_000_000
    av.ingest(msg, yaw, t0)
    active = av.thrust(t0 + int(timeout_s * 1e6) - 1)
    assert np.hypot(*active) > 0 and not av.report.stale
    gone_at = t0 + int(round((timeout_s + fade_s) * 1e6)) + 1
    assert np.array_equal(av.thrust(gone_at), [0.0, 0.0])
    assert av.report.stale


@SETTINGS
@given(braking_case(), st.floats(0.0, 5.0))
def test_braking_holds_on_harder_while_the_sensor_is_silent(case, silent_s) -> None:
    """The braking layer keeps the last scan and counts its age into the delay: an older
    scan never brakes less (the repulsion fades; the obstacles have not gone away)."""
    msg, vel, sp = case
    v = (abs(vel[0]), vel[1], 0.0)
    # the disturbance observer off: with the velocity held while thrust is applied it would
    # (rightly) infer a drag against the thrust and brake less, which is not what this is about
    av = Avoidance(AvoidanceParams(gain=0.0, brake_unseen=False, dist_tau_s=0.0))
    av.ingest(msg, 0.0, 1_000)
    av.thrust(1_000, v)
    av.apply(sp)
    fresh = av.report.brake_thrust_ne[0]
    av.thrust(1_000 + int(silent_s * 1e6), v)
    av.apply(sp)
    assert av.report.brake_thrust_ne[0] <= fresh + 1e-6 * (1 + abs(fresh))


@st.composite
def thesis_single_obstacle(draw):
    """The 2018 RPLidar setup: 40 rays, 9 deg, 40-600 cm, element 0 at the body rear, CCW."""
    d = np.full(72, UNUSED, dtype=np.int64)
    d[:40] = 0  # Gazebo no-hit rays arrived as 0 through mavros and were skipped
    i = draw(st.integers(0, 39))
    d[i] = draw(st.integers(41, 599))
    return ObstacleDistance(distances_cm=d, increment_deg=9, min_distance_cm=40,
                            max_distance_cm=600), i


def test_hypothesis_finds_the_thesis2018_direction_defect() -> None:
    """thesis2018 pushes an obstacle 3-6 m away toward the wrong side (integer weights)."""
    from hypothesis import find

    params = AvoidanceParams(profile="thesis2018")

    def pushes_wrong_way(case) -> bool:
        msg, i = case
        f = _thrust(msg, 0.0, params)
        if np.hypot(*f) == 0:
            return False
        # element i sits i*9 deg counter-clockwise from the rear: bearing 180 - 9 i
        b = math.radians(180.0 - 9.0 * i)
        away = np.array([-math.cos(b), -math.sin(b)])
        return float(f @ away) / np.hypot(*f) < math.cos(math.radians(45))

    msg, i = find(thesis_single_obstacle(), pushes_wrong_way,
                  settings=settings(max_examples=2000, database=None, derandomize=True))
    d = int(msg.distances_cm[i])
    assert 300 < d < 600, f"defect expected for 3-6 m, found at {d} cm"
    # the push is always to body-left (-E at yaw 0), wherever the obstacle is
    f = _thrust(msg, 0.0, params)
    assert f[1] < 0 and abs(f[0]) < 1e-6
    # and the spec profile, fed the same geometry in its convention, pushes away
    no_hit_as_free = np.where(msg.distances_cm == 0, 601, msg.distances_cm)
    spec = ObstacleDistance(distances_cm=no_hit_as_free, increment_f_deg=-9.0,
                            angle_offset_deg=180.0, min_distance_cm=40, max_distance_cm=600,
                            frame=MAV_FRAME_BODY_FRD)
    g = _thrust(spec, 0.0)
    b = math.radians(180.0 - 9.0 * i)
    assert g @ np.array([-math.cos(b), -math.sin(b)]) > 0.99 * np.hypot(*g)


@st.composite
def clutter(draw):
    """A few obstacles around, the vehicle moving among them."""
    n = draw(st.integers(1, 8))
    d = np.full(72, UNUSED, dtype=np.int64)
    for _ in range(n):
        d[draw(st.integers(0, 71))] = draw(st.integers(20, 800))
    msg = ObstacleDistance(distances_cm=d, increment_f_deg=5.0, min_distance_cm=10,
                           max_distance_cm=800)
    speed = draw(st.floats(0.0, 8.0))
    heading = draw(st.floats(-math.pi, math.pi))
    f32 = lambda x: float(np.float32(x))  # what the module sees  # noqa: E731
    vel = (f32(speed * math.cos(heading)), f32(speed * math.sin(heading)), 0.0)
    sp = (f32(draw(st.floats(-0.5, 0.5))), f32(draw(st.floats(-0.5, 0.5))), -0.5)
    return msg, vel, sp


def _least_norm(t0: np.ndarray, u: np.ndarray, a: np.ndarray) -> np.ndarray | None:
    """Brute force: the nearest feasible point among all single projections and vertices."""
    idx = [j for j in range(len(a)) if np.isfinite(a[j])]
    cands = [t0 - max(0.0, t0 @ u[j] - a[j]) * u[j] for j in idx]
    for i in idx:
        for j in idx:
            m = np.array([u[i], u[j]])
            if i < j and abs(np.linalg.det(m)) > 1e-6:
                cands.append(np.linalg.solve(m, [a[i], a[j]]))
    tol = 1e-9 * (1 + np.abs(a[idx]).max() if idx else 1)
    feas = [t for t in cands if all(t @ u[j] <= a[j] + tol for j in idx)]
    return min(feas, key=lambda t: float(np.hypot(*(t - t0)))) if feas else None


@SETTINGS
@given(clutter())
def test_braking_is_the_least_norm_correction(case) -> None:
    from bambi_fw import reference as ref

    msg, vel, sp = case
    corr, _ = _brake(msg, vel, sp)
    p = ref.RefParams(gain=0.0, brake_unseen=False)
    d = msg.distances_cm.astype(np.float64)
    dist = np.where(d == UNUSED, np.nan, d / 100.0)
    bearing = np.radians(np.arange(72) * 5.0)
    bi = ref.BrakeInputs(on=np.array([True]), bearing=bearing[None, :], dist_m=dist[None, :],
                         clear=(d >= msg.max_distance_cm)[None, :],
                         vel=np.array([vel[:2]]), t0=np.array([sp[:2]]), tau_s=np.array([0.4]))
    u, v, a = ref._brake_bounds(p, bi)
    t0 = np.array(sp[:2], dtype=np.float64)
    best = _least_norm(t0, u[0], a[0])
    assume(best is not None)  # boxed in: no least-norm point to compare with
    assert np.hypot(*(t0 + corr - best)) <= 1e-4 * (1 + np.abs(best).sum())


# ---- NaN and inf straight into C ----------------------------------------------------------
# The Python wrapper refuses most non-finite input itself (ObstacleDistance, real_array), so the
# test above mostly checks the wrapper; here every float goes to the C API unfiltered, through
# cffi, and the C status is checked against the header's rules (bf_status.h):
#   increment_f / angle_offset not finite, |angle_offset| > 1e6 deg -> BF_ERR_OBSTACLE_ANGLE
#   |increment_f| > 360 deg                                         -> BF_ERR_OBSTACLE_INCREMENT
#   yaw not finite or |yaw| > 1e6 rad                               -> BF_ERR_INGEST_YAW
#   a velocity component NaN/inf or |.| > 1000 m/s                  -> BF_ERR_THRUST_VELOCITY
#   a setpoint component NaN/inf or |.| > 1000                      -> BF_ERR_APPLY_NOT_FINITE
# a rejected call leaves the state byte for byte; an accepted one gives finite outputs.

nasty32 = st.one_of(st.sampled_from([math.nan, math.inf, -math.inf, 1e7, -1e7, 2e3, 361.0]),
                    st.floats(allow_nan=True, allow_infinity=True, width=32))


def _f32(x: float) -> float:
    return float(np.float32(x))


@SETTINGS
@given(nasty32, nasty32, nasty32, st.tuples(nasty32, nasty32, nasty32), st.tuples(nasty32, nasty32, nasty32),
       st.sampled_from(["spec", "eq2018", "thesis2018"]))
def test_nan_and_inf_reach_c_and_are_rejected_or_give_finite_outputs(inc_f, off, yaw, vel, sp, prof) -> None:
    from bambi_fw._native import ffi, lib

    with np.errstate(over="ignore"):
        inc_f, off, yaw = _f32(inc_f), _f32(off), _f32(yaw)
        vel, sp = tuple(map(_f32, vel)), tuple(map(_f32, sp))
    state = ffi.new("bf_avoidance_t *")
    assert lib.bf_avoidance_init(state, AvoidanceParams(profile=prof, approach_gain=1.0).to_c()) == lib.BF_OK
    good = ObstacleDistance(distances_cm=np.full(72, 300), increment_deg=5, max_distance_cm=600)
    rec = good.record.copy()
    assert lib.bf_avoidance_ingest(state, ffi.cast("const bf_obstacle_msg_t *", ffi.from_buffer(rec)), 0.0, 50) == 0
    rec["increment_f_deg"], rec["angle_offset_deg"] = inc_f, off
    snapshot = lambda: bytes(ffi.buffer(state))  # noqa: E731

    # ingest
    want = set()
    if not (math.isfinite(inc_f) and math.isfinite(off)) or abs(off) > 1e6:
        want.add(int(lib.BF_ERR_OBSTACLE_ANGLE))
    if math.isfinite(inc_f) and abs(inc_f) > 360.0:
        want.add(int(lib.BF_ERR_OBSTACLE_INCREMENT))
    if not math.isfinite(yaw) or abs(yaw) > 1e6:
        want.add(int(lib.BF_ERR_INGEST_YAW))
    before = snapshot()
    status = lib.bf_avoidance_ingest(state, ffi.cast("const bf_obstacle_msg_t *", ffi.from_buffer(rec)), yaw, 100)
    if want:
        assert status in want, (status, want)
        assert snapshot() == before
    else:
        assert status >= 0

    # thrust
    out2 = ffi.new("float[2]", [123.0, 456.0])
    v = ffi.new("float[3]", vel)
    before = snapshot()
    status = lib.bf_avoidance_thrust(state, 100, v, out2)
    if not all(math.isfinite(x) and abs(x) <= 1000.0 for x in vel):
        assert status == lib.BF_ERR_THRUST_VELOCITY and snapshot() == before
    else:
        assert status >= 0 and math.isfinite(out2[0]) and math.isfinite(out2[1])

    # apply
    out3 = ffi.new("float[3]")
    p = ffi.new("float[3]", sp)
    before = snapshot()
    status = lib.bf_avoidance_apply(state, p, out3)
    if not all(math.isfinite(x) and abs(x) <= 1000.0 for x in sp):
        assert status == lib.BF_ERR_APPLY_NOT_FINITE and snapshot() == before
    else:
        assert status >= 0 and all(math.isfinite(out3[k]) for k in range(3))
