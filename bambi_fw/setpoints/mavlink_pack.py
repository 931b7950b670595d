"""SET_POSITION_TARGET_LOCAL_NED setpoints from a Trajectory (pymavlink, MAVLink 2, common set).

The frame is MAV_FRAME_LOCAL_NED and yaw is NED yaw, as PX4 expects when it is talked to
directly (no mavros ENU conversion in between). Ignore bits select the fields PX4 uses:

    content                      type_mask
    position + yaw               2552
    position + velocity + yaw    2496   (the original; velocity is feed-forward)
    pos + vel + acc + yaw        2048   (acceleration feed-forward from ``acc_ff_ned``)
    pos + vel + acc + yaw + rate    0
"""

from __future__ import annotations

import enum
from typing import Iterator

import numpy as np
from pymavlink.dialects.v20 import common as mavlink2

from bambi_fw.trajectory import Trajectory

_M = mavlink2
_IGNORE_POS = (
    _M.POSITION_TARGET_TYPEMASK_X_IGNORE
    | _M.POSITION_TARGET_TYPEMASK_Y_IGNORE
    | _M.POSITION_TARGET_TYPEMASK_Z_IGNORE
)
_IGNORE_VEL = (
    _M.POSITION_TARGET_TYPEMASK_VX_IGNORE
    | _M.POSITION_TARGET_TYPEMASK_VY_IGNORE
    | _M.POSITION_TARGET_TYPEMASK_VZ_IGNORE
)
_IGNORE_ACC = (
    _M.POSITION_TARGET_TYPEMASK_AX_IGNORE
    | _M.POSITION_TARGET_TYPEMASK_AY_IGNORE
    | _M.POSITION_TARGET_TYPEMASK_AZ_IGNORE
)
_IGNORE_YAW_RATE = _M.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
_IGNORE_YAW = _M.POSITION_TARGET_TYPEMASK_YAW_IGNORE


class SetpointContent(enum.IntEnum):
    """Which setpoint fields are used; the value is the MAVLink type_mask."""

    POS_YAW = _IGNORE_VEL | _IGNORE_ACC | _IGNORE_YAW_RATE
    POS_VEL_YAW = _IGNORE_ACC | _IGNORE_YAW_RATE
    POS_VEL_ACC_YAW = _IGNORE_YAW_RATE
    POS_VEL_ACC_YAW_RATE = 0


TYPE_MASK_POS_VEL_YAW = int(SetpointContent.POS_VEL_YAW)
TYPE_MASK_POS_VEL_ACC_YAW = int(SetpointContent.POS_VEL_ACC_YAW)


def setpoint_message(
    traj: Trajectory,
    k: int,
    content: SetpointContent = SetpointContent.POS_VEL_YAW,
    *,
    target_system: int = 1,
    target_component: int = 1,
    time_boot_ms: int | None = None,
) -> mavlink2.MAVLink_set_position_target_local_ned_message:
    """The k-th setpoint of ``traj`` as a SET_POSITION_TARGET_LOCAL_NED message.

    Ignored fields are sent as 0. ``time_boot_ms`` defaults to the sample time in ms.
    """
    content = SetpointContent(content)
    mask = int(content)
    p = traj.pos_ned[k]
    v = traj.vel_ned[k] if not mask & _IGNORE_VEL else np.zeros(3)
    a = traj.acc_ff_ned[k] if not mask & _IGNORE_ACC else np.zeros(3)
    yaw = float(traj.yaw_rad[k]) if not mask & _IGNORE_YAW else 0.0
    yaw_rate = float(traj.yaw_rate_rad_s[k]) if not mask & _IGNORE_YAW_RATE else 0.0
    ms = int(round(float(traj.t_s[k]) * 1000.0)) if time_boot_ms is None else int(time_boot_ms)
    return mavlink2.MAVLink_set_position_target_local_ned_message(
        ms & 0xFFFFFFFF,
        target_system,
        target_component,
        _M.MAV_FRAME_LOCAL_NED,
        mask,
        float(p[0]),
        float(p[1]),
        float(p[2]),
        float(v[0]),
        float(v[1]),
        float(v[2]),
        float(a[0]),
        float(a[1]),
        float(a[2]),
        yaw,
        yaw_rate,
    )


def iter_setpoint_messages(
    traj: Trajectory,
    content: SetpointContent = SetpointContent.POS_VEL_YAW,
    *,
    target_system: int = 1,
    target_component: int = 1,
    time_boot_ms0: int = 0,
) -> Iterator[mavlink2.MAVLink_set_position_target_local_ned_message]:
    """All setpoints of ``traj`` in order; time_boot_ms = time_boot_ms0 + t in ms."""
    for k in range(len(traj)):
        yield setpoint_message(
            traj,
            k,
            content,
            target_system=target_system,
            target_component=target_component,
            time_boot_ms=time_boot_ms0 + int(round(float(traj.t_s[k]) * 1000.0)),
        )


def encode_setpoints(
    traj: Trajectory,
    content: SetpointContent = SetpointContent.POS_VEL_YAW,
    *,
    src_system: int = 255,
    src_component: int = 190,
    target_system: int = 1,
    target_component: int = 1,
) -> list[bytes]:
    """Packed MAVLink 2 frames of every setpoint, with running sequence numbers."""
    mav = mavlink2.MAVLink(None, srcSystem=src_system, srcComponent=src_component)
    frames = []
    for msg in iter_setpoint_messages(
        traj, content, target_system=target_system, target_component=target_component
    ):
        frames.append(bytes(msg.pack(mav)))
        mav.seq = (mav.seq + 1) % 256
    return frames
