"""bambi_fw.avoidance.module and .params: the typed Python API around the C core.

Covers AvoidanceParams (documented C defaults, brake_unseen's accepted spellings, the
Python-side type/finite/range checks with messages naming the field, the us conversion in
to_c), Avoidance's argument checks (type errors naming the field and the type, the
|value| <= 1000 bound on vel_ned / thrust_sp_ned checked in float64 before the float32 cast,
float32 outputs), and Avoidance.batch (argument checks, output shapes, and agreement with
the same cycles run through ingest / thrust / apply one at a time).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bambi_fw._native import ffi, lib
from bambi_fw.avoidance import (
    MAV_FRAME_GLOBAL,
    N_ELEMENTS,
    OBSTACLE_MSG_DTYPE,
    UNUSED,
    Avoidance,
    AvoidanceParams,
    ObstacleDistance,
    Profile,
    as_record_array,
)
from bambi_fw.errors import ConfigError, InputError
from bambi_fw.status import Status

# float32 spacing at 1000 is 2**-14 ~ 6.1e-5: this rounds to exactly 1000.0f, yet is > 1000
JUST_OVER_1000 = 1000.00001
assert float(np.float32(JUST_OVER_1000)) == 1000.0 and JUST_OVER_1000 > 1000.0


def _scan(near_cm: int = 200) -> ObstacleDistance:
    d = np.full(N_ELEMENTS, UNUSED, dtype=np.int64)
    d[:36] = 601
    d[1] = near_cm  # element 1 at 10 deg
    return ObstacleDistance(distances_cm=d, increment_deg=10, min_distance_cm=20,
                            max_distance_cm=600, frame=MAV_FRAME_GLOBAL)


# ---------------------------------------------------------------- AvoidanceParams


def test_defaults_are_the_documented_c_defaults() -> None:
    p = AvoidanceParams()
    assert p.profile is Profile.SPEC
    assert p.gain == 0.0 and p.repulsion_range_m == 0.0
    assert p.timeout_s == pytest.approx(0.5) and p.fade_s == pytest.approx(0.2)
    assert p.filter_sample_rate_hz == 20.0 and p.filter_cutoff_hz == 0.0
    assert p.tilt_max_rad == pytest.approx(math.radians(45.0), rel=1e-6)
    assert p.thr_max == 1.0 and p.hover_thrust == 0.5
    assert p.brake_unseen is True


def test_defaults_equal_a_fresh_c_config_default() -> None:
    c = ffi.new("bf_avoidance_config_t *")
    assert lib.bf_avoidance_config_default(c) == 0
    mine = AvoidanceParams().to_c()
    for name in ("profile", "timeout_us", "fade_us", "brake_unseen", "hold_us"):
        assert getattr(mine, name) == getattr(c, name), name
    for name in ("gain", "filter_sample_rate_hz", "tilt_max_rad", "thr_max", "hover_thrust",
                 "d_keep_m", "delay_s", "gamma_per_s", "gamma_clear_per_s", "brake_accel_frac",
                 "dist_tau_s", "hold_travel_m"):
        assert getattr(mine, name) == getattr(c, name), name


@pytest.mark.parametrize(("given", "stored"), [(0, False), (1, True), (False, False), (True, True),
                                                (np.bool_(True), True)])
def test_brake_unseen_accepts_bools_and_0_1(given: object, stored: bool) -> None:
    p = AvoidanceParams(brake_unseen=given)
    assert p.brake_unseen is stored
    assert p.to_c().brake_unseen == int(stored)


@pytest.mark.parametrize("given", [2, -1, 0.5, "yes"])
def test_brake_unseen_refuses_other_values(given: object) -> None:
    with pytest.raises(ConfigError, match=r"^brake_unseen: expected True/False, got "):
        AvoidanceParams(brake_unseen=given)


@pytest.mark.parametrize("field", ["gain", "thr_max", "dist_tau_s", "timeout_s", "hold_s",
                                   "hold_travel_m"])
@pytest.mark.parametrize(("value", "shown"), [(float("nan"), "nan"), (float("inf"), "inf"),
                                              ("0.5", "'0.5'"), (True, "True"), (None, "None")])
def test_numeric_params_must_be_finite_numbers(field: str, value: object, shown: str) -> None:
    with pytest.raises(ConfigError, match=rf"^{field}: expected a finite number, got {shown}$"):
        AvoidanceParams(**{field: value})


@pytest.mark.parametrize("field", ["timeout_s", "fade_s"])
def test_times_accept_exactly_4294_s(field: str) -> None:
    p = AvoidanceParams(**{field: 4294.0})
    assert getattr(p.to_c(), field.replace("_s", "_us")) == 4_294_000_000


@pytest.mark.parametrize("field", ["timeout_s", "fade_s"])
@pytest.mark.parametrize("value", [4294.5, -0.001, 1e12])
def test_times_outside_0_4294_s_are_refused_naming_the_field(field: str, value: float) -> None:
    with pytest.raises(ConfigError, match=rf"^{field}: must be in \[0, 4294\] s$"):
        AvoidanceParams(**{field: value})


@pytest.mark.parametrize(("seconds", "us"),
                         [(1.0, 1_000_000), (0.2, 200_000), (0.0, 0), (1.5e-6, 2)])
def test_fade_and_timeout_convert_to_microseconds(seconds: float, us: int) -> None:
    assert AvoidanceParams(fade_s=seconds).to_c().fade_us == us
    if seconds > 0:
        assert AvoidanceParams(timeout_s=seconds).to_c().timeout_us == us


# ---------------------------------------------------------------- Avoidance argument checks


@pytest.mark.parametrize(("params", "type_name"), [("spec", "str"), ({"gain": 1.0}, "dict")])
def test_init_refuses_non_params_naming_the_type(params: object, type_name: str) -> None:
    with pytest.raises(ConfigError, match=rf"^params: expected AvoidanceParams, got {type_name}$"):
        Avoidance(params)  # type: ignore[arg-type]


def test_ingest_refuses_a_non_message_naming_the_type() -> None:
    av = Avoidance()
    with pytest.raises(InputError, match=r"^msg: expected ObstacleDistance, got ndarray$"):
        av.ingest(_scan().record, 0.0, 1_000)  # type: ignore[arg-type]


@pytest.mark.parametrize(("yaw", "shown"),
                         [("0.5", r"str '0\.5'"), (True, "bool True"), (None, "NoneType None")])
def test_ingest_refuses_a_non_number_yaw_naming_type_and_value(yaw: object, shown: str) -> None:
    av = Avoidance()
    before = av.state_bytes()
    with pytest.raises(InputError, match=rf"^yaw_rad: expected a real number, got {shown}$"):
        av.ingest(_scan(), yaw, 1_000)  # type: ignore[arg-type]
    assert av.state_bytes() == before


def test_thrust_velocity_bound_is_inclusive_1000() -> None:
    av = Avoidance(AvoidanceParams(gain=1.0))
    av.ingest(_scan(), 0.0, 1_000)
    out = av.thrust(1_000, vel_ned=[1000.0, -1000.0, 0.0])
    assert out.shape == (2,)


@pytest.mark.parametrize("v", [JUST_OVER_1000, 1000.5, -1e6])
def test_thrust_velocity_above_1000_is_refused_before_float32(v: float) -> None:
    av = Avoidance(AvoidanceParams(gain=1.0))
    av.ingest(_scan(), 0.0, 1_000)
    before = av.state_bytes()
    with pytest.raises(InputError, match=r"^vel_ned: every element must have \|value\| <= 1000$"):
        av.thrust(1_000, vel_ned=[0.0, v, 0.0])
    assert av.state_bytes() == before


def test_apply_setpoint_bound_is_inclusive_1000() -> None:
    av = Avoidance()
    out = av.apply([0.0, 0.0, -1000.0])
    assert out.shape == (3,)


@pytest.mark.parametrize("v", [JUST_OVER_1000, 1000.5, -1e6])
def test_apply_setpoint_above_1000_is_refused_before_float32(v: float) -> None:
    av = Avoidance()
    pattern = r"^thrust_sp_ned: every element must have \|value\| <= 1000$"
    with pytest.raises(InputError, match=pattern):
        av.apply([0.0, 0.0, v])


def test_thrust_and_apply_return_float32() -> None:
    av = Avoidance(AvoidanceParams(gain=1.0))
    av.ingest(_scan(200), 0.0, 1_000)
    f = av.thrust(1_000)
    assert f.dtype == np.float32 and f.shape == (2,) and f.flags.c_contiguous
    # one obstacle 2 m away at bearing 10 deg, Dmax 6 m, K = 1: |F| = 6/2 - 1 = 2, pointing away
    b = math.radians(10.0)
    np.testing.assert_allclose(f, [-2.0 * math.cos(b), -2.0 * math.sin(b)], atol=1e-5)
    sp = av.apply([0.0, 0.0, -0.5])
    assert sp.dtype == np.float32 and sp.shape == (3,) and sp.flags.c_contiguous


# ---------------------------------------------------------------- batch


def _batch_inputs(n: int = 3):
    msgs = as_record_array([_scan(150 + 50 * i) for i in range(n)])
    yaw = np.zeros(n)
    now = np.array([1_000 + 50_000 * i for i in range(n)], dtype=np.uint64)
    sp = np.tile([0.1, 0.0, -0.5], (n, 1))
    return msgs, yaw, now, sp


def test_batch_refuses_non_arrays_and_wrong_shapes_naming_msgs() -> None:
    msgs, yaw, now, _ = _batch_inputs(1)
    av = Avoidance()
    pattern = r"^msgs: expected a 1-D array of OBSTACLE_MSG_DTYPE \(as_record_array\)$"
    with pytest.raises(InputError, match=pattern):
        av.batch([_scan()], yaw, now)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=pattern):
        av.batch(msgs.reshape(1, 1), yaw, now)
    with pytest.raises(InputError, match=pattern):
        av.batch(np.zeros(1, dtype=np.float64), yaw, now)


def test_batch_setpoint_errors_name_the_field() -> None:
    msgs, yaw, now, sp = _batch_inputs(2)
    av = Avoidance()
    with pytest.raises(InputError, match=r"^thrust_sp_ned: expected shape \(2, 3\), got \(3, 2\)$"):
        av.batch(msgs, yaw, now, thrust_sp_ned=sp.T)
    with pytest.raises(InputError, match=r"^thrust_sp_ned: every element must be finite$"):
        av.batch(msgs, yaw, now, thrust_sp_ned=np.full((2, 3), np.nan))


def test_batch_matches_single_calls() -> None:
    n = 3
    msgs, yaw, now, sp = _batch_inputs(n)
    params = AvoidanceParams(gain=1.0)
    res = Avoidance(params).batch(msgs, yaw, now, thrust_sp_ned=sp)
    assert res.thrust_ne.shape == (n, 2) and res.thrust_sp_ned.shape == (n, 3)
    assert res.distance_m.shape == (n, 2)
    assert res.status.shape == (n, 3) and res.status.dtype == np.int32
    one = Avoidance(params)
    for i in range(n):
        st = one.ingest(ObstacleDistance.from_record(msgs[i]), float(yaw[i]), int(now[i]))
        f = one.thrust(int(now[i]))
        out = one.apply(sp[i])
        assert res.status[i, 0] == int(st) == int(Status.BF_OK)
        np.testing.assert_array_equal(res.thrust_ne[i], f)
        np.testing.assert_array_equal(res.thrust_sp_ned[i], out)
        assert res.distance_m[i, 0] == pytest.approx(one.report.lowest_distance_m)
    assert res.distance_m[0, 0] == pytest.approx(1.5)  # nearest reading of the first scan: 150 cm


def test_batch_msgs_dtype_is_the_record_dtype() -> None:
    msgs, *_ = _batch_inputs(2)
    assert msgs.dtype == OBSTACLE_MSG_DTYPE and msgs.flags.c_contiguous
