"""Reactive collision avoidance: OBSTACLE_DISTANCE -> repulsive NED thrust (C core)."""

from bambi_fw.avoidance.messages import (
    MAV_FRAME_BODY_FRD,
    MAV_FRAME_GLOBAL,
    MAV_FRAME_LOCAL_NED,
    N_ELEMENTS,
    OBSTACLE_MSG_DTYPE,
    UNUSED,
    ObstacleDistance,
    as_record_array,
)
from bambi_fw.avoidance.module import Avoidance, AvoidanceReport, BatchResult
from bambi_fw.avoidance.params import AvoidanceParams, Profile

__all__ = [
    "Avoidance",
    "AvoidanceParams",
    "AvoidanceReport",
    "BatchResult",
    "MAV_FRAME_BODY_FRD",
    "MAV_FRAME_GLOBAL",
    "MAV_FRAME_LOCAL_NED",
    "N_ELEMENTS",
    "OBSTACLE_MSG_DTYPE",
    "ObstacleDistance",
    "Profile",
    "UNUSED",
    "as_record_array",
]
