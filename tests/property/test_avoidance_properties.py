"""Hypothesis invariants of the spec profile (and the thesis2018 direction defect)."""

from __future__ import annotations

import math

import numpy as np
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

SETTINGS = settings(max_examples=200, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])

dmax_st = st.integers(100, 3000)
frames = st.sampled_from([MAV_FRAME_GLOBAL, MAV_FRAME_LOCAL_NED, MAV_FRAME_BODY_FRD])
yaws = st.floats(-math.pi, math.pi, allow_nan=False)


def _thrust(msg: ObstacleDistance, yaw: float, params: AvoidanceParams | None = None) -> np.ndarray:
    av = Avoidance(params or AvoidanceParams())
    av.ingest(msg, yaw, 1_000_000)
    return av.thrust(1_000_000).astype(np.float64)


def _bearing_ned(msg: ObstacleDistance, j: int, yaw: float) -> float:
    inc = msg.increment_f_deg if msg.increment_f_deg != 0 else msg.increment_deg
    b = math.radians(msg.angle_offset_deg + j * inc)
    return b + (yaw if msg.frame == MAV_FRAME_BODY_FRD else 0.0)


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
def test_thrust_points_away_from_a_single_obstacle(case, yaw) -> None:
    msg, j = case
    f = _thrust(msg, yaw)
    assert np.hypot(*f) > 0
    b = _bearing_ned(msg, j, yaw)
    away = np.array([-math.cos(b), -math.sin(b)])
    inc = abs(msg.increment_f_deg if msg.increment_f_deg != 0 else msg.increment_deg)
    angle = math.degrees(math.acos(np.clip(f @ away / np.hypot(*f), -1, 1)))
    assert angle <= inc, f"thrust {angle:.3f} deg off the away direction (element width {inc})"


@st.composite
def scans(draw, frame=None):
    dmax = draw(dmax_st)
    dmin = draw(st.integers(0, dmax // 4))
    d = draw(st.lists(st.one_of(st.integers(0, dmax + 1), st.just(UNUSED)), min_size=72, max_size=72))
    return ObstacleDistance(
        distances_cm=np.array(d), increment_deg=draw(st.integers(1, 10)), min_distance_cm=dmin,
        max_distance_cm=dmax, increment_f_deg=draw(st.floats(-10, 10)),
        angle_offset_deg=draw(st.floats(-360, 360)),
        frame=draw(frames) if frame is None else frame)


@SETTINGS
@given(scans(frame=MAV_FRAME_BODY_FRD), yaws, st.floats(-180, 180))
def test_rotating_scan_and_yaw_together_leaves_ned_thrust_unchanged(msg, yaw, rot_deg) -> None:
    inc = msg.increment_f_deg if msg.increment_f_deg != 0 else msg.increment_deg
    assume(inc != 0)
    f0 = _thrust(msg, yaw)
    # the body turns by +rot: body bearings of the world-fixed obstacles drop by rot
    turned = ObstacleDistance(
        distances_cm=msg.distances_cm, increment_deg=msg.increment_deg,
        min_distance_cm=msg.min_distance_cm, max_distance_cm=msg.max_distance_cm,
        increment_f_deg=msg.increment_f_deg, angle_offset_deg=msg.angle_offset_deg - rot_deg,
        frame=MAV_FRAME_BODY_FRD)
    f1 = _thrust(turned, yaw + math.radians(rot_deg))
    scale = 1e-4 * (np.hypot(*f0) + 1.0)
    assert np.allclose(f0, f1, atol=scale * 50), (f0, f1)


@SETTINGS
@given(scans(), yaws, st.integers(1, 500))
def test_magnitude_never_increases_when_every_distance_grows(msg, yaw, grow_cm) -> None:
    d = msg.distances_cm.astype(np.int64)
    # readings that count: touching (0) or inside [min, max]; ignored readings stay put
    # (a reading below min_distance that "grows" into range would rightly start counting)
    real = (d != UNUSED) & (d <= msg.max_distance_cm) & ((d >= msg.min_distance_cm) | (d == 0))
    farther = np.where(real & (d > 0), np.minimum(d + grow_cm, msg.max_distance_cm + 1), d)
    # touching (0) readings grow to the smallest valid distance at least
    farther = np.where(real & (d == 0), max(msg.min_distance_cm, 1), farther)
    msg2 = ObstacleDistance(
        distances_cm=farther, increment_deg=msg.increment_deg,
        min_distance_cm=msg.min_distance_cm, max_distance_cm=msg.max_distance_cm,
        increment_f_deg=msg.increment_f_deg, angle_offset_deg=msg.angle_offset_deg,
        frame=msg.frame)
    assert np.hypot(*_thrust(msg2, yaw)) <= np.hypot(*_thrust(msg, yaw)) * (1 + 1e-6) + 1e-7


@SETTINGS
@given(scans(), yaws)
def test_nothing_valid_gives_zero_thrust(msg, yaw) -> None:
    d = msg.distances_cm.astype(np.int64)
    # keep only invalid readings: unused, beyond max, or below min (but not 0)
    invalid = np.where(d > msg.max_distance_cm, d, UNUSED)
    msg2 = ObstacleDistance(
        distances_cm=invalid, increment_deg=msg.increment_deg,
        min_distance_cm=msg.min_distance_cm, max_distance_cm=msg.max_distance_cm,
        increment_f_deg=msg.increment_f_deg, angle_offset_deg=msg.angle_offset_deg,
        frame=msg.frame)
    av = Avoidance()
    assert int(av.ingest(msg2, yaw, 10)) == 1  # BF_INFO_NO_VALID
    assert np.array_equal(av.thrust(10), [0.0, 0.0])


thrust_sp = st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-1.5, 0.5))


@SETTINGS
@given(scans(), yaws, thrust_sp, st.floats(0.05, 1.5), st.floats(0.05, 1.0))
def test_saturated_output_respects_tilt_and_thr_max_and_keeps_tz(msg, yaw, sp, tilt, thr) -> None:
    av = Avoidance(AvoidanceParams(tilt_max_rad=tilt, thr_max=thr))
    av.ingest(msg, yaw, 5)
    av.thrust(5)
    out = av.apply(sp).astype(np.float64)
    tz = float(np.float32(sp[2]))
    assert out[2] == tz
    limit = min(abs(tz) * math.tan(tilt), math.sqrt(max(thr * thr - tz * tz, 0.0)))
    assert math.hypot(out[0], out[1]) <= limit * (1 + 2e-6) + 1e-7


@SETTINGS
@given(
    st.lists(st.integers(0, 65535), min_size=72, max_size=72),
    st.integers(0, 255), st.integers(0, 65535), st.integers(0, 65535),
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.integers(0, 255), st.floats(-1e7, 1e7), thrust_sp,
    st.tuples(st.floats(-50, 50), st.floats(-50, 50), st.floats(-50, 50)),
)
def test_no_nan_or_inf_for_any_input(d, inc, dmin, dmax, inc_f, off, frame, yaw, sp, vel) -> None:
    av = Avoidance(AvoidanceParams(filter_cutoff_hz=4.0, approach_gain=1.0))
    try:
        msg = ObstacleDistance(distances_cm=np.array(d), increment_deg=inc, min_distance_cm=dmin,
                               max_distance_cm=dmax, increment_f_deg=inc_f,
                               angle_offset_deg=off, frame=frame)
    except ValueError:
        assume(False)
        return
    before = av.state_bytes()
    try:
        av.ingest(msg, yaw, 100)
    except ValueError:
        assert av.state_bytes() == before, "a rejected scan changed the state"
    f = av.thrust(100, vel)
    out = av.apply(sp)
    assert np.all(np.isfinite(f)) and np.all(np.isfinite(out))
    r = av.report
    assert np.isfinite(r.lowest_distance_m) and np.isfinite(r.lowest_distance_filtered_m)


@SETTINGS
@given(single_obstacle(), yaws, st.floats(0.05, 2.0), st.floats(0.0, 1.0))
def test_stale_scan_stops_acting_after_timeout(case, yaw, timeout_s, fade_s) -> None:
    msg, _ = case
    av = Avoidance(AvoidanceParams(timeout_s=timeout_s, fade_s=fade_s))
    t0 = 1_000_000
    av.ingest(msg, yaw, t0)
    active = av.thrust(t0 + int(timeout_s * 1e6) - 1)
    assert np.hypot(*active) > 0 and not av.report.stale
    gone_at = t0 + int(round((timeout_s + fade_s) * 1e6)) + 1
    assert np.array_equal(av.thrust(gone_at), [0.0, 0.0])
    assert av.report.stale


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
