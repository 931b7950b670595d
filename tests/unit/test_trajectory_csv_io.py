"""The original's CSV layout, field by field, against rows written out by hand.

The file is local ENU (x east, y north, z up), yaw in degrees counter-clockwise from east and
its rate in deg/s; a Trajectory is NED (yaw clockwise from north). So a sample at 3 m north,
2 m east, 10 m up, flying east at 4 m/s and climbing 1 m/s, facing east, turning right at
10 deg/s is the row ``t;2;3;10;0;4;0;1;-10`` (ENU yaw of east is 0, a right turn is negative).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bambi_fw.trajectory.csv_io import CSV_ACC_COLUMNS, CSV_HEADER, read_csv, write_csv
from bambi_fw.trajectory.errors import TrajectoryInputError
from bambi_fw.trajectory.types import Trajectory


def _one_sample_each(n: int = 3) -> Trajectory:
    t = np.arange(n) * 0.1
    pos = np.tile([3.0, 2.0, -10.0], (n, 1))            # north, east, down
    vel = np.tile([0.0, 4.0, -1.0], (n, 1))             # east 4 m/s, climbing 1 m/s
    acc_ff = np.tile([0.5, -0.25, 0.125], (n, 1))
    return Trajectory(t_s=t, pos_ned=pos, vel_ned=vel, acc_ned=np.zeros((n, 3)),
                      yaw_rad=np.full(n, math.pi / 2.0), yaw_rate_rad_s=np.full(n, math.radians(10.0)),
                      rate_hz=10.0, jerk_ned=np.zeros((n, 3)), acc_ff_ned=acc_ff, generator="test")


def _rows(path: Path) -> list[list[float]]:
    return [[float(v) for v in line.split(";")] for line in path.read_text().splitlines()[1:]]


def test_write_puts_enu_degrees_in_the_originals_columns(tmp_path: Path) -> None:
    f = tmp_path / "t.csv"
    write_csv(_one_sample_each(), f)
    assert f.read_text().splitlines()[0] == CSV_HEADER
    rows = _rows(f)
    assert [r[0] for r in rows] == pytest.approx([0.0, 0.1, 0.2])
    for r in rows:
        assert r[1:] == pytest.approx([2.0, 3.0, 10.0, 0.0, 4.0, 0.0, 1.0, -10.0])


def test_write_with_acceleration_adds_its_three_enu_columns(tmp_path: Path) -> None:
    f = tmp_path / "t.csv"
    write_csv(_one_sample_each(2), f, acceleration=True)
    assert f.read_text().splitlines()[0] == CSV_HEADER + CSV_ACC_COLUMNS
    for r in _rows(f):
        assert len(r) == 12 and r[9:] == pytest.approx([-0.25, 0.5, -0.125])


def test_write_wraps_the_enu_yaw_to_plus_minus_180(tmp_path: Path) -> None:
    traj = _one_sample_each(2)
    # NED yaw -120 deg (240 deg clockwise from north): ENU 90 + 120 = 210 deg, wrapped to -150
    traj = Trajectory(**{**traj.__dict__, "yaw_rad": np.full(2, math.radians(-120.0))})
    f = tmp_path / "t.csv"
    write_csv(traj, f)
    assert [r[4] for r in _rows(f)] == pytest.approx([-150.0, -150.0])


def test_read_turns_a_hand_written_row_into_ned(tmp_path: Path) -> None:
    f = tmp_path / "t.csv"
    f.write_text(CSV_HEADER + "\n0;2;3;10;0;4;0;1;-10\n0.02;2;3;10;90;4;0;1;-10\n0.04;2;3;10;180;4;0;1;-10\n")
    tr = read_csv(f)
    assert tr.generator == "csv" and len(tr) == 3
    assert tr.pos_ned[0] == pytest.approx([3.0, 2.0, -10.0])
    assert tr.vel_ned[0] == pytest.approx([0.0, 4.0, -1.0])
    # ENU 0 (east) -> NED 90, ENU 90 (north) -> 0, ENU 180 (west) -> -90
    assert np.degrees(tr.yaw_rad) == pytest.approx([90.0, 0.0, -90.0])
    assert np.degrees(tr.yaw_rate_rad_s) == pytest.approx([10.0, 10.0, 10.0])
    assert tr.rate_hz == pytest.approx(50.0)          # from the median spacing, 0.02 s
    assert np.all(tr.acc_ned == 0.0) and np.all(tr.acc_ff_ned == 0.0) and np.all(tr.jerk_ned == 0.0)


def test_read_takes_the_acceleration_columns_as_feed_forward(tmp_path: Path) -> None:
    f = tmp_path / "t.csv"
    f.write_text(CSV_HEADER + CSV_ACC_COLUMNS + "\n0;0;0;0;0;0;0;0;0;-0.25;0.5;-0.125\n")
    tr = read_csv(f)
    assert tr.acc_ff_ned[0] == pytest.approx([0.5, -0.25, 0.125])
    assert tr.acc_ned[0] == pytest.approx([0.5, -0.25, 0.125])
    assert np.all(tr.jerk_ned == 0.0)
    # the arrays are separate: the feed-forward is not the same buffer as the acceleration
    assert not np.shares_memory(tr.acc_ned, tr.acc_ff_ned)
    assert not np.shares_memory(tr.jerk_ned, tr.acc_ned)


def test_rate_is_the_median_spacings_inverse_or_given_or_50_hz_for_one_row(tmp_path: Path) -> None:
    f = tmp_path / "t.csv"
    # spacings 0.1, 0.1, 0.5: the median is 0.1 s -> 10 Hz (a mean would give 4.3)
    f.write_text(CSV_HEADER + "\n" + "".join(f"{t};0;0;0;0;0;0;0;0\n" for t in (0.0, 0.1, 0.2, 0.7)))
    assert read_csv(f).rate_hz == pytest.approx(10.0)
    assert read_csv(f, rate_hz=25.0).rate_hz == 25.0
    one = tmp_path / "one.csv"
    one.write_text(CSV_HEADER + "\n0;0;0;0;0;0;0;0;0\n")
    assert read_csv(one).rate_hz == 50.0
    two = tmp_path / "two.csv"
    two.write_text(CSV_HEADER + "\n0;0;0;0;0;0;0;0;0\n0.04;0;0;0;0;0;0;0;0\n")
    assert read_csv(two).rate_hz == pytest.approx(25.0)
    assert isinstance(read_csv(f, rate_hz=25).rate_hz, float)


def test_write_then_read_gives_the_trajectory_back(tmp_path: Path) -> None:
    traj = _one_sample_each(4)
    f = tmp_path / "t.csv"
    write_csv(traj, f, acceleration=True)
    back = read_csv(f)
    for name in ("t_s", "pos_ned", "vel_ned", "yaw_rad", "yaw_rate_rad_s", "acc_ff_ned"):
        assert getattr(back, name) == pytest.approx(getattr(traj, name), abs=1e-8), name
    assert back.rate_hz == pytest.approx(10.0)


@pytest.mark.parametrize("header", ["t;x;y", CSV_HEADER + ";extra", CSV_HEADER.replace(";", ","), ""])
def test_another_header_is_refused_naming_the_file_and_the_layout(tmp_path: Path, header: str) -> None:
    f = tmp_path / "bad.csv"
    f.write_text(header + "\n0;0;0;0;0;0;0;0;0\n")
    with pytest.raises(TrajectoryInputError) as ei:
        read_csv(f)
    assert str(f) in str(ei.value) and repr(CSV_HEADER) in str(ei.value) and repr(header) in str(ei.value)


@pytest.mark.parametrize("header, row, ncol, got", [
    (CSV_HEADER, "0;0;0;0;0;0;0;0;0;1;2;3", 9, 12),
    (CSV_HEADER + CSV_ACC_COLUMNS, "0;0;0;0;0;0;0;0;0", 12, 9),
])
def test_rows_of_the_other_width_are_refused(tmp_path: Path, header: str, row: str, ncol: int, got: int) -> None:
    f = tmp_path / "bad.csv"
    f.write_text(header + "\n" + row + "\n")
    with pytest.raises(TrajectoryInputError) as ei:
        read_csv(f)
    assert str(ei.value) == f"{f}: expected {ncol} columns, got {got}"


def test_a_header_with_surrounding_spaces_is_the_layout(tmp_path: Path) -> None:
    f = tmp_path / "t.csv"
    f.write_text("  " + CSV_HEADER + "  \n0;1;2;3;0;0;0;0;0\n")
    assert read_csv(f).pos_ned[0] == pytest.approx([2.0, 1.0, -3.0])
