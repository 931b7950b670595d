"""Algorithm 2.1 against hand-worked cases, and the thesis generator's feed-forward and quirks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bambi_fw.trajectory import TrajectoryInputError, generate_thesis, sample_constant_speed
from bambi_fw.trajectory.thesis import quirk_yaw
from bambi_fw.trajectory.types import yaw_from_velocity


def _ned(xy: list[tuple[float, float]], z: float = -10.0) -> np.ndarray:
    return np.array([[x, y, z] for x, y in xy], dtype=float)


def test_several_samples_in_one_segment() -> None:
    # GIVEN a 1 m segment and 0.25 m spacing
    out = sample_constant_speed(_ned([(0, 0), (1, 0)]), 0.25)
    # THEN 4 samples on it (residual 0), then the last path point is appended again
    np.testing.assert_allclose(out[:, 0], [0.0, 0.25, 0.5, 0.75, 1.0, 1.0])
    np.testing.assert_allclose(out[:, 1:], [[0.0, -10.0]] * 6)


def test_residual_is_carried_into_the_next_segment_and_the_corner_is_skipped() -> None:
    # GIVEN (0,0) -> (0.3,0) -> (0.3,0.5), spacing 0.2
    out = sample_constant_speed(_ned([(0, 0), (0.3, 0), (0.3, 0.5)]), 0.2)
    # Segment 1: 0.3 m -> 1 sample at 0.2, residual 0.1.
    # Segment 2: 0.1 + 0.5 = 0.6 -> 3 samples at 0.2 - 0.1 = 0.1, 0.3, 0.5 along it.
    expected = [(0, 0), (0.2, 0), (0.3, 0.1), (0.3, 0.3), (0.3, 0.5), (0.3, 0.5)]
    np.testing.assert_allclose(out[:, :2], expected, atol=1e-12)
    # The corner (0.3, 0) itself is not a sample.
    assert not np.any(np.all(np.isclose(out[:, :2], [0.3, 0.0]), axis=1))


def test_a_segment_with_no_sample_is_replaced_by_the_chord() -> None:
    # GIVEN spacing 0.5 and a short wiggle (0.6,0) -> (0.7,0.1) that is closer than the spacing
    path = _ned([(0, 0), (0.6, 0), (0.7, 0.1), (0.7, 1.0)])
    out = sample_constant_speed(path, 0.5)
    # Segment 1: 1 sample at (0.5, 0), residual 0.1.
    # From (0.6,0): 0.1 + |(0.1,0.1)| = 0.241 < 0.5, so (0.7,0.1) is skipped; the chord to
    # (0.7,1.0) has length sqrt(0.01 + 1) and 0.1 + that = 1.105 -> 2 samples at 0.4 and 0.9.
    chord = math.sqrt(0.1**2 + 1.0**2)
    u = np.array([0.1, 1.0]) / chord
    s1 = np.array([0.6, 0.0]) + 0.4 * u
    s2 = np.array([0.6, 0.0]) + 0.9 * u
    expected = np.array([[0, 0], [0.5, 0], s1, s2, [0.7, 1.0]])
    np.testing.assert_allclose(out[:, :2], expected, atol=1e-12)
    # The skipped vertex is not on the output and no sample lies between (0.6,0) and (0.7,0.1).
    assert not np.any(np.all(np.isclose(out[:, :2], [0.7, 0.1]), axis=1))


def test_horizontal_spacing_only_and_altitude_interpolation() -> None:
    # GIVEN a climbing segment: 1 m horizontal, 1 m up, spacing 0.25 (2-D)
    path = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, -1.0]])
    good = sample_constant_speed(path, 0.25)
    lag = sample_constant_speed(path, 0.25, altitude_lag=True)
    # THEN spacing is horizontal (0.25 in x), altitude on the chord...
    np.testing.assert_allclose(good[:, 0], [0, 0.25, 0.5, 0.75, 1.0, 1.0])
    np.testing.assert_allclose(good[:, 2], [0, -0.25, -0.5, -0.75, -1.0, -1.0])
    # ...and the original's z_i + k (z_j - z_i) / N with k from 0 is one sample late.
    np.testing.assert_allclose(lag[:, 2], [0, 0.0, -0.25, -0.5, -0.75, -1.0])


def test_generate_thesis_speed_yaw_and_timing() -> None:
    # GIVEN a 40 m straight leg heading north-east at 4 m/s, 50 Hz
    d = 40.0 / math.sqrt(2.0)
    traj = generate_thesis(np.array([[0.0, 0.0, -10.0], [d, d, -10.0]]), 4.0, 50.0)
    # THEN samples are 0.08 m apart and t_n = n / 50
    step = np.linalg.norm(np.diff(traj.pos_ned[:-1], axis=0), axis=1)
    np.testing.assert_allclose(step, 0.08, atol=1e-9)
    np.testing.assert_allclose(np.diff(traj.t_s), 0.02)
    assert len(traj) == 40.0 / 0.08 + 2
    # AND away from the ends the spline velocity is 4 m/s along the leg, yaw 45 deg (NED)
    mid = slice(100, -100)
    np.testing.assert_allclose(np.linalg.norm(traj.vel_ned[mid], axis=1), 4.0, rtol=1e-6)
    np.testing.assert_allclose(traj.yaw_rad[mid], math.radians(45.0), atol=1e-9)
    np.testing.assert_allclose(traj.yaw_rate_rad_s[mid], 0.0, atol=1e-9)
    assert traj.duration_s == pytest.approx((len(traj) - 1) / 50.0)


def test_spline_velocity_is_the_derivative_of_the_samples() -> None:
    # A square corner at 4 m/s: 10+ samples away from the corner and the ends, the spline
    # derivative equals the samples' central difference (the spline's wiggle decays ~0.27^k).
    traj = generate_thesis(_ned([(0, 0), (20, 0), (20, 20)]), 4.0)
    fd = (traj.pos_ned[2:] - traj.pos_ned[:-2]) / (2.0 / 50.0)
    corner = 250  # 20 m / 0.08 m
    away = np.r_[12:corner - 12, corner + 12 : len(traj) - 14]
    np.testing.assert_allclose(traj.vel_ned[1:-1][away], fd[away], atol=1e-4)
    # At the corner the spline overshoots: speed above 4 m/s and a large acceleration, the
    # thesis method's known weakness (infinite acceleration asked at a constant-speed corner).
    assert traj.max_speed_m_s > 4.3
    assert traj.max_acc_m_s2 > 50.0


def test_quirks_replay_the_original() -> None:
    path = _ned([(0, 0), (10, 0), (10, 10)])
    good = generate_thesis(path, 4.0)
    bad = generate_thesis(path, 4.0, quirks=True)
    # setpoint 0 is never sent: the replay starts at sample 1, at t = 0
    np.testing.assert_allclose(bad.pos_ned[:, :2], good.pos_ned[1:, :2])
    assert bad.t_s[0] == 0.0 and len(bad) == len(good) - 1
    # yaw is the same where moving (north-going leg: NED yaw 0; east-going: +90 deg)
    np.testing.assert_allclose(bad.yaw_rad[5:50], good.yaw_rad[6:51], atol=1e-9)
    np.testing.assert_allclose(good.yaw_rad[5:50], 0.0, atol=1e-6)
    # yaw_rate holds -atan2(a_N, a_E): the acceleration direction, not a rate
    acc = good.acc_ned[1:]
    np.testing.assert_allclose(bad.yaw_rate_rad_s, -np.arctan2(acc[:, 0], acc[:, 1]), atol=1e-9)


def test_quirk_yaw_faces_east_when_stopped_and_correct_yaw_holds() -> None:
    vel = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    acc = np.zeros((3, 3))
    yaw, _ = quirk_yaw(vel, acc)
    np.testing.assert_allclose(yaw, [0.0, math.pi / 2, math.pi / 2])  # stopped -> east
    yaw, rate = yaw_from_velocity(vel, acc)
    np.testing.assert_allclose(yaw, [0.0, 0.0, math.pi / 2])  # stopped -> hold north
    np.testing.assert_allclose(rate, 0.0)


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((_ned([(0, 0), (1, 0)]), 0.0), "speed_m_s"),
        ((_ned([(0, 0), (1, 0)]), -4.0), "speed_m_s"),
        ((_ned([(0, 0), (1, 0)]), 4.0, 0.0), "rate_hz"),
        ((_ned([(0, 0)]), 4.0), "fewer than two"),
        ((np.array([[0.0, np.nan, 0.0], [1.0, 0.0, 0.0]]), 4.0), "NaN"),
        ((np.zeros((3, 2)), 4.0), "shape"),
    ],
)
def test_bad_input_names_the_field(args: tuple, name: str) -> None:
    with pytest.raises(TrajectoryInputError, match=name):
        generate_thesis(*args)


# ---- yaw_from_velocity, by hand ------------------------------------------------------------------
def test_yaw_holds_the_last_heading_while_stopped_and_takes_the_first_before_moving() -> None:
    # NED: north, east, down. Still, then east, then still, then south-west, then still.
    vel = np.array([[0, 0, 0], [0, 0, 0], [0, 2, 0], [0, 0, 0], [-1, -1, 0], [0, 0, 1.0]], dtype=float)
    yaw, rate = yaw_from_velocity(vel, np.zeros_like(vel))
    e, sw = math.pi / 2, -3 * math.pi / 4
    np.testing.assert_allclose(yaw, [e, e, e, e, sw, sw])  # a vertical velocity is "stopped"
    np.testing.assert_array_equal(rate, 0.0)


def test_yaw_is_zero_for_a_trajectory_that_never_moves_horizontally() -> None:
    vel = np.array([[0, 0, -1.0], [0, 0, 0], [0, 0, 1.0]])
    yaw, rate = yaw_from_velocity(vel, np.ones_like(vel))
    np.testing.assert_array_equal(yaw, 0.0)
    np.testing.assert_array_equal(rate, 0.0)


@pytest.mark.parametrize("omega", [0.5, -0.25])
def test_yaw_rate_on_a_circle_is_its_angular_rate(omega: float) -> None:
    # v = r w (-sin wt, cos wt), a = -r w^2 (cos wt, sin wt): heading wt + 90 deg, rate w
    r, t = 20.0, np.linspace(0.0, 3.0, 7)
    vel = np.column_stack([-r * omega * np.sin(omega * t), r * omega * np.cos(omega * t), np.zeros_like(t)])
    acc = np.column_stack([-r * omega ** 2 * np.cos(omega * t), -r * omega ** 2 * np.sin(omega * t), np.zeros_like(t)])
    yaw, rate = yaw_from_velocity(vel, acc)
    expected = np.arctan2(vel[:, 1], vel[:, 0])
    np.testing.assert_allclose(yaw, expected, atol=1e-12)
    np.testing.assert_allclose(rate, omega, rtol=1e-12)


def test_the_hold_speed_is_a_strict_bound() -> None:
    vel = np.array([[0.0, 0.5, 0.0], [0.5, 0.0, 0.0], [0.0, 0.7, 0.0]])
    acc = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    yaw, rate = yaw_from_velocity(vel, acc, hold_below_m_s=0.5)
    np.testing.assert_allclose(yaw, [math.pi / 2] * 3)  # 0.5 m/s is not above 0.5: held
    np.testing.assert_array_equal(rate, [0.0, 0.0, 0.0])
    yaw, rate = yaw_from_velocity(vel, acc, hold_below_m_s=0.4)
    np.testing.assert_allclose(yaw, [math.pi / 2, 0.0, math.pi / 2])
    np.testing.assert_allclose(rate, [(0.0 * 0.0 - 0.5 * 1.0) / 0.25, (0.5 * 1.0 - 0.0) / 0.25, 0.0])


def test_a_heading_from_the_first_sample_is_held_after_it() -> None:
    vel = np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    yaw, _ = yaw_from_velocity(vel, np.zeros_like(vel))
    np.testing.assert_allclose(yaw, [math.pi / 4] * 3)


def test_velocities_all_below_the_hold_speed_face_north() -> None:
    # below the hold speed but not zero: no heading is taken from them (not 90 deg here)
    vel = np.tile([0.0, 1e-7, 0.0], (4, 1))
    yaw, rate = yaw_from_velocity(vel, np.ones_like(vel))
    assert yaw.shape == (4,) and np.all(yaw == 0.0) and np.all(rate == 0.0)
