"""The feasible generator on hand-worked cases: S-curve timing, stops, blends, feed-forward."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bambi_fw.trajectory import TrajectoryInputError, generate_feasible
from bambi_fw.trajectory.geometry import blend_tangent_length_per_m
from bambi_fw.trajectory.profile import scurve_distance_m, scurve_time_s

RATE = 50.0
DT = 1.0 / RATE


def _fd_norms(traj):  # finite differences of the samples, independent of the analytic fields
    v = np.linalg.norm(np.diff(traj.pos_ned, axis=0), axis=1) / DT
    a = np.linalg.norm(np.diff(traj.vel_ned, axis=0), axis=1) / DT
    j = np.linalg.norm(np.diff(traj.acc_ned, axis=0), axis=1) / DT
    return v, a, j


def test_scurve_formulas_by_hand() -> None:
    # 0 -> 4 m/s with a = 3, j = 4: a^2/j = 2.25 < 4, so T = 4/3 + 3/4 and d = 2 T
    assert scurve_time_s(4.0, 3.0, 4.0) == pytest.approx(4.0 / 3.0 + 0.75)
    assert scurve_distance_m(0.0, 4.0, 3.0, 4.0) == pytest.approx(2.0 * (4.0 / 3.0 + 0.75))
    # 0 -> 1 m/s: 1 < 2.25, jerk-only: T = 2 sqrt(1/4) = 1 s, d = 0.5 m
    assert scurve_time_s(1.0, 3.0, 4.0) == pytest.approx(1.0)
    assert scurve_distance_m(1.0, 0.0, 3.0, 4.0) == pytest.approx(0.5)


def test_straight_line_duration_and_rest_to_rest() -> None:
    # GIVEN 100 m north at v = 4, a = 3, j = 4
    traj = generate_feasible(np.array([[0.0, 0.0, -10.0], [100.0, 0.0, -10.0]]), 4.0, 3.0, 4.0, RATE)
    # THEN T = 2 * 2.0833 s (S-curves) + (100 - 2 * 4.1667 m) / 4 m/s = 27.083 s
    t_ramp = 4.0 / 3.0 + 0.75
    expected = 2 * t_ramp + (100.0 - 2 * 2 * t_ramp) / 4.0
    # (caps sit 1e-9 below the limits, hence the 1e-6 s tolerance)
    assert traj.info["profile_duration_s"] == pytest.approx(expected, abs=1e-6)
    assert expected <= traj.duration_s < expected + DT
    # AND it starts/ends at rest on the end points, cruises at 4 m/s and keeps yaw north
    np.testing.assert_allclose(traj.pos_ned[0], [0, 0, -10], atol=1e-12)
    np.testing.assert_allclose(traj.pos_ned[-1], [100, 0, -10], atol=1e-9)
    np.testing.assert_allclose(traj.vel_ned[[0, -1]], 0.0, atol=1e-12)
    assert traj.max_speed_m_s == pytest.approx(4.0, rel=1e-6)
    assert traj.max_acc_m_s2 == pytest.approx(3.0, rel=1e-6)
    assert traj.max_jerk_m_s3 == pytest.approx(4.0, rel=1e-6)
    np.testing.assert_allclose(traj.yaw_rad, 0.0)


def test_sharp_corner_is_a_stop_on_the_vertex() -> None:
    # GIVEN a 90 deg corner and stop_angle 60 deg
    path = np.array([[0.0, 0.0, -10.0], [30.0, 0.0, -10.0], [30.0, 30.0, -10.0]])
    traj = generate_feasible(path, 4.0, 3.0, 4.0, RATE, stop_angle_deg=60.0)
    assert traj.info["stops"] == 1 and traj.info["blends"] == 0
    # THEN the trajectory passes through the vertex (within one sample of motion) at ~rest
    d = np.linalg.norm(traj.pos_ned - path[1], axis=1)
    k = int(np.argmin(d))
    assert d[k] < 1e-3
    assert np.linalg.norm(traj.vel_ned[k]) < 0.05
    # AND never leaves the two legs (x <= 30, y >= 0)
    assert traj.pos_ned[:, 0].max() <= 30.0 + 1e-9
    assert traj.pos_ned[:, 1].min() >= -1e-9


def test_blended_corner_respects_limits_and_cuts_inside() -> None:
    path = np.array([[0.0, 0.0, -10.0], [60.0, 0.0, -10.0], [60.0, 60.0, -10.0]])
    traj = generate_feasible(path, 4.0, 3.0, 4.0, RATE)
    assert traj.info["blends"] == 1 and traj.info["stops"] == 0
    # A blend sized for 4 m/s: L >= 2 theta v^2 / a; the vertex is missed by a bounded margin.
    theta = math.pi / 2
    L = 1.01 * max(2 * theta * 16 / 3.0, math.sqrt(4 * 64 * theta * math.sqrt(1 + theta**2) / 4.0))
    tangent = blend_tangent_length_per_m(theta) * L
    assert tangent < 30.0
    d = np.linalg.norm(traj.pos_ned - path[1], axis=1)
    assert 0.1 < d.min() < tangent
    # Flown at constant speed through the blend, within the limits.
    v, a, j = _fd_norms(traj)
    assert v.max() <= 4.0 + 1e-9 and a.max() <= 3.0 + 1e-9 and j.max() <= 4.0 + 1e-9
    assert traj.max_acc_m_s2 <= 3.0 and traj.max_jerk_m_s3 <= 4.0
    assert np.min(np.linalg.norm(traj.vel_ned[len(traj) // 2 - 5 : len(traj) // 2 + 5], axis=1)) > 3.5


def test_position_velocity_acceleration_are_consistent() -> None:
    path = np.array([[0, 0, -10], [40, 5, -12], [45, 40, -12], [0, 50, -10]], dtype=float)
    traj = generate_feasible(path, 5.0, 2.5, 3.0, RATE)
    # Trapezoid rule: the mean of the endpoint derivatives matches the difference quotient.
    np.testing.assert_allclose(
        np.diff(traj.pos_ned, axis=0) / DT, (traj.vel_ned[1:] + traj.vel_ned[:-1]) / 2, atol=2e-3
    )
    np.testing.assert_allclose(
        np.diff(traj.vel_ned, axis=0) / DT, (traj.acc_ned[1:] + traj.acc_ned[:-1]) / 2, atol=2e-2
    )
    np.testing.assert_allclose(
        np.diff(traj.acc_ned, axis=0) / DT, (traj.jerk_ned[1:] + traj.jerk_ned[:-1]) / 2, atol=1.6
    )


def test_drag_compensation_and_constant_yaw() -> None:
    path = np.array([[0.0, 0.0, -10.0], [0.0, 50.0, -10.0]])
    traj = generate_feasible(path, 4.0, 3.0, 4.0, RATE, drag_coeff_per_s=0.37, yaw_mode="constant",
                             yaw_constant_rad=1.0)
    np.testing.assert_allclose(traj.acc_ff_ned - traj.acc_ned, 0.37 * traj.vel_ned)
    np.testing.assert_allclose(traj.yaw_rad, 1.0)
    # On a cruise phase the drag feed-forward is 0.37 * 4 = 1.48 m/s^2 east.
    cruise = np.linalg.norm(traj.vel_ned, axis=1) > 4.0 - 1e-6
    np.testing.assert_allclose(traj.acc_ff_ned[cruise, 1], 1.48, atol=1e-6)


def test_yaw_follows_travel_with_exact_rate_in_a_blend() -> None:
    path = np.array([[0.0, 0.0, -10.0], [60.0, 0.0, -10.0], [60.0, 60.0, -10.0]])
    traj = generate_feasible(path, 4.0, 3.0, 4.0, RATE)
    # yaw turns from north (0) to east (+90 deg, clockwise); its rate integrates to that turn
    assert traj.yaw_rad[5] == pytest.approx(0.0, abs=1e-9)
    assert traj.yaw_rad[-5] == pytest.approx(math.pi / 2, abs=1e-9)
    integral = float(np.sum((traj.yaw_rate_rad_s[1:] + traj.yaw_rate_rad_s[:-1]) / 2) * DT)
    assert integral == pytest.approx(math.pi / 2, abs=2e-3)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"v_max_m_s": 0.0}, "v_max_m_s"),
        ({"a_max_m_s2": -1.0}, "a_max_m_s2"),
        ({"j_max_m_s3": float("inf")}, "j_max_m_s3"),
        ({"rate_hz": 0.0}, "rate_hz"),
        ({"drag_coeff_per_s": -0.1}, "drag_coeff_per_s"),
        ({"stop_angle_deg": 0.0}, "stop_angle_deg"),
        ({"yaw_mode": "lane"}, "yaw_mode"),
    ],
)
def test_bad_input_names_the_field(kwargs: dict, name: str) -> None:
    args = {"path_ned": [[0, 0, 0], [10, 0, 0]], "v_max_m_s": 4.0, "a_max_m_s2": 3.0, "j_max_m_s3": 4.0}
    args.update(kwargs)
    with pytest.raises(TrajectoryInputError, match=name):
        generate_feasible(**args)
