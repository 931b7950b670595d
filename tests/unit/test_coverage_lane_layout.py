"""The planner's lanes inside one cell, the boundary simplification, and its work estimate.

Hand-computed on shapes where the answer is geometry: a right triangle (each lane ends where
its swath band leaves the hypotenuse), a fragment smaller than one footprint (one capture at
its middle), a boundary with 0.3 m GPS jitter (the 0.5 m simplification keeps it one cell),
and rectangles for ``_estimate_work`` (lanes = width / spacing, length = area / spacing,
captures = length / trigger distance + lanes).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from shapely import Polygon, box
from shapely.affinity import rotate

from bambi_fw.coverage.planner import _cells_at, _estimate_work, _lane_layout, _route_len

#: swath 20 m, footprint 10 m along the lanes, lanes 20 m apart (no side overlap), trigger 8 m
CAM = SimpleNamespace(swath_width_m=20.0, footprint_length_m=10.0, lane_spacing_m=20.0, trigger_distance_m=8.0)


def test_lanes_of_a_right_triangle_end_where_their_swath_leaves_the_hypotenuse() -> None:
    # lane frame (a along the lanes, c across); hypotenuse a + c = 100. Five lanes at c = 10,
    # 30, ..., 90 (centred: (100 - 4 * 20) / 2 = 10). A lane's band [c - 10, c + 10] reaches
    # a = 100 - (c - 10) at its lower edge; the first and last captures sit half a footprint
    # (5 m) inside: from 5 to 105 - c.
    lanes = _lane_layout(Polygon([(0, 0), (100, 0), (0, 100)]), CAM)
    assert lanes == [pytest.approx((c, 5.0, 105.0 - c)) for c in (10.0, 30.0, 50.0, 70.0, 90.0)]


def test_a_fragment_smaller_than_a_footprint_gets_one_capture_at_its_middle() -> None:
    assert _lane_layout(box(0.0, 0.0, 0.5, 0.5), CAM) == [pytest.approx((0.25, 0.25, 0.25))]
    assert _lane_layout(box(3.0, -1.0, 9.0, 1.0), CAM) == [pytest.approx((0.0, 6.0, 6.0))]


def _jittered() -> Polygon:
    """200 x 100 m with a sawtooth of 0.3 m on its south edge (every 4 m): GPS jitter."""
    xs = np.arange(0.0, 201.0, 4.0)
    return Polygon([(float(x), 0.3 if i % 2 else 0.0) for i, x in enumerate(xs)] + [(200.0, 100.0), (0.0, 100.0)])


def test_boundary_jitter_below_the_tolerance_is_simplified_away() -> None:
    # lanes across the sawtooth: each tooth is a split point of the decomposition unless the
    # boundary is simplified first (0.5 m here, the planner's min(0.5, 0.02 * spacing))
    simplified = _cells_at(_jittered(), 90.0, CAM, 0.5, Polygon())
    raw = _cells_at(_jittered(), 90.0, CAM, 0.0, Polygon())
    assert len(simplified) == 1 and len(simplified[0].lanes) == 5
    assert len(raw) > 20  # the teeth: what the simplification is there to avoid
    # along the sawtooth nothing splits either way
    assert len(_cells_at(_jittered(), 0.0, CAM, 0.5, Polygon())) == 1


@pytest.mark.parametrize("angle", [0.0, 30.0, 90.0])
def test_work_estimate_of_a_rectangle(angle: float) -> None:
    region = rotate(box(0.0, 0.0, 1000.0, 200.0), angle, origin=(0, 0))
    lanes, length, captures = _estimate_work(region, CAM)
    assert lanes == pytest.approx(200.0 / 20.0)
    assert length == pytest.approx(200_000.0 / 20.0)
    assert captures == pytest.approx(10_000.0 / 8.0 + 10.0)


def test_work_estimate_of_a_strip_narrower_than_a_lane_is_one_lane() -> None:
    lanes, length, captures = _estimate_work(box(0.0, 0.0, 1000.0, 5.0), CAM)
    assert lanes == 1.0
    assert length == pytest.approx(5000.0 / 20.0)
    assert captures == pytest.approx(250.0 / 8.0 + 1.0)


@pytest.mark.parametrize("pts, expected", [
    ([[0.0, 0.0], [3.0, 4.0]], 5.0),
    ([[0.0, 0.0], [3.0, 4.0], [3.0, -1.0]], 10.0),
    ([[7.0, 7.0]], 0.0),
    (np.zeros((0, 2)), 0.0),
])
def test_route_length(pts: object, expected: float) -> None:
    assert _route_len(np.asarray(pts, float)) == expected


def test_a_hole_smaller_than_the_tolerance_survives_the_simplification() -> None:
    """Holes are never surveyed, however small: the simplification keeps the topology, so a
    0.5 m hole (a post, a well) still splits the lanes around it instead of vanishing."""
    region = box(0.0, 0.0, 200.0, 100.0).difference(box(100.0, 50.0, 100.5, 50.5))
    cells = _cells_at(region, 0.0, CAM, 0.5, Polygon())
    assert len(cells) == 4
    from shapely import union_all

    assert union_all([c.poly_lane for c in cells]).area < 200.0 * 100.0 - 0.1
