"""Properties of the braking layer's hold (bambi/bf_brake.h, bf_brake_hold_t), checked
against the module itself fed the scan the hold stands for.

A pole seen at d and missed by the next scan, dt later, must brake exactly as a fresh
module does that is given the pole at the counted-down distance d - max(0, v . u) dt in
one scan: the hold is nothing but that reading carried over. (The message carries whole
centimetres, so the two differ by the rounding of the distance: 5 mm at most, which moves
the bound by at most hover/g gamma / tau0 * 5 mm = 1.7e-3 here, tau0 = 0.15 s being the
steeper of the two branches of a_max.)
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from bambi_fw._native import lib
from bambi_fw.avoidance import MAV_FRAME_GLOBAL, UNUSED, Avoidance, AvoidanceParams, ObstacleDistance

SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
PARAMS = dict(gain=0.0, brake_unseen=False, dist_tau_s=0.0)  # the braking layer alone
T0 = 1_000_000


def one_pole(j: int, d_cm: int | None) -> ObstacleDistance:
    d = np.full(72, UNUSED, dtype=np.int64)
    if d_cm is not None:
        d[j] = d_cm
    return ObstacleDistance(distances_cm=d, increment_f_deg=5.0, min_distance_cm=20,
                            max_distance_cm=600, frame=MAV_FRAME_GLOBAL)


@given(st.integers(0, 71), st.integers(150, 550), st.floats(-3.0, 3.0), st.floats(-3.0, 3.0),
       st.integers(10_000, 300_000), st.floats(-0.45, 0.45), st.floats(-0.45, 0.45))
@SETTINGS
def test_a_held_pole_brakes_as_the_counted_down_reading_would(j, d_cm, vn, ve, dt_us, sn, se) -> None:
    vel = [vn, ve, 0.0]
    u = (math.cos(math.radians(5.0 * j)), math.sin(math.radians(5.0 * j)))
    # inside the travel limit (0.5 m across the element's ray)
    assume(abs(vn * u[1] - ve * u[0]) * dt_us * 1e-6 <= 0.45)
    sp = [sn, se, -0.5]
    # GIVEN the pole seen, then missed dt later
    held = Avoidance(AvoidanceParams(**PARAMS))
    held.ingest(one_pole(j, d_cm), 0.0, T0)
    held.thrust(T0, vel)
    held.apply(sp)
    held.ingest(one_pole(j, None), 0.0, T0 + dt_us)
    held.thrust(T0 + dt_us, vel)
    out_held = held.apply(sp).astype(np.float64)
    # AND a fresh module given the counted-down reading
    closing = max(0.0, vn * u[0] + ve * u[1])
    d_now_cm = round(d_cm - 100.0 * closing * dt_us * 1e-6)
    assume(d_now_cm >= 120)  # outside d_keep + the rounding
    fresh = Avoidance(AvoidanceParams(**PARAMS))
    fresh.ingest(one_pole(j, d_now_cm), 0.0, T0 + dt_us)
    fresh.thrust(T0 + dt_us, vel)
    out_fresh = fresh.apply(sp).astype(np.float64)
    # (at the tilt limit, 0.5 horizontal here, the saturation cuts across the braking
    # direction, and where that cut is nearly tangent it magnifies a change of the bound)
    assume(max(np.hypot(*out_fresh[:2]), np.hypot(*out_held[:2])) < 0.49)
    # THEN both give the same thrust, to the centimetre rounding of the reading
    assert np.abs(out_held - out_fresh).max() <= 1.8e-3, (out_held, out_fresh)
    assert held.report.flags & lib.BF_AVOIDANCE_FLAG_HELD


@given(st.integers(0, 71), st.integers(150, 550), st.floats(-3.0, 3.0), st.floats(-3.0, 3.0),
       st.integers(10_000, 900_000), st.floats(-0.45, 0.45), st.floats(-0.45, 0.45))
@SETTINGS
def test_the_hold_never_loosens_a_bound_along_the_held_element(j, d_cm, vn, ve, dt_us, sn, se) -> None:
    # the same two scans with and without the hold: with it, the thrust towards the pole
    # is never larger (the held reading only adds a bound)
    vel, sp = [vn, ve, 0.0], [sn, se, -0.5]
    outs = []
    for hold_s in (1.0, 0.0):
        av = Avoidance(AvoidanceParams(**PARAMS, hold_s=hold_s))
        av.ingest(one_pole(j, d_cm), 0.0, T0)
        av.thrust(T0, vel)
        av.apply(sp)
        av.ingest(one_pole(j, None), 0.0, T0 + dt_us)
        av.thrust(T0 + dt_us, vel)
        outs.append(av.apply(sp).astype(np.float64))
    u = np.array([math.cos(math.radians(5.0 * j)), math.sin(math.radians(5.0 * j))])
    assert outs[0][:2] @ u <= outs[1][:2] @ u + 1e-6
