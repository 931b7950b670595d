"""Hand-computed cases of the braking layer's hold (bambi/bf_brake.h, bf_brake_hold_t).

A pole seen by one scan and missed by the next still constrains the vehicle: its reading
is held for hold_s (default 3 s) or until the vehicle has flown hold_travel_m (default
0.5 m) across the element's ray since, counted down by the closing speed along it,
    d_held = d_seen - max(0, v . u_j) age,
and it then bounds the thrust as an obstacle at d_held would (the bound() of
test_avoidance_braking, worked out from the equations). Every expected value is computed
here, not read off the module.
"""

from __future__ import annotations

import pytest

from bambi_fw._native import ffi, lib
from bambi_fw.avoidance import MAV_FRAME_BODY_FRD, Avoidance, AvoidanceParams
from bambi_fw.errors import ConfigError
from tests.unit.test_avoidance_braking import bound, scan

T0 = 1_000_000  # us
SP = [0.3, 0.0, -0.5]  # pushes north harder than any bound below allows


def fly(first, second, vel, dt_us: int, *, yaw2: float = 0.0, sp=SP, **params):
    """Scan ``first`` at T0 and ``second`` dt_us later, each followed by a thrust call at
    the scan's own time with ``vel`` (NED) and an apply of SP; returns (output, module)."""
    # the braking layer alone: no repulsion, "no obstacle" readings free, and no disturbance
    # observer (two calls at one velocity under a thrust would read as a disturbance)
    kw = dict(gain=0.0, brake_unseen=False, dist_tau_s=0.0)
    kw.update(params)
    av = Avoidance(AvoidanceParams(**kw))
    av.ingest(first, 0.0, T0)
    av.thrust(T0, vel)
    av.apply(sp)
    av.ingest(second, yaw2, T0 + dt_us)
    av.thrust(T0 + dt_us, vel)
    return av.apply(sp), av


POLE = scan({0: 300})          # a pole 3 m north (max 6 m)
MISSED = scan({})              # the next scan does not return it (element 0 unknown)
MISSED_FREE = scan({0: 601})   # ... or reports "no obstacle" there


@pytest.mark.parametrize("second", [MISSED, MISSED_FREE], ids=["unknown", "no-obstacle"])
def test_a_missed_pole_still_bounds_the_thrust_counted_down(second) -> None:
    # 1 m/s north, the second scan 0.1 s later: the pole counts as 3 - 0.1 = 2.9 m ahead
    out, av = fly(POLE, second, [1.0, 0.0, 0.0], 100_000)
    assert out[0] == pytest.approx(bound(2.9, 1.0), abs=2e-6)
    assert out[0] < SP[0]
    assert av.report.flags & lib.BF_AVOIDANCE_FLAG_HELD and av.report.held
    # not on the wire: COLLISION_AVOIDANCE_STATUS carries the flags it defines
    assert not av.report.to_mavlink().flags & lib.BF_AVOIDANCE_FLAG_HELD


def test_without_the_hold_a_missed_pole_is_forgotten() -> None:
    out, av = fly(POLE, MISSED, [1.0, 0.0, 0.0], 100_000, hold_s=0.0)
    assert out[0] == pytest.approx(SP[0], abs=1e-7)
    assert not av.report.held


def test_the_hold_ends_after_hold_s() -> None:
    # slow (0.1 m/s east and north: 0.32 m across the ray in 3.2 s, inside the travel limit)
    # but older than the default 3 s
    out, _ = fly(POLE, MISSED, [0.1, 0.1, 0.0], 3_200_000)
    assert out[0] == pytest.approx(SP[0], abs=1e-7)
    # at 2.9 s it is still held: 3 - 0.29 m
    out, _ = fly(POLE, MISSED, [0.1, 0.1, 0.0], 2_900_000)
    assert out[0] == pytest.approx(bound(2.71, 0.1), abs=2e-6)
    # a shorter hold_s ends it sooner
    out, _ = fly(POLE, MISSED, [0.1, 0.1, 0.0], 1_200_000, hold_s=1.0)
    assert out[0] == pytest.approx(SP[0], abs=1e-7)


def test_the_hold_ends_after_hold_travel_m_flown_across_the_element() -> None:
    # straight at the pole at 1 m/s nothing moves across element 0: with a 0.1 m limit the
    # reading is still held after 0.6 s and 0.6 m flown, counted down to 3 - 0.6 m
    out, _ = fly(POLE, MISSED, [1.0, 0.0, 0.0], 600_000, hold_travel_m=0.1)
    assert out[0] == pytest.approx(bound(2.4, 1.0), abs=2e-6)
    # 1 m/s north and 1 m/s east: after 0.3 s the pole has moved 0.3 m across its ray
    # (held, 3 - 0.3 m ahead), after 0.6 s 0.6 m (gone at the default 0.5 m limit, although
    # inside hold_s)
    out, _ = fly(POLE, MISSED, [1.0, 1.0, 0.0], 300_000)
    assert out[0] == pytest.approx(bound(2.7, 1.0), abs=2e-6)
    out, _ = fly(POLE, MISSED, [1.0, 1.0, 0.0], 600_000)
    assert out[0] == pytest.approx(SP[0], abs=1e-7)
    # 3 m/s east for 0.2 s is 0.6 m across; held, the pole would bound north thrust to
    # bound(3.0, 0.0) = 0.255 < 0.3
    assert bound(3.0, 0.0) < SP[0]
    out, _ = fly(POLE, MISSED, [0.0, 3.0, 0.0], 200_000)
    assert out[0] == pytest.approx(SP[0], abs=1e-7)
    out, _ = fly(POLE, MISSED, [0.0, 3.0, 0.0], 100_000)
    assert out[0] == pytest.approx(bound(3.0, 0.0), abs=2e-6)


def test_receding_does_not_count_the_held_reading_down() -> None:
    # moving away at 0.5 m/s for 0.2 s (0.1 m flown): the pole stays at 3 m
    sp = [0.45, 0.0, -0.5]
    assert bound(3.0, -0.5) < sp[0]
    out, _ = fly(POLE, MISSED, [-0.5, 0.0, 0.0], 200_000, sp=sp)
    assert out[0] == pytest.approx(bound(3.0, -0.5), abs=2e-6)


def test_any_obstacle_reading_replaces_the_held_one() -> None:
    out, av = fly(POLE, scan({0: 250}), [1.0, 0.0, 0.0], 100_000)
    assert out[0] == pytest.approx(bound(2.5, 1.0), abs=2e-6)
    assert not av.report.held
    # a reading at 4 m in the same element replaces the held 2.9 m too: the element returns
    # an obstacle (a wall flown along keeps its distance; counting it down would not)
    sp = [0.45, 0.0, -0.5]
    assert bound(2.9, 1.0) < bound(4.0, 1.0) < sp[0]
    out, av = fly(POLE, scan({0: 400}), [1.0, 0.0, 0.0], 100_000, sp=sp)
    assert out[0] == pytest.approx(bound(4.0, 1.0), abs=2e-6)
    assert not av.report.held
    # ... and it is the one held from then on: missed 0.1 s later, 4 - 0.1 m stands in
    _, av = fly(POLE, scan({0: 400}), [1.0, 0.0, 0.0], 100_000, sp=sp)
    av.ingest(MISSED, 0.0, T0 + 200_000)
    av.thrust(T0 + 200_000, [1.0, 0.0, 0.0])
    out = av.apply(sp)
    assert out[0] == pytest.approx(bound(3.9, 1.0), abs=2e-6)
    assert av.report.held


def test_a_held_reading_beyond_the_new_range_is_dropped() -> None:
    # the sensor now reports 2.5 m at most: the held 2.9 m is beyond what it can see
    out, _ = fly(POLE, scan({}, dmax=250), [1.0, 0.0, 0.0], 100_000)
    assert out[0] == pytest.approx(SP[0], abs=1e-7)


def test_a_turn_of_the_body_frame_drops_the_holds() -> None:
    pole_body = scan({0: 300}, frame=MAV_FRAME_BODY_FRD)
    missed_body = scan({}, frame=MAV_FRAME_BODY_FRD)
    # 2 deg of yaw: the element still points within 2.5 deg of where the pole was
    out, _ = fly(pole_body, missed_body, [1.0, 0.0, 0.0], 100_000, yaw2=0.0349)
    assert out[0] < SP[0] - 0.01
    out, _ = fly(pole_body, missed_body, [1.0, 0.0, 0.0], 100_000, yaw2=0.0524)  # 3 deg
    assert out[0] == pytest.approx(SP[0], abs=1e-7)


def test_a_new_element_layout_drops_the_holds() -> None:
    out, _ = fly(POLE, scan({}, inc=4.0), [1.0, 0.0, 0.0], 100_000)
    assert out[0] == pytest.approx(SP[0], abs=1e-7)


@pytest.mark.parametrize(("field", "value"), [("hold_s", 5.5), ("hold_s", -0.1),
                                              ("hold_travel_m", 20.5), ("hold_travel_m", -1.0)])
def test_out_of_range_hold_parameters_name_the_field(field: str, value: float) -> None:
    with pytest.raises(ConfigError, match=field):
        AvoidanceParams(**{field: value})


def test_the_c_check_refuses_out_of_range_holds() -> None:
    cfg = ffi.new("bf_avoidance_config_t *")
    lib.bf_avoidance_config_default(cfg)
    assert lib.bf_avoidance_config_check(cfg) == 0
    assert cfg.hold_us == 3_000_000 and cfg.hold_travel_m == pytest.approx(0.5)
    cfg.hold_us = lib.BF_AVOIDANCE_HOLD_MAX_US + 1
    assert lib.bf_avoidance_config_check(cfg) == lib.BF_ERR_CONFIG_BRAKE
    cfg.hold_us = lib.BF_AVOIDANCE_HOLD_MAX_US
    cfg.hold_travel_m = float("nan")
    assert lib.bf_avoidance_config_check(cfg) == lib.BF_ERR_CONFIG_BRAKE

