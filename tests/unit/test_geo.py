"""Geodesy: the tangent plane against PROJ's own topocentric conversion, and the UTM replay error."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pyproj import Geod, Transformer

from bambi_fw.geo import (
    GeoInputError,
    LocalTangentPlane,
    UtmFromHome,
    enu_to_ned,
    ned_to_enu,
    utm_zone_for,
    wrap_pi,
    yaw_enu_to_ned,
)

HOME = (46.452895, 11.490920, 1420.0)


def _proj_topocentric(lat0: float, lon0: float, h0: float) -> Transformer:
    # PROJ's cart + topocentric pipeline is an independent ENU implementation.
    return Transformer.from_pipeline(
        f"+proj=pipeline +step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={lat0} +lon_0={lon0} +h_0={h0}"
    )


def test_enu_matches_proj_topocentric() -> None:
    # GIVEN points up to ~3 km around the SITL home at various heights
    rng = np.random.default_rng(7)
    lat = HOME[0] + rng.uniform(-0.03, 0.03, 200)
    lon = HOME[1] + rng.uniform(-0.04, 0.04, 200)
    alt = HOME[2] + rng.uniform(-100.0, 300.0, 200)
    ltp = LocalTangentPlane(*HOME)
    # WHEN converted by us and by PROJ
    enu = ltp.to_enu(lat, lon, alt)
    e, n, u = _proj_topocentric(*HOME).transform(lon, lat, alt)
    # THEN they agree to a millimetre
    np.testing.assert_allclose(enu, np.column_stack([e, n, u]), atol=1e-3)


def test_ned_is_enu_with_swapped_axes_and_round_trips() -> None:
    ltp = LocalTangentPlane(*HOME)
    ned = np.array([[120.0, -40.0, -35.0], [-250.0, 310.0, 5.0], [0.0, 0.0, 0.0]])
    lat, lon, alt = ltp.from_ned(ned)
    np.testing.assert_allclose(ltp.to_ned(lat, lon, alt), ned, atol=1e-6)
    np.testing.assert_allclose(ltp.to_enu(lat, lon, alt), ned_to_enu(ned), atol=1e-6)
    np.testing.assert_allclose(enu_to_ned(ned_to_enu(ned)), ned)
    # The origin maps to the origin.
    np.testing.assert_allclose(ltp.to_ned(*HOME), np.zeros((1, 3)), atol=1e-6)


def test_north_and_east_distances_match_geodesic() -> None:
    # GIVEN a point 500 m north and one 500 m east of home along the ellipsoid (pyproj Geod)
    geod = Geod(ellps="WGS84")
    lon_n, lat_n, _ = geod.fwd(HOME[1], HOME[0], 0.0, 500.0)
    lon_e, lat_e, _ = geod.fwd(HOME[1], HOME[0], 90.0, 500.0)
    ltp = LocalTangentPlane(HOME[0], HOME[1], 0.0)
    ned = ltp.to_ned([lat_n, lat_e], [lon_n, lon_e], [0.0, 0.0])
    # THEN the horizontal components are 500 m on the right axis (the plane drops by ~2 cm).
    assert ned[0, 0] == pytest.approx(500.0, abs=0.01)
    assert abs(ned[0, 1]) < 1e-3
    assert ned[1, 1] == pytest.approx(500.0, abs=0.01)
    assert abs(ned[1, 0]) < 0.01  # a geodesic east is not a straight east line: ~3 mm off
    # Earth curvature: d^2 / (2 R) below the plane, i.e. positive down.
    assert ned[0, 2] == pytest.approx(500.0**2 / (2 * 6.37e6), rel=0.02)


def test_utm_replay_is_rotated_by_grid_convergence() -> None:
    # GIVEN the original's UTM-difference frame at the SITL home (zone 32)
    utm = UtmFromHome(HOME[0], HOME[1])
    assert utm.zone == utm_zone_for(HOME[1]) == 32
    gamma = utm.grid_convergence_deg()
    # THEN the convergence is ~ (lon - 9 deg) * sin(lat) = 1.8 deg
    assert gamma == pytest.approx((HOME[1] - 9.0) * math.sin(math.radians(HOME[0])), abs=0.01)
    assert gamma == pytest.approx(1.8, abs=0.05)

    # WHEN a point 200 m true north and one 200 m east (tangent plane at ellipsoid height 0)
    ltp = LocalTangentPlane(HOME[0], HOME[1], 0.0)
    lat, lon, alt = ltp.from_ned(np.array([[200.0, 0.0, 0.0], [0.0, 200.0, 0.0]]))
    replay = utm.to_ned(lat, lon, 0.0)
    # THEN the replay frame sees both rotated by -gamma (grid north is east of true north here)
    ang_north = math.degrees(math.atan2(replay[0, 1], replay[0, 0]))
    ang_east = math.degrees(math.atan2(replay[1, 1], replay[1, 0])) - 90.0
    assert ang_north == pytest.approx(-gamma, abs=0.005)
    assert ang_east == pytest.approx(-gamma, abs=0.005)
    # AND the position error is the rotation chord plus the scale error, ~6.3 m at 200 m
    k = utm.scale_factor()
    expected = 200.0 * abs(complex(k * math.cos(math.radians(gamma)), k * math.sin(math.radians(gamma))) - 1)
    err = np.linalg.norm(replay[:, :2] - np.array([[200.0, 0.0], [0.0, 200.0]]), axis=1)
    np.testing.assert_allclose(err, expected, rtol=0.01)
    assert 6.0 < err[0] < 6.6


def test_utm_replay_round_trips_and_passes_altitude_through() -> None:
    utm = UtmFromHome(HOME[0], HOME[1])
    enu = utm.to_enu([46.4531, 46.4540], [11.4925, 11.4950], [10.0, 8.0])
    lat, lon, alt = utm.from_enu(enu)
    np.testing.assert_allclose(lat, [46.4531, 46.4540], atol=1e-10)
    np.testing.assert_allclose(lon, [11.4925, 11.4950], atol=1e-10)
    np.testing.assert_allclose(alt, [10.0, 8.0])
    np.testing.assert_allclose(utm.to_enu(HOME[0], HOME[1], 0.0), [[0.0, 0.0, 0.0]], atol=1e-6)


def test_yaw_conversions() -> None:
    # ENU yaw 0 (east) is NED yaw +90 deg; ENU 90 (north) is NED 0.
    np.testing.assert_allclose(yaw_enu_to_ned([0.0, math.pi / 2, math.pi]), [math.pi / 2, 0.0, -math.pi / 2])
    assert wrap_pi(-math.pi) == pytest.approx(math.pi)
    assert wrap_pi(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


@pytest.mark.parametrize(
    ("args", "word"),
    [((95.0, 11.0, 0.0), "latitude"), ((46.0, 200.0, 0.0), "longitude"), ((float("nan"), 11.0, 0.0), "NaN")],
)
def test_bad_origin_is_rejected_with_its_name(args: tuple[float, float, float], word: str) -> None:
    with pytest.raises(GeoInputError, match=word):
        LocalTangentPlane(*args)


def test_bad_points_are_rejected() -> None:
    ltp = LocalTangentPlane(*HOME)
    with pytest.raises(GeoInputError, match="shape"):
        ltp.from_ned(np.zeros((4, 2)))
    with pytest.raises(GeoInputError, match="differ in length"):
        ltp.to_ned([46.0, 46.1], [11.0, 11.1, 11.2], 0.0)
    assert issubclass(GeoInputError, ValueError)
