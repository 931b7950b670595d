"""generate_thesis's feed-forward against an independent spline and hand-derived lines.

The thesis generator samples the path at v/f (Algorithm 2.1, checked in
test_trajectory_thesis.py) and differentiates a natural cubic spline through (n/f, p_n).
Here: the derivatives against scipy's B-spline construction of the same natural interpolant
(``make_interp_spline``, a different algorithm from ``CubicSpline``), a straight line where every
derivative is known by hand, the two-sample case, and what ``quirks`` drops and renames.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

from bambi_fw.trajectory.thesis import generate_thesis, sample_constant_speed

L_PATH = np.array([[0.0, 0.0, -10.0], [6.3, 0.0, -10.0], [6.3, 4.1, -12.0]])


def test_velocity_acceleration_and_jerk_are_the_natural_splines_derivatives() -> None:
    tr = generate_thesis(L_PATH, 4.0, rate_hz=20.0)
    pos = sample_constant_speed(L_PATH, 4.0 / 20.0)
    t = np.arange(len(pos)) / 20.0
    assert tr.t_s == pytest.approx(t) and tr.pos_ned == pytest.approx(pos)
    bs = make_interp_spline(t, pos, k=3, bc_type="natural", axis=0)
    assert tr.vel_ned == pytest.approx(bs(t, 1), abs=1e-9)
    assert tr.acc_ned == pytest.approx(bs(t, 2), abs=1e-7)
    # third derivative: constant per interval, the one after each sample (the last sample
    # takes the last interval's)
    mid = np.append((t[:-1] + t[1:]) / 2.0, t[-1] - 1e-3)
    assert tr.jerk_ned == pytest.approx(bs(mid, 3), abs=1e-5)
    assert tr.acc_ff_ned == pytest.approx(tr.acc_ned) and not np.shares_memory(tr.acc_ff_ned, tr.acc_ned)


def test_a_straight_line_flies_at_the_speed_with_no_acceleration() -> None:
    # 10.02 m north at 4 m/s, 50 Hz: samples 8 cm apart, 0.02 s; the spline of equally spaced
    # collinear points is the line itself except near the end (the last chord is 2 cm long)
    path = np.array([[0.0, 0.0, -5.0], [10.02, 0.0, -5.0]])
    tr = generate_thesis(path, 4.0)
    assert tr.rate_hz == 50.0 and tr.generator == "thesis"
    assert tr.info == {"speed_m_s": 4.0, "spacing_m": pytest.approx(0.08)}
    assert np.diff(tr.t_s) == pytest.approx(np.full(len(tr) - 1, 0.02))
    body = slice(0, len(tr) - 10)
    assert tr.vel_ned[body] == pytest.approx(np.tile([4.0, 0.0, 0.0], (len(tr) - 10, 1)), abs=1e-3)
    assert np.degrees(tr.yaw_rad[body]) == pytest.approx(np.zeros(len(tr) - 10), abs=1e-6)
    assert tr.yaw_rate_rad_s[body] == pytest.approx(np.zeros(len(tr) - 10), abs=1e-6)
    assert np.abs(tr.vel_ned[:, 1:]).max() == 0.0     # nothing east or down


def test_two_samples_are_a_constant_velocity_line() -> None:
    # 5 cm east at 4 m/s and 50 Hz: shorter than one spacing, so the first and last points only
    path = np.array([[1.0, 2.0, -3.0], [1.0, 2.05, -3.5]])
    tr = generate_thesis(path, 4.0)
    assert len(tr) == 2 and tr.t_s == pytest.approx([0.0, 0.02])
    assert tr.vel_ned == pytest.approx(np.tile([0.0, 2.5, -25.0], (2, 1)))
    assert np.all(tr.acc_ned == 0.0) and np.all(tr.jerk_ned == 0.0)
    assert tr.yaw_rad == pytest.approx([math.pi / 2.0] * 2)


def test_quirks_drop_setpoint_zero_and_restart_the_clock() -> None:
    plain = generate_thesis(L_PATH, 4.0, rate_hz=20.0)
    q = generate_thesis(L_PATH, 4.0, rate_hz=20.0, quirks=True)
    assert q.generator == "thesis-quirks" and len(q) == len(plain) - 1
    assert q.t_s == pytest.approx(plain.t_s[:-1])     # 0, 1/f, ... again
    # horizontal samples are the same (only the altitude is interpolated late)
    assert q.pos_ned[:, :2] == pytest.approx(plain.pos_ned[1:, :2])
    lagged = sample_constant_speed(L_PATH, 0.2, altitude_lag=True)
    assert q.pos_ned == pytest.approx(lagged[1:])
    # yaw from the ENU velocity direction, converted to NED
    assert q.yaw_rad == pytest.approx(np.arctan2(q.vel_ned[:, 1], q.vel_ned[:, 0]), abs=1e-9)
    # the "yaw rate" is the negated ENU direction of the acceleration
    assert q.yaw_rate_rad_s == pytest.approx(-np.arctan2(q.acc_ned[:, 0], q.acc_ned[:, 1]))
    assert q.jerk_ned.shape == (len(q), 3) and q.acc_ff_ned == pytest.approx(q.acc_ned)


@pytest.mark.parametrize("speed, rate", [(0.0, 50.0), (-1.0, 50.0), (4.0, 0.0), (4.0, -5.0)])
def test_speed_and_rate_must_be_positive(speed: float, rate: float) -> None:
    from bambi_fw.trajectory.errors import TrajectoryInputError

    with pytest.raises(TrajectoryInputError) as ei:
        generate_thesis(L_PATH, speed, rate_hz=rate)
    assert ("speed_m_s" if speed <= 0 else "rate_hz") in str(ei.value)


def test_three_samples_already_take_the_spline() -> None:
    # 10 cm north at 4 m/s, 50 Hz: samples at 0, 8 and 10 cm; unevenly spaced in distance, so
    # the spline's velocity is not the chord's constant 2.5 m/s
    path = np.array([[0.0, 0.0, -5.0], [0.1, 0.0, -5.0]])
    tr = generate_thesis(path, 4.0)
    assert len(tr) == 3 and tr.pos_ned[:, 0] == pytest.approx([0.0, 0.08, 0.1])
    bs = make_interp_spline(tr.t_s, tr.pos_ned, k=3, bc_type="natural", axis=0)
    assert tr.vel_ned == pytest.approx(bs(tr.t_s, 1), abs=1e-9)
    assert tr.vel_ned[0, 0] > 2.5 > tr.vel_ned[-1, 0]
