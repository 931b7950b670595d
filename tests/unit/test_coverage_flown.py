"""What will be flown: yaw limits, CSV acceleration, track coverage against a footprint union,
terrain following on a synthetic DEM."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely import Polygon

from bambi_fw.coverage import Camera, Field, load_sample_field, plan_coverage, sample_home_lat_lon_deg
from bambi_fw.coverage.check import track_coverage
from bambi_fw.geo import LocalTangentPlane
from bambi_fw.trajectory import generate_feasible, read_csv, write_csv

HOME = LocalTangentPlane(46.45, 11.49, 0.0)


def ll(en: list[tuple[float, float]]) -> np.ndarray:
    a = np.asarray(en, dtype=float)
    lat, lon, _ = HOME.from_enu(np.column_stack([a, np.zeros(len(a))]))
    return np.column_stack([lon, lat])


L_FIELD = [(0, 0), (300, 0), (300, 120), (120, 120), (120, 300), (0, 300)]


@pytest.mark.parametrize("turn", ["arc", "corner"])
@pytest.mark.parametrize("speed", [4.0, 8.0])
def test_yaw_follows_the_lanes_within_the_rate_limit(turn: str, speed: float) -> None:
    path = plan_coverage(load_sample_field(), Camera(40.0), origin=sample_home_lat_lon_deg(), turn=turn)  # type: ignore[arg-type]
    limit = math.radians(45.0)
    tr = generate_feasible(path.waypoints_ned, speed, 3.0, 4.0, yaw_rate_max_rad_s=limit)
    dpsi = np.angle(np.exp(1j * np.diff(tr.yaw_rad)))
    # No jump: between two samples the yaw turns at most limit / rate (plus rounding).
    assert np.max(np.abs(dpsi)) <= limit / tr.rate_hz * 1.02
    # The yaw-rate column is the derivative of the yaw column (trapezoid rule, independent).
    mid = 0.5 * (tr.yaw_rate_rad_s[1:] + tr.yaw_rate_rad_s[:-1])
    np.testing.assert_allclose(dpsi * tr.rate_hz, mid, atol=math.radians(1.0))
    assert np.max(np.abs(tr.yaw_rate_rad_s)) <= limit * 1.001
    # On every lane the yaw is the lane direction.
    wp = path.waypoints_ned
    for k in np.nonzero(path.segment_is_lane)[0][:3]:
        a, b = wp[k], wp[k + 1]
        lane_yaw = math.atan2(b[1] - a[1], b[0] - a[0])
        mid_pt = (a + b) / 2.0
        j = int(np.argmin(np.linalg.norm(tr.pos_ned - mid_pt, axis=1)))
        assert abs(np.angle(np.exp(1j * (tr.yaw_rad[j] - lane_yaw)))) < math.radians(1.0)


def test_csv_carries_the_acceleration_feed_forward(tmp_path: Path) -> None:
    path = plan_coverage(load_sample_field(), Camera(40.0), origin=sample_home_lat_lon_deg())
    a = generate_feasible(path.waypoints_ned, 4.0, 3.0, 4.0)
    b = generate_feasible(path.waypoints_ned, 4.0, 3.0, 4.0, drag_coeff_per_s=0.3)
    fa, fb = tmp_path / "a.csv", tmp_path / "b.csv"
    write_csv(a, fa, acceleration=True)
    write_csv(b, fb, acceleration=True)
    assert fa.read_bytes() != fb.read_bytes()  # --drag shows in the file
    back = read_csv(fb)
    np.testing.assert_allclose(back.acc_ff_ned, b.acc_ned + 0.3 * b.vel_ned, atol=1e-6)
    header = fa.read_text().splitlines()[0].split(";")
    assert header[9:] == ["a_x(t)[m/s^2]", "a_y(t)[m/s^2]", "a_z(t)[m/s^2]"]


def _frames_along(pos_en: np.ndarray, yaw: np.ndarray, length: float, width: float) -> shapely.Geometry:
    rects = []
    for c, psi in zip(pos_en, yaw):
        u = np.array([math.sin(psi), math.cos(psi)])
        w = np.array([-u[1], u[0]])
        rects.append(Polygon([c + length / 2 * u + width / 2 * w, c + length / 2 * u - width / 2 * w,
                              c - length / 2 * u - width / 2 * w, c - length / 2 * u + width / 2 * w]))
    return shapely.union_all(rects)


@pytest.mark.parametrize("speed", [4.0, 8.0])
def test_blended_lane_ends_are_flagged_and_a_turnaround_fixes_them(speed: float) -> None:
    field = Field.from_lonlat(ll(L_FIELD))
    cam = Camera(40.0)
    truth = Polygon(L_FIELD)
    shares = {}
    for turnaround in (0.0, 20.0):
        path = plan_coverage(field, cam, origin=HOME, turn="corner", turnaround_m=turnaround)
        tr = generate_feasible(path.waypoints_ned, speed, 3.0, 4.0)
        rep = track_coverage(path, tr.pos_ned, tr.yaw_rad)
        # Independent union: a footprint every 2 m of track where the nearest planned segment is a
        # lane within half a lane spacing (the same recording rule, continuous frames).
        en = tr.pos_ned[:, [1, 0]]
        wp = path.waypoints_ned[:, [1, 0]]
        segs = [shapely.LineString([wp[k], wp[k + 1]]) for k in range(len(wp) - 1)]
        step = max(1, int(2.0 / speed * tr.rate_hz))
        sel = []
        for i in range(0, len(en), step):
            d = [g.distance(shapely.Point(en[i])) for g in segs]
            k = int(np.argmin(d))
            if path.segment_is_lane[k] and d[k] <= path.lane_spacing_m / 2.0:
                sel.append(i)
        indep = _frames_along(en[sel], tr.yaw_rad[sel], cam.footprint_length_m, cam.swath_width_m)
        indep_share = indep.intersection(truth).area / truth.area
        assert rep.share == pytest.approx(indep_share, abs=0.01)
        shares[turnaround] = (rep.share, bool(rep.warnings))
    # The corner blends cut into the lane ends: the check reports it ...
    assert shares[0.0][0] < 0.995 and shares[0.0][1]
    # ... and a run-out beyond the lane ends brings the flown coverage back.
    assert shares[20.0][0] > 0.995 and not shares[20.0][1]


def test_track_coverage_finds_a_skipped_lane_and_says_where() -> None:
    field = Field.from_lonlat(ll([(0, 0), (300, 0), (300, 200), (0, 200)]))
    path = plan_coverage(field, Camera(40.0), origin=HOME, turn="corner", lane_heading_deg=90.0)
    wp = path.waypoints_ned
    lanes = np.nonzero(path.segment_is_lane)[0]
    k = lanes[len(lanes) // 2]
    skipped_north = wp[k, 0]
    # A track that flies every lane except that one (dense samples along the rest).
    pts = []
    for j in range(len(wp) - 1):
        if j == k:
            continue
        for s in np.linspace(0.0, 1.0, 50, endpoint=False):
            pts.append(wp[j] + s * (wp[j + 1] - wp[j]))
    rep = track_coverage(path, np.asarray(pts), None)
    assert rep.share < 0.97 and rep.warnings
    gap = rep.gaps[0]
    assert abs(gap["north_m"] - skipped_north) < path.lane_spacing_m
    assert rep.uncovered_m2 > 0.5 * 300 * path.lane_spacing_m * 0.2


def test_terrain_following_on_a_synthetic_dem(tmp_path: Path) -> None:
    rasterio = pytest.importorskip("rasterio")
    from rasterio.transform import from_origin

    from bambi_fw.coverage.terrain import Dem, follow_terrain

    # A 40 m high Gaussian hill, 1 m grid in UTM 32N around HOME.
    from pyproj import Transformer

    tr = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    x0, y0 = tr.transform(11.49, 46.45)
    xs = np.arange(-200.0, 500.0, 2.0)
    ys = np.arange(500.0, -200.0, -2.0)
    X, Y = np.meshgrid(xs, ys)
    hill = 1000.0 + 40.0 * np.exp(-((X - 150.0) ** 2 + (Y - 100.0) ** 2) / (2 * 60.0**2))
    f = tmp_path / "dem.tif"
    with rasterio.open(f, "w", driver="GTiff", height=hill.shape[0], width=hill.shape[1], count=1,
                       dtype="float32", crs="EPSG:32632", transform=from_origin(x0 - 201.0, y0 + 501.0, 2.0, 2.0)) as ds:
        ds.write(hill.astype(np.float32), 1)
    field = Field.from_lonlat(ll([(0, 0), (300, 0), (300, 200), (0, 200)]))
    flat = plan_coverage(field, Camera(40.0), origin=HOME, turn="corner")
    path = follow_terrain(flat, Dem.open(f), agl_tol_m=3.0, max_climb_m_s=2.0, speed_m_s=5.0)

    def ground(en: np.ndarray) -> np.ndarray:  # the analytic hill, relative to home's ground
        lat, lon, _ = HOME.from_enu(np.column_stack([en, np.zeros(len(en))]))
        x, y = tr.transform(lon, lat)
        h = 40.0 * np.exp(-((np.asarray(x) - x0 - 150.0) ** 2 + (np.asarray(y) - y0 - 100.0) ** 2) / (2 * 60.0**2))
        h0 = 40.0 * np.exp(-((150.0) ** 2 + (100.0) ** 2) / (2 * 60.0**2))
        return h - h0

    # Between waypoints (as flown, linear) the AGL stays >= nominal - small and within tolerance above.
    wp = path.waypoints_ned
    dense = np.vstack([wp[k] + s * (wp[k + 1] - wp[k]) for k in range(len(wp) - 1) for s in np.linspace(0, 1, 10)])
    agl = -dense[:, 2] - ground(dense[:, [1, 0]])
    assert agl.min() > 40.0 - 1.0
    assert agl.max() < 40.0 + 3.0 + 1.0
    # The climb rate at 5 m/s stays within 2 m/s on every segment.
    seg = np.diff(wp, axis=0)
    horiz = np.hypot(seg[:, 0], seg[:, 1])
    ok = horiz > 1e-6
    assert np.max(np.abs(seg[ok, 2]) / horiz[ok] * 5.0) <= 2.0 + 1e-6
    assert path.stats["terrain_relief_m"] > 20.0
    assert len(path.segment_is_lane) == len(wp) - 1
