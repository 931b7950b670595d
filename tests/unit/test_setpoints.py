"""MAVLink setpoints (type_mask, frame, NED fields through pymavlink's parser) and the CSV layout."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink2

from bambi_fw.setpoints import (
    TYPE_MASK_POS_VEL_ACC_YAW,
    TYPE_MASK_POS_VEL_YAW,
    SetpointContent,
    encode_setpoints,
    setpoint_message,
)
from bambi_fw.trajectory import CSV_HEADER, generate_feasible, generate_thesis, read_csv, write_csv

# Ignore bits from the MAVLink spec, by hand: X 1, Y 2, Z 4, VX 8, VY 16, VZ 32, AX 64, AY 128,
# AZ 256, FORCE 512, YAW 1024, YAW_RATE 2048.
HAND_POS_VEL_YAW = 64 + 128 + 256 + 2048
HAND_POS_VEL_ACC_YAW = 2048
HAND_POS_YAW = 8 + 16 + 32 + 64 + 128 + 256 + 2048


def _traj():
    path = np.array([[0.0, 0.0, -10.0], [30.0, 0.0, -10.0], [30.0, 30.0, -12.0]])
    return generate_feasible(path, 4.0, 3.0, 4.0, 50.0, drag_coeff_per_s=0.37)


def test_type_masks_match_the_spec() -> None:
    assert TYPE_MASK_POS_VEL_YAW == HAND_POS_VEL_YAW == 2496
    assert TYPE_MASK_POS_VEL_ACC_YAW == HAND_POS_VEL_ACC_YAW
    assert int(SetpointContent.POS_YAW) == HAND_POS_YAW == 2552
    assert int(SetpointContent.POS_VEL_ACC_YAW_RATE) == 0


@pytest.mark.parametrize("content", list(SetpointContent))
def test_frames_decode_to_the_trajectory_in_ned(content: SetpointContent) -> None:
    traj = _traj()
    frames = encode_setpoints(traj, content, target_system=7, target_component=3)
    assert len(frames) == len(traj)
    parser = mavlink2.MAVLink(None)
    for k in (0, len(traj) // 3, len(traj) - 1):
        msg = parser.decode(bytearray(frames[k]))
        assert msg.get_type() == "SET_POSITION_TARGET_LOCAL_NED"
        assert msg.coordinate_frame == mavlink2.MAV_FRAME_LOCAL_NED == 1
        assert msg.type_mask == int(content)
        assert (msg.target_system, msg.target_component) == (7, 3)
        assert msg.time_boot_ms == round(traj.t_s[k] * 1000)
        np.testing.assert_allclose([msg.x, msg.y, msg.z], traj.pos_ned[k], rtol=1e-6, atol=1e-5)
        uses_vel = not (int(content) & 8)
        uses_acc = not (int(content) & 64)
        vel = traj.vel_ned[k] if uses_vel else np.zeros(3)
        acc = traj.acc_ff_ned[k] if uses_acc else np.zeros(3)
        np.testing.assert_allclose([msg.vx, msg.vy, msg.vz], vel, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose([msg.afx, msg.afy, msg.afz], acc, rtol=1e-6, atol=1e-6)
        assert msg.yaw == pytest.approx(traj.yaw_rad[k], abs=1e-6)
    # Sequence numbers run on.
    seqs = [parser.decode(bytearray(f)).get_seq() for f in frames[:300]]
    assert seqs == [k % 256 for k in range(300)]


def test_yaw_is_ned_east_is_plus_90() -> None:
    traj = generate_thesis(np.array([[0.0, 0.0, -5.0], [0.0, 40.0, -5.0]]), 4.0)
    msg = setpoint_message(traj, len(traj) // 2)
    assert msg.yaw == pytest.approx(math.pi / 2)
    assert msg.vy == pytest.approx(4.0) and abs(msg.vx) < 1e-9


def test_csv_has_the_original_layout_in_enu(tmp_path: Path) -> None:
    # GIVEN a leg flying east at 4 m/s, 10 m up
    traj = generate_thesis(np.array([[0.0, 0.0, -10.0], [0.0, 40.0, -10.0]]), 4.0)
    f = tmp_path / "trajectory.csv"
    write_csv(traj, f)
    lines = f.read_text().splitlines()
    assert lines[0] == (
        "t[s];x(t)[m];y(t)[m];z(t)[m];yaw(t)[deg];v_x(t)[m/s];v_y(t)[m/s];v_z(t)[m/s];yawrate(t)[deg/s]"
    )
    assert lines[0] == CSV_HEADER
    row = [float(v) for v in lines[1 + len(traj) // 2].split(";")]
    # THEN x is east, z is up, yaw is ENU (0 = east), v_x is the east speed
    assert row[1] == pytest.approx(traj.pos_ned[len(traj) // 2, 1])
    assert row[3] == pytest.approx(10.0)
    assert row[4] == pytest.approx(0.0, abs=1e-6)
    assert row[5] == pytest.approx(4.0, rel=1e-6)
    # AND reading it back gives the NED trajectory again
    back = read_csv(f)
    np.testing.assert_allclose(back.pos_ned, traj.pos_ned, atol=1e-6)
    np.testing.assert_allclose(back.vel_ned, traj.vel_ned, atol=1e-6)
    np.testing.assert_allclose(np.cos(back.yaw_rad - traj.yaw_rad), 1.0, atol=1e-9)
    assert back.rate_hz == pytest.approx(50.0)
