"""CoveragePath GeoJSON writer and reader, ``with_altitudes`` and the turn speed limit.

The paths are built by hand (no planner run): known NED waypoints, (east, north) polygons and
captures about an origin 2000 m above the ellipsoid. Positions are checked against an
independent WGS84 <-> ENU conversion written here with pyproj's geodetic -> ECEF transform
and the textbook ENU rotation; a hand-written path document checks the reader's documented
defaults (an absent property gives NaN / 0 / "corner" / "distance" / empty) and its errors.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pyproj
import pytest
import shapely
from shapely import GeometryCollection, LineString, MultiPolygon, Polygon, box

from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.errors import BambiValueError
from bambi_fw.coverage.planner import CoveragePath, with_altitudes
from bambi_fw.geo import LocalTangentPlane

LAT0, LON0, H0 = 46.45, 11.49, 2000.0
_ECEF = pyproj.Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)


def _rot() -> np.ndarray:
    p, l = math.radians(LAT0), math.radians(LON0)
    return np.array([
        [-math.sin(l), math.cos(l), 0.0],
        [-math.sin(p) * math.cos(l), -math.sin(p) * math.sin(l), math.cos(p)],
        [math.cos(p) * math.cos(l), math.cos(p) * math.sin(l), math.sin(p)],
    ])


def enu_ref(lat: np.ndarray, lon: np.ndarray, h: np.ndarray | float) -> np.ndarray:
    x, y, z = _ECEF.transform(np.asarray(lon, float), np.asarray(lat, float), np.broadcast_to(h, np.shape(lat)).astype(float))
    x0, y0, z0 = _ECEF.transform(LON0, LAT0, H0)
    d = np.column_stack([np.atleast_1d(x) - x0, np.atleast_1d(y) - y0, np.atleast_1d(z) - z0])
    return d @ _rot().T


def lla_ref(enu: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x0, y0, z0 = _ECEF.transform(LON0, LAT0, H0)
    ecef = np.asarray(enu, float) @ _rot() + [x0, y0, z0]
    lon, lat, h = _ECEF.transform(ecef[:, 0], ecef[:, 1], ecef[:, 2], direction="INVERSE")
    return np.asarray(lat), np.asarray(lon), np.asarray(h)


def ll_of_en(en: list[tuple[float, float]] | np.ndarray) -> list[list[float]]:
    """(east, north) at the origin's height -> [lon, lat] positions."""
    en = np.asarray(en, float)
    lat, lon, _ = lla_ref(np.column_stack([en, np.zeros(len(en))]))
    return np.column_stack([lon, lat]).tolist()


def en_of_ll(ring: list[list[float]]) -> np.ndarray:
    r = np.asarray(ring, float)
    return enu_ref(r[:, 1], r[:, 0], H0)[:, :2]


ORIGIN = LocalTangentPlane(LAT0, LON0, H0)
NED = np.array([[0.0, 0.0, -40.0], [100.0, 0.0, -40.0], [100.0, 30.0, -45.0], [0.0, 30.0, -45.0]])
FIELD = Polygon([(-10, -10), (40, -10), (40, 110), (-10, 110)], [[(10, 40), (20, 40), (20, 50), (10, 50)]])
PARCEL_A = box(-10, -10, 15, 110)
PARCEL_B = box(15, -10, 40, 110)
CELLS = (box(-10, -10, 15, 110), box(15, -10, 40, 110))
NOFLY = box(50, 50, 60, 60)
CAPS = np.array([[0.0, 0.0], [0.0, 50.0], [30.0, 100.0]])


def make_path(**over: object) -> CoveragePath:
    kw: dict[str, object] = dict(
        waypoints_ned=NED.copy(),
        altitude_agl_m=np.array([40.0, 40.0, 42.0, 42.0]),
        segment_is_lane=np.array([True, False, True]),
        origin=ORIGIN,
        field_en=FIELD,
        lane_heading_deg=0.0,
        lane_spacing_m=30.0,
        swath_width_m=37.5,
        footprint_length_m=30.25,
        n_lanes=2,
        coverage_share=0.97,
        turn="arc",
        turn_radius_m=15.0,
        captures_en=CAPS.copy(),
        capture_heading_deg=np.array([0.0, 0.0, 180.0]),
        trigger="hover",
        trigger_distance_m=24.5,
        terrain_m=np.array([0.0, 0.0, 3.0, 3.0]),
        parcels_en=(PARCEL_A, PARCEL_B),
        parcel_names=("A", "B"),
        cells_en=CELLS,
        cell_heading_deg=(0.0, 90.0),
        nofly_en=NOFLY,
        coverage_per_parcel=(0.9, 1.0),
        stats={"path_length_m": 230.4, "n_cells": 2.0},
        warnings=("check the barn",),
        notes=("origin given",),
    )
    kw.update(over)
    return CoveragePath(**kw)  # type: ignore[arg-type]


def same_area(a: shapely.Geometry, b: shapely.Geometry, tol_m2: float = 1e-3) -> bool:
    return a.symmetric_difference(b).area < tol_m2


# == writer ========================================================================================
def test_path_line_is_lon_lat_ellipsoidal_height_of_each_waypoint() -> None:
    gj = make_path().to_geojson()
    assert gj["type"] == "FeatureCollection"
    f0 = gj["features"][0]
    assert f0["properties"]["kind"] == "coverage_path" and f0["geometry"]["type"] == "LineString"
    enu = np.column_stack([NED[:, 1], NED[:, 0], -NED[:, 2]])
    lat, lon, h = lla_ref(enu)
    got = np.asarray(f0["geometry"]["coordinates"])
    np.testing.assert_allclose(got[:, 0], lon, atol=1e-10)
    np.testing.assert_allclose(got[:, 1], lat, atol=1e-10)
    np.testing.assert_allclose(got[:, 2], h, atol=1e-4)
    np.testing.assert_allclose(got[:, 2], H0 + np.array([40, 40, 45, 45]), atol=0.01)  # flat-earth sanity


def test_path_properties_carry_every_plan_figure() -> None:
    p = make_path().to_geojson()["features"][0]["properties"]
    assert p["origin_lat_deg"] == LAT0 and p["origin_lon_deg"] == LON0 and p["origin_alt_m"] == H0
    assert p["altitude_agl_m"] == [40.0, 40.0, 42.0, 42.0]
    assert p["terrain_m"] == [0.0, 0.0, 3.0, 3.0]
    assert p["segment_is_lane"] == [True, False, True]
    assert p["turn"] == "arc" and p["turn_radius_m"] == 15.0
    assert p["trigger"] == "hover" and p["trigger_distance_m"] == 24.5
    assert (p["lane_heading_deg"], p["lane_spacing_m"], p["swath_width_m"], p["footprint_length_m"]) == (0.0, 30.0, 37.5, 30.25)
    assert p["n_lanes"] == 2 and p["coverage_share"] == 0.97 and p["coverage_per_parcel"] == [0.9, 1.0]
    assert p["length_m"] == pytest.approx(100.0 + math.hypot(30.0, 5.0) + 100.0, abs=1e-9)
    assert p["stats"] == {"path_length_m": 230.4, "n_cells": 2.0}
    assert p["warnings"] == ["check the barn"] and p["notes"] == ["origin given"]


def test_corner_path_without_terrain_writes_nulls_and_is_strict_json() -> None:
    path = make_path(turn="corner", turn_radius_m=float("nan"), terrain_m=None)
    text = json.dumps(path.to_geojson(), allow_nan=False)  # no NaN leaks into the file
    p = json.loads(text)["features"][0]["properties"]
    assert p["turn_radius_m"] is None
    assert p["terrain_m"] is None


def test_feature_kinds_and_polygons_are_written_in_lon_lat() -> None:
    feats = make_path().to_geojson()["features"]
    kinds = [f["properties"]["kind"] for f in feats]
    assert kinds == ["coverage_path", "field", "captures", "parcel", "parcel", "cell", "cell", "nofly"]
    by = {k: [f for f in feats if f["properties"]["kind"] == k] for k in kinds}
    # field: one polygon, outer ring and one hole, each closed, (lon, lat) pairs
    fld = by["field"][0]["geometry"]
    assert fld["type"] == "MultiPolygon" and len(fld["coordinates"]) == 1 and len(fld["coordinates"][0]) == 2
    outer, hole = fld["coordinates"][0]
    assert Polygon(en_of_ll(outer), [en_of_ll(hole)]).symmetric_difference(FIELD).area < 1e-3
    np.testing.assert_allclose(outer[0], ll_of_en([(-10, -10)])[0], atol=1e-11)
    assert all(len(pt) == 2 for ring in fld["coordinates"][0] for pt in ring)
    # captures
    cap = by["captures"][0]
    assert cap["geometry"]["type"] == "MultiPoint"
    np.testing.assert_allclose(cap["geometry"]["coordinates"], ll_of_en(CAPS), atol=1e-11)
    assert cap["properties"]["heading_deg"] == [0.0, 0.0, 180.0]
    # parcels, cells, no-fly
    assert [f["properties"]["name"] for f in by["parcel"]] == ["A", "B"]
    for f, g in zip(by["parcel"], (PARCEL_A, PARCEL_B)):
        assert same_area(Polygon(en_of_ll(f["geometry"]["coordinates"][0][0])), g)
    assert [f["properties"]["heading_deg"] for f in by["cell"]] == [0.0, 90.0]
    for f, g in zip(by["cell"], CELLS):
        assert same_area(Polygon(en_of_ll(f["geometry"]["coordinates"][0][0])), g)
    assert same_area(Polygon(en_of_ll(by["nofly"][0]["geometry"]["coordinates"][0][0])), NOFLY)


def test_empty_no_fly_area_writes_no_nofly_feature() -> None:
    feats = make_path(nofly_en=Polygon()).to_geojson()["features"]
    assert "nofly" not in [f["properties"]["kind"] for f in feats]


def test_only_polygons_of_a_mixed_geometry_are_written() -> None:
    # A difference can leave slivers as lines; only area is a no-fly polygon.
    mixed = GeometryCollection([NOFLY, LineString([(0, 0), (5, 5)]), Polygon()])
    feats = make_path(nofly_en=mixed).to_geojson()["features"]
    nf = [f for f in feats if f["properties"]["kind"] == "nofly"][0]["geometry"]
    assert len(nf["coordinates"]) == 1
    assert same_area(Polygon(en_of_ll(nf["coordinates"][0][0])), NOFLY)


def test_polygon_heights_are_dropped_from_the_written_rings() -> None:
    draped = Polygon([(-10, -10, 3.0), (40, -10, 4.0), (40, 110, 5.0), (-10, 110, 6.0)])
    fld = make_path(field_en=draped).to_geojson()["features"][1]["geometry"]
    ring = fld["coordinates"][0][0]
    assert all(len(pt) == 2 for pt in ring)
    np.testing.assert_allclose(ring, ll_of_en([(-10, -10), (40, -10), (40, 110), (-10, 110), (-10, -10)]), atol=1e-11)


# == round trip ====================================================================================
def test_written_path_reads_back_identically() -> None:
    path = make_path()
    back = CoveragePath.from_geojson(json.loads(json.dumps(path.to_geojson())))
    assert back.origin.origin == (LAT0, LON0, H0)
    np.testing.assert_allclose(back.waypoints_ned, NED, atol=1e-6)
    np.testing.assert_array_equal(back.altitude_agl_m, [40.0, 40.0, 42.0, 42.0])
    np.testing.assert_array_equal(back.terrain_m, [0.0, 0.0, 3.0, 3.0])
    assert back.terrain_m.dtype == np.float64
    assert back.segment_is_lane.dtype == bool
    np.testing.assert_array_equal(back.segment_is_lane, [True, False, True])
    assert same_area(back.field_en, FIELD) and len(back.field_en.interiors) == 1
    assert (back.lane_heading_deg, back.lane_spacing_m, back.swath_width_m, back.footprint_length_m) == (0.0, 30.0, 37.5, 30.25)
    assert back.n_lanes == 2 and back.coverage_share == 0.97
    assert back.turn == "arc" and back.turn_radius_m == 15.0
    assert back.trigger == "hover" and back.trigger_distance_m == 24.5
    np.testing.assert_allclose(back.captures_en, CAPS, atol=1e-6)
    np.testing.assert_array_equal(back.capture_heading_deg, [0.0, 0.0, 180.0])
    assert back.parcel_names == ("A", "B")
    assert len(back.parcels_en) == 2
    assert all(same_area(a, b) for a, b in zip(back.parcels_en, (PARCEL_A, PARCEL_B)))
    assert len(back.cells_en) == 2 and all(same_area(a, b) for a, b in zip(back.cells_en, CELLS))
    assert back.cell_heading_deg == (0.0, 90.0)
    assert same_area(back.nofly_en, NOFLY) and not back.nofly_en.is_empty
    assert back.coverage_per_parcel == (0.9, 1.0)
    assert back.stats == {"path_length_m": 230.4, "n_cells": 2.0}
    assert back.warnings == ("check the barn",) and back.notes == ("origin given",)
    assert back.length_m == pytest.approx(path.length_m, abs=1e-6)
    assert back.lane_length_m == pytest.approx(200.0, abs=1e-6)


def test_corner_path_reads_back_with_nan_radius_and_no_terrain() -> None:
    path = make_path(turn="corner", turn_radius_m=float("nan"), terrain_m=None, nofly_en=Polygon())
    back = CoveragePath.from_geojson(json.loads(json.dumps(path.to_geojson())))
    assert back.turn == "corner" and math.isnan(back.turn_radius_m)
    assert back.terrain_m is None
    assert back.nofly_en.is_empty


# == hand-written documents ========================================================================
def path_feature(coords: list, **props: object) -> dict:
    base = {"kind": "coverage_path", "origin_lat_deg": LAT0, "origin_lon_deg": LON0, "origin_alt_m": H0}
    base.update(props)
    return {"type": "Feature", "properties": base, "geometry": {"type": "LineString", "coordinates": coords}}


def line_coords(ned: np.ndarray) -> list[list[float]]:
    lat, lon, h = lla_ref(np.column_stack([ned[:, 1], ned[:, 0], -ned[:, 2]]))
    return np.column_stack([lon, lat, h]).tolist()


def test_minimal_document_gets_the_documented_defaults() -> None:
    ned = np.array([[0.0, 0.0, -40.0], [80.0, 0.0, -40.0], [80.0, 25.0, -40.0]])
    back = CoveragePath.from_geojson({"type": "FeatureCollection", "features": [path_feature(line_coords(ned))]})
    np.testing.assert_allclose(back.waypoints_ned, ned, atol=1e-6)
    np.testing.assert_allclose(back.altitude_agl_m, [40.0, 40.0, 40.0], atol=1e-6)  # height above the origin
    assert back.altitude_agl_m.dtype == np.float64
    np.testing.assert_array_equal(back.segment_is_lane, [True, True])
    assert back.segment_is_lane.dtype == bool
    for v in (back.lane_heading_deg, back.lane_spacing_m, back.swath_width_m, back.footprint_length_m,
              back.coverage_share, back.trigger_distance_m, back.turn_radius_m):
        assert isinstance(v, float) and math.isnan(v)
    assert back.n_lanes == 0 and back.turn == "corner" and back.trigger == "distance"
    assert back.terrain_m is None
    assert back.captures_en.shape == (0, 2) and back.capture_heading_deg.shape == (0,)
    assert isinstance(back.field_en, (Polygon, MultiPolygon)) and back.field_en.is_empty
    assert back.parcels_en == () and back.parcel_names == () and back.cells_en == () and back.cell_heading_deg == ()
    assert isinstance(back.nofly_en, Polygon) and back.nofly_en.is_empty
    assert back.coverage_per_parcel == () and back.stats == {} and back.warnings == () and back.notes == ()


def test_hand_written_polygons_and_captures_are_read_in_east_north() -> None:
    square = [(0.0, 0.0), (200.0, 0.0), (200.0, 300.0), (0.0, 300.0), (0.0, 0.0)]
    other = [(300.0, 0.0), (400.0, 0.0), (400.0, 100.0), (300.0, 0.0)]
    ll_sq, ll_other = ll_of_en(square), ll_of_en(other)
    caps = [(10.0, 20.0), (150.0, 280.0)]
    ned = np.array([[0.0, 0.0, -40.0], [300.0, 200.0, -40.0]])
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"kind": "field"}, "geometry": {"type": "Polygon", "coordinates": [ll_sq]}},
        path_feature(line_coords(ned), segment_is_lane=[False]),
        {"type": "Feature", "properties": {"kind": "captures", "heading_deg": [0, 45]},
         "geometry": {"type": "MultiPoint", "coordinates": ll_of_en(caps)}},
        {"type": "Feature", "properties": {"kind": "parcel"}, "geometry": {"type": "MultiPolygon", "coordinates": [[ll_sq], [ll_other]]}},
        {"type": "Feature", "properties": {"kind": "cell"}, "geometry": {"type": "Polygon", "coordinates": [ll_sq]}},
        {"type": "Feature", "properties": {"kind": "nofly"}, "geometry": {"type": "Polygon", "coordinates": [ll_other]}},
        {"type": "Feature", "properties": {"kind": "nofly"}, "geometry": {"type": "Polygon", "coordinates": [ll_sq]}},
    ]}
    back = CoveragePath.from_geojson(doc)
    assert not back.field_en.has_z
    np.testing.assert_allclose(np.asarray(back.field_en.exterior.coords), square, atol=1e-6)
    np.testing.assert_array_equal(back.segment_is_lane, [False])
    np.testing.assert_allclose(back.captures_en, caps, atol=1e-6)
    assert back.capture_heading_deg.dtype == np.float64
    np.testing.assert_array_equal(back.capture_heading_deg, [0.0, 45.0])
    assert back.parcel_names == ("",)
    assert back.parcels_en[0].area == pytest.approx(200 * 300 + 100 * 100 / 2, abs=1e-3)
    assert back.cell_heading_deg == (0.0,)  # an absent cell heading reads as 0
    np.testing.assert_allclose(np.asarray(back.cells_en[0].exterior.coords), square, atol=1e-6)
    assert same_area(back.nofly_en, Polygon(other))  # the first no-fly feature


def test_single_capture_point_is_read_as_one_position() -> None:
    ned = np.array([[0.0, 0.0, -40.0], [10.0, 0.0, -40.0]])
    cap = ll_of_en([(5.0, 7.0)])[0]
    doc = {"type": "FeatureCollection", "features": [
        path_feature(line_coords(ned)),
        {"type": "Feature", "properties": {"kind": "captures", "heading_deg": [90.0]},
         "geometry": {"type": "MultiPoint", "coordinates": [cap]}},
    ]}
    back = CoveragePath.from_geojson(doc)
    np.testing.assert_allclose(back.captures_en, [[5.0, 7.0]], atol=1e-6)


# == reader errors =================================================================================
@pytest.mark.parametrize("doc", [[], {"type": "FeatureCollection", "features": []}, {"type": "Feature"}, "path"],
                         ids=["list", "no-features", "feature", "string"])
def test_reader_refuses_what_is_not_a_plan_collection(doc: object) -> None:
    with pytest.raises(CoverageInputError, match=r"^path GeoJSON must be a FeatureCollection from 'bambi-fw plan'$"):
        CoveragePath.from_geojson(doc)  # type: ignore[arg-type]


def test_reader_refuses_a_collection_without_the_path_feature() -> None:
    doc = {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"kind": "field"}, "geometry": None},
                                                     {"type": "Feature", "properties": None, "geometry": None}]}
    with pytest.raises(CoverageInputError, match=r"^path GeoJSON has no feature with properties\.kind == 'coverage_path'; write it with 'bambi-fw plan'$"):
        CoveragePath.from_geojson(doc)


@pytest.mark.parametrize("missing", ["origin_lat_deg", "origin_lon_deg", "origin_alt_m"])
def test_reader_names_a_missing_origin_property(missing: str) -> None:
    f = path_feature([[LON0, LAT0, H0], [LON0, LAT0 + 1e-4, H0]])
    del f["properties"][missing]
    with pytest.raises(CoverageInputError, match=rf"^path GeoJSON properties lack '{missing}'$"):
        CoveragePath.from_geojson({"type": "FeatureCollection", "features": [f]})


@pytest.mark.parametrize(
    "coords",
    [[[LON0, LAT0, H0]], [[LON0, LAT0], [LON0, LAT0 + 1e-4]], [LON0, LAT0, H0], [[LON0, LAT0, H0, 1.0], [LON0, LAT0, H0, 1.0]]],
    ids=["one-point", "no-height", "flat-list", "four-values"],
)
def test_reader_refuses_a_path_line_that_is_not_lon_lat_alt(coords: list) -> None:
    doc = {"type": "FeatureCollection", "features": [path_feature(coords)]}
    with pytest.raises(CoverageInputError, match=r"^path LineString needs >= 2 \(lon, lat, alt\) coordinates$"):
        CoveragePath.from_geojson(doc)


def test_two_point_path_is_enough() -> None:
    ned = np.array([[0.0, 0.0, -30.0], [0.0, 50.0, -30.0]])
    back = CoveragePath.from_geojson({"type": "FeatureCollection", "features": [path_feature(line_coords(ned))]})
    np.testing.assert_allclose(back.waypoints_ned, ned, atol=1e-6)
    assert back.length_m == pytest.approx(50.0, abs=1e-6)


# == with_altitudes ================================================================================
def test_with_altitudes_sets_down_from_terrain_plus_agl_and_keeps_the_rest() -> None:
    path = make_path()
    out = with_altitudes(path, [1, 2, 3, 4], [40, 41, 42, 43])
    np.testing.assert_array_equal(out.waypoints_ned[:, :2], NED[:, :2])
    np.testing.assert_array_equal(out.waypoints_ned[:, 2], [-41.0, -43.0, -45.0, -47.0])
    assert out.altitude_agl_m.dtype == np.float64 and out.terrain_m.dtype == np.float64
    np.testing.assert_array_equal(out.altitude_agl_m, [40.0, 41.0, 42.0, 43.0])
    np.testing.assert_array_equal(out.terrain_m, [1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(out.segment_is_lane, [True, False, True])
    np.testing.assert_array_equal(out.captures_en, CAPS)
    assert out.parcel_names == ("A", "B") and out.origin is ORIGIN
    np.testing.assert_array_equal(path.waypoints_ned, NED)  # the input path is not changed


def test_with_altitudes_takes_new_east_north_waypoints_and_lane_flags() -> None:
    en = np.array([[5.0, 0.0], [5.0, 60.0], [25.0, 60.0]])  # (east, north)
    out = with_altitudes(make_path(), np.zeros(3), np.full(3, 35.0), waypoints_en=en,
                         segment_is_lane=np.array([True, False]))
    np.testing.assert_array_equal(out.waypoints_ned, [[0.0, 5.0, -35.0], [60.0, 5.0, -35.0], [60.0, 25.0, -35.0]])
    np.testing.assert_array_equal(out.segment_is_lane, [True, False])
    assert out.lane_length_m == pytest.approx(60.0)


# == turn speed ====================================================================================
def test_turn_speed_limit_is_sqrt_of_acceleration_times_radius() -> None:
    assert make_path(turn_radius_m=15.0).turn_speed_limit_m_s(2.4) == pytest.approx(6.0)
    assert make_path(turn="corner", turn_radius_m=float("nan")).turn_speed_limit_m_s(2.4) == 0.0


def test_empty_polygons_read_back_as_empty_polygons() -> None:
    path = make_path(field_en=Polygon(), cells_en=(Polygon(),), cell_heading_deg=(0.0,))
    doc = json.loads(json.dumps(path.to_geojson()))
    fld = [f for f in doc["features"] if f["properties"]["kind"] == "field"][0]
    assert fld["geometry"] == {"type": "MultiPolygon", "coordinates": []}
    back = CoveragePath.from_geojson(doc)
    assert isinstance(back.field_en, (Polygon, MultiPolygon)) and back.field_en.is_empty
    assert isinstance(back.cells_en[0], (Polygon, MultiPolygon)) and back.cells_en[0].is_empty


@pytest.mark.parametrize("where", ["path", "captures"])
def test_null_position_is_refused_as_a_bad_value(where: str) -> None:
    ned = np.array([[0.0, 0.0, -40.0], [10.0, 0.0, -40.0]])
    coords = line_coords(ned)
    caps = ll_of_en([(1.0, 2.0), (3.0, 4.0)])
    if where == "path":
        coords[1][1] = None
    else:
        caps[1][0] = None
    doc = {"type": "FeatureCollection", "features": [
        path_feature(coords),
        {"type": "Feature", "properties": {"kind": "captures"}, "geometry": {"type": "MultiPoint", "coordinates": caps}},
    ]}
    with pytest.raises(BambiValueError, match="contains NaN or inf"):
        CoveragePath.from_geojson(doc)


def test_captures_without_headings_read_as_no_headings() -> None:
    ned = np.array([[0.0, 0.0, -40.0], [10.0, 0.0, -40.0]])
    doc = {"type": "FeatureCollection", "features": [
        path_feature(line_coords(ned)),
        {"type": "Feature", "properties": {"kind": "captures"},
         "geometry": {"type": "MultiPoint", "coordinates": ll_of_en([(1.0, 2.0)])}},
    ]}
    back = CoveragePath.from_geojson(doc)
    np.testing.assert_allclose(back.captures_en, [[1.0, 2.0]], atol=1e-6)
    assert back.capture_heading_deg.shape == (0,) and back.capture_heading_deg.dtype == np.float64


def test_integer_json_values_read_as_float_heights_and_boolean_lane_flags() -> None:
    # Another tool may write 40 for 40.0 and 1/0 for true/false; the arrays keep their documented types.
    ned = np.array([[0.0, 0.0, -41.0], [100.0, 0.0, -41.0], [100.0, 30.0, -42.0]])
    doc = {"type": "FeatureCollection", "features": [
        path_feature(line_coords(ned), altitude_agl_m=[40, 40, 40], terrain_m=[1, 1, 2], segment_is_lane=[1, 0]),
    ]}
    back = CoveragePath.from_geojson(doc)
    assert back.altitude_agl_m.dtype == np.float64 and back.terrain_m.dtype == np.float64
    assert back.segment_is_lane.dtype == bool
    np.testing.assert_array_equal(back.segment_is_lane, [True, False])
    assert back.lane_length_m == pytest.approx(100.0, abs=1e-6)  # the first segment only


def test_default_lane_flags_and_heights_have_their_documented_types() -> None:
    ned = np.array([[0.0, 0.0, -40.0], [60.0, 0.0, -40.0]])
    back = CoveragePath.from_geojson({"type": "FeatureCollection", "features": [path_feature(line_coords(ned))]})
    assert back.segment_is_lane.dtype == bool and back.altitude_agl_m.dtype == np.float64
    assert back.lane_length_m == pytest.approx(60.0, abs=1e-6)
