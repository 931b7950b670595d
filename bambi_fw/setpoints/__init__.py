"""Setpoints: a Trajectory as MAVLink SET_POSITION_TARGET_LOCAL_NED messages (NED frame, NED yaw).

The CSV export in the original's layout lives in :mod:`bambi_fw.trajectory.csv_io`.
"""

from bambi_fw.setpoints.mavlink_pack import (
    TYPE_MASK_POS_VEL_ACC_YAW,
    TYPE_MASK_POS_VEL_YAW,
    SetpointContent,
    encode_setpoints,
    iter_setpoint_messages,
    setpoint_message,
)

__all__ = [
    "TYPE_MASK_POS_VEL_ACC_YAW",
    "TYPE_MASK_POS_VEL_YAW",
    "SetpointContent",
    "encode_setpoints",
    "iter_setpoint_messages",
    "setpoint_message",
]
