"""WGS84 <-> local tangent plane (ENU / NED) about a given origin.

PX4's local frame is a tangent plane about its EKF origin (``GPS_GLOBAL_ORIGIN``), so every
local coordinate in this project is relative to such an origin, never a UTM difference.
The conversion is exact: geodetic (lat, lon, ellipsoidal height) -> ECEF with pyproj, then the
fixed rotation ECEF -> ENU at the origin. Altitudes are WGS84 ellipsoidal heights in metres;
callers who work with heights above the origin just pass ``origin_alt_m + height``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pyproj import Transformer

from bambi_fw.geo.errors import GeoInputError

FloatArray = NDArray[np.float64]


@lru_cache(maxsize=1)
def _geodetic_to_ecef() -> Transformer:
    # EPSG:4979 is WGS84 geographic 3D (lon, lat, h with always_xy), EPSG:4978 is WGS84 ECEF.
    return Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)


def _as_1d(name: str, value: ArrayLike) -> FloatArray:
    arr = np.atleast_1d(np.asarray(value, dtype=np.float64))
    if arr.ndim != 1:
        raise GeoInputError(f"{name} must be a scalar or 1-D array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise GeoInputError(f"{name} contains NaN or inf; pass finite values")
    return arr


def _check_lat_lon(lat: FloatArray, lon: FloatArray) -> None:
    if np.any(np.abs(lat) > 90.0):
        raise GeoInputError("latitude_deg must be within [-90, 90]; did you swap lat and lon?")
    if np.any(np.abs(lon) > 180.0):
        raise GeoInputError("longitude_deg must be within [-180, 180]")


class LocalTangentPlane:
    """A local tangent plane (ENU and NED) about a WGS84 origin.

    Args:
        origin_lat_deg: origin latitude, degrees (WGS84).
        origin_lon_deg: origin longitude, degrees (WGS84).
        origin_alt_m: origin ellipsoidal height, metres.
    """

    def __init__(self, origin_lat_deg: float, origin_lon_deg: float, origin_alt_m: float = 0.0):
        lat = _as_1d("origin_lat_deg", origin_lat_deg)
        lon = _as_1d("origin_lon_deg", origin_lon_deg)
        alt = _as_1d("origin_alt_m", origin_alt_m)
        if lat.size != 1 or lon.size != 1 or alt.size != 1:
            raise GeoInputError("the origin must be a single (lat, lon, alt) point")
        _check_lat_lon(lat, lon)
        self.origin_lat_deg = float(lat[0])
        self.origin_lon_deg = float(lon[0])
        self.origin_alt_m = float(alt[0])
        x0, y0, z0 = _geodetic_to_ecef().transform(lon, lat, alt)
        self._origin_ecef = np.array([x0[0], y0[0], z0[0]], dtype=np.float64)
        phi = np.radians(self.origin_lat_deg)
        lam = np.radians(self.origin_lon_deg)
        sp, cp, sl, cl = np.sin(phi), np.cos(phi), np.sin(lam), np.cos(lam)
        # Rows are the east, north and up unit vectors expressed in ECEF.
        self._r_enu_from_ecef = np.array(
            [[-sl, cl, 0.0], [-sp * cl, -sp * sl, cp], [cp * cl, cp * sl, sp]], dtype=np.float64
        )

    def __repr__(self) -> str:
        return (
            f"LocalTangentPlane(origin_lat_deg={self.origin_lat_deg!r}, "
            f"origin_lon_deg={self.origin_lon_deg!r}, origin_alt_m={self.origin_alt_m!r})"
        )

    @property
    def origin(self) -> tuple[float, float, float]:
        """(lat_deg, lon_deg, alt_m) of the origin."""
        return (self.origin_lat_deg, self.origin_lon_deg, self.origin_alt_m)

    def to_enu(self, lat_deg: ArrayLike, lon_deg: ArrayLike, alt_m: ArrayLike = 0.0) -> FloatArray:
        """WGS84 points to local ENU, metres; returns an (N, 3) array (east, north, up)."""
        lat = _as_1d("latitude_deg", lat_deg)
        lon = _as_1d("longitude_deg", lon_deg)
        alt = _as_1d("altitude_m", alt_m)
        try:
            lat, lon, alt = np.broadcast_arrays(lat, lon, alt)
        except ValueError as exc:
            raise GeoInputError("latitude_deg, longitude_deg and altitude_m differ in length") from exc
        _check_lat_lon(lat, lon)
        x, y, z = _geodetic_to_ecef().transform(lon, lat, alt)
        d = np.stack([x, y, z], axis=-1) - self._origin_ecef
        return np.asarray(d @ self._r_enu_from_ecef.T, dtype=np.float64)

    def to_ned(self, lat_deg: ArrayLike, lon_deg: ArrayLike, alt_m: ArrayLike = 0.0) -> FloatArray:
        """WGS84 points to local NED, metres; returns an (N, 3) array (north, east, down)."""
        return enu_to_ned(self.to_enu(lat_deg, lon_deg, alt_m))

    def from_enu(self, enu_m: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Local ENU (N, 3) metres back to WGS84 arrays (lat_deg, lon_deg, alt_m)."""
        enu = _as_points("enu_m", enu_m)
        ecef = enu @ self._r_enu_from_ecef + self._origin_ecef
        lon, lat, alt = _geodetic_to_ecef().transform(
            ecef[:, 0], ecef[:, 1], ecef[:, 2], direction="INVERSE"
        )
        return (np.asarray(lat), np.asarray(lon), np.asarray(alt))

    def from_ned(self, ned_m: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Local NED (N, 3) metres back to WGS84 arrays (lat_deg, lon_deg, alt_m)."""
        return self.from_enu(ned_to_enu(_as_points("ned_m", ned_m)))


def _as_points(name: str, value: ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 1 and arr.shape[0] == 3:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise GeoInputError(f"{name} must have shape (N, 3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise GeoInputError(f"{name} contains NaN or inf; pass finite values")
    return arr


def enu_to_ned(enu: ArrayLike) -> FloatArray:
    """Swap ENU (east, north, up) to NED (north, east, down); (N, 3) -> (N, 3)."""
    a = np.asarray(enu, dtype=np.float64)
    return np.stack([a[..., 1], a[..., 0], -a[..., 2]], axis=-1)


def ned_to_enu(ned: ArrayLike) -> FloatArray:
    """Swap NED (north, east, down) to ENU (east, north, up); (N, 3) -> (N, 3)."""
    a = np.asarray(ned, dtype=np.float64)
    return np.stack([a[..., 1], a[..., 0], -a[..., 2]], axis=-1)


def yaw_enu_to_ned(yaw_enu_rad: ArrayLike) -> FloatArray:
    """ENU yaw (counter-clockwise from east) to NED yaw (clockwise from north), wrapped to (-pi, pi]."""
    return wrap_pi(np.pi / 2.0 - np.asarray(yaw_enu_rad, dtype=np.float64))


def yaw_ned_to_enu(yaw_ned_rad: ArrayLike) -> FloatArray:
    """NED yaw to ENU yaw; the map is its own inverse."""
    return yaw_enu_to_ned(yaw_ned_rad)


def wrap_pi(angle_rad: ArrayLike) -> FloatArray:
    """Wrap angles to (-pi, pi]."""
    a = np.asarray(angle_rad, dtype=np.float64)
    w = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)
