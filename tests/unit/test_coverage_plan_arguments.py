"""plan_coverage's arguments: every option's range (the error names the option, the
boundary values are accepted), the defaults the docstring states, the origin forms, and the
checks on where the field lies (distance from home, span without a home, overlapping
parcels, no-fly areas covering everything).

Fields are built in (east, north) metres about an origin with the pyproj-based conversion of
tests/unit/test_coverage_path_geojson.py (the origin 2,000 m above the ellipsoid: a parcel
converted at the wrong height moves by centimetres, which the checks here see).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from bambi_fw.coverage import Camera, CoverageInputError, Field, PointObstacle, plan_coverage
from bambi_fw.geo import LocalTangentPlane
from tests.unit.test_coverage_path_geojson import H0, LAT0, LON0, en_of_ll, enu_ref, ll_of_en

HOME = LocalTangentPlane(LAT0, LON0, H0)
CAM = Camera(40.0)  #: about 33 m x 27 m footprint


def box_en(e0: float, n0: float, e1: float, n1: float) -> list[tuple[float, float]]:
    return [(e0, n0), (e1, n0), (e1, n1), (e0, n1)]


def field_en(*rings: list[tuple[float, float]], name: str = "") -> Field:
    """One parcel per ring, each given in (east, north) metres about HOME at HOME's height."""
    if len(rings) == 1:
        return Field.from_lonlat(ll_of_en(rings[0]), name=name)
    return Field.from_geojson({"type": "MultiPolygon", "coordinates": [[ll_of_en(r) + ll_of_en(r)[:1]] for r in rings]})


FIELD = field_en(box_en(10.0, 10.0, 210.0, 110.0))


@pytest.mark.parametrize("kw, name", [
    ({"heading_mode": "each"}, "heading_mode"),
    ({"trigger": "always"}, "trigger"),
    ({"turn": "loop"}, "turn"),
    ({"arc_step_deg": 0.0}, "arc_step_deg"),
    ({"arc_step_deg": -5.0}, "arc_step_deg"),
    ({"arc_step_deg": 90.5}, "arc_step_deg"),
    ({"arc_step_deg": math.nan}, "arc_step_deg"),
    ({"arc_step_deg": math.inf}, "arc_step_deg"),
    ({"lane_heading_deg": math.nan}, "lane_heading_deg"),
    ({"lane_heading_deg": -math.inf}, "lane_heading_deg"),
    ({"obstacle_margin_m": -0.1}, "obstacle_margin_m"),
    ({"obstacle_margin_m": 1000.5}, "obstacle_margin_m"),
    ({"obstacle_margin_m": math.nan}, "obstacle_margin_m"),
    ({"turnaround_m": 1000.5}, "turnaround_m"),
    ({"turnaround_m": -1.0}, "turnaround_m"),
    ({"turnaround_m": math.inf}, "turnaround_m"),
    ({"min_coverage": 1.01}, "min_coverage"),
    ({"min_coverage": -0.01}, "min_coverage"),
    ({"min_coverage": math.nan}, "min_coverage"),
])
def test_an_option_out_of_range_is_refused_by_name(kw: dict[str, Any], name: str) -> None:
    with pytest.raises(CoverageInputError, match=f"^{name}"):
        plan_coverage(FIELD, CAM, origin=HOME, **kw)


@pytest.mark.parametrize("kw", [
    {"arc_step_deg": 90.0}, {"arc_step_deg": 0.5}, {"obstacle_margin_m": 0.0}, {"obstacle_margin_m": 1000.0},
    {"turnaround_m": 1000.0}, {"min_coverage": 0.0}, {"min_coverage": 1.0}, {"heading_mode": "per-cell"},
    {"trigger": "hover"}, {"lane_heading_deg": -30.0},
])
def test_the_ends_of_every_range_are_accepted(kw: dict[str, Any]) -> None:
    assert plan_coverage(FIELD, CAM, origin=HOME, **kw).n_lanes >= 1


def test_defaults_are_the_documented_values() -> None:
    poles = [PointObstacle(*np.asarray(_ll((110.0, 60.0)))[::-1], radius_m=2.0)]
    # lanes north-south: seven semicircle turns, each a polyline of arc_step_deg steps
    implicit = plan_coverage(FIELD, CAM, origin=HOME, obstacles=poles, lane_heading_deg=0.0)
    explicit = plan_coverage(FIELD, CAM, origin=HOME, obstacles=poles, lane_heading_deg=0.0, arc_step_deg=15.0, obstacle_margin_m=5.0,
                             turnaround_m=0.0, trigger="distance", heading_mode="global", min_coverage=0.995,
                             turn="arc", transit=True)
    np.testing.assert_array_equal(implicit.waypoints_ned, explicit.waypoints_ned)
    np.testing.assert_array_equal(implicit.captures_en, explicit.captures_en)
    # and they matter: another arc step or margin gives another path
    assert implicit.n_lanes >= 6
    other_step = plan_coverage(FIELD, CAM, origin=HOME, obstacles=poles, lane_heading_deg=0.0, arc_step_deg=20.0)
    assert len(other_step.waypoints_ned) < len(implicit.waypoints_ned)  # 9 steps a turn, not 12
    wider = plan_coverage(FIELD, CAM, origin=HOME, obstacles=poles, lane_heading_deg=0.0, obstacle_margin_m=6.0)
    assert wider.nofly_en.area > implicit.nofly_en.area


def _ll(en: tuple[float, float]) -> tuple[float, float]:
    lon, lat = ll_of_en([en])[0]
    return lon, lat


def test_the_field_is_converted_at_the_origins_height() -> None:
    path = plan_coverage(FIELD, CAM, origin=HOME)
    ring = np.asarray(path.parcels_en[0].exterior.coords)
    assert ring.shape[1] == 2  # (east, north), no third column
    ll = np.asarray(FIELD.parcels[0].exterior_deg)
    ref = enu_ref(ll[:, 1], ll[:, 0], H0)[:, :2]
    assert min(np.min(np.linalg.norm(ring[:, None, :] - ref[None, :, :], axis=2), axis=1)) < 1e-4
    np.testing.assert_allclose(np.sort(ring[:-1], axis=0), np.sort(ref, axis=0), atol=1e-4)


# ---- the origin ------------------------------------------------------------------------------
def test_origin_forms_give_the_same_frame() -> None:
    by_ltp = plan_coverage(FIELD, CAM, origin=HOME)
    by_tuple = plan_coverage(FIELD, CAM, origin=(LAT0, LON0, H0))
    np.testing.assert_allclose(by_tuple.waypoints_ned, by_ltp.waypoints_ned, atol=1e-9)
    assert by_tuple.origin.origin == HOME.origin
    at_zero = plan_coverage(FIELD, CAM, origin=[LAT0, LON0])
    assert at_zero.origin.origin == (LAT0, LON0, 0.0)
    assert not [n for n in by_ltp.notes + by_tuple.notes + at_zero.notes if "no origin" in n]


def test_without_an_origin_the_centroid_at_height_0_is_used_and_said() -> None:
    path = plan_coverage(FIELD, CAM)
    lat, lon = FIELD.centroid_lat_lon_deg
    assert path.origin.origin == (lat, lon, 0.0)
    assert [n for n in path.notes if n.startswith(f"no origin/home given: the field centroid {lat:.6f}N {lon:.6f}E")]


@pytest.mark.parametrize("origin, word", [((LAT0,), "got 1 numbers"), ((LAT0, LON0, 0.0, 1.0), "got 4 numbers"),
                                          (("north", LON0), "numbers"), (5.0, "numbers")])
def test_a_malformed_origin_is_refused(origin: Any, word: str) -> None:
    with pytest.raises(CoverageInputError, match=f"^origin must be.*{word}"):
        plan_coverage(FIELD, CAM, origin=origin)


# ---- where the field lies --------------------------------------------------------------------
def test_the_start_distance_limit_is_measured_to_the_nearest_point_of_the_field() -> None:
    near = field_en(box_en(1999.0, -50.0, 2100.0, 50.0))
    far = field_en(box_en(2000.6, -50.0, 2100.0, 50.0))
    north = field_en(box_en(-50.0, 2000.6, 50.0, 2100.0))
    assert plan_coverage(near, CAM, origin=HOME).n_lanes >= 1
    for f in (far, north):
        with pytest.raises(CoverageInputError, match=r"is 2\.0 km from the origin/home .*max_start_distance_m=2000 m"):
            plan_coverage(f, CAM, origin=HOME)
    assert plan_coverage(far, CAM, origin=HOME, max_start_distance_m=2001.0).n_lanes >= 1
    with pytest.raises(CoverageInputError, match=r"is 3\.0 km .*max_start_distance_m=500 m\)\. Give the take-off"):
        plan_coverage(field_en(box_en(2951.0, 0.0, 3100.0, 80.0)), CAM, origin=HOME, max_start_distance_m=500.0)


@pytest.mark.parametrize("toward, dist_m, swapped", [("west", 10.0, True), ("west", 1999.5, True),
                                                     ("west", 2000.5, False), ("south", 1999.5, True),
                                                     ("south", 2000.5, False)])
def test_a_field_with_swapped_coordinates_is_said_to_look_swapped(toward: str, dist_m: float, swapped: bool) -> None:
    """Read as (lat, lon) the field would lie dist_m west or south of home: within the start
    limit the error says the columns look swapped, beyond it only where the field is."""
    en = (box_en(-dist_m - 200.0, 10.0, -dist_m, 110.0) if toward == "west"
          else box_en(10.0, -dist_m - 100.0, 210.0, -dist_m))
    ring = [[lat, lon] for lon, lat in ll_of_en(en)]
    with pytest.raises(CoverageInputError, match="km from the origin/home") as ei:
        plan_coverage(Field.from_lonlat(ring), CAM, origin=HOME)
    assert ("look swapped" in str(ei.value)) is swapped
    assert ("Give the take-off point as origin" in str(ei.value)) is not swapped


def test_a_field_spanning_more_than_20_km_is_refused_only_without_a_home() -> None:
    long_strip = field_en(box_en(0.0, 0.0, 20_100.0, 30.0))
    with pytest.raises(CoverageInputError, match="spans more than 20 km"):
        plan_coverage(long_strip, Camera(120.0))
    tall_strip = field_en(box_en(0.0, 0.0, 30.0, 20_100.0))
    with pytest.raises(CoverageInputError, match="spans more than 20 km"):
        plan_coverage(tall_strip, Camera(120.0))
    # with a home given, the distance to it is the check (the strip starts next to it)
    assert plan_coverage(long_strip, Camera(120.0), origin=HOME, transit=False).n_lanes >= 1
    # 0.5 m beyond: the strip's length set in the frame the planner measures it in (the
    # centroid's tangent plane at height 0, not HOME's at 2,000 m: 6 m shorter there)
    length = 20_000.5
    for _ in range(3):
        strip = field_en(box_en(0.0, 0.0, length, 30.0))
        lat, lon = strip.centroid_lat_lon_deg
        x0, _, x1, _ = strip.polygon_en(LocalTangentPlane(lat, lon, 0.0)).bounds
        length *= 20_000.5 / (x1 - x0)
    assert x1 - x0 == pytest.approx(20_000.5, abs=0.05)
    with pytest.raises(CoverageInputError, match="spans more than 20 km"):
        plan_coverage(strip, Camera(120.0))
    # 19.9 km without a home: planned
    assert plan_coverage(field_en(box_en(0.0, 0.0, 19_900.0, 30.0)), Camera(120.0)).n_lanes >= 1


def test_overlapping_parcels_are_noted_and_their_union_surveyed() -> None:
    two = field_en(box_en(0.0, 0.0, 100.0, 100.0), box_en(50.0, 0.0, 150.0, 100.0))
    path = plan_coverage(two, CAM, origin=HOME)
    assert "parcels overlap; their union is surveyed" in path.notes
    assert path.field_en.area == pytest.approx(150.0 * 100.0, rel=1e-5)
    sliver = field_en(box_en(0.0, 0.0, 100.0, 100.0), box_en(99.995, 0.0, 200.0, 100.0))  # 0.5 m^2 in common
    assert "parcels overlap; their union is surveyed" in plan_coverage(sliver, CAM, origin=HOME).notes
    apart = field_en(box_en(0.0, 0.0, 100.0, 100.0), box_en(100.0, 0.0, 200.0, 100.0))  # touching only
    assert "parcels overlap; their union is surveyed" not in plan_coverage(apart, CAM, origin=HOME).notes


def test_unnamed_parcels_are_numbered_from_1() -> None:
    a = field_en(box_en(0.0, 0.0, 100.0, 100.0)).parcels[0]
    b = field_en(box_en(300.0, 0.0, 400.0, 100.0), name="Wiese").parcels[0]
    assert (a.name, b.name) == ("", "Wiese")
    two = Field(parcels=(a, b), name="")
    assert list(plan_coverage(two, CAM, origin=HOME).parcel_names) == ["parcel 1", "Wiese"]


def test_no_fly_polygons_covering_the_field_leave_nothing_to_survey() -> None:
    cover = field_en(box_en(0.0, 0.0, 220.0, 120.0))
    with pytest.raises(CoverageInputError, match="^nothing to survey"):
        plan_coverage(FIELD, CAM, origin=HOME, exclusions=[cover])
    # a strip 8 mm wide (0.8 m^2) left is still surveyed
    most = field_en(box_en(0.0, 0.0, 209.992, 120.0))
    path = plan_coverage(FIELD, CAM, origin=HOME, exclusions=[most], obstacle_margin_m=0.0)
    assert path.field_en.area == pytest.approx(0.008 * 100.0, rel=0.05) and path.n_lanes >= 1


def test_a_field_exactly_at_the_start_limit_is_accepted() -> None:
    """The limit is inclusive: max_start_distance_m set to the field's own distance (the
    same float the planner computes) plans; a hair less refuses."""
    from shapely import Point

    far = field_en(box_en(1500.0, -50.0, 1700.0, 50.0))
    d = float(far.polygon_en(HOME).distance(Point(0.0, 0.0)))
    assert d == pytest.approx(1500.0, abs=1e-3)
    assert plan_coverage(far, CAM, origin=HOME, max_start_distance_m=d).n_lanes >= 1
    with pytest.raises(CoverageInputError, match="km from the origin/home"):
        plan_coverage(far, CAM, origin=HOME, max_start_distance_m=math.nextafter(d, 0.0))
    # the swapped reading is measured with the same inclusive limit
    ring = [[lat, lon] for lon, lat in ll_of_en(box_en(-1700.0, 10.0, -1500.0, 110.0))]
    swapped = Field.from_lonlat(ring)
    d_sw = float(swapped.swapped().polygon_en(HOME).distance(Point(0.0, 0.0)))
    with pytest.raises(CoverageInputError, match="look swapped"):
        plan_coverage(swapped, CAM, origin=HOME, max_start_distance_m=d_sw)


# ---- the work bounds -------------------------------------------------------------------------
from bambi_fw.coverage import planner  # noqa: E402


def _estimate(field: Field, camera: Camera) -> tuple[float, float, float]:
    """The planner's estimate for this field, from the same target geometry (a fixed input
    the limits are set against: the estimate itself is checked in test_coverage_lane_layout)."""
    return planner._estimate_work(field.polygon_en(HOME), camera)


@pytest.mark.parametrize("limit", ["MAX_LANES", "MAX_PATH_KM", "MAX_CAPTURES"])
def test_each_work_limit_alone_refuses_a_plan_beyond_it(limit: str, monkeypatch: pytest.MonkeyPatch) -> None:
    lanes, length_m, caps = _estimate(FIELD, CAM)
    at = {"MAX_LANES": lanes, "MAX_PATH_KM": length_m / 1000.0, "MAX_CAPTURES": caps}[limit]
    monkeypatch.setattr(planner, limit, at)  # exactly at the limit: planned
    assert plan_coverage(FIELD, CAM, origin=HOME).n_lanes >= 1
    monkeypatch.setattr(planner, limit, math.nextafter(at, 0.0))
    with pytest.raises(CoverageInputError, match="beyond the limits") as ei:
        plan_coverage(FIELD, CAM, origin=HOME)
    expected = (f"this plan would need ~{lanes:.0f} lanes, ~{length_m / 1000.0:.1f} km of lanes, ~{caps:.0f} "
                f"captures (swath {CAM.swath_width_m:.3g} m, spacing {CAM.lane_spacing_m:.3g} m, trigger every "
                f"{CAM.trigger_distance_m:.3g} m)")
    assert str(ei.value).startswith(expected)


def test_the_estimate_in_the_message_gives_lane_kilometres_to_a_tenth() -> None:
    # 2,951 m of lanes: "3.0 km" (a divisor of 1001 would print 2.9)
    width = 2951.0 * CAM.lane_spacing_m / 300.0
    f = field_en(box_en(0.0, 10.0, 300.0, 10.0 + width))
    lanes, length_m, caps = _estimate(f, CAM)
    assert length_m == pytest.approx(2951.0, abs=0.05)
    with pytest.raises(CoverageInputError, match=r", ~3\.0 km of lanes, "):
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(planner, "MAX_CAPTURES", 1)
            plan_coverage(f, CAM, origin=HOME)


@pytest.mark.parametrize("limit, est", [("WARN_LANES", 0), ("WARN_CAPTURES", 2)])
def test_each_size_warning_alone_is_given_beyond_its_bound(limit: str, est: int,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    at = _estimate(FIELD, CAM)[est]
    monkeypatch.setattr(planner, limit, at)
    assert not [w for w in plan_coverage(FIELD, CAM, origin=HOME).warnings if w.startswith("large plan")]
    monkeypatch.setattr(planner, limit, math.nextafter(at, 0.0))
    assert [w for w in plan_coverage(FIELD, CAM, origin=HOME).warnings if w.startswith("large plan: ~")]


@pytest.mark.parametrize("overlap, front, warned", [(0.9, 0.2, True), (0.8999, 0.2, False), (0.2, 0.95, True),
                                                    (0.2, 0.9499, False)])
def test_extreme_overlaps_alone_give_the_size_warning(overlap: float, front: float, warned: bool) -> None:
    cam = Camera(40.0, overlap=overlap, front_overlap=front)
    small = field_en(box_en(10.0, 10.0, 60.0, 40.0))
    assert bool([w for w in plan_coverage(small, cam, origin=HOME).warnings if w.startswith("large plan")]) is warned


# ---- obstacles and the home position -----------------------------------------------------------
def _pole(e: float, n: float, radius_m: float = 2.0) -> PointObstacle:
    lon, lat = _ll((e, n))
    return PointObstacle(lat, lon, radius_m=radius_m)


def test_a_pole_is_a_32_sided_disc_of_radius_plus_margin_at_its_position() -> None:
    path = plan_coverage(FIELD, CAM, origin=HOME, obstacles=[_pole(110.0, 60.0)], obstacle_margin_m=5.0)
    disc = path.nofly_en
    ring = np.asarray(disc.exterior.coords)
    assert len(ring) == 33  # 8 segments a quarter circle, closed
    np.testing.assert_allclose(np.hypot(ring[:, 0] - 110.0, ring[:, 1] - 60.0), 7.0, atol=1e-3)
    assert disc.centroid.x == pytest.approx(110.0, abs=1e-3) and disc.centroid.y == pytest.approx(60.0, abs=1e-3)


@pytest.mark.parametrize("pole_en", [(-6.5, 0.0), (0.0, -6.5), (4.6, 4.6)])
def test_home_inside_a_pole_margin_is_refused(pole_en: tuple[float, float]) -> None:
    # radius 2 m + margin 5 m = 7 m: home (0, 0) lies 6.5 m from the pole, inside
    with pytest.raises(CoverageInputError, match="^the origin/home lies inside a no-fly area"):
        plan_coverage(FIELD, CAM, origin=HOME, obstacles=[_pole(*pole_en)])
    # without transit home is neither left nor reached: no refusal
    assert plan_coverage(FIELD, CAM, origin=HOME, obstacles=[_pole(*pole_en)], transit=False).n_lanes >= 1


def test_home_just_outside_a_pole_margin_is_fine() -> None:
    assert plan_coverage(FIELD, CAM, origin=HOME, obstacles=[_pole(-7.5, 0.0)]).n_lanes >= 1


# ---- boundary simplification -------------------------------------------------------------------
def _sawtooth_field(amp_m: float) -> Field:
    """200 x 100 m with a sawtooth of amp_m on its south edge, every 4 m."""
    xs = np.arange(10.0, 211.0, 4.0)
    ring = [(float(x), 10.0 + (amp_m if i % 2 else 0.0)) for i, x in enumerate(xs)] + [(210.0, 110.0), (10.0, 110.0)]
    return field_en(ring)


@pytest.mark.parametrize("alt, amp, one_cell", [
    (40.0, 0.3, True),     # spacing 26.5 m: tolerance min(0.5, 0.53) = 0.5 m
    (40.0, 0.52, False),   # teeth beyond it are kept (and split the lanes)
    (20.0, 0.2, True),     # spacing 13.3 m: tolerance 0.02 * 13.3 = 0.27 m
    (20.0, 0.4, False),
])
def test_boundary_detail_below_min_half_metre_or_2_percent_of_the_spacing_is_simplified(
        alt: float, amp: float, one_cell: bool) -> None:
    path = plan_coverage(_sawtooth_field(amp), Camera(alt), origin=HOME, lane_heading_deg=90.0)
    assert (len(path.cells_en) == 1) is one_cell


# ---- per-cell headings -------------------------------------------------------------------------
def test_per_cell_mode_turns_even_a_single_cell_to_its_own_best_heading() -> None:
    """Given a poor global heading (45 deg on a 200 m x 100 m rectangle), per-cell mode
    re-plans each cell over its own candidates: the one cell gets lanes along its long side
    (east-west, 90 deg: 4 lanes of 200 m instead of 11 diagonal ones)."""
    glob = plan_coverage(FIELD, CAM, origin=HOME, lane_heading_deg=45.0)
    per = plan_coverage(FIELD, CAM, origin=HOME, lane_heading_deg=45.0, heading_mode="per-cell")
    assert list(glob.cell_heading_deg) == [45.0]
    assert len(per.cells_en) == 1 and per.cell_heading_deg[0] == pytest.approx(90.0)
    assert per.n_lanes == 4 and glob.n_lanes > per.n_lanes


def _lane_segments_en(path: Any) -> list[Any]:
    from shapely import LineString

    wp = np.asarray(path.waypoints_ned)
    return [LineString([(wp[k, 1], wp[k, 0]), (wp[k + 1, 1], wp[k + 1, 0])])
            for k in np.flatnonzero(path.segment_is_lane)]


R_TREE = 25.0  #: a wide tree crown: lanes beside it must be clipped, not only ended short


@pytest.mark.parametrize("mode", ["global", "per-cell"])
def test_lanes_keep_off_a_pole_in_either_heading_mode(mode: str) -> None:
    path = plan_coverage(FIELD, CAM, origin=HOME, obstacles=[_pole(110.0, 60.0, radius_m=R_TREE)],
                         heading_mode=mode)  # type: ignore[arg-type]
    disc = path.nofly_en
    assert disc.area == pytest.approx(math.pi * (R_TREE + 5.0) ** 2, rel=0.02)
    segs = _lane_segments_en(path)
    assert len(segs) >= 4
    assert all(s.intersection(disc).length < 1e-6 for s in segs)


# ---- the order of the cells ----------------------------------------------------------------------
def _first_lane_start_en(path: Any) -> np.ndarray:
    k = int(np.flatnonzero(path.segment_is_lane)[0])
    return np.asarray(path.waypoints_ned)[k, [1, 0]]


def _last_lane_end_en(path: Any) -> np.ndarray:
    k = int(np.flatnonzero(path.segment_is_lane)[-1])
    return np.asarray(path.waypoints_ned)[k + 1, [1, 0]]


def test_with_transit_the_flight_starts_at_the_parcel_next_to_home() -> None:
    """Two parcels 100 m x 100 m, one next to home and one 900 m east, the far one listed
    first. Home -> near -> far -> home is the shortest flight: the first lane starts in the
    near parcel at its corner next to home (within a footprint of it), the last one ends in
    the far parcel."""
    near = box_en(10.0, 10.0, 110.0, 110.0)
    far = box_en(1000.0, 10.0, 1100.0, 110.0)
    path = plan_coverage(field_en(far, near), CAM, origin=HOME, lane_heading_deg=0.0)
    start, end = _first_lane_start_en(path), _last_lane_end_en(path)
    assert start[0] < 120.0 and end[0] > 990.0
    assert np.hypot(*start) < np.hypot(10.0, 10.0) + np.hypot(CAM.swath_width_m, CAM.footprint_length_m)
    wp = np.asarray(path.waypoints_ned)
    assert np.all(wp[0, :2] == 0.0) and np.all(wp[-1, :2] == 0.0)
    # without transit nothing ties the flight to home: no constraint to check but a valid plan
    assert plan_coverage(field_en(far, near), CAM, origin=HOME, lane_heading_deg=0.0, transit=False).n_lanes >= 4


def test_the_return_home_counts_in_the_order() -> None:
    """Parcels 100 m east, 100 m west and 1 km north of home. The shortest round trip flies
    east, north, west (or the reverse) and comes home from the near parcel; the shortest
    one-way trip would end in the far one (east, west, north) and come back 1 km."""
    east, west, north = box_en(100.0, -30.0, 160.0, 30.0), box_en(-160.0, -30.0, -100.0, 30.0), \
        box_en(-30.0, 1000.0, 30.0, 1060.0)
    path = plan_coverage(field_en(north, east, west), CAM, origin=HOME, lane_heading_deg=0.0)
    start, end = _first_lane_start_en(path), _last_lane_end_en(path)
    assert np.hypot(*start) < 250.0 and np.hypot(*end) < 250.0
    assert start[0] * end[0] < 0.0  # out from one side, home from the other


@pytest.mark.parametrize("given, heading", [(-30.0, 150.0), (200.0, 20.0), (180.0, 0.0), (359.5, 179.5)])
def test_a_given_lane_heading_is_taken_modulo_180(given: float, heading: float) -> None:
    path = plan_coverage(FIELD, CAM, origin=HOME, lane_heading_deg=given)
    assert list(path.cell_heading_deg) == [pytest.approx(heading)]
    assert path.lane_heading_deg % 180.0 == pytest.approx(heading)  # the first lane flies either way


def test_on_a_comb_of_many_cells_the_search_finds_the_shorter_heading() -> None:
    """A comb of 16 prongs (20 m wide, 150 m long) on a 30 m base: across the prongs (90 deg)
    the region falls into 17 cells, more than the exact order handles, and headings are
    ranked by the cells' own cost plus two lane spacings of transit per cell. The search
    must end up no longer than either axis-aligned plan."""
    from shapely import box as sbox, union_all

    comb = union_all([sbox(0.0, 0.0, 620.0, 30.0)] + [sbox(40.0 * k, 0.0, 40.0 * k + 20.0, 180.0) for k in range(16)])
    f = field_en([tuple(c) for c in list(comb.exterior.coords)[:-1]])
    auto = plan_coverage(f, CAM, origin=HOME)
    along = plan_coverage(f, CAM, origin=HOME, lane_heading_deg=0.0)
    across = plan_coverage(f, CAM, origin=HOME, lane_heading_deg=90.0)
    assert len(across.cells_en) > 16 and len(along.cells_en) == 1
    assert auto.stats["path_length_m"] <= min(along.stats["path_length_m"], across.stats["path_length_m"]) + 1e-6
    assert auto.coverage_share >= 0.995


def test_when_no_lane_fits_the_error_says_so() -> None:
    """A tree crown over a 100 m square: at r = 72 m (32-gon, inner radius 71.7 m) it covers
    the square whose corners are 70.7 m from its centre; at r = 68 m only corner slivers are
    left, and lanes north-south through them all cross the crown."""
    f = field_en(box_en(10.0, 10.0, 110.0, 110.0))
    with pytest.raises(CoverageInputError, match=r"^no lane fits in the field; check the geometry"):
        plan_coverage(f, CAM, origin=HOME, obstacles=[_pole(60.0, 60.0, radius_m=72.0)], obstacle_margin_m=0.0,
                      transit=False)
    with pytest.raises(CoverageInputError, match=r"^no lane fits in the field \(no-fly areas and margins"):
        plan_coverage(f, CAM, origin=HOME, obstacles=[_pole(60.0, 60.0, radius_m=68.0)], obstacle_margin_m=0.0,
                      transit=False, lane_heading_deg=0.0)
    # diagonal lanes reach into the slivers
    assert plan_coverage(f, CAM, origin=HOME, obstacles=[_pole(60.0, 60.0, radius_m=68.0)], obstacle_margin_m=0.0,
                         transit=False).n_lanes >= 1


def test_of_two_equally_long_headings_the_first_candidate_is_kept() -> None:
    """A square whose diagonal runs through home: lanes north-south and east-west give
    mirror-image plans of the same length (to rounding); the search keeps the first (0 deg)
    unless a later one is shorter by more than a micrometre."""
    sq = field_en(box_en(20.0, 20.0, 120.0, 120.0))
    path = plan_coverage(sq, CAM, origin=HOME)
    h0 = plan_coverage(sq, CAM, origin=HOME, lane_heading_deg=0.0)
    h90 = plan_coverage(sq, CAM, origin=HOME, lane_heading_deg=90.0)
    assert h0.stats["path_length_m"] == pytest.approx(h90.stats["path_length_m"], abs=1e-6)
    assert list(path.cell_heading_deg) == [0.0]


# ---- transit legs around no-fly areas ------------------------------------------------------------
def test_transit_legs_go_around_no_fly_areas_and_are_not_lanes() -> None:
    """A no-fly wall between home and the field (and a tree inside it): every transit leg
    (home -> first lane, between cells, last lane -> home) keeps out of the no-fly area,
    and no detour point is flagged as a lane (lanes lie inside the field)."""
    from shapely import LineString

    wall = field_en(box_en(-60.0, 20.0, 80.0, 22.0))
    path = plan_coverage(FIELD, CAM, origin=HOME, exclusions=[wall], obstacles=[_pole(110.0, 60.0, radius_m=12.0)],
                         lane_heading_deg=0.0)
    wp = np.asarray(path.waypoints_ned)[:, [1, 0]]
    core = path.nofly_en.buffer(-1e-3)
    lane = np.asarray(path.segment_is_lane)
    segs = [LineString([wp[k], wp[k + 1]]) for k in range(len(wp) - 1)]
    assert not any(s.intersects(core) for s, is_lane in zip(segs, lane) if not is_lane)
    inside = path.field_en.buffer(1e-6)
    assert all(inside.covers(s) for s, is_lane in zip(segs, lane) if is_lane)
    first_lane = int(np.flatnonzero(lane)[0])
    assert first_lane >= 2  # home, at least one detour point, then the first lane
    # the straight line from home to the first lane would cross the wall
    assert LineString([wp[0], wp[first_lane]]).intersects(core)


# ---- what the path reports ---------------------------------------------------------------------
def test_captures_every_trigger_distance_from_each_lane_start_and_at_its_end() -> None:
    path = plan_coverage(FIELD, CAM, origin=HOME, lane_heading_deg=90.0)
    wp = np.asarray(path.waypoints_ned)[:, [1, 0]]
    d = CAM.trigger_distance_m
    expected, headings = [], []
    for k in np.flatnonzero(path.segment_is_lane):
        a, b = wp[k], wp[k + 1]
        length = float(np.hypot(*(b - a)))
        s = list(np.arange(0.0, length, d))
        if length - s[-1] > 1e-6 * length:
            s.append(length)
        expected.extend(a + (b - a) * (si / length) for si in s)
        headings.extend([math.degrees(math.atan2(*(b - a)))] * len(s))
    np.testing.assert_allclose(path.captures_en, np.asarray(expected), atol=1e-9)
    np.testing.assert_allclose(path.capture_heading_deg, headings, atol=1e-9)
    assert path.stats["n_captures"] == len(expected)
    assert {round(h % 180.0, 6) for h in headings} == {90.0}


def test_the_path_statistics_follow_from_its_waypoints() -> None:
    path = plan_coverage(FIELD, CAM, origin=HOME, obstacles=[_pole(110.0, 60.0, radius_m=8.0)])
    wp = np.asarray(path.waypoints_ned)[:, [1, 0]]
    seg = np.hypot(*np.diff(wp, axis=0).T)
    lane = np.asarray(path.segment_is_lane)
    k0, k1 = int(np.flatnonzero(lane)[0]), int(np.flatnonzero(lane)[-1])
    st = path.stats
    assert st["path_length_m"] == pytest.approx(seg.sum())
    assert st["lane_length_m"] == pytest.approx(seg[lane].sum())
    assert st["transit_length_m"] == pytest.approx(seg.sum() - seg[lane].sum())
    assert st["survey_length_m"] == pytest.approx(seg[k0:k1 + 1].sum())
    assert st["transit_share"] == pytest.approx(st["transit_length_m"] / st["path_length_m"])
    assert st["area_m2"] == pytest.approx(path.field_en.area)
    assert st["area_swath_bound_m"] == pytest.approx(path.field_en.area / CAM.lane_spacing_m)


def test_a_fine_arc_step_keeps_every_short_arc_segment() -> None:
    # 1-degree steps on a turn of diameter 26.5 m: 180 segments of 0.23 m each
    path = plan_coverage(FIELD, CAM, origin=HOME, lane_heading_deg=90.0, arc_step_deg=1.0, transit=False)
    lane = np.asarray(path.segment_is_lane)
    first_turn = np.flatnonzero(lane)[:2]
    assert first_turn[1] - first_turn[0] - 1 == 180
    wp = np.asarray(path.waypoints_ned)[:, [1, 0]]
    turn = np.hypot(*np.diff(wp[first_turn[0] + 1:first_turn[1] + 1], axis=0).T)
    np.testing.assert_allclose(turn, CAM.lane_spacing_m * math.sin(math.radians(0.5)), rtol=1e-6)


def test_coverage_per_parcel_counts_only_what_may_be_flown() -> None:
    """Per parcel the share is of the parcel minus the no-fly polygons: a parcel half under
    a no-fly polygon is still fully covered, and one entirely under it counts as covered
    (1.0, nothing to survey there) without a warning."""
    a = box_en(0.0, 0.0, 200.0, 100.0)
    b = box_en(400.0, 0.0, 500.0, 100.0)
    c = box_en(700.0, 0.0, 800.0, 100.0)
    excl = [field_en(box_en(0.0, 0.0, 100.0, 100.0)), field_en(box_en(690.0, -10.0, 810.0, 110.0))]
    path = plan_coverage(field_en(a, b, c), CAM, origin=HOME, exclusions=excl, obstacle_margin_m=0.0,
                         lane_heading_deg=0.0)
    shares = list(path.coverage_per_parcel)
    assert shares[0] == pytest.approx(1.0, abs=1e-6) and shares[1] == pytest.approx(1.0, abs=1e-6)
    assert shares[2] == 1.0
    assert not [w for w in path.warnings if "planned coverage" in w]


def test_a_parcel_below_min_coverage_is_warned_with_its_share() -> None:
    """The warning is given below min_coverage, not at it. The limit is set from the share
    the planner reports (a footprint union rounds to just below 1 here, 1 - 3e-12)."""
    path = plan_coverage(FIELD, CAM, origin=HOME)
    share = float(path.coverage_per_parcel[0])
    assert 0.99 < share < 1.0
    at = plan_coverage(FIELD, CAM, origin=HOME, min_coverage=share)
    assert not [w for w in at.warnings if "planned coverage" in w]
    above = math.nextafter(share, 2.0)
    below = plan_coverage(FIELD, CAM, origin=HOME, min_coverage=above)
    assert [w for w in below.warnings if "planned coverage" in w] == [
        f"parcel 1: planned coverage {100 * share:.2f} % is below {100 * above:.1f} %"]


def test_a_single_lane_without_transit_is_a_two_point_path() -> None:
    strip = field_en(box_en(10.0, 10.0, 210.0, 30.0))  # 20 m wide: one lane along it
    path = plan_coverage(strip, CAM, origin=HOME, lane_heading_deg=90.0, transit=False)
    assert len(path.waypoints_ned) == 2 and list(path.segment_is_lane) == [True]
    length = float(np.hypot(*np.diff(np.asarray(path.waypoints_ned)[:, :2], axis=0)[0]))
    assert length == pytest.approx(200.0 - CAM.footprint_length_m, abs=1e-2)
    assert path.stats["path_length_m"] == pytest.approx(length) == pytest.approx(path.stats["lane_length_m"])
    assert path.stats["survey_length_m"] == pytest.approx(length) and path.stats["transit_length_m"] == 0.0


def test_a_fragment_without_transit_is_a_single_capture_point() -> None:
    """Half a metre square: one capture at its middle, no segment at all, and every length
    and share in the statistics 0 (not NaN, not a division by zero)."""
    path = plan_coverage(field_en(box_en(10.0, 10.0, 10.5, 10.5)), CAM, origin=HOME, transit=False)
    np.testing.assert_allclose(np.asarray(path.waypoints_ned)[:, :2], [[10.25, 10.25]], atol=1e-3)
    assert len(path.segment_is_lane) == 0 and path.n_lanes == 1
    np.testing.assert_allclose(path.captures_en, [[10.25, 10.25]], atol=1e-3)
    st = path.stats
    for key in ("path_length_m", "survey_length_m", "lane_length_m", "transit_length_m", "transit_share",
                "survey_to_bound_ratio", "lane_over_gap_m", "lane_over_gap_share", "uncovered_m2"):
        assert st[key] == 0.0, key
    assert st["n_captures"] == 1.0 and st["area_swath_bound_m"] == pytest.approx(0.25 / CAM.lane_spacing_m, rel=1e-6)


def test_lane_length_over_gaps_and_the_uncovered_area_follow_from_the_geometry() -> None:
    """Lanes along a comb's prongs (0 deg) cross the gaps between them over the base; the
    length outside the field, measured here with shapely, is what the statistics report."""
    from shapely import LineString, box as sbox, union_all

    comb = union_all([sbox(0.0, 0.0, 620.0, 30.0)] + [sbox(40.0 * k, 0.0, 40.0 * k + 20.0, 180.0) for k in range(16)])
    f = field_en([tuple(c) for c in list(comb.exterior.coords)[:-1]])
    path = plan_coverage(f, CAM, origin=HOME, lane_heading_deg=0.0)
    wp = np.asarray(path.waypoints_ned)[:, [1, 0]]
    lanes = [LineString([wp[k], wp[k + 1]]) for k in np.flatnonzero(path.segment_is_lane)]
    outside = union_all(lanes).difference(path.field_en.buffer(1e-6)).length
    st = path.stats
    assert outside > 100.0
    assert st["lane_over_gap_m"] == pytest.approx(outside, rel=1e-6)
    assert st["lane_over_gap_share"] == pytest.approx(outside / st["path_length_m"], rel=1e-6)
    assert st["survey_to_bound_ratio"] == pytest.approx(st["survey_length_m"] / st["area_swath_bound_m"])
    assert st["uncovered_m2"] == pytest.approx(path.field_en.area * (1.0 - path.coverage_share), abs=1e-3)


@pytest.mark.parametrize("west", [False, True])
def test_the_first_lane_heading_is_its_direction_of_travel(west: bool) -> None:
    box_ = box_en(-210.0, 10.0, -10.0, 110.0) if west else box_en(10.0, 10.0, 210.0, 110.0)
    path = plan_coverage(field_en(box_), CAM, origin=HOME, lane_heading_deg=90.0)
    k = int(np.flatnonzero(path.segment_is_lane)[0])
    wp = np.asarray(path.waypoints_ned)
    d_n, d_e = wp[k + 1, 0] - wp[k, 0], wp[k + 1, 1] - wp[k, 1]
    assert path.lane_heading_deg == pytest.approx(math.degrees(math.atan2(d_e, d_n)) % 360.0)
    assert path.lane_heading_deg == pytest.approx(270.0 if west else 90.0)


# ---- boundary rings and the returned path's own fields ----------------------------------------
@pytest.mark.parametrize("ring, word", [
    ([11.49, 46.45, 11.50, 46.46], r"must be a list of \(lon, lat\[, alt\]\) points, got shape \(4,\)"),
    ([[11.49], [11.50], [11.51]], r"must be a list of \(lon, lat\[, alt\]\) points, got shape \(3, 1\)"),
    ([[11.49, 46.45], [11.50, math.nan], [11.50, 46.46]], "contains NaN or inf coordinates"),
    ([[11.49, 46.45], [11.50, 46.45], [math.inf, 46.46]], "contains NaN or inf coordinates"),
])
def test_a_malformed_boundary_ring_names_the_problem(ring: Any, word: str) -> None:
    with pytest.raises(CoverageInputError, match=f"^field boundary {word}"):
        Field.from_lonlat(ring)


def test_a_ring_with_more_than_three_columns_keeps_lon_lat_alt() -> None:
    ring = [[11.49, 46.45, 500.0, 7.0], [11.50, 46.45, 501.0, 7.0], [11.50, 46.46, 502.0, 7.0]]
    p = Field.from_lonlat(ring).parcels[0]
    np.testing.assert_array_equal(p.exterior_deg, np.asarray(ring)[:, :3])


def test_a_field_without_parcels_is_refused() -> None:
    with pytest.raises(CoverageInputError, match="^the field has no polygon; give at least one"):
        Field(parcels=())


@pytest.mark.parametrize("turn", ["arc", "corner"])
def test_the_path_records_its_turns_cells_and_flat_terrain(turn: str) -> None:
    path = plan_coverage(FIELD, CAM, origin=HOME, turn=turn)  # type: ignore[arg-type]
    assert path.turn == turn
    if turn == "arc":
        assert path.turn_radius_m == pytest.approx(CAM.lane_spacing_m / 2.0)
    else:
        assert math.isnan(path.turn_radius_m)
    assert path.terrain_m is None or np.all(np.asarray(path.terrain_m) == 0.0)
    from shapely import union_all

    assert len(path.cells_en) == len(path.cell_heading_deg) >= 1
    assert union_all(list(path.cells_en)).area == pytest.approx(path.field_en.area, rel=1e-6)


def test_a_vertex_repeated_with_another_altitude_is_one_vertex() -> None:
    ring = [[11.49, 46.45, 500.0], [11.50, 46.45, 500.0], [11.50, 46.45, 507.0], [11.50, 46.46, 500.0]]
    p = Field.from_lonlat(ring).parcels[0]
    np.testing.assert_array_equal(p.exterior_deg[:, :2], [[11.49, 46.45], [11.50, 46.45], [11.50, 46.46]])


@pytest.mark.parametrize("lon, lat, ok", [(180.0, 46.0, True), (-180.0, 46.0, True), (180.5, 46.0, False),
                                          (-180.5, 46.0, False), (11.5, 90.0, True), (11.5, 90.5, False),
                                          (11.5, -90.5, False), (100.0, 46.0, True)])
def test_coordinates_must_lie_on_the_globe(lon: float, lat: float, ok: bool) -> None:
    """One vertex at (lon, lat), the others 0.01 deg away (toward the inside of the ranges)."""
    dlon = -0.01 if lon > 0 else 0.01
    dlat = -0.01 if lat > 0 else 0.01
    ring = [[lon, lat], [lon + dlon, lat], [lon + dlon, lat + dlat]]
    if ok:
        assert len(Field.from_lonlat(ring).parcels[0].exterior_deg) == 3
    else:
        with pytest.raises(CoverageInputError, match="has latitude outside"):
            Field.from_lonlat(ring)


def test_errors_name_the_unnamed_boundary_and_its_holes_from_1() -> None:
    outer = ll_of_en(box_en(0.0, 0.0, 100.0, 100.0))
    good = ll_of_en(box_en(10.0, 10.0, 20.0, 20.0))
    with pytest.raises(CoverageInputError, match=r"^field boundary hole 2 contains NaN"):
        Field.from_lonlat(outer, holes=[good, [[11.49, math.nan], [11.5, 46.4], [11.5, 46.5]]])
    with pytest.raises(CoverageInputError, match=r"^parcel 'Acker' hole 1 contains NaN"):
        Field.from_lonlat(outer, name="Acker", holes=[[[11.49, math.nan], [11.5, 46.4], [11.5, 46.5]]])


def test_a_tree_crown_left_unsurveyed_lowers_the_parcel_share_and_is_warned() -> None:
    """A 25 m crown (30 m with its margin) in the middle of the field is neither flown nor
    photographed beyond what the footprints next to it see: the parcel's share drops well
    below 1 and the warning gives it in percent beside min_coverage."""
    path = plan_coverage(FIELD, CAM, origin=HOME, obstacles=[_pole(110.0, 60.0, radius_m=25.0)])
    share = float(path.coverage_per_parcel[0])
    assert 0.8 < share < 0.99
    assert [w for w in path.warnings if "planned coverage" in w] == [
        f"parcel 1: planned coverage {100 * share:.2f} % is below 99.5 %"]
