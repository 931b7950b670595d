"""Geodesy: WGS84 <-> local tangent plane (ENU/NED) and the original's UTM-difference replay frame.

Frames: NED (north, east, down) and ENU (east, north, up), metres, about an explicit origin.
Yaw is NED yaw (clockwise from north) unless a name says ``_enu``.
"""

from bambi_fw.geo.errors import GeoInputError
from bambi_fw.geo.ltp import (
    LocalTangentPlane,
    enu_to_ned,
    ned_to_enu,
    wrap_pi,
    yaw_enu_to_ned,
    yaw_ned_to_enu,
)
from bambi_fw.geo.utm_replay import UtmFromHome, utm_zone_for

__all__ = [
    "GeoInputError",
    "LocalTangentPlane",
    "UtmFromHome",
    "enu_to_ned",
    "ned_to_enu",
    "utm_zone_for",
    "wrap_pi",
    "yaw_enu_to_ned",
    "yaw_ned_to_enu",
]
