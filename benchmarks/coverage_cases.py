"""The coverage planner on hand-made real-field cases; prints the table of the README.

Run: ``.venv/bin/python benchmarks/coverage_cases.py``. Every coverage figure is the union of the
camera frames at the plan's capture positions, built here with shapely and cut with the
hand-made polygon (holes and all), not the planner's own number.
"""

from __future__ import annotations

import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import shapely
from shapely import LineString, Polygon, box

from bambi_fw.coverage import Camera, CoverageInputError, Field, plan_coverage
from bambi_fw.geo import LocalTangentPlane

HOME = LocalTangentPlane(46.45, 11.49, 0.0)
CAM = Camera(40.0)


def ll(en: list[tuple[float, float]]) -> np.ndarray:
    a = np.asarray(en, dtype=float)
    lat, lon, _ = HOME.from_enu(np.column_stack([a, np.zeros(len(a))]))
    return np.column_stack([lon, lat])


def ring_text(en: list[tuple[float, float]]) -> str:
    return " ".join(f"{lon:.9f},{lat:.9f},0" for lon, lat in ll(list(en) + [en[0]]))


def frames(path) -> shapely.Geometry:  # type: ignore[no-untyped-def]
    rects = []
    hl, hw = CAM.footprint_length_m / 2.0, CAM.swath_width_m / 2.0
    for c, h in zip(path.captures_en, path.capture_heading_deg):
        u = np.array([math.sin(math.radians(h)), math.cos(math.radians(h))])
        w = np.array([-u[1], u[0]])
        rects.append(Polygon([c + hl * u + hw * w, c + hl * u - hw * w, c - hl * u - hw * w, c - hl * u + hw * w]))
    return shapely.union_all(rects)


FIELD = [(0.0, 0.0), (300.0, 0.0), (300.0, 200.0), (0.0, 200.0)]
POND = [(110.0, 70.0), (190.0, 70.0), (190.0, 130.0), (110.0, 130.0)]
PARCEL_B = [(450.0, 0.0), (650.0, 0.0), (650.0, 250.0), (450.0, 250.0)]
U_SHAPE = [(0, 0), (300, 0), (300, 250), (200, 250), (200, 80), (100, 80), (100, 250), (0, 250)]
COMB = [(0, 0), (400, 0), (400, 300), (330, 300), (330, 60), (240, 60), (240, 300), (160, 300),
        (160, 60), (70, 60), (70, 300), (0, 300)]
CONVEX = {
    "rectangle 5 ha": [(0, 0), (250, 0), (250, 200), (0, 200)],
    "rotated 9 ha": [(0, 0), (250, 120), (130, 370), (-120, 250)],
    "triangle 6 ha": [(0, 0), (400, 0), (200, 300)],
    "pentagon 11 ha": [(0, 0), (300, -40), (420, 150), (260, 330), (-30, 260)],
}


def main() -> int:
    tmp = Path(tempfile.mkdtemp())
    kml_pond = tmp / "pond.kml"
    kml_pond.write_text(
        '<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Document><Placemark><name>m</name>'
        f"<Polygon><outerBoundaryIs><LinearRing><coordinates>{ring_text(FIELD)}</coordinates></LinearRing>"
        f"</outerBoundaryIs><innerBoundaryIs><LinearRing><coordinates>{ring_text(POND)}</coordinates>"
        "</LinearRing></innerBoundaryIs></Polygon></Placemark></Document></kml>")
    plon, plat = ll([(10.0, 10.0)])[0]
    kml_point = tmp / "point.kml"
    kml_point.write_text(
        '<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Document>'
        f"<Placemark><name>gate</name><Point><coordinates>{plon},{plat},0</coordinates></Point></Placemark>"
        f"<Placemark><name>m</name><Polygon><outerBoundaryIs><LinearRing><coordinates>{ring_text(FIELD)}"
        "</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark></Document></kml>")

    def closed(en: list[tuple[float, float]]) -> list[list[float]]:
        return ll(list(en) + [en[0]]).tolist()

    two = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "a"}, "geometry": {"type": "Polygon", "coordinates": [closed(FIELD)]}},
        {"type": "Feature", "properties": {"name": "b"}, "geometry": {"type": "Polygon", "coordinates": [closed(PARCEL_B)]}}]}
    strip = [(0.0, 0.0), (400.0, 0.0), (400.0, 20.0), (0.0, 20.0)]
    tiny = [(50.0, 50.0), (65.0, 50.0), (65.0, 62.0), (50.0, 62.0)]
    cases = [
        ("KML pond (innerBoundaryIs)", lambda: Field.load(kml_pond), [Polygon(FIELD, [POND])]),
        ("GeoJSON polygon with hole", lambda: Field.from_geojson({"type": "Polygon", "coordinates": [closed(FIELD), closed(POND)]}),
         [Polygon(FIELD, [POND])]),
        ("FeatureCollection, two parcels", lambda: Field.from_geojson(two), [Polygon(FIELD), Polygon(PARCEL_B)]),
        ("MultiPolygon, two parcels", lambda: Field.from_geojson({"type": "MultiPolygon", "coordinates": [[closed(FIELD)], [closed(PARCEL_B)]]}),
         [Polygon(FIELD), Polygon(PARCEL_B)]),
        ("KML, Point placemark first", lambda: Field.load(kml_point), [Polygon(FIELD)]),
        ("U shape", lambda: Field.from_lonlat(ll(U_SHAPE)), [Polygon(U_SHAPE)]),
        ("3-prong comb", lambda: Field.from_lonlat(ll(COMB)), [Polygon(COMB)]),
        ("strip 20 m x 400 m", lambda: Field.from_lonlat(ll(strip)), [Polygon(strip)]),
        ("field 15 m x 12 m", lambda: Field.from_lonlat(ll(tiny)), [Polygon(tiny)]),
        ("lon/lat swapped", lambda: Field.from_lonlat(ll(FIELD)[:, ::-1]), [Polygon(FIELD)]),
    ]
    print("| case | result | coverage by an independent union (per parcel) | lanes | cells | lane length over gaps / path |")
    print("|---|---|---|---|---|---|")
    for name, make, truths in cases:
        t0 = time.perf_counter()
        try:
            p = plan_coverage(make(), CAM, origin=HOME)
        except CoverageInputError as exc:
            print(f"| {name} | error: {str(exc)[:60]}...{str(exc)[str(exc).find(' The coordinates'):][:90]} | - | - | - | - |")
            continue
        f = frames(p)
        shares = ", ".join(f"{100 * f.intersection(t).area / t.area:.2f} %" for t in truths)
        union = shapely.union_all(truths)
        outside = box(*union.bounds).buffer(50.0).difference(union)
        wp = p.waypoints_ned[:, [1, 0]]
        gap = sum(LineString([wp[k], wp[k + 1]]).intersection(outside).length for k in np.nonzero(p.segment_is_lane)[0])
        print(f"| {name} | plan ({time.perf_counter() - t0:.2f} s) | {shares} | {p.n_lanes} | {len(p.cells_en)} | "
              f"{100 * gap / p.length_m:.2f} % |")
    print()
    print("| convex field | turn | survey path / (area / lane spacing) | coverage |")
    print("|---|---|---|---|")
    for name, shape in CONVEX.items():
        for turn in ("arc", "corner"):
            p = plan_coverage(Field.from_lonlat(ll(shape)), CAM, origin=HOME, turn=turn)  # type: ignore[arg-type]
            truth = Polygon(shape)
            lanes = np.nonzero(p.segment_is_lane)[0]
            wp = p.waypoints_ned
            survey = float(np.sum(np.linalg.norm(np.diff(wp[lanes[0] : lanes[-1] + 2], axis=0), axis=1)))
            ratio = survey / (truth.area / CAM.lane_spacing_m)
            print(f"| {name} | {turn} | {ratio:.3f} | {100 * frames(p).intersection(truth).area / truth.area:.2f} % |")
    print()
    for label, cam in (("altitude 0.001 m", Camera(0.001)), ("overlap 0.9999999", Camera(40.0, overlap=0.9999999)),
                       ("overlap 0.99", Camera(40.0, overlap=0.99))):
        t0 = time.perf_counter()
        try:
            p = plan_coverage(Field.from_lonlat(ll(FIELD)), cam, origin=HOME, lane_heading_deg=90.0)
            print(f"- {label}: planned in {time.perf_counter() - t0:.2f} s, {p.n_lanes} lanes, warning: {p.warnings[0]}")
        except CoverageInputError as exc:
            print(f"- {label}: refused in {time.perf_counter() - t0:.3f} s: {exc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
