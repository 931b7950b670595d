"""The original's "UTM difference from home" frame, kept only to replay and measure its error.

The 2018 trajectory generator took ``x = easting - easting_home``, ``y = northing - northing_home``
and ``z = altitude over ground`` and used the result as local ENU. UTM grid north is rotated from
true north by the meridian convergence (about 1.8 deg at 46.45N 11.49E, zone 32) and UTM distances
carry the grid scale factor, so that frame is rotated and scaled against the vehicle's real local
frame. Use :class:`bambi_fw.geo.LocalTangentPlane` for anything that flies.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pyproj import CRS, Proj, Transformer

from bambi_fw.geo.errors import GeoInputError
from bambi_fw.geo.ltp import _as_1d, _as_points, _check_lat_lon, enu_to_ned, ned_to_enu

FloatArray = NDArray[np.float64]


def utm_zone_for(lon_deg: float) -> int:
    """Standard 6-degree UTM zone number for a longitude (no Norway/Svalbard exceptions)."""
    return int((np.floor((lon_deg + 180.0) / 6.0) % 60) + 1)


class UtmFromHome:
    """Replay frame: UTM easting/northing differences from home, altitude passed through.

    Args:
        home_lat_deg: home latitude, degrees (WGS84).
        home_lon_deg: home longitude, degrees (WGS84).
        zone: UTM zone; default is the home's zone, as ``geodesy::UTMPoint`` chose it.
    """

    def __init__(self, home_lat_deg: float, home_lon_deg: float, zone: int | None = None):
        lat = _as_1d("home_lat_deg", home_lat_deg)
        lon = _as_1d("home_lon_deg", home_lon_deg)
        _check_lat_lon(lat, lon)
        self.home_lat_deg = float(lat[0])
        self.home_lon_deg = float(lon[0])
        self.zone = utm_zone_for(self.home_lon_deg) if zone is None else int(zone)
        if not 1 <= self.zone <= 60:
            raise GeoInputError(f"zone must be 1..60, got {self.zone}")
        south = self.home_lat_deg < 0.0
        self._crs = CRS.from_dict({"proj": "utm", "zone": self.zone, "south": south, "ellps": "WGS84"})
        self._proj = Proj(self._crs)
        self._fwd = Transformer.from_crs("EPSG:4326", self._crs, always_xy=True)
        e0, n0 = self._fwd.transform(self.home_lon_deg, self.home_lat_deg)
        self._home_en = np.array([e0, n0], dtype=np.float64)

    def to_enu(self, lat_deg: ArrayLike, lon_deg: ArrayLike, alt_agl_m: ArrayLike = 0.0) -> FloatArray:
        """(N, 3) "ENU" as the original computed it: UTM deltas from home, z = altitude over ground."""
        lat = _as_1d("latitude_deg", lat_deg)
        lon = _as_1d("longitude_deg", lon_deg)
        alt = _as_1d("alt_agl_m", alt_agl_m)
        lat, lon, alt = np.broadcast_arrays(lat, lon, alt)
        _check_lat_lon(lat, lon)
        e, n = self._fwd.transform(lon, lat)
        return np.stack([np.asarray(e) - self._home_en[0], np.asarray(n) - self._home_en[1], alt], axis=-1)

    def to_ned(self, lat_deg: ArrayLike, lon_deg: ArrayLike, alt_agl_m: ArrayLike = 0.0) -> FloatArray:
        """Same as :meth:`to_enu`, axes swapped to NED as mavros did on the way to PX4."""
        return enu_to_ned(self.to_enu(lat_deg, lon_deg, alt_agl_m))

    def from_enu(self, enu_m: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Inverse of :meth:`to_enu`: (lat_deg, lon_deg, alt_agl_m) arrays."""
        enu = _as_points("enu_m", enu_m)
        lon, lat = self._fwd.transform(
            enu[:, 0] + self._home_en[0], enu[:, 1] + self._home_en[1], direction="INVERSE"
        )
        return (np.asarray(lat), np.asarray(lon), enu[:, 2].copy())

    def from_ned(self, ned_m: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Inverse of :meth:`to_ned`."""
        return self.from_enu(ned_to_enu(_as_points("ned_m", ned_m)))

    def grid_convergence_deg(self, lat_deg: float | None = None, lon_deg: float | None = None) -> float:
        """Meridian convergence (angle from true north to grid north), degrees, at a point (default home)."""
        lat = self.home_lat_deg if lat_deg is None else lat_deg
        lon = self.home_lon_deg if lon_deg is None else lon_deg
        return float(self._proj.get_factors(lon, lat).meridian_convergence)

    def scale_factor(self, lat_deg: float | None = None, lon_deg: float | None = None) -> float:
        """UTM point scale factor k at a point (default home); grid distance = k * true distance."""
        lat = self.home_lat_deg if lat_deg is None else lat_deg
        lon = self.home_lon_deg if lon_deg is None else lon_deg
        return float(self._proj.get_factors(lon, lat).meridional_scale)
