"""Hand-computed cases: angle conventions of every frame, increment_f, angle_offset,
sentinels, the thesis2018 mapping, and errors that name the field."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from bambi_fw._native import ffi, lib
from bambi_fw.avoidance import (
    MAV_FRAME_BODY_FRD,
    MAV_FRAME_GLOBAL,
    MAV_FRAME_LOCAL_NED,
    UNUSED,
    Avoidance,
    AvoidanceParams,
    ObstacleDistance,
)
from bambi_fw.errors import STATUS_ERRORS, ConfigError, InputError, InvalidMessageError
from bambi_fw.status import Status


def scan(readings: dict[int, int], **kw) -> ObstacleDistance:
    d = np.full(72, UNUSED, dtype=np.int64)
    d[:36] = kw.pop("free", 601)
    for j, v in readings.items():
        d[j] = v
    kw.setdefault("min_distance_cm", 20)
    kw.setdefault("max_distance_cm", 600)
    return ObstacleDistance(distances_cm=d, **kw)


def thrust_of(msg: ObstacleDistance, yaw: float = 0.0, **params) -> np.ndarray:
    params.setdefault("gain", 1.0)  # the repulsion's scale (spec's default gain is 0)
    av = Avoidance(AvoidanceParams(**params))
    av.ingest(msg, yaw, 1_000)
    return av.thrust(1_000)


# GIVEN one obstacle 2 m away with Dmax 6 m, WHEN K = 1, THEN |F| = 6/2 - 1 = 2, away from it.
@pytest.mark.parametrize("frame", [MAV_FRAME_GLOBAL, MAV_FRAME_LOCAL_NED])
def test_world_frames_are_north_aligned_and_ignore_yaw(frame: int) -> None:
    msg = scan({1: 200}, increment_deg=90, frame=frame)  # element 1: bearing 90 = east
    for yaw in (0.0, 1.0, -2.5):
        assert np.allclose(thrust_of(msg, yaw), [0.0, -2.0], atol=1e-6)


def test_body_frd_is_rotated_by_yaw() -> None:
    msg = scan({0: 200}, increment_deg=5, frame=MAV_FRAME_BODY_FRD)  # element 0: body forward
    assert np.allclose(thrust_of(msg, 0.0), [-2.0, 0.0], atol=1e-6)          # facing north
    assert np.allclose(thrust_of(msg, math.pi / 2), [0.0, -2.0], atol=1e-6)   # facing east
    assert np.allclose(thrust_of(msg, math.pi), [2.0, 0.0], atol=1e-6)        # facing south


def test_negative_increment_f_runs_counter_clockwise() -> None:
    msg = scan({9: 200}, increment_f_deg=-10.0, frame=MAV_FRAME_GLOBAL)  # 9 * -10 = -90: west
    assert np.allclose(thrust_of(msg), [0.0, 2.0], atol=1e-6)


def test_increment_f_overrides_increment() -> None:
    msg = scan({3: 200}, increment_deg=5, increment_f_deg=30.0)  # 3 * 30 = 90, not 15
    assert np.allclose(thrust_of(msg), [0.0, -2.0], atol=1e-6)


def test_angle_offset_shifts_element_zero_clockwise() -> None:
    msg = scan({0: 200}, increment_deg=5, angle_offset_deg=45.0)
    assert np.allclose(thrust_of(msg), [-math.sqrt(2), -math.sqrt(2)], atol=1e-6)
    body = scan({2: 300}, increment_f_deg=15.0, angle_offset_deg=-120.0, frame=MAV_FRAME_BODY_FRD)
    # element 2: -120 + 30 = -90 body (left); yaw 90 -> NED bearing 0 (north); |F| = 1
    assert np.allclose(thrust_of(body, math.pi / 2), [-1.0, 0.0], atol=1e-6)


def test_eq2018_weighted_mean_direction_of_two_obstacles() -> None:
    # north at 2 m (w = 2), east at 3 m (w = 1): direction atan2(1, 2); |F| from nearest = 2
    msg = scan({0: 200, 18: 300}, increment_deg=5)
    f = thrust_of(msg, profile="eq2018")
    u = np.array([2.0, 1.0]) / math.sqrt(5.0)
    assert np.allclose(f, -2.0 * u, atol=1e-6)


def test_spec_two_obstacles_by_hand() -> None:
    # the same scan: S = 2^2 (1, 0) + 1^2 (0, 1) = (4, 1), W = 4 + 1 = 5, M = 6/2 - 1 = 2
    # F = -M S / W = (-1.6, -0.4): direction from S, magnitude 2 * |S| / W = 2 * 0.8246
    msg = scan({0: 200, 18: 300}, increment_deg=5)
    assert np.allclose(thrust_of(msg), [-1.6, -0.4], atol=1e-6)


def test_spec_opposite_obstacles_cancel_whatever_came_before() -> None:
    # north and south at 3 m: S = 0 exactly, so F = 0 on a fresh module and after a scan
    # with an obstacle east (eq2018 holds that scan's direction and pushes west, at 1)
    pair = scan({0: 300, 36: 300}, increment_deg=5)
    east = scan({18: 300}, increment_deg=5)
    for prof, expect_after in (("spec", [0.0, 0.0]), ("eq2018", [0.0, -1.0])):
        fresh = Avoidance(AvoidanceParams(profile=prof, gain=1.0))
        fresh.ingest(pair, 0.0, 10)
        assert np.allclose(fresh.thrust(10), 0.0, atol=1e-7)
        av = Avoidance(AvoidanceParams(profile=prof, gain=1.0))
        av.ingest(east, 0.0, 10)
        av.thrust(10)
        av.ingest(pair, 0.0, 20)
        assert np.allclose(av.thrust(20), expect_after, atol=1e-6), prof


def _corridor(half_width_m: float, dmax_cm: int, inc: float = 5.0) -> ObstacleDistance:
    """Two walls half_width_m left and right of the body x axis, as a lidar sees them."""
    b = np.radians(np.arange(72) * inc)
    lateral = np.abs(np.sin(b))
    with np.errstate(divide="ignore"):
        r_cm = np.where(lateral > 1e-9, 100.0 * half_width_m / lateral, np.inf)
    d = np.where(r_cm <= dmax_cm, np.round(r_cm), dmax_cm + 1).astype(np.int64)
    return ObstacleDistance(distances_cm=d, increment_f_deg=inc, min_distance_cm=10,
                            max_distance_cm=dmax_cm, frame=MAV_FRAME_BODY_FRD)


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.0])
def test_spec_symmetric_corridor_has_no_lateral_push(yaw: float) -> None:
    # walls 2 m left and right, max 6 m (eq2018 pushes 1.92 towards one wall here)
    f = thrust_of(_corridor(2.0, 600), yaw)
    lateral = -f[0] * math.sin(yaw) + f[1] * math.cos(yaw)
    assert abs(lateral) <= 1e-5
    e = thrust_of(_corridor(2.0, 600), yaw, profile="eq2018")
    assert abs(-e[0] * math.sin(yaw) + e[1] * math.cos(yaw)) > 1.0


def test_spec_uniform_ring_pushes_nowhere() -> None:
    # 72 readings of 7 m with max 20 m (PX4's "no bias" case) and a ring at 21 cm
    for d_cm in (700, 21):
        msg = ObstacleDistance(distances_cm=np.full(72, d_cm), increment_deg=5,
                               min_distance_cm=20, max_distance_cm=2000, frame=MAV_FRAME_BODY_FRD)
        m = 2000 / d_cm - 1
        assert np.hypot(*thrust_of(msg, 0.3)) <= 1e-6 * (1 + m)


def test_sentinels_unused_out_of_range_and_touching() -> None:
    av = Avoidance(AvoidanceParams(gain=1.0))
    # max+1 and UINT16_MAX are not obstacles; readings below min are ignored
    assert av.ingest(scan({0: 601, 1: UNUSED, 2: 10}, increment_deg=5), 0.0, 1) == Status.BF_INFO_NO_VALID
    assert np.array_equal(av.thrust(1), [0.0, 0.0])
    # 0 = touching is valid and counts as the closest resolvable distance (1 cm)
    assert av.ingest(scan({4: 0}, increment_deg=90), 0.0, 2) == Status.BF_OK
    r = av.report
    assert r.valid_count == 1 and r.lowest_distance_m == pytest.approx(0.01)
    # reading exactly at max is valid with weight 0: no push
    assert av.ingest(scan({0: 600}, increment_deg=5), 0.0, 3) == Status.BF_OK
    assert np.allclose(av.thrust(3), 0.0)


def test_gain_scales_the_magnitude() -> None:
    msg = scan({0: 150}, increment_deg=5)  # 600/150 - 1 = 3
    assert np.allclose(thrust_of(msg, gain=0.5), [-1.5, 0.0], atol=1e-6)


def test_thesis2018_element_zero_is_body_rear_and_counter_clockwise() -> None:
    rear = scan({0: 100}, increment_deg=9, min_distance_cm=40, free=0)  # Gazebo no-hit = 0
    # |F| = 0.5 (600/100 - 1) = 2.5, pushed forward (north at yaw 0)
    assert np.allclose(thrust_of(rear, profile="thesis2018"), [2.5, 0.0], atol=1e-5)
    right = scan({10: 100}, increment_deg=9, min_distance_cm=40, free=0)  # 90 deg CCW of rear
    assert np.allclose(thrust_of(right, profile="thesis2018"), [0.0, -2.5], atol=1e-5)
    # the patch ignores increment_f / angle_offset / frame
    same = scan({10: 100}, increment_deg=9, min_distance_cm=40, free=0, increment_f_deg=33.0,
                angle_offset_deg=70.0, frame=MAV_FRAME_BODY_FRD)
    assert np.allclose(thrust_of(same, profile="thesis2018"), [0.0, -2.5], atol=1e-5)


def test_thesis2018_stops_at_first_unused_and_holds_forever() -> None:
    d = scan({0: 100}, increment_deg=9, min_distance_cm=40, free=0)
    arr = d.distances_cm.copy()
    arr[0] = UNUSED  # everything after the first 65535 is ignored
    arr[5] = 100
    cut = ObstacleDistance(distances_cm=arr, increment_deg=9, min_distance_cm=40, max_distance_cm=600)
    av = Avoidance(AvoidanceParams(profile="thesis2018"))
    assert av.ingest(cut, 0.0, 0) == Status.BF_INFO_NO_VALID
    av.ingest(d, 0.0, 10)
    assert np.allclose(av.thrust(10 + 3_600_000_000), [2.5, 0.0], atol=1e-5)  # an hour later


def test_filter_starts_at_first_sample_and_matches_scipy_butterworth() -> None:
    fs, fc = 20.0, 2.0
    seq = [300, 300, 150, 150, 150, 150, 500, 500, 250, 250]
    av = Avoidance(AvoidanceParams(filter_sample_rate_hz=fs, filter_cutoff_hz=fc, gain=1.0))
    got = []
    for k, d in enumerate(seq):
        av.ingest(scan({0: d}, increment_deg=5), 0.0, 50_000 * k)
        got.append(av.report.lowest_distance_filtered_m)
    b, a = signal.butter(2, fc, fs=fs)
    x = np.array(seq) / 100.0
    expect, _ = signal.lfilter(b, a, x, zi=signal.lfilter_zi(b, a) * x[0])
    assert got[0] == pytest.approx(3.0, rel=1e-6)  # not ramping up from 0
    assert np.allclose(got, expect, rtol=1e-5)


def test_stale_thrust_fades_linearly() -> None:
    av = Avoidance(AvoidanceParams(timeout_s=0.5, fade_s=0.2, gain=1.0))
    av.ingest(scan({0: 200}, increment_deg=5), 0.0, 0)
    assert np.allclose(av.thrust(500_000), [-2.0, 0.0], atol=1e-6)
    assert np.allclose(av.thrust(600_000), [-1.0, 0.0], atol=1e-6)  # half way through the fade
    assert av.report.stale
    assert np.array_equal(av.thrust(700_000), [0.0, 0.0])


BAD_MESSAGES = [
    (dict(increment_deg=0, increment_f_deg=0.0), "increment"),
    (dict(increment_f_deg=400.0), "increment_f"),
    (dict(min_distance_cm=700, max_distance_cm=600), "min_distance"),
    (dict(max_distance_cm=0, min_distance_cm=0), "max_distance"),
    (dict(frame=7), "frame"),
    (dict(angle_offset_deg=2e6), "angle_offset"),
]


@pytest.mark.parametrize(("fields", "named"), BAD_MESSAGES)
def test_bad_message_names_the_field_and_leaves_state_unchanged(fields: dict, named: str) -> None:
    av = Avoidance(AvoidanceParams(filter_cutoff_hz=3.0))
    av.ingest(scan({0: 250}, increment_deg=5), 0.3, 1000)
    av.thrust(1000)
    before = av.state_bytes()
    kw = dict(increment_deg=5, **fields) if "increment_deg" not in fields else fields
    with pytest.raises(InvalidMessageError, match=named):
        av.ingest(scan({0: 100}, **kw), 0.3, 2000)
    assert av.state_bytes() == before


def test_python_side_rejections_name_the_field() -> None:
    with pytest.raises(InvalidMessageError, match="distances_cm"):
        ObstacleDistance(distances_cm=np.zeros(71, dtype=np.uint16))
    with pytest.raises(InvalidMessageError, match="increment_f_deg"):
        scan({}, increment_f_deg=float("nan"))
    av = Avoidance()
    msg = scan({0: 200}, increment_deg=5)
    for yaw in (float("nan"), float("inf")):
        with pytest.raises(InputError, match="yaw_rad"):
            av.ingest(msg, yaw, 1)
    av.ingest(msg, 0.0, 100)
    before = av.state_bytes()
    with pytest.raises(InputError, match="now_us"):
        av.ingest(msg, 0.0, 50)  # time going backwards
    with pytest.raises(InputError, match="thrust_sp_ned"):
        av.apply([0.0, float("nan"), -0.5])
    with pytest.raises(InputError, match="thrust_sp_ned"):
        av.apply([0.0, -0.5])
    with pytest.raises(InputError, match="vel_ned"):
        av.thrust(100, [0.0, float("inf"), 0.0])
    assert av.state_bytes() == before


@pytest.mark.parametrize(("params", "named"), [
    (dict(filter_sample_rate_hz=20.0, filter_cutoff_hz=10.0), "filter"),
    (dict(filter_sample_rate_hz=0.0), "filter"),
    (dict(filter_cutoff_hz=-1.0), "filter"),
    (dict(gain=-0.1), "gain"),
    (dict(tilt_max_rad=0.0), "tilt_max_rad"),
    (dict(tilt_max_rad=2.0), "tilt_max_rad"),
    (dict(thr_max=1.5), "thr_max"),
    (dict(hover_thrust=0.0), "hover_thrust"),
    (dict(timeout_s=0.0), "timeout_s"),
    (dict(profile="px4"), "profile"),
    (dict(gain=float("nan")), "gain"),
    (dict(d_keep_m=-0.5), "d_keep_m"),
    (dict(d_keep_m=25.0), "d_keep_m"),
    (dict(delay_s=6.0), "delay_s"),
    (dict(gamma_per_s=0.0), "gamma_per_s"),
    (dict(brake_accel_frac=0.0), "brake_accel_frac"),
    (dict(brake_accel_frac=1.5), "brake_accel_frac"),
    (dict(hover_thrust=0.8, thr_max=0.7), "hover_thrust"),
    (dict(brake_unseen=2), "brake_unseen"),
])
def test_bad_parameters_name_the_field(params: dict, named: str) -> None:
    with pytest.raises(ConfigError, match=named):
        AvoidanceParams(**params)


def test_every_c_status_has_exactly_one_python_meaning() -> None:
    c_codes = ffi.typeof("bf_status_t").relements
    assert set(c_codes) == {s.name for s in Status}
    errors = {v for v in c_codes.values() if v < 0}
    assert errors == set(STATUS_ERRORS)


def test_every_status_code_can_be_produced() -> None:
    seen = set()
    av = Avoidance(AvoidanceParams(gain=1.0))
    good = scan({0: 200}, increment_deg=5)
    out2 = ffi.new("float[2]")
    out3 = ffi.new("float[3]")
    state = av._state
    seen.add(lib.bf_avoidance_thrust(state, 0, ffi.NULL, out2))
    seen.add(int(av.ingest(good, 0.0, 10)))
    seen.add(int(av.ingest(scan({}, increment_deg=5), 0.0, 20)))
    seen.add(lib.bf_avoidance_thrust(state, 10_000_000, ffi.NULL, out2))
    av.ingest(good, 0.0, 10_000_001)
    lib.bf_avoidance_thrust(state, 10_000_001, ffi.NULL, out2)
    seen.add(lib.bf_avoidance_apply(state, ffi.new("float[3]", [0, 0, -0.5]), out3))
    seen.add(lib.bf_avoidance_apply(state, ffi.new("float[3]", [0, 0, -0.5 - 1e-9]), out3))
    seen.add(lib.bf_avoidance_ingest(ffi.NULL, ffi.NULL, 0.0, 0))
    for fields, _ in BAD_MESSAGES:
        kw = dict(increment_deg=5, **fields) if "increment_deg" not in fields else fields
        rec = scan({0: 100}, **kw).record
        seen.add(lib.bf_avoidance_ingest(state, ffi.cast("bf_obstacle_msg_t *", ffi.from_buffer(rec)),
                                         0.0, 10_000_002))
    rec = good.record
    ptr = ffi.cast("bf_obstacle_msg_t *", ffi.from_buffer(rec))
    seen.add(lib.bf_avoidance_ingest(state, ptr, float("nan"), 10_000_003))
    seen.add(lib.bf_avoidance_ingest(state, ptr, 0.0, 5))
    seen.add(lib.bf_avoidance_thrust(state, 1, ffi.new("float[3]", [0, 1e9, 0]), out2))
    seen.add(lib.bf_avoidance_thrust(state, 1, ffi.NULL, out2))  # before the last scan
    seen.add(lib.bf_avoidance_apply(state, ffi.new("float[3]", [0, float("inf"), 0]), out3))
    cfg = ffi.new("bf_avoidance_config_t *")
    for field, value in [("profile", 9), ("gain", -1.0), ("filter_cutoff_hz", 50.0),
                         ("timeout_us", 0), ("tilt_max_rad", 3.0), ("thr_max", 2.0),
                         ("approach_gain", -1.0), ("gamma_per_s", 0.0)]:
        lib.bf_avoidance_config_default(cfg)
        setattr(cfg, field, value)
        seen.add(lib.bf_avoidance_config_check(cfg))
    assert seen >= set(int(s) for s in Status), sorted(set(int(s) for s in Status) - seen)


# GIVEN one obstacle 2 m away at bearing 45 deg (Dmax 6 m, K = 1, filter off, hover 0.5),
# WHEN the vehicle moves at (3, 1) m/s, THEN eq. 3.9 adds a = v0^2 / (2 d) with v0 the closing
# speed (3 + 1) / sqrt(2): a = 8 / 4 = 2 m/s^2, times approach_gain * hover / g in thrust.
@pytest.mark.parametrize("profile", ["eq2018", "spec"])
@pytest.mark.parametrize("approach_gain", [1.0, 0.5])
def test_approach_term_of_eq_3_9_by_hand(profile: str, approach_gain: float) -> None:
    msg = scan({9: 200}, increment_deg=5)
    u = np.array([math.cos(math.radians(45.0)), math.sin(math.radians(45.0))])
    av = Avoidance(AvoidanceParams(profile=profile, gain=1.0, approach_gain=approach_gain,
                                   hover_thrust=0.5, filter_cutoff_hz=0.0))
    assert av.ingest(msg, 0.0, 1_000) == Status.BF_OK
    term = approach_gain * 2.0 * 0.5 / 9.80665
    np.testing.assert_allclose(av.thrust(1_000, (3.0, 1.0, 0.0)), -(2.0 + term) * u, atol=2e-6)
    # moving away, or across the bearing, adds nothing (v0 <= 0)
    np.testing.assert_allclose(av.thrust(1_000, (-3.0, -1.0, 0.0)), -2.0 * u, atol=2e-6)
    np.testing.assert_allclose(av.thrust(1_000, (1.0, -1.0, 0.0)), -2.0 * u, atol=2e-6)
    # without a velocity, nothing either
    np.testing.assert_allclose(av.thrust(1_000), -2.0 * u, atol=2e-6)
    # and the term grows with 1/d: the same speed at 1 m (magnitude 6/1 - 1 = 5) gives a = 4
    av.ingest(scan({9: 100}, increment_deg=5), 0.0, 2_000)
    np.testing.assert_allclose(av.thrust(2_000, (3.0, 1.0, 0.0)), -(5.0 + 2.0 * term) * u, atol=4e-6)


def test_approach_term_needs_a_reading_inside_the_range() -> None:
    # GIVEN eq2018 with the approach term, a scan with an obstacle, then one with none in range
    av = Avoidance(AvoidanceParams(profile="eq2018", gain=1.0, approach_gain=1.0))
    av.ingest(scan({0: 200}, increment_deg=5), 0.0, 1_000)
    av.ingest(scan({}, increment_deg=5), 0.0, 2_000)
    # WHEN closing fast on the held direction THEN no braking term is added to the zero push
    np.testing.assert_allclose(av.thrust(2_000, (5.0, 0.0, 0.0)), [0.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("profile", ["spec", "eq2018", "thesis2018"])
def test_report_flags_name_the_profile(profile: str) -> None:
    from bambi_fw.avoidance.module import FLAG_PROFILE_EQ2018, FLAG_PROFILE_THESIS2018, WIRE_FLAGS_MASK

    # GIVEN each profile, one obstacle ahead, a thrust cycle
    av = Avoidance(AvoidanceParams(profile=profile))
    av.ingest(ObstacleDistance(distances_cm=np.where(np.arange(72) == 0, 300, 65535), increment_deg=5,
                               max_distance_cm=600), 0.0, 1_000)
    av.thrust(1_000)
    flags = av.report.flags
    # THEN exactly its own profile bit is set (spec: neither), and both go on the wire
    assert bool(flags & FLAG_PROFILE_THESIS2018) == (profile == "thesis2018")
    assert bool(flags & FLAG_PROFILE_EQ2018) == (profile == "eq2018")
    assert FLAG_PROFILE_THESIS2018 & WIRE_FLAGS_MASK and FLAG_PROFILE_EQ2018 & WIRE_FLAGS_MASK


def test_a_reading_of_65534_cm_counts_when_max_distance_is_65535() -> None:
    # GIVEN max_distance 65535 cm (UNUSED itself, the largest the field holds) and one
    # reading of 65534 cm north, the largest valid distance
    d = np.full(72, 65535)
    d[0] = 65534
    av = Avoidance(AvoidanceParams(gain=1.0))
    st = av.ingest(ObstacleDistance(distances_cm=d, increment_deg=5, max_distance_cm=65535), 0.0, 1_000)
    # THEN it is a valid reading (BF_OK, not NO_VALID), the nearest distance is 655.34 m, and
    # the push is eq. 3.12's K (Dmax / d - 1) = 65535 / 65534 - 1, pointing south
    assert int(st) == 0
    f = av.thrust(1_000).astype(np.float64)
    assert av.report.lowest_distance_m == pytest.approx(655.34, abs=1e-3)
    assert f[0] == pytest.approx(-(65535 / 65534 - 1.0), rel=1e-2) and abs(f[1]) < 1e-9


def _cycle_inputs(n: int = 40):
    rng = np.random.default_rng(17)
    msgs = []
    for k in range(n):
        d = np.full(72, 65535)
        d[rng.integers(0, 72, 6)] = rng.integers(50, 900, 6)
        msgs.append(ObstacleDistance(distances_cm=d, increment_deg=5, min_distance_cm=20, max_distance_cm=1000))
    yaw = rng.uniform(-3.0, 3.0, n).astype(np.float32)
    t = (np.arange(n, dtype=np.uint64) + 1) * 50_000
    sp = np.column_stack([rng.uniform(-0.2, 0.2, (n, 2)), np.full(n, -0.5)]).astype(np.float32)
    vel = np.column_stack([rng.uniform(-4.0, 4.0, (n, 2)), np.zeros(n)]).astype(np.float32)
    return msgs, yaw, t, sp, vel


def test_batch_with_setpoints_and_velocities_equals_the_cycles_one_by_one() -> None:
    from bambi_fw.avoidance.messages import as_record_array

    # GIVEN 40 scans, yaws, setpoints and velocities, the braking layer and the filter on
    msgs, yaw, t, sp, vel = _cycle_inputs()
    params = AvoidanceParams(gain=1.0, filter_cutoff_hz=4.0)
    one = Avoidance(params)
    want_f, want_sp, want_d = [], [], []
    for k, m in enumerate(msgs):
        one.ingest(m, float(yaw[k]), int(t[k]))
        want_f.append(one.thrust(int(t[k]), vel[k]))
        want_sp.append(one.apply(sp[k]))
        r = one.report
        want_d.append((r.lowest_distance_m, r.lowest_distance_filtered_m))
    # WHEN the same cycles go through batch in one call
    out = Avoidance(params).batch(as_record_array(msgs), yaw, t, sp, vel)
    # THEN every output row is the per-call one, bit for bit, and every status is OK or info
    np.testing.assert_array_equal(out.thrust_ne, np.array(want_f))
    np.testing.assert_array_equal(out.thrust_sp_ned, np.array(want_sp))
    np.testing.assert_array_equal(out.distance_m, np.array(want_d, dtype=np.float32))
    assert (out.status >= 0).all()
    # AND the velocity matters (braking acts on the setpoint), so dropping it would show
    no_vel = Avoidance(params).batch(as_record_array(msgs), yaw, t, sp)
    assert not np.array_equal(no_vel.thrust_sp_ned, out.thrust_sp_ned)


def test_report_goes_on_the_wire_field_by_field() -> None:
    from pymavlink.dialects.v20 import common  # noqa: F401  (pymavlink present)
    from bambi_fw.mavlink.dialect import dialect

    msgs, yaw, t, sp, vel = _cycle_inputs(5)
    av = Avoidance(AvoidanceParams(gain=1.0))
    for k, m in enumerate(msgs):
        av.ingest(m, float(yaw[k]), int(t[k]))
        av.thrust(int(t[k]), vel[k])
        av.apply(sp[k])
    r = av.report
    mav = dialect().MAVLink(None)
    decoded = mav.decode(bytearray(r.to_mavlink().pack(mav)))
    f32 = lambda x: float(np.float32(x))  # noqa: E731
    assert decoded.time_usec == r.time_us
    assert list(decoded.desired_thrust) == [f32(x) for x in r.desired_thrust_ned]
    pairs = {"lowest_distance": r.lowest_distance_m, "lowest_distance_filtered": r.lowest_distance_filtered_m,
             "avoidance_thrust_n": r.avoidance_thrust_ne[0], "avoidance_thrust_e": r.avoidance_thrust_ne[1],
             "thrust_setpoint_n": r.thrust_sp_ne[0], "thrust_setpoint_e": r.thrust_sp_ne[1],
             "brake_thrust_n": r.brake_thrust_ne[0], "brake_thrust_e": r.brake_thrust_ne[1],
             "brake_margin": r.brake_margin_m}
    for name, v in pairs.items():
        got = getattr(decoded, name)
        assert (math.isnan(got) and math.isnan(v)) or got == f32(v), name
    # the east/north pairs differ here, so a swapped field shows
    assert r.avoidance_thrust_ne[0] != r.avoidance_thrust_ne[1] and r.thrust_sp_ne[0] != r.thrust_sp_ne[1]
    assert decoded.last_status == int(r.last_status)


def test_saturate_refuses_null_outputs_and_inputs() -> None:
    # bf_saturate.h's contract: a NULL avoidance thrust or output is BF_ERR_NULL, output untouched
    sp = ffi.new("float[3]", [0.1, -0.1, -0.5])
    avoid = ffi.new("float[2]", [0.05, 0.02])
    out = ffi.new("float[3]", [7.0, 7.0, 7.0])
    args = (ffi.NULL, ffi.NULL, 0.5, 0.9)
    assert lib.bf_saturate_apply(sp, ffi.NULL, *args, out) == lib.BF_ERR_NULL
    assert list(out) == [7.0, 7.0, 7.0]
    assert lib.bf_saturate_apply(sp, avoid, *args, ffi.NULL) == lib.BF_ERR_NULL
    # and with both given: the sum, unsaturated here (|(0.15, -0.08)| = 0.17 < |Tz| tan = 0.25)
    assert lib.bf_saturate_apply(sp, avoid, *args, out) == lib.BF_OK
    np.testing.assert_allclose(list(out), [0.15, -0.08, -0.5], rtol=1e-6)
