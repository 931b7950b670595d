"""Real fields: holes, parcels, KML placemarks, swapped coordinates, strips, tiny fields, concave
shapes, obstacles, work bounds. Every coverage figure is checked against a footprint union the
test builds itself from hand-made geometry (shapely), never against the planner's own area."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely import LineString, Point, Polygon, box

from bambi_fw.coverage import Camera, CoverageInputError, CoveragePath, Field, PointObstacle, plan_coverage
from bambi_fw.coverage.decompose import boustrophedon_cells
from bambi_fw.coverage.route import order_cells
from bambi_fw.geo import LocalTangentPlane

HOME = LocalTangentPlane(46.45, 11.49, 0.0)
CAM = Camera(40.0)  # WIRIS 640x512, 13 mm: 33.1 m swath, 26.8 m along track


def ll(en: list[tuple[float, float]] | np.ndarray) -> np.ndarray:
    """(east, north) metres about HOME -> (lon, lat) degrees."""
    a = np.asarray(en, dtype=float)
    lat, lon, _ = HOME.from_enu(np.column_stack([a, np.zeros(len(a))]))
    return np.column_stack([lon, lat])


def ring_text(en: list[tuple[float, float]]) -> str:
    pts = ll(list(en) + [en[0]])
    return " ".join(f"{lon:.9f},{lat:.9f},0" for lon, lat in pts)


def closed(en: list[tuple[float, float]]) -> list[list[float]]:
    return ll(list(en) + [en[0]]).tolist()


FIELD = [(0.0, 0.0), (300.0, 0.0), (300.0, 200.0), (0.0, 200.0)]  # 60,000 m2
POND = [(110.0, 70.0), (190.0, 70.0), (190.0, 130.0), (110.0, 130.0)]  # 80 x 60 = 4,800 m2
PARCEL_B = [(450.0, 0.0), (650.0, 0.0), (650.0, 250.0), (450.0, 250.0)]  # 50,000 m2, 150 m east


def frames_along_lanes(path: CoveragePath, step_m: float = 1.0) -> shapely.Geometry:
    """Footprints every step_m along the lane segments (continuous recording), east/north."""
    wp = path.waypoints_ned[:, [1, 0]]
    rects = []
    hl, hw = CAM.footprint_length_m / 2.0, CAM.swath_width_m / 2.0
    for k in np.nonzero(path.segment_is_lane)[0]:
        a, b = wp[k], wp[k + 1]
        length = float(np.hypot(*(b - a)))
        u = (b - a) / length
        w = np.array([-u[1], u[0]])
        for s in np.linspace(0.0, length, max(2, int(length / step_m) + 1)):
            c = a + s * u
            rects.append(Polygon([c + hl * u + hw * w, c + hl * u - hw * w, c - hl * u - hw * w, c - hl * u + hw * w]))
    return shapely.union_all(rects)


def frames_at_captures(path: CoveragePath) -> shapely.Geometry:
    """The images the camera takes: one footprint per capture, long side along its heading."""
    rects = []
    hl, hw = CAM.footprint_length_m / 2.0, CAM.swath_width_m / 2.0
    for c, h in zip(path.captures_en, path.capture_heading_deg):
        u = np.array([math.sin(math.radians(h)), math.cos(math.radians(h))])
        w = np.array([-u[1], u[0]])
        rects.append(Polygon([c + hl * u + hw * w, c + hl * u - hw * w, c - hl * u - hw * w, c - hl * u + hw * w]))
    return shapely.union_all(rects)


def share(cover: shapely.Geometry, truth: shapely.Geometry) -> float:
    return float(cover.intersection(truth).area / truth.area)


def lane_length_inside(path: CoveragePath, area: shapely.Geometry) -> float:
    wp = path.waypoints_ned[:, [1, 0]]
    return sum(LineString([wp[k], wp[k + 1]]).intersection(area).length for k in np.nonzero(path.segment_is_lane)[0])


# -- silent wrong answers of the old reader --------------------------------------------------------
def test_kml_pond_is_a_hole_not_surveyed(tmp_path: Path) -> None:
    kml = tmp_path / "pond.kml"
    kml.write_text(
        '<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Document><Placemark>'
        "<name>meadow</name><Polygon>"
        f"<outerBoundaryIs><LinearRing><coordinates>{ring_text(FIELD)}</coordinates></LinearRing></outerBoundaryIs>"
        f"<innerBoundaryIs><LinearRing><coordinates>{ring_text(POND)}</coordinates></LinearRing></innerBoundaryIs>"
        "</Polygon></Placemark></Document></kml>"
    )
    path = plan_coverage(Field.load(kml), CAM, origin=HOME)
    truth = Polygon(FIELD, [POND])
    assert truth.area == pytest.approx(55_200.0)
    assert path.field_en.area == pytest.approx(55_200.0, rel=2e-3)  # not 60,000
    assert share(frames_at_captures(path), truth) > 0.995
    assert share(frames_along_lanes(path), truth) > 0.995
    assert path.coverage_share == pytest.approx(share(frames_at_captures(path), truth), abs=0.003)
    # No lane runs over the pond (the camera is off there).
    assert lane_length_inside(path, Polygon(POND).buffer(-1.0)) == pytest.approx(0.0, abs=1e-6)


def test_geojson_polygon_with_hole() -> None:
    gj = {"type": "Feature", "properties": {"name": "meadow"},
          "geometry": {"type": "Polygon", "coordinates": [closed(FIELD), closed(POND)]}}
    path = plan_coverage(Field.from_geojson(gj), CAM, origin=HOME)
    truth = Polygon(FIELD, [POND])
    assert share(frames_at_captures(path), truth) > 0.995
    assert lane_length_inside(path, Polygon(POND).buffer(-1.0)) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("form", ["collection", "multipolygon"])
def test_two_parcels_are_both_planned(form: str) -> None:
    if form == "collection":
        gj = {"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": {"name": "north"}, "geometry": {"type": "Polygon", "coordinates": [closed(FIELD)]}},
            {"type": "Feature", "properties": {"name": "east"}, "geometry": {"type": "Polygon", "coordinates": [closed(PARCEL_B)]}},
        ]}
    else:
        gj = {"type": "MultiPolygon", "coordinates": [[closed(FIELD)], [closed(PARCEL_B)]]}
    field = Field.from_geojson(gj)
    assert len(field.parcels) == 2
    path = plan_coverage(field, CAM, origin=HOME)
    caps = frames_at_captures(path)
    for truth in (Polygon(FIELD), Polygon(PARCEL_B)):
        assert share(caps, truth) > 0.995
    assert len(path.coverage_per_parcel) == 2 and min(path.coverage_per_parcel) > 0.995
    # The 150 m between the parcels is transit, not lanes.
    gap = box(300.0, 0.0, 450.0, 250.0).buffer(-17.0)
    assert lane_length_inside(path, gap) == pytest.approx(0.0, abs=1e-6)


def test_kml_point_placemark_first_is_skipped_with_a_note(tmp_path: Path) -> None:
    lon, lat = ll([(10.0, 10.0)])[0]
    kml = tmp_path / "point_first.kml"
    kml.write_text(
        '<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Document>'
        f"<Placemark><name>gate</name><Point><coordinates>{lon},{lat},0</coordinates></Point></Placemark>"
        "<Placemark><name>meadow</name><Polygon><outerBoundaryIs><LinearRing>"
        f"<coordinates>{ring_text(FIELD)}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>"
        "<Placemark><name>west</name><MultiGeometry><Polygon><outerBoundaryIs><LinearRing>"
        f"<coordinates>{ring_text(PARCEL_B)}</coordinates></LinearRing></outerBoundaryIs></Polygon></MultiGeometry></Placemark>"
        "</Document></kml>"
    )
    field = Field.load(kml)
    assert [p.name for p in field.parcels] == ["meadow", "west"]
    assert any("gate" in n and "Point ignored" in n for n in field.notes)
    path = plan_coverage(field, CAM, origin=HOME)
    assert any("Point ignored" in n for n in path.notes)
    caps = frames_at_captures(path)
    assert share(caps, Polygon(FIELD)) > 0.995 and share(caps, Polygon(PARCEL_B)) > 0.995


def test_swapped_coordinates_are_refused_naming_the_swap() -> None:
    good = ll(FIELD)
    swapped = Field.from_lonlat(good[:, ::-1])  # (lat, lon) in range: a field in the Gulf of Aden
    with pytest.raises(CoverageInputError, match="look swapped"):
        plan_coverage(swapped, CAM, origin=HOME)
    far = LocalTangentPlane(47.5, 11.49, 0.0)
    with pytest.raises(CoverageInputError, match="km from the origin"):
        plan_coverage(Field.from_lonlat(good), CAM, origin=far)


def test_without_a_home_the_assumed_origin_is_noted() -> None:
    path = plan_coverage(Field.from_lonlat(ll(FIELD)), CAM)
    assert any("no origin/home given" in n for n in path.notes)


# -- strips, tiny fields -------------------------------------------------------------------------
def test_strip_narrower_than_a_footprint_is_one_centre_lane() -> None:
    strip = [(0.0, 0.0), (400.0, 0.0), (400.0, 20.0), (0.0, 20.0)]
    path = plan_coverage(Field.from_lonlat(ll(strip)), CAM, origin=HOME)
    assert path.n_lanes == 1
    lane = path.waypoints_ned[np.r_[path.segment_is_lane, False] | np.r_[False, path.segment_is_lane]]
    np.testing.assert_allclose(lane[:, 0], 10.0, atol=1e-6)  # north = centre line
    assert share(frames_at_captures(path), Polygon(strip)) > 0.995


def test_tiny_field_is_one_capture_point() -> None:
    tiny = [(50.0, 50.0), (65.0, 50.0), (65.0, 62.0), (50.0, 62.0)]
    path = plan_coverage(Field.from_lonlat(ll(tiny)), CAM, origin=HOME)
    assert len(path.captures_en) == 1
    np.testing.assert_allclose(path.captures_en[0], [57.5, 56.0], atol=2e-3)  # mm grid
    assert share(frames_at_captures(path), Polygon(tiny)) == pytest.approx(1.0)
    assert np.any(np.all(np.isclose(path.waypoints_ned[:, :2], [56.0, 57.5]), axis=1))  # flown to it


# -- concave shapes and convex bound --------------------------------------------------------------
U_SHAPE = [(0, 0), (300, 0), (300, 250), (200, 250), (200, 80), (100, 80), (100, 250), (0, 250)]
COMB = [(0, 0), (400, 0), (400, 300), (330, 300), (330, 60), (240, 60), (240, 300), (160, 300),
        (160, 60), (70, 60), (70, 300), (0, 300)]


@pytest.mark.parametrize("shape", [U_SHAPE, COMB], ids=["U", "comb"])
@pytest.mark.parametrize("mode", ["global", "per-cell"])
def test_concave_lanes_stay_off_the_gaps(shape: list[tuple[float, float]], mode: str) -> None:
    truth = Polygon(shape)
    path = plan_coverage(Field.from_lonlat(ll(shape)), CAM, origin=HOME, heading_mode=mode)  # type: ignore[arg-type]
    outside = box(*truth.bounds).buffer(50.0).difference(truth)
    over_gap = lane_length_inside(path, outside)
    assert over_gap / path.length_m <= 0.05
    assert share(frames_at_captures(path), truth) > 0.995
    assert path.stats["lane_over_gap_share"] == pytest.approx(over_gap / path.length_m, abs=1e-6)


@pytest.mark.parametrize(
    "shape",
    [
        [(0, 0), (250, 0), (250, 200), (0, 200)],  # 5 ha rectangle
        [(0, 0), (250, 120), (130, 370), (-120, 250)],  # 9 ha, rotated
        [(0, 0), (400, 0), (200, 300)],  # 6 ha triangle
        [(0, 0), (300, -40), (420, 150), (260, 330), (-30, 260)],  # 11 ha pentagon
    ],
    ids=["rect", "rotated", "triangle", "pentagon"],
)
@pytest.mark.parametrize("turn", ["arc", "corner"])
def test_convex_fields_are_within_125_percent_of_the_area_swath_bound(shape: list[tuple[float, float]], turn: str) -> None:
    truth = Polygon(shape)
    assert truth.area >= 50_000.0
    path = plan_coverage(Field.from_lonlat(ll(shape)), CAM, origin=HOME, turn=turn)  # type: ignore[arg-type]
    bound = truth.area / CAM.lane_spacing_m
    wp = path.waypoints_ned
    lanes = np.nonzero(path.segment_is_lane)[0]
    survey = float(np.sum(np.linalg.norm(np.diff(wp[lanes[0] : lanes[-1] + 2], axis=0), axis=1)))
    assert survey / bound <= 1.25
    assert share(frames_at_captures(path), truth) > 0.995


# -- obstacles and no-fly polygons ----------------------------------------------------------------
def test_path_keeps_clear_of_poles_and_no_fly_polygons() -> None:
    pole_en = (150.0, 100.0)
    plon, plat = ll([pole_en])[0]
    barn = [(40.0, 150.0), (90.0, 150.0), (90.0, 190.0), (40.0, 190.0)]
    excl = Field.from_lonlat(ll(barn))
    path = plan_coverage(
        Field.from_lonlat(ll(FIELD)), CAM, origin=HOME,
        obstacles=[PointObstacle(plat, plon, radius_m=2.0)], exclusions=[excl], obstacle_margin_m=5.0,
        turn="corner",
    )
    line = LineString(path.waypoints_ned[:, [1, 0]])
    assert line.distance(Point(pole_en)) >= 7.0 - 0.05
    assert line.distance(Polygon(barn)) >= 5.0 - 0.05
    truth = Polygon(FIELD).difference(Polygon(barn))
    assert share(frames_at_captures(path), truth) > 0.97  # the margins are seen from outside


def test_transit_is_routed_around_a_no_fly_polygon_between_home_and_field() -> None:
    wall = [(-40.0, -250.0), (40.0, -250.0), (40.0, -150.0), (-40.0, -150.0)]
    home_south = LocalTangentPlane(*HOME.from_enu(np.array([[0.0, -400.0, 0.0]]))[0:2], 0.0)
    home = (float(np.asarray(home_south.origin_lat_deg)), float(np.asarray(home_south.origin_lon_deg)))
    path = plan_coverage(Field.from_lonlat(ll(FIELD)), CAM, origin=home, exclusions=[Field.from_lonlat(ll(wall))],
                         obstacle_margin_m=5.0)
    # Back in HOME's frame: the whole path keeps 5 m from the wall.
    lat, lon, _ = path.waypoints_wgs84()
    en = HOME.to_enu(lat, lon, 0.0)[:, :2]
    assert LineString(en).distance(Polygon(wall)) >= 5.0 - 0.05


# -- work bounds ------------------------------------------------------------------------------------
def test_extreme_overlap_and_altitude_are_bounded() -> None:
    field = Field.from_lonlat(ll(FIELD))
    with pytest.raises(CoverageInputError, match=r"beyond the limits.*lanes"):
        plan_coverage(field, Camera(0.001), origin=HOME)
    with pytest.raises(CoverageInputError, match="beyond the limits"):
        plan_coverage(field, Camera(40.0, overlap=0.9999999), origin=HOME)
    warned = plan_coverage(field, Camera(40.0, overlap=0.99), origin=HOME, lane_heading_deg=90.0)
    assert any("large plan" in w and "lanes" in w for w in warned.warnings)


# -- the building blocks against brute force --------------------------------------------------------
def test_held_karp_order_matches_brute_force() -> None:
    """order_cells' dynamic programme against every order and every way of flying each cell
    (5 cells x 4 ways: 120 orders x 1,024 way choices), enumerated with numpy."""
    rng = np.random.default_rng(7)
    n, n_ways = 5, 4
    ways_all = np.array(list(itertools.product(range(n_ways), repeat=n)))  # (1024, n)
    for _ in range(5):
        entries = rng.uniform(-200, 200, (n, n_ways, 2))
        exits = rng.uniform(-200, 200, (n, n_ways, 2))
        home = np.zeros(2)
        order, ways, cost = order_cells(entries, exits, home, home)
        best = math.inf
        for perm in itertools.permutations(range(n)):
            p = np.array(perm)
            ent = entries[p[None, :], ways_all]  # (1024, n, 2): entry of the k-th cell flown
            ext = exits[p[None, :], ways_all]
            c = np.hypot(*(ent[:, 0] - home).T) + np.hypot(*(ext[:, -1] - home).T)
            c += np.hypot(*(ent[:, 1:] - ext[:, :-1]).transpose(2, 0, 1)).sum(axis=1)
            best = min(best, float(c.min()))
        assert cost == pytest.approx(best, rel=1e-12)
        got = float(np.hypot(*(entries[order[0], ways[0]]))) + float(np.hypot(*(exits[order[-1], ways[-1]])))
        got += sum(float(np.hypot(*(entries[order[k + 1], ways[k + 1]] - exits[order[k], ways[k]]))) for k in range(n - 1))
        assert got == pytest.approx(best, rel=1e-12)


def test_cells_partition_the_region_and_are_monotone() -> None:
    region = Polygon(COMB).difference(Point(30, 30).buffer(12)).union(box(500, 0, 600, 80))
    cells = boustrophedon_cells(region)
    assert sum(c.area for c in cells) == pytest.approx(region.area, rel=1e-6)
    assert shapely.union_all(cells).symmetric_difference(region).area < 1e-6
    for c in cells:
        x0, y0, x1, y1 = c.bounds
        for y in np.linspace(y0, y1, 23)[1:-1]:
            cut = c.intersection(LineString([(x0 - 1, y), (x1 + 1, y)]))
            assert len(getattr(cut, "geoms", [cut])) == 1  # one interval: no lane over a gap
    assert len(cells) >= 6  # four prongs' worth of splits, the hole and the second part


def test_plan_geojson_round_trip_keeps_captures_cells_and_parcels(tmp_path: Path) -> None:
    gj = {"type": "MultiPolygon", "coordinates": [[closed(FIELD), closed(POND)], [closed(PARCEL_B)]]}
    path = plan_coverage(Field.from_geojson(gj), CAM, origin=HOME)
    back = CoveragePath.from_geojson(json.loads(json.dumps(path.to_geojson())))
    np.testing.assert_allclose(back.captures_en, path.captures_en, atol=1e-4)
    assert len(back.cells_en) == len(path.cells_en) and len(back.parcels_en) == 2
    assert back.field_en.area == pytest.approx(path.field_en.area, rel=1e-6)
