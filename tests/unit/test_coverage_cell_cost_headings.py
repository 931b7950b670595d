"""The planner's cell cost estimate and its lane heading candidates.

``_Cell.cost`` ranks cells and headings before the route is built. It is checked against the
route actually flown (``_cell_route``, measured here with numpy): with corner turns the cost is
the mean flown length over the four ways to fly the cell (a turn happens at the high end on one
way and at the low end on the other), and with arc turns between lanes of equal ends it is the
flown length itself, each semicircle pi * spacing / 2 long. ``_heading_candidates`` follows the
``plan_coverage`` docstring: 15-degree steps plus the directions of the region's edges.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely import MultiPolygon, Polygon, box
from shapely.affinity import rotate

from bambi_fw.coverage.planner import _Cell, _cell_route, _heading_candidates

STEPS = [15.0 * k for k in range(12)]


def flown_length(cell: _Cell, way: int, turn: str) -> float:
    pts, flags = _cell_route(cell, way, turn, 0.05, 0.0)
    assert len(flags) == len(pts) - 1
    return float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))


LANES_UNEVEN = [(0.0, 0.0, 100.0), (30.0, 10.0, 80.0), (55.0, -5.0, 120.0)]  # (c, lo, hi), spacing 30 then 25


@pytest.mark.parametrize("heading", [0.0, 37.0])
def test_corner_cost_is_the_mean_flown_length_over_the_four_ways(heading: float) -> None:
    cell = _Cell(heading, box(-10, -10, 130, 60), list(LANES_UNEVEN))
    lengths = [flown_length(cell, w, "corner") for w in range(4)]
    assert cell.cost("corner") == pytest.approx(float(np.mean(lengths)), abs=1e-9)
    # by hand: lanes 100 + 70 + 125, crossings 30 + 25, run-outs (20 + 10) / 2 + (40 + 15) / 2
    assert cell.cost("corner") == pytest.approx(295.0 + 55.0 + 15.0 + 27.5, abs=1e-9)


def test_arc_cost_between_lanes_of_equal_ends_is_the_flown_length() -> None:
    lanes = [(0.0, 0.0, 100.0), (30.0, 0.0, 100.0), (50.0, 0.0, 100.0), (90.0, 0.0, 100.0)]
    cell = _Cell(0.0, box(-10, -10, 110, 100), lanes)
    expected = 400.0 + math.pi * (30.0 + 20.0 + 40.0) / 2.0  # three semicircles of diameter 30, 20, 40
    assert cell.cost("arc") == pytest.approx(expected, abs=1e-9)
    for way in range(4):
        assert flown_length(cell, way, "arc") == pytest.approx(expected, rel=1e-6)


def test_single_lane_cost_is_its_length() -> None:
    cell = _Cell(0.0, box(0, 0, 10, 10), [(5.0, 2.0, 9.5)])
    assert cell.cost("arc") == 7.5 and cell.cost("corner") == 7.5


def test_heading_candidates_of_an_axis_aligned_rectangle_are_the_15_degree_steps() -> None:
    assert _heading_candidates(box(0, 0, 200, 80)) == STEPS


@pytest.mark.parametrize("angle", [20.0, 52.5])
def test_heading_candidates_add_the_edge_directions_of_a_turned_rectangle(angle: float) -> None:
    # shapely rotates counter-clockwise in (east, north); headings are clockwise from north.
    poly = rotate(box(0, 0, 200, 80), -angle, origin=(0, 0))
    along, across = angle + 90.0, angle  # long side runs east-ish, i.e. heading 90 + angle
    got = _heading_candidates(poly)
    assert got == sorted(set(STEPS) | {along % 180.0, across % 180.0})



def edge_headings(ring: np.ndarray) -> list[float]:
    d = np.diff(ring, axis=0)
    return [round(float(math.degrees(math.atan2(e, n))) % 180.0, 3) for e, n in d]


def test_heading_candidates_take_only_the_eight_longest_edges() -> None:
    # Nine vertices on a circle: seven 40-degree edges, one 60-degree and one short 20-degree edge
    # that runs nearly north-south (so length, not northing alone, must rank it last).
    ang = np.radians(np.array([0, 40, 80, 120, 160, 200, 240, 280, 340]) + 97.123456)  # odd decimals: rounding shows
    ring = np.column_stack([300 * np.sin(ang), 300 * np.cos(ang)])
    poly = Polygon(ring)
    closed_ring = np.asarray(poly.exterior.coords)
    headings = edge_headings(closed_ring)
    lengths = np.hypot(*np.diff(closed_ring, axis=0).T)
    short = headings[int(np.argmin(lengths))]
    longest8 = set(headings) - {short}
    got = _heading_candidates(poly)
    sides = edge_headings(np.asarray(poly.minimum_rotated_rectangle.exterior.coords))
    assert got == sorted(set(STEPS) | longest8 | set(sides))
    assert short not in got  # the ninth, shortest edge adds no candidate


def test_heading_candidates_add_the_minimum_rectangle_of_scattered_parts() -> None:
    # Two axis-aligned squares far apart on a diagonal: the edges give 0/90, the bounding
    # rectangle of the pair runs along the diagonal.
    region = MultiPolygon([box(0, 0, 10, 10), box(300, 100, 310, 110)])
    mrr = region.minimum_rotated_rectangle
    sides = set(edge_headings(np.asarray(mrr.exterior.coords)))
    assert len(sides) == 2 and not sides & set(STEPS)  # a direction the steps do not have
    assert _heading_candidates(region) == sorted(set(STEPS) | sides)


@pytest.mark.parametrize("turn_deg", [1e-4, -1e-4, 90.0 + 1e-4])
def test_heading_candidates_stay_in_0_to_180_when_rounding_reaches_180(turn_deg: float) -> None:
    # a rectangle turned by 1e-4 deg has edge and rectangle headings of 179.9999 deg (or
    # 89.9999 + 90): rounded to 3 decimals that is 180.0, the same lane direction as 0.0
    region = rotate(box(0.0, 0.0, 200.0, 80.0), turn_deg, origin="centroid")
    cands = _heading_candidates(region)
    assert all(0.0 <= h < 180.0 for h in cands), cands
    assert len(cands) == len(set(cands))
    assert 180.0 not in cands and 0.0 in cands


def test_frame_polygons_are_computed_in_float64_whatever_the_input_dtype() -> None:
    from bambi_fw.coverage.planner import frame_polygons

    # one frame centred at (10, -4) m ENU, long side (4 m) along heading 30 deg (clockwise
    # from north), width 2 m: corners c +- 2 u +- 1 w with u = (sin, cos), w = (cos, -sin)
    s, c = math.sin(math.radians(30.0)), math.cos(math.radians(30.0))
    u, w = np.array([s, c]), np.array([c, -s])
    ctr = np.array([10.0, -4.0])
    expected = np.array([ctr + 2 * u + w, ctr + 2 * u - w, ctr - 2 * u - w, ctr - 2 * u + w, ctr + 2 * u + w])
    for dt in (np.float64, np.float32, np.int64):
        frames = frame_polygons(np.array([[10, -4]], dtype=dt), np.array([30], dtype=dt), dt(4), dt(2))
        assert len(frames) == 1
        # float32 trigonometry would be off by ~1e-7 of the 2 m arm
        np.testing.assert_allclose(np.asarray(frames[0].exterior.coords), expected, rtol=0, atol=1e-12)


# ---- _clip_lane: the longest part of a lane outside the no-fly area (lane frame, m) ----------

def test_clip_lane_keeps_the_longest_part_beside_a_no_fly_box() -> None:
    from bambi_fw.coverage.planner import _clip_lane

    # lane y = 5 from x = 0 to 20; a no-fly box over x in [3, 14]: parts [0, 3] and [14, 20]
    assert _clip_lane(5.0, 0.0, 20.0, box(3.0, 0.0, 14.0, 10.0)) == (14.0, 20.0)
    # mirrored: the left part is the longer one
    assert _clip_lane(5.0, 0.0, 20.0, box(6.0, 0.0, 17.0, 10.0)) == (0.0, 6.0)


def test_clip_lane_keeps_a_part_shorter_than_a_metre() -> None:
    from bambi_fw.coverage.planner import _clip_lane

    # only x in [19.4, 20] is left: 0.6 m of lane is still lane
    lo, hi = _clip_lane(5.0, 0.0, 20.0, box(-1.0, 0.0, 19.4, 10.0))
    assert (lo, hi) == pytest.approx((19.4, 20.0), abs=1e-9)


def test_clip_lane_of_a_lane_inside_the_no_fly_area_is_none_and_without_one_is_whole() -> None:
    from bambi_fw.coverage.planner import _clip_lane

    assert _clip_lane(5.0, 2.0, 8.0, box(0.0, 0.0, 10.0, 10.0)) is None
    assert _clip_lane(5.0, 2.0, 8.0, None) == (2.0, 8.0)
    assert _clip_lane(5.0, 2.0, 8.0, box(0.0, 20.0, 10.0, 30.0)) == (2.0, 8.0)


@pytest.mark.parametrize("x, inside", [(5.0, True), (12.0, False)])
def test_clip_lane_of_a_single_point_lane(x: float, inside: bool) -> None:
    from bambi_fw.coverage.planner import _clip_lane

    nofly = box(0.0, 0.0, 10.0, 10.0)
    assert _clip_lane(5.0, x, x, nofly) == (None if inside else (x, x))


# ---- _cell_route, by hand ----------------------------------------------------------------------
#: two lanes (c, lo, hi), the second shorter, for corner turns with a 5 m run-out
TWO = [(0.0, 0.0, 100.0), (30.0, 10.0, 80.0)]
#: (a, c) waypoints and lane flags of each way (bit 0: last lane first, bit 1: first lane in -a),
#: derived by hand from the docstring: run-in before the first lane, run-out 5 m past each
#: lane end, the corner at the farther of the two ends, run-out after the last lane
CORNER_WAYS = {
    0: ([(-5, 0), (0, 0), (100, 0), (105, 0), (105, 30), (80, 30), (10, 30), (5, 30)],
        [False, True, False, False, False, True, False]),
    1: ([(5, 30), (10, 30), (80, 30), (105, 30), (105, 0), (100, 0), (0, 0), (-5, 0)],
        [False, True, False, False, False, True, False]),
    2: ([(105, 0), (100, 0), (0, 0), (-5, 0), (-5, 30), (10, 30), (80, 30), (85, 30)],
        [False, True, False, False, False, True, False]),
    3: ([(85, 30), (80, 30), (10, 30), (-5, 30), (-5, 0), (0, 0), (100, 0), (105, 0)],
        [False, True, False, False, False, True, False]),
}


@pytest.mark.parametrize("way", [0, 1, 2, 3])
def test_cell_route_with_corner_turns_and_run_outs_by_hand(way: int) -> None:
    # heading 90: lanes run east (a = east) and c grows to the south (north = -c)
    cell = _Cell(90.0, box(-10, -40, 120, 10), list(TWO))
    pts, flags = _cell_route(cell, way, "corner", 15.0, 5.0)
    ac, expected_flags = CORNER_WAYS[way]
    np.testing.assert_allclose(pts, [(a, -c) for a, c in ac], atol=1e-12)
    assert flags == expected_flags


def test_cell_route_arc_bulges_beyond_the_lane_ends() -> None:
    # equal lanes, a semicircle in two 90-degree steps: its middle 15 m beyond the lane ends
    cell = _Cell(90.0, box(-10, -40, 120, 10), [(0.0, 0.0, 100.0), (30.0, 0.0, 100.0)])
    # (the turn ends on the next lane's start, which the lane then repeats: the planner drops
    # repeated points when it joins the cells)
    pts, flags = _cell_route(cell, 0, "arc", 90.0, 0.0)
    np.testing.assert_allclose(pts, [(0, 0), (100, 0), (115, -15), (100, -30), (100, -30), (0, -30)], atol=1e-9)
    assert flags == [True, False, False, False, True]
    pts2, _ = _cell_route(cell, 2, "arc", 90.0, 0.0)  # first lane westward: the bulge is west
    np.testing.assert_allclose(pts2, [(100, 0), (0, 0), (-15, -15), (0, -30), (0, -30), (100, -30)], atol=1e-9)


def test_cell_route_without_run_out_has_no_extra_points() -> None:
    cell = _Cell(90.0, box(-10, -40, 120, 10), list(TWO))
    pts, flags = _cell_route(cell, 0, "corner", 15.0, 0.0)
    np.testing.assert_allclose(pts, [(0, 0), (100, 0), (100, -30), (80, -30), (10, -30)], atol=1e-12)
    assert flags == [True, False, False, True]


def test_cell_route_arc_with_run_out_on_lanes_of_unequal_ends() -> None:
    # run-out 5 m: the semicircle joins (105, 0) and (85, 30); its middle lies r = |(10, -15)|
    # from the chord's middle (95, 15), perpendicular to the chord and beyond the lane ends
    cell = _Cell(90.0, box(-10, -40, 120, 10), list(TWO))
    pts, flags = _cell_route(cell, 0, "arc", 90.0, 5.0)
    ac = [(-5, 0), (0, 0), (100, 0), (105, 0), (110, 25), (85, 30), (80, 30), (10, 30), (5, 30)]
    np.testing.assert_allclose(pts, [(a, -c) for a, c in ac], atol=1e-9)
    assert flags == [False, True, False, False, False, False, True, False]


def test_cell_route_arc_on_a_steep_chord_bulges_away_from_the_lanes() -> None:
    # lane ends at a = 60 and 100, lanes 10 m apart: the chord (60, 0) -> (100, 10) is steep;
    # the semicircle's middle lies perpendicular to it on the side beyond the first lane's end
    # (the +a side): mid (80, 5) + (5, -20) = (85, -15), not (75, 25) back over the lanes
    cell = _Cell(90.0, box(-10, -40, 120, 10), [(0.0, 0.0, 60.0), (10.0, 0.0, 100.0)])
    pts, _ = _cell_route(cell, 0, "arc", 90.0, 0.0)
    np.testing.assert_allclose(pts[2], (85.0, 15.0), atol=1e-9)  # (a, c) = (85, -15) -> EN (85, 15)


def test_cell_route_short_run_out_still_runs_out_past_the_last_lane() -> None:
    cell = _Cell(90.0, box(-10, -40, 120, 10), list(TWO))
    pts, _ = _cell_route(cell, 0, "corner", 15.0, 0.5)
    np.testing.assert_allclose(pts[0], (-0.5, 0.0), atol=1e-12)
    np.testing.assert_allclose(pts[-1], (9.5, -30.0), atol=1e-12)
