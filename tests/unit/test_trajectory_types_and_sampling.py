"""The trajectory container's and the sampler's checks and small cases, by hand.

Errors must name the field (a message of None would leave a user guessing), an empty
trajectory has maxima of zero, and Algorithm 2.1's altitude follows the chord from a start
that is not at zero altitude, over a chord that is not one metre long.
"""

from __future__ import annotations

import numpy as np
import pytest

from bambi_fw.trajectory.errors import TrajectoryInputError
from bambi_fw.trajectory.geometry import KIND_BLEND, KIND_STOP, build_pieces
from bambi_fw.trajectory.thesis import sample_constant_speed
from bambi_fw.trajectory.types import Trajectory, check_path


def _traj(n: int, **over: np.ndarray) -> Trajectory:
    z3 = np.zeros((n, 3))
    kw = dict(t_s=np.arange(n) * 0.1, pos_ned=z3, vel_ned=z3, acc_ned=z3, yaw_rad=np.zeros(n),
              yaw_rate_rad_s=np.zeros(n), rate_hz=10.0, jerk_ned=z3, acc_ff_ned=z3)
    kw.update(over)
    return Trajectory(**kw)  # type: ignore[arg-type]


@pytest.mark.parametrize("field, bad, msg", [
    ("vel_ned", np.zeros((3, 2)), "Trajectory.vel_ned must have shape (3, 3)"),
    ("jerk_ned", np.zeros((2, 3)), "Trajectory.jerk_ned must have shape (3, 3)"),
    ("yaw_rad", np.zeros(4), "Trajectory.yaw_rad must have shape (3,)"),
    ("yaw_rate_rad_s", np.zeros((3, 1)), "Trajectory.yaw_rate_rad_s must have shape (3,)"),
])
def test_a_trajectory_of_mismatched_shapes_names_the_field(field: str, bad: np.ndarray, msg: str) -> None:
    with pytest.raises(TrajectoryInputError) as ei:
        _traj(3, **{field: bad})
    assert str(ei.value) == msg


def test_an_empty_trajectory_has_zero_maxima_and_duration() -> None:
    tr = _traj(0)
    assert (tr.max_speed_m_s, tr.max_horizontal_speed_m_s, tr.max_acc_m_s2, tr.max_jerk_m_s3,
            tr.duration_s) == (0.0, 0.0, 0.0, 0.0, 0.0)


def test_an_empty_path_is_refused_by_name() -> None:
    with pytest.raises(TrajectoryInputError) as ei:
        check_path(np.zeros((0, 3)), name="lanes_ned")
    assert str(ei.value) == "lanes_ned is empty; pass at least two distinct points"


def test_the_sample_spacing_must_be_positive_and_is_named() -> None:
    with pytest.raises(TrajectoryInputError) as ei:
        sample_constant_speed(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), 0.0)
    assert str(ei.value).startswith("spacing_m=0.0 ")


def test_altitude_follows_the_chord_from_a_start_above_zero() -> None:
    # 2 m north climbing from 10 m to 12 m (NED down -10 -> -12), spacing 0.5 m
    path = np.array([[0.0, 0.0, -10.0], [2.0, 0.0, -12.0]])
    good = sample_constant_speed(path, 0.5)
    assert good[:, 0] == pytest.approx([0.0, 0.5, 1.0, 1.5, 2.0, 2.0])
    assert good[:, 2] == pytest.approx([-10.0, -10.5, -11.0, -11.5, -12.0, -12.0])
    # the original's z_i + (k - 1)(z_j - z_i) / N: one sample late
    lag = sample_constant_speed(path, 0.5, altitude_lag=True)
    assert lag[:, 2] == pytest.approx([-10.0, -10.0, -10.5, -11.0, -11.5, -12.0])


def test_build_pieces_blends_a_vertical_corner_unless_asked_to_stop_there() -> None:
    path = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 0.0, -5.0], [10.0, 10.0, -5.0]])
    plain = build_pieces(path, np.radians(120.0), lambda th: 1.0)
    assert list(plain.kind[[2, 4]]) == [KIND_BLEND, KIND_BLEND]
    stops = build_pieces(path, np.radians(120.0), lambda th: 1.0, stop_next_to_vertical=True)
    assert list(stops.kind[[2, 4]]) == [KIND_STOP, KIND_STOP]


def test_an_integer_path_is_checked_into_float_metres() -> None:
    p = check_path([[0, 0, 0], [3, 4, 0], [3, 4, 0]])
    assert p.dtype == np.float64 and p.tolist() == [[0.0, 0.0, 0.0], [3.0, 4.0, 0.0]]
