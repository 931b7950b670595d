"""Coverage planner: footprint numbers, a hand-worked rectangle, the sample field, bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely import Polygon

from bambi_fw.coverage import (
    Camera,
    CoverageInputError,
    CoveragePath,
    Field,
    PointObstacle,
    load_sample_field,
    plan_coverage,
    sample_home_lat_lon_deg,
)
from bambi_fw.geo import LocalTangentPlane

ORIGIN = LocalTangentPlane(46.45, 11.49, 0.0)


def _field_from_en(en: list[tuple[float, float]], ltp: LocalTangentPlane = ORIGIN) -> Field:
    enu = np.column_stack([np.asarray(en, dtype=float), np.zeros(len(en))])
    lat, lon, _ = ltp.from_enu(enu)
    return Field.from_lonlat(np.column_stack([lon, lat]))


def test_camera_footprint_matches_the_wiris_table() -> None:
    # anchors-trajectory §6.2: at 40 m, 45x37 deg gives 33.1 x 26.8 m and 26.5 m lanes at 20 %
    cam = Camera(40.0, 45.0, 37.0, 0.2)
    assert cam.swath_width_m == pytest.approx(33.1, abs=0.05)
    assert cam.footprint_length_m == pytest.approx(26.8, abs=0.05)
    assert cam.lane_spacing_m == pytest.approx(26.5, abs=0.05)


def test_rectangle_gets_hand_computed_lanes() -> None:
    # GIVEN a 200 m (east) x 100 m (north) rectangle and a 20 m swath, no overlap
    field = _field_from_en([(0, 0), (200, 0), (200, 100), (0, 100)])
    h = 10.0 / math.tan(math.radians(22.5))  # swath = 2 h tan(22.5 deg) = 20 m
    cam = Camera(h, 45.0, 45.0, 0.0)
    # WHEN planned with corner turns and no transit
    path = plan_coverage(field, cam, origin=ORIGIN, turn="corner", transit=False)
    # THEN the lanes run east-west (fewest lanes): 5 lanes at north = 10, 30, 50, 70, 90
    assert path.n_lanes == 5
    assert path.lane_heading_deg % 180.0 == pytest.approx(90.0)
    lane_pts = path.waypoints_ned[np.r_[path.segment_is_lane, False] | np.r_[False, path.segment_is_lane]]
    np.testing.assert_allclose(sorted(set(np.round(lane_pts[:, 0], 6))), [10, 30, 50, 70, 90], atol=0.01)
    # AND each lane is trimmed by half a footprint (10 m) at both ends: east from 10 to 190
    np.testing.assert_allclose([lane_pts[:, 1].min(), lane_pts[:, 1].max()], [10.0, 190.0], atol=0.01)
    assert path.lane_length_m == pytest.approx(5 * 180.0, abs=0.05)
    # AND every waypoint flies at the camera height: down = -h
    np.testing.assert_allclose(path.waypoints_ned[:, 2], -h)
    assert path.coverage_share == pytest.approx(1.0, abs=1e-9)
    # AND corner turns are straight 20 m hops between lane ends
    turns = np.linalg.norm(np.diff(path.waypoints_ned, axis=0), axis=1)[~path.segment_is_lane]
    np.testing.assert_allclose(turns, 20.0, atol=1e-6)


def test_arc_turns_are_semicircles_between_lanes() -> None:
    field = _field_from_en([(0, 0), (200, 0), (200, 100), (0, 100)])
    cam = Camera(10.0 / math.tan(math.radians(22.5)), 45.0, 45.0, 0.0)
    path = plan_coverage(field, cam, origin=ORIGIN, turn="arc", transit=False, arc_step_deg=10.0)
    assert path.turn_radius_m == pytest.approx(10.0)
    wp = path.waypoints_ned
    # Every non-lane vertex lies 10 m from the centre of its turn (lane end + lane start) / 2.
    k = 0
    flags = path.segment_is_lane
    while k < len(flags):
        if not flags[k]:
            start = k
            while k < len(flags) and not flags[k]:
                k += 1
            a, b = wp[start], wp[k]
            centre = (a + b) / 2.0
            r = np.linalg.norm(wp[start : k + 1, :2] - centre[:2], axis=1)
            np.testing.assert_allclose(r, 10.0, atol=1e-6)
            assert k - start == 18  # 180 deg in 10 deg steps
        k += 1
    assert path.turn_speed_limit_m_s(2.0) == pytest.approx(math.sqrt(20.0))


def _footprint_union(path: CoveragePath, step_m: float = 1.0) -> shapely.Geometry:
    """Union of camera footprints placed every step_m along the lanes (east, north)."""
    wp = path.waypoints_ned
    rects = []
    for k in np.nonzero(path.segment_is_lane)[0]:
        a, b = wp[k, [1, 0]], wp[k + 1, [1, 0]]
        d = b - a
        length = float(np.hypot(*d))
        u = d / length if length > 0 else np.array([1.0, 0.0])
        w = np.array([-u[1], u[0]])
        for s in np.linspace(0.0, length, max(2, int(length / step_m) + 1)):
            c = a + s * u
            hl, hw = path.footprint_length_m / 2.0, path.swath_width_m / 2.0
            corners = [c + hl * u + hw * w, c + hl * u - hw * w, c - hl * u - hw * w, c - hl * u + hw * w]
            rects.append(Polygon(corners))
    return shapely.union_all(rects)


def test_sample_field_coverage_share_matches_an_independent_footprint_union() -> None:
    # GIVEN the packaged sample field and the WIRIS camera at 40 m
    field = load_sample_field()
    path = plan_coverage(field, Camera(40.0), origin=sample_home_lat_lon_deg())
    # WHEN the footprints are laid down along the flown lanes, frame by frame
    covered = _footprint_union(path).intersection(path.field_en).area / path.field_en.area
    # THEN the reported share agrees, and the field is covered
    assert path.coverage_share == pytest.approx(covered, abs=0.002)
    assert covered > 0.995
    # AND with 50 % of the lanes dropped the independent share falls accordingly (not a constant)
    half = CoveragePath(**{**path.__dict__, "segment_is_lane": path.segment_is_lane & (np.cumsum(path.segment_is_lane) % 2 == 0)})
    part = _footprint_union(half).intersection(path.field_en).area / path.field_en.area
    assert 0.4 < part < 0.75


def test_sample_field_kml_and_geojson_agree() -> None:
    g = load_sample_field("geojson")
    k = load_sample_field("kml")
    np.testing.assert_allclose(g.lonlat_deg[:, :2], k.lonlat_deg[:, :2])
    lat, lon = g.centroid_lat_lon_deg
    assert 46.44 < lat < 46.47 and 11.48 < lon < 11.50


def test_path_geojson_round_trip(tmp_path: Path) -> None:
    path = plan_coverage(load_sample_field(), Camera(40.0), origin=sample_home_lat_lon_deg())
    f = tmp_path / "p.geojson"
    f.write_text(json.dumps(path.to_geojson()))
    back = CoveragePath.from_geojson(json.loads(f.read_text()))
    np.testing.assert_allclose(back.waypoints_ned, path.waypoints_ned, atol=1e-6)
    np.testing.assert_array_equal(back.segment_is_lane, path.segment_is_lane)
    assert back.field_en.area == pytest.approx(path.field_en.area, rel=1e-6)


def test_heading_can_be_forced() -> None:
    field = _field_from_en([(0, 0), (200, 0), (200, 100), (0, 100)])
    path = plan_coverage(field, Camera(20.0), origin=ORIGIN, lane_heading_deg=0.0, transit=False)
    seg = np.diff(path.waypoints_ned, axis=0)[path.segment_is_lane]
    assert np.all(np.abs(seg[:, 1]) < 1e-6)  # lanes run north-south


def test_bad_fields_are_rejected() -> None:
    with pytest.raises(CoverageInputError, match="[Ss]elf-intersection"):
        _field_from_en([(0, 0), (100, 100), (100, 0), (0, 100)])  # bow tie
    with pytest.raises(CoverageInputError, match="empty or degenerate"):
        Field.from_lonlat(np.zeros((0, 2)))
    with pytest.raises(CoverageInputError, match="empty or degenerate"):
        Field.from_lonlat([[11.0, 46.0], [11.0, 46.0], [11.001, 46.0]])
    with pytest.raises(CoverageInputError, match="holes lie inside"):
        Field.from_geojson(  # a hole outside its parcel
            {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]], [[2.1, 2.1], [2.2, 2.1], [2.2, 2.2], [2.1, 2.1]]]}
        )
    with pytest.raises(CoverageInputError, match="lon, lat"):
        Field.from_lonlat([[46.0, 11.0], [46.0, 95.0], [46.1, 11.0]])


def test_bad_plans_are_rejected() -> None:
    field = _field_from_en([(0, 0), (60, 0), (60, 30), (0, 30)])
    # A field narrower than one footprint is flown as one centre lane, not refused.
    one = plan_coverage(field, Camera(60.0), origin=ORIGIN)
    assert one.n_lanes == 1 and one.coverage_share > 0.995
    far = LocalTangentPlane(46.60, 11.49, 0.0)  # ~17 km north
    with pytest.raises(CoverageInputError, match="max_start_distance_m"):
        plan_coverage(field, Camera(5.0), origin=far)
    with pytest.raises(CoverageInputError, match="turn="):
        plan_coverage(field, Camera(5.0), origin=ORIGIN, turn="spiral")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"altitude_agl_m": -1.0}, "altitude_agl_m"),
        ({"altitude_agl_m": 40.0, "hfov_deg": 180.0}, "hfov_deg"),
        ({"altitude_agl_m": 40.0, "vfov_deg": 0.0}, "vfov_deg"),
        ({"altitude_agl_m": 40.0, "overlap": 1.0}, "overlap"),
    ],
)
def test_bad_camera_names_the_field(kwargs: dict[str, float], name: str) -> None:
    with pytest.raises(CoverageInputError, match=name):
        Camera(**kwargs)


def test_strip_left_out_by_a_no_fly_margin_gives_the_hand_computed_share() -> None:
    # GIVEN the 200 m x 100 m rectangle, a 20 m x 20 m footprint, no overlap, and a no-fly
    # strip along the north edge (north 90..100, a hedge) kept 10 m clear: the lanes are laid
    # over north 0..80, the share is counted over the field less the no-fly strip (north 0..90)
    field = _field_from_en([(0, 0), (200, 0), (200, 100), (0, 100)])
    hedge = _field_from_en([(0, 90), (200, 90), (200, 100), (0, 100)])
    cam = Camera(10.0 / math.tan(math.radians(22.5)), 45.0, 45.0, 0.0, 0.0)
    # WHEN planned with east-west lanes
    path = plan_coverage(field, cam, origin=ORIGIN, turn="corner", transit=False, lane_heading_deg=90.0,
                         exclusions=[hedge], obstacle_margin_m=10.0)
    # THEN 4 lanes at north 10, 30, 50, 70 from east 10 to 190 (half a footprint inside)
    assert path.n_lanes == 4
    lane_pts = path.waypoints_ned[np.r_[path.segment_is_lane, False] | np.r_[False, path.segment_is_lane]]
    np.testing.assert_allclose(sorted(set(np.round(lane_pts[:, 0], 3))), [10, 30, 50, 70], atol=0.01)
    np.testing.assert_allclose([lane_pts[:, 1].min(), lane_pts[:, 1].max()], [10.0, 190.0], atol=0.01)
    # AND the share is 200 * 80 covered over 200 * 90 surveyable: 8/9
    assert path.field_en.area == pytest.approx(200.0 * 90.0, rel=1e-4)
    assert path.coverage_share == pytest.approx(8.0 / 9.0, abs=1e-4)
    # AND an independent union of footprints laid along the lanes agrees
    covered = _footprint_union(path).intersection(path.field_en).area / path.field_en.area
    assert covered == pytest.approx(8.0 / 9.0, abs=0.002)


def test_pole_margin_on_a_turned_field_matches_the_footprint_union() -> None:
    # GIVEN a 160 m x 90 m rectangle turned by 30 deg, the WIRIS camera at 20 m with 20 %
    # overlap, and a pole in the middle kept 15 m clear
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    corners = [(x * c - y * s + 300, x * s + y * c + 100) for x, y in ((0, 0), (160, 0), (160, 90), (0, 90))]
    field = _field_from_en(corners)
    mid = ORIGIN.from_enu(np.array([[80 * c - 45 * s + 300, 80 * s + 45 * c + 100, 0.0]]))
    pole = PointObstacle(float(mid[0][0]), float(mid[1][0]), radius_m=1.0)
    path = plan_coverage(field, Camera(20.0), origin=ORIGIN, obstacles=[pole], obstacle_margin_m=15.0)
    covered = _footprint_union(path, step_m=0.5).intersection(path.field_en).area / path.field_en.area
    # THEN the reported share is that of the frames actually flown, below 1: the lanes break
    # off 16 m around the pole; the disc alone is pi * 16^2 = 804 m^2 of the 14400 m^2, and
    # footprints of the lanes beside and the lane ends reach into part of it
    assert path.coverage_share == pytest.approx(covered, abs=0.003)
    assert 1.0 - 804.0 / 14400.0 - 0.01 < path.coverage_share < 0.995
