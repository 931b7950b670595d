"""Coverage path over a field, in the local NED frame of an origin (home / PX4's EKF origin).

Pipeline: parcels (holes removed) minus no-fly areas -> boustrophedon cells for the lane
heading (:mod:`bambi_fw.coverage.decompose`) -> lanes per cell, ``lane_spacing_m`` apart and
trimmed so the footprint just reaches the cell edge -> cell order and entry way
(:mod:`bambi_fw.coverage.route`) -> transit legs around no-fly areas -> capture positions
every trigger distance along each lane -> coverage of the field by the union of the captured
frames (shapely), per parcel.

A cell narrower than one swath is flown as one centre lane; a cell shorter than one footprint
as one capture point (hover). Turns are semicircles (``turn="arc"``) or corners
(``turn="corner"``), after a straight run-out to the outer lane end (and ``turnaround_m``).
The ground is flat at the origin's height (``down = -altitude_agl_m``) unless a terrain model is
applied afterwards (:mod:`bambi_fw.coverage.terrain`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Literal, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely import MultiPolygon, Point, Polygon, box
from shapely.affinity import affine_transform
from shapely.geometry.base import BaseGeometry

from bambi_fw.coverage.camera import Camera
from bambi_fw.coverage.decompose import boustrophedon_cells, polygons
from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.coverage.field import Field
from bambi_fw.coverage.route import EXACT_MAX_CELLS, TransitRouter, order_cells
from bambi_fw.geo import LocalTangentPlane

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
TurnKind = Literal["arc", "corner"]
HeadingMode = Literal["global", "per-cell"]
TriggerMode = Literal["distance", "hover"]
Origin = LocalTangentPlane | Sequence[float] | None

#: Work bounds: beyond these the plan is refused with the estimate; above the warn values it
#: is planned with a warning.
MAX_LANES = 5000
MAX_PATH_KM = 2000.0
MAX_CAPTURES = 200_000
WARN_LANES = 300
WARN_CAPTURES = 20_000


@dataclass(frozen=True)
class PointObstacle:
    """A pole, tree or mast the path keeps clear of.

    Attributes:
        lat_deg, lon_deg: position, degrees WGS84.
        radius_m: radius of the object itself, metres (>= 0); the planner adds its margin.
        name: label for reports.
    """

    lat_deg: float
    lon_deg: float
    radius_m: float = 1.0
    name: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.lat_deg) and abs(self.lat_deg) <= 90.0
                and math.isfinite(self.lon_deg) and abs(self.lon_deg) <= 180.0):
            raise CoverageInputError(
                f"obstacle {self.name or ''} position ({self.lat_deg!r}, {self.lon_deg!r}) is not "
                "a latitude/longitude in degrees; give LAT,LON,RADIUS"
            )
        if not (math.isfinite(self.radius_m) and 0.0 <= self.radius_m <= 1000.0):
            raise CoverageInputError(f"obstacle radius_m={self.radius_m!r} must be in [0, 1000] m")


@dataclass(frozen=True)
class CoveragePath:
    """A coverage path in the local NED frame of ``origin``.

    Attributes:
        waypoints_ned: (N, 3) waypoints, metres, NED about ``origin``; down = -(terrain + AGL).
        altitude_agl_m: (N,) height above ground at each waypoint, metres.
        segment_is_lane: (N-1,) True where the segment from waypoint k to k+1 is a survey lane.
        origin: the tangent plane the waypoints are expressed in.
        field_en: the area to survey (parcels minus holes minus no-fly polygons), (east, north) m.
        lane_heading_deg: heading of the first lane, degrees clockwise from north (NED yaw).
        lane_spacing_m: distance between lanes, metres.
        swath_width_m: footprint width across track, metres.
        footprint_length_m: footprint length along track, metres.
        n_lanes: number of survey lanes (capture points count as lanes of length 0).
        coverage_share: share of ``field_en`` inside the union of the captured frames, 0..1.
        turn: "arc" or "corner".
        turn_radius_m: radius of the semicircle turns, metres (NaN for corner turns).
        captures_en: (K, 2) capture positions, (east, north) metres.
        capture_heading_deg: (K,) direction of travel at each capture, degrees from north.
        trigger: "distance" (camera triggered every ``trigger_distance_m`` on lanes) or "hover".
        trigger_distance_m: distance between captures along a lane, metres.
        terrain_m: (N,) ground height above the origin under each waypoint, metres (0 = flat).
        parcels_en: each parcel (holes removed), (east, north) metres.
        parcel_names: a name per parcel.
        cells_en: the boustrophedon cells, (east, north) metres.
        cell_heading_deg: lane axis of each cell, degrees from north, in [0, 180).
        nofly_en: keep-out area (no-fly polygons and obstacle discs with margin), or empty.
        coverage_per_parcel: per parcel share covered, 0..1.
        stats: lengths, shares and bound ratio (see :meth:`stats_dict`).
        warnings: things the pilot must know (work bounds, blocked legs, low coverage).
        notes: what was assumed (origin, skipped placemarks).
    """

    waypoints_ned: FloatArray
    altitude_agl_m: FloatArray
    segment_is_lane: BoolArray
    origin: LocalTangentPlane
    field_en: Polygon | MultiPolygon
    lane_heading_deg: float
    lane_spacing_m: float
    swath_width_m: float
    footprint_length_m: float
    n_lanes: int
    coverage_share: float
    turn: str
    turn_radius_m: float
    captures_en: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    capture_heading_deg: FloatArray = field(default_factory=lambda: np.zeros(0))
    trigger: str = "distance"
    trigger_distance_m: float = float("nan")
    terrain_m: FloatArray | None = None
    parcels_en: tuple[Polygon, ...] = ()
    parcel_names: tuple[str, ...] = ()
    cells_en: tuple[Polygon, ...] = ()
    cell_heading_deg: tuple[float, ...] = ()
    nofly_en: BaseGeometry = field(default_factory=Polygon)
    coverage_per_parcel: tuple[float, ...] = ()
    stats: dict[str, float] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def length_m(self) -> float:
        """Total 3-D path length, metres."""
        return float(np.sum(np.linalg.norm(np.diff(self.waypoints_ned, axis=0), axis=1)))

    @property
    def lane_length_m(self) -> float:
        """Length of the survey lanes only, metres."""
        seg = np.linalg.norm(np.diff(self.waypoints_ned, axis=0), axis=1)
        return float(np.sum(seg[self.segment_is_lane]))

    def turn_speed_limit_m_s(self, lateral_acc_m_s2: float) -> float:
        """Highest constant speed through the arc turns at a lateral acceleration, m/s."""
        if not math.isfinite(self.turn_radius_m):
            return 0.0
        return math.sqrt(lateral_acc_m_s2 * self.turn_radius_m)

    def waypoints_wgs84(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(lat_deg, lon_deg, alt_m) of the waypoints; alt is ellipsoidal height."""
        return self.origin.from_ned(self.waypoints_ned)

    def captures_wgs84(self) -> tuple[FloatArray, FloatArray]:
        """(lat_deg, lon_deg) of the capture positions."""
        enu = np.column_stack([self.captures_en, np.zeros(len(self.captures_en))])
        lat, lon, _ = self.origin.from_enu(enu)
        return lat, lon

    # -- GeoJSON ---------------------------------------------------------------------------------
    def _geom_ll(self, g: BaseGeometry) -> dict[str, Any]:
        def ring(coords: Any) -> list[list[float]]:
            a = np.asarray(coords)[:, :2]
            lat, lon, _ = self.origin.from_enu(np.column_stack([a, np.zeros(len(a))]))
            return np.column_stack([lon, lat]).tolist()

        polys = [p for p in getattr(g, "geoms", [g]) if isinstance(p, Polygon) and not p.is_empty]
        coords = [[ring(p.exterior.coords), *[ring(r.coords) for r in p.interiors]] for p in polys]
        return {"type": "MultiPolygon", "coordinates": coords}

    def to_geojson(self) -> dict[str, Any]:
        """The plan as a GeoJSON FeatureCollection: path, field, parcels, cells, captures, no-fly.

        Path coordinates are (lon, lat, ellipsoidal height); the origin is stored in the
        properties so that readers can rebuild exactly the same local frame.
        """
        lat, lon, alt = self.waypoints_wgs84()
        clat, clon = self.captures_wgs84()
        props = {
            "kind": "coverage_path",
            "origin_lat_deg": self.origin.origin_lat_deg,
            "origin_lon_deg": self.origin.origin_lon_deg,
            "origin_alt_m": self.origin.origin_alt_m,
            "altitude_agl_m": self.altitude_agl_m.tolist(),
            "terrain_m": None if self.terrain_m is None else self.terrain_m.tolist(),
            "segment_is_lane": self.segment_is_lane.tolist(),
            "lane_heading_deg": self.lane_heading_deg,
            "lane_spacing_m": self.lane_spacing_m,
            "swath_width_m": self.swath_width_m,
            "footprint_length_m": self.footprint_length_m,
            "n_lanes": self.n_lanes,
            "coverage_share": self.coverage_share,
            "coverage_per_parcel": list(self.coverage_per_parcel),
            "turn": self.turn,
            "turn_radius_m": None if not math.isfinite(self.turn_radius_m) else self.turn_radius_m,
            "trigger": self.trigger,
            "trigger_distance_m": self.trigger_distance_m,
            "length_m": self.length_m,
            "stats": self.stats,
            "warnings": list(self.warnings),
            "notes": list(self.notes),
        }
        feats: list[dict[str, Any]] = [
            {"type": "Feature", "properties": props,
             "geometry": {"type": "LineString", "coordinates": np.column_stack([lon, lat, alt]).tolist()}},
            {"type": "Feature", "properties": {"kind": "field"}, "geometry": self._geom_ll(self.field_en)},
            {"type": "Feature",
             "properties": {"kind": "captures", "heading_deg": self.capture_heading_deg.tolist()},
             "geometry": {"type": "MultiPoint", "coordinates": np.column_stack([clon, clat]).tolist()}},
        ]
        for name, p in zip(self.parcel_names, self.parcels_en):
            feats.append({"type": "Feature", "properties": {"kind": "parcel", "name": name},
                          "geometry": self._geom_ll(p)})
        for h, c in zip(self.cell_heading_deg, self.cells_en):
            feats.append({"type": "Feature", "properties": {"kind": "cell", "heading_deg": h},
                          "geometry": self._geom_ll(c)})
        if not self.nofly_en.is_empty:
            feats.append({"type": "Feature", "properties": {"kind": "nofly"},
                          "geometry": self._geom_ll(self.nofly_en)})
        return {"type": "FeatureCollection", "features": feats}

    @classmethod
    def from_geojson(cls, data: dict[str, Any]) -> "CoveragePath":
        """Rebuild a path written by :meth:`to_geojson`."""
        feats = data.get("features") if isinstance(data, dict) else None
        if not feats:
            raise CoverageInputError("path GeoJSON must be a FeatureCollection from 'bambi-fw plan'")
        by_kind: dict[str, list[dict[str, Any]]] = {}
        for f in feats:
            by_kind.setdefault(str((f.get("properties") or {}).get("kind")), []).append(f)
        if "coverage_path" not in by_kind:
            raise CoverageInputError(
                "path GeoJSON has no feature with properties.kind == 'coverage_path'; "
                "write it with 'bambi-fw plan'"
            )
        path_feat = by_kind["coverage_path"][0]
        p = path_feat["properties"]
        try:
            origin = LocalTangentPlane(p["origin_lat_deg"], p["origin_lon_deg"], p["origin_alt_m"])
        except KeyError as exc:
            raise CoverageInputError(f"path GeoJSON properties lack {exc.args[0]!r}") from exc
        coords = np.asarray(path_feat["geometry"]["coordinates"], dtype=np.float64)
        if coords.ndim != 2 or coords.shape[1] != 3 or len(coords) < 2:
            raise CoverageInputError("path LineString needs >= 2 (lon, lat, alt) coordinates")
        ned = origin.to_ned(coords[:, 1], coords[:, 0], coords[:, 2])

        def geom_en(f: dict[str, Any]) -> BaseGeometry:
            g = f["geometry"]
            polys = g["coordinates"] if g["type"] == "MultiPolygon" else [g["coordinates"]]
            out = []
            for rings in polys:
                en = [origin.to_enu(np.asarray(r)[:, 1], np.asarray(r)[:, 0], origin.origin_alt_m)[:, :2]
                      for r in rings]
                out.append(Polygon(en[0], en[1:]))
            return shapely.union_all(out) if out else Polygon()

        field_en = geom_en(by_kind["field"][0]) if "field" in by_kind else Polygon()
        captures = np.zeros((0, 2))
        cap_heading = np.zeros(0)
        if "captures" in by_kind:
            cf = by_kind["captures"][0]
            cc = np.asarray(cf["geometry"]["coordinates"], dtype=np.float64).reshape(-1, 2)
            if len(cc):
                captures = origin.to_enu(cc[:, 1], cc[:, 0], origin.origin_alt_m)[:, :2]
            cap_heading = np.asarray(cf["properties"].get("heading_deg", []), dtype=np.float64)
        radius = p.get("turn_radius_m")
        terrain = p.get("terrain_m")
        return cls(
            waypoints_ned=ned,
            altitude_agl_m=np.asarray(p.get("altitude_agl_m", -ned[:, 2]), dtype=np.float64),
            segment_is_lane=np.asarray(p.get("segment_is_lane", [True] * (len(ned) - 1)), dtype=bool),
            origin=origin,
            field_en=field_en,
            lane_heading_deg=float(p.get("lane_heading_deg", float("nan"))),
            lane_spacing_m=float(p.get("lane_spacing_m", float("nan"))),
            swath_width_m=float(p.get("swath_width_m", float("nan"))),
            footprint_length_m=float(p.get("footprint_length_m", float("nan"))),
            n_lanes=int(p.get("n_lanes", 0)),
            coverage_share=float(p.get("coverage_share", float("nan"))),
            turn=str(p.get("turn", "corner")),
            turn_radius_m=float("nan") if radius is None else float(radius),
            captures_en=captures,
            capture_heading_deg=cap_heading,
            trigger=str(p.get("trigger", "distance")),
            trigger_distance_m=float(p.get("trigger_distance_m", float("nan"))),
            terrain_m=None if terrain is None else np.asarray(terrain, dtype=np.float64),
            parcels_en=tuple(geom_en(f) for f in by_kind.get("parcel", [])),
            parcel_names=tuple(str(f["properties"].get("name", "")) for f in by_kind.get("parcel", [])),
            cells_en=tuple(geom_en(f) for f in by_kind.get("cell", [])),
            cell_heading_deg=tuple(float(f["properties"].get("heading_deg", 0.0)) for f in by_kind.get("cell", [])),
            nofly_en=geom_en(by_kind["nofly"][0]) if "nofly" in by_kind else Polygon(),
            coverage_per_parcel=tuple(float(v) for v in p.get("coverage_per_parcel", [])),
            stats=dict(p.get("stats") or {}),
            warnings=tuple(p.get("warnings") or ()),
            notes=tuple(p.get("notes") or ()),
        )


# == geometry helpers ==============================================================================
def _lane_axes(heading_deg: float) -> tuple[FloatArray, FloatArray]:
    """Along-lane unit u and right-hand cross unit w, both in (east, north)."""
    psi = math.radians(heading_deg)
    u = np.array([math.sin(psi), math.cos(psi)])
    w = np.array([math.cos(psi), -math.sin(psi)])
    return u, w


def _to_lane_frame(geom: BaseGeometry, heading_deg: float) -> BaseGeometry:
    u, w = _lane_axes(heading_deg)
    # (a, c) = (p.u, p.w); shapely's affine matrix is [a, b, d, e, xoff, yoff].
    return affine_transform(geom, [u[0], u[1], w[0], w[1], 0.0, 0.0])


def _from_lane_frame(geom: BaseGeometry, heading_deg: float) -> BaseGeometry:
    u, w = _lane_axes(heading_deg)
    return affine_transform(geom, [u[0], w[0], u[1], w[1], 0.0, 0.0])


def frame_polygons(centres_en: FloatArray, heading_deg: FloatArray, length_m: float | FloatArray,
                   width_m: float | FloatArray) -> list[Polygon]:
    """Camera frames (rectangles) centred at ``centres_en``, long side along ``heading_deg``."""
    c = np.asarray(centres_en, dtype=np.float64).reshape(-1, 2)
    psi = np.radians(np.asarray(heading_deg, dtype=np.float64).reshape(-1))
    u = np.column_stack([np.sin(psi), np.cos(psi)])
    w = np.column_stack([np.cos(psi), -np.sin(psi)])
    hl = np.broadcast_to(np.asarray(length_m, dtype=np.float64) / 2.0, (len(c),))[:, None]
    hw = np.broadcast_to(np.asarray(width_m, dtype=np.float64) / 2.0, (len(c),))[:, None]
    corners = np.stack([c + hl * u + hw * w, c + hl * u - hw * w, c - hl * u - hw * w, c - hl * u + hw * w], axis=1)
    return list(shapely.polygons(corners))


# == cells and lanes ===============================================================================
@dataclass
class _Cell:
    heading_deg: float
    poly_lane: Polygon
    lanes: list[tuple[float, float, float]]  # (c, a_lo, a_hi) in the lane frame

    def cost(self, turn: str) -> float:
        lane_len = sum(hi - lo for _, lo, hi in self.lanes)
        turns = 0.0
        for (c0, lo0, hi0), (c1, lo1, hi1) in zip(self.lanes[:-1], self.lanes[1:]):
            dc = abs(c1 - c0)
            turns += (math.pi * dc / 2.0 if turn == "arc" else dc) + abs(hi1 - hi0) / 2.0 + abs(lo1 - lo0) / 2.0
        return lane_len + turns


def _clip_lane(c: float, lo: float, hi: float, nofly_lane: BaseGeometry | None) -> tuple[float, float] | None:
    """The longest part of the lane y = c, x in [lo, hi] outside the no-fly area (lane frame)."""
    if nofly_lane is None or nofly_lane.is_empty:
        return lo, hi
    if lo == hi:
        return None if nofly_lane.contains(Point(lo, c)) else (lo, hi)
    rest = shapely.LineString([(lo, c), (hi, c)]).difference(nofly_lane)
    parts = [g for g in getattr(rest, "geoms", [rest]) if not g.is_empty and g.length > 0]
    if not parts:
        return None
    best = max(parts, key=lambda g: g.length)
    x0, _, x1, _ = best.bounds
    return float(x0), float(x1)


def _lane_layout(poly_lane: Polygon, camera: Camera, nofly_lane: BaseGeometry | None = None
                 ) -> list[tuple[float, float, float]]:
    a_min, c_min, a_max, c_max = poly_lane.bounds
    extent = c_max - c_min
    spacing = camera.lane_spacing_m
    n = max(1, math.ceil((extent - camera.swath_width_m) / spacing - 1e-9) + 1)
    first = c_min + (extent - (n - 1) * spacing) / 2.0
    centres = first + spacing * np.arange(n)
    half_s, half_f = camera.swath_width_m / 2.0, camera.footprint_length_m / 2.0
    strips = shapely.intersection(poly_lane, shapely.box(a_min - 1.0, centres - half_s, a_max + 1.0, centres + half_s))
    lanes = []
    for c, strip in zip(centres, strips):
        if strip.is_empty or strip.area <= 0.0:
            continue
        lo, _, hi, _ = strip.bounds
        a_lo, a_hi = lo + half_f, hi - half_f
        if a_lo > a_hi:  # shorter than one footprint: a single capture at its middle
            a_lo = a_hi = (lo + hi) / 2.0
        clipped = _clip_lane(float(c), float(a_lo), float(a_hi), nofly_lane)
        if clipped is not None:
            lanes.append((float(c), clipped[0], clipped[1]))
    return lanes


def _cells_at(region_en: BaseGeometry, heading: float, camera: Camera, simplify_m: float,
              nofly_en: BaseGeometry | None = None) -> list[_Cell]:
    region_lane = _to_lane_frame(region_en, heading)
    nofly_lane = _to_lane_frame(nofly_en, heading) if nofly_en is not None and not nofly_en.is_empty else None
    if simplify_m > 0:
        simple = region_lane.simplify(simplify_m, preserve_topology=True)
        region_lane = simple if not simple.is_empty else region_lane
    out = []
    for cell in boustrophedon_cells(region_lane):
        lanes = _lane_layout(cell, camera, nofly_lane)
        if lanes:
            out.append(_Cell(heading, cell, lanes))
    return out


def _cell_route(cell: _Cell, way: int, turn: str, arc_step_deg: float, turnaround_m: float
                ) -> tuple[FloatArray, list[bool]]:
    """(east, north) waypoints and lane flags for flying ``cell`` one of four ways.

    way bit 0: start on the last lane (highest c) instead of the first; bit 1: first lane in -a.
    """
    lanes = cell.lanes[::-1] if way & 1 else list(cell.lanes)
    positive = not (way & 2)
    pts: list[tuple[float, float]] = []
    flags: list[bool] = []

    def add(p: tuple[float, float], lane: bool) -> None:
        if pts:
            flags.append(lane)
        pts.append(p)

    for k, (c, lo, hi) in enumerate(lanes):
        start, end = (lo, hi) if positive else (hi, lo)
        sgn = 1.0 if positive else -1.0
        if k == 0 and turnaround_m > 0:
            add((start - sgn * turnaround_m, c), False)
        add((start, c), False)
        if end != start:
            add((end, c), True)
        if k + 1 < len(lanes):
            c1, lo1, hi1 = lanes[k + 1]
            nxt_start = hi1 if positive else lo1  # next lane flies the other way
            if turn == "arc":
                # A semicircle on the chord from this lane's end to the next lane's start (after
                # any run-out); with lanes of unequal length the chord is oblique, which is
                # shorter than running out to the outer end first.
                a0, a1 = end + sgn * turnaround_m, nxt_start + sgn * turnaround_m
                if a0 != end:
                    add((a0, c), False)
                mid = np.array([(a0 + a1) / 2.0, (c + c1) / 2.0])
                half = np.array([a0, c]) - mid
                out = np.array([sgn, 0.0])  # bulge beyond the lane ends
                n = max(2, math.ceil(180.0 / arc_step_deg))
                r = float(np.hypot(*half))
                perp = np.array([-half[1], half[0]]) / r
                perp = perp if np.dot(perp, out) >= 0 else -perp
                for phi in np.linspace(0.0, math.pi, n + 1)[1:-1]:
                    q = mid + half * math.cos(phi) + perp * r * math.sin(phi)
                    add((float(q[0]), float(q[1])), False)
                add((a1, c1), False)
            else:
                a_t = (max(end, nxt_start) if positive else min(end, nxt_start)) + sgn * turnaround_m
                if a_t != end:
                    add((a_t, c), False)
                add((a_t, c1), False)
            positive = not positive
        elif turnaround_m > 0:
            add((end + sgn * turnaround_m, c), False)
    u, w = _lane_axes(cell.heading_deg)
    ac = np.asarray(pts, dtype=np.float64)
    return ac[:, :1] * u + ac[:, 1:2] * w, flags


# == the planner ===================================================================================
def _resolve_origin(field: Field, origin: Origin) -> tuple[LocalTangentPlane, bool]:
    if isinstance(origin, LocalTangentPlane):
        return origin, True
    if origin is None:
        lat, lon = field.centroid_lat_lon_deg
        return LocalTangentPlane(lat, lon, 0.0), False
    try:
        vals = [float(v) for v in origin]
    except (TypeError, ValueError) as exc:
        raise CoverageInputError(f"origin must be (lat_deg, lon_deg[, alt_m]) numbers: {exc}") from exc
    if len(vals) not in (2, 3):
        raise CoverageInputError(
            "origin must be a LocalTangentPlane or (lat_deg, lon_deg[, alt_m]); "
            f"got {len(vals)} numbers"
        )
    return LocalTangentPlane(vals[0], vals[1], vals[2] if len(vals) == 3 else 0.0), True


def _check_position(field: Field, ltp: LocalTangentPlane, target: BaseGeometry, max_start_m: float) -> None:
    d = float(target.distance(Point(0.0, 0.0)))
    if d <= max_start_m:
        return
    hint = ""
    try:
        sw = field.swapped().polygon_en(ltp)
        if float(sw.distance(Point(0.0, 0.0))) <= max_start_m:
            hint = (" The coordinates look swapped: read as (lat, lon) the field lies next to the "
                    "home position. GeoJSON and KML store (lon, lat); swap the two columns.")
    except (CoverageInputError, ValueError):
        pass
    lat, lon = field.centroid_lat_lon_deg
    raise CoverageInputError(
        f"the field (centroid {lat:.5f}N {lon:.5f}E) is {d / 1000.0:.1f} km from the origin/home "
        f"{ltp.origin_lat_deg:.5f}N {ltp.origin_lon_deg:.5f}E (limit max_start_distance_m="
        f"{max_start_m:.0f} m).{hint or ' Give the take-off point as origin, or check the file.'}"
    )


def _heading_candidates(region: BaseGeometry) -> list[float]:
    cands = set(float(h) for h in np.arange(0.0, 180.0, 15.0))
    edges = []
    for p in polygons(region):
        xy = np.asarray(p.exterior.coords)
        d = np.diff(xy, axis=0)
        edges.extend(zip(np.hypot(d[:, 0], d[:, 1]), np.degrees(np.arctan2(d[:, 0], d[:, 1])) % 180.0))
    edges.sort(reverse=True)
    for _, h in edges[:8]:
        cands.add(round(float(h), 3) % 180.0)
    mrr = region.minimum_rotated_rectangle
    if isinstance(mrr, Polygon):
        xy = np.asarray(mrr.exterior.coords)
        d = xy[1] - xy[0]
        h = math.degrees(math.atan2(d[0], d[1])) % 180.0
        # rounding can give 180.0 (h = 179.9996): wrapped like the edge headings
        cands.update({round(h, 3) % 180.0, round((h + 90.0) % 180.0, 3) % 180.0})
    return sorted(cands)


def _estimate_work(region: BaseGeometry, camera: Camera) -> tuple[float, float, float]:
    """(lanes, lane length m, captures) estimated from area and width, before any planning."""
    mrr = region.minimum_rotated_rectangle
    xy = np.asarray(mrr.exterior.coords) if isinstance(mrr, Polygon) else np.zeros((3, 2))
    sides = np.hypot(*np.diff(xy[:3], axis=0).T)
    width = float(np.min(sides)) if len(sides) else 0.0
    lanes = max(1.0, width / camera.lane_spacing_m)
    length = region.area / camera.lane_spacing_m
    return lanes, length, length / camera.trigger_distance_m + lanes


def plan_coverage(
    field: Field,
    camera: Camera,
    origin: Origin = None,
    lane_heading_deg: float | None = None,
    turn: TurnKind = "arc",
    *,
    arc_step_deg: float = 15.0,
    transit: bool = True,
    max_start_distance_m: float = 2000.0,
    heading_mode: HeadingMode = "global",
    exclusions: Sequence[Field] = (),
    obstacles: Sequence[PointObstacle] = (),
    obstacle_margin_m: float = 5.0,
    turnaround_m: float = 0.0,
    trigger: TriggerMode = "distance",
    min_coverage: float = 0.995,
) -> CoveragePath:
    """Plan a coverage path over ``field`` for ``camera``.

    Args:
        field: the parcels (WGS84), holes are not surveyed.
        camera: camera, height above ground, side and front overlap.
        origin: local frame origin and start/return point (PX4's EKF origin / home):
            a LocalTangentPlane or (lat_deg, lon_deg[, alt_m]); default the field centroid.
        lane_heading_deg: lane direction, degrees clockwise from north; None searches the
            polygon's edge directions and 15-degree steps for the shortest path.
        turn: "arc" (semicircle of diameter = lane spacing) or "corner" (two sharp corners).
        arc_step_deg: angular step of the semicircle polyline, degrees.
        transit: start at the origin and return to it, at survey height.
        max_start_distance_m: refuse an origin farther than this from the field, metres.
        heading_mode: "global" (one heading for every cell) or "per-cell" (each cell picks its
            own from its edges and 15-degree steps).
        exclusions: no-fly polygons: neither surveyed nor entered (plus ``obstacle_margin_m``).
        obstacles: poles and trees: the path keeps ``radius_m + obstacle_margin_m`` from them.
        obstacle_margin_m: clearance added around exclusions and obstacles, metres.
        turnaround_m: straight run-out beyond each lane end before turning, metres.
        trigger: "distance" (trigger every ``camera.trigger_distance_m`` on the lanes) or
            "hover" (stop and capture at each capture position).
        min_coverage: warn when the planned coverage of any parcel is below this share.

    Returns:
        The path in the origin's NED frame, with its captures, cells and coverage.

    Raises:
        CoverageInputError: the origin is far from the field (or the coordinates look swapped),
            the work would be unbounded, or an option is out of range.
    """
    if turn not in ("arc", "corner"):
        raise CoverageInputError(f"turn={turn!r} is unknown; use 'arc' or 'corner'")
    if heading_mode not in ("global", "per-cell"):
        raise CoverageInputError(f"heading_mode={heading_mode!r} is unknown; use 'global' or 'per-cell'")
    if trigger not in ("distance", "hover"):
        raise CoverageInputError(f"trigger={trigger!r} is unknown; use 'distance' or 'hover'")
    if not (math.isfinite(arc_step_deg) and 0.0 < arc_step_deg <= 90.0):
        raise CoverageInputError(f"arc_step_deg={arc_step_deg!r} is invalid; use (0, 90] deg")
    if lane_heading_deg is not None and not math.isfinite(lane_heading_deg):
        raise CoverageInputError("lane_heading_deg must be finite degrees or None (automatic)")
    for name, v, hi in (("obstacle_margin_m", obstacle_margin_m, 1000.0), ("turnaround_m", turnaround_m, 1000.0)):
        if not (math.isfinite(v) and 0.0 <= v <= hi):
            raise CoverageInputError(f"{name}={v!r} must be in [0, {hi:g}] m")
    if not (math.isfinite(min_coverage) and 0.0 <= min_coverage <= 1.0):
        raise CoverageInputError(f"min_coverage={min_coverage!r} must be a share in [0, 1]")

    ltp, origin_given = _resolve_origin(field, origin)
    notes = list(field.notes)
    warnings: list[str] = []
    if not origin_given:
        lat, lon = field.centroid_lat_lon_deg
        notes.append(f"no origin/home given: the field centroid {lat:.6f}N {lon:.6f}E is the origin; "
                     "check that this is where the field is (lon/lat order)")
    parcels = [p.polygon_en(ltp) for p in field.parcels]
    parcel_names = [p.name or f"parcel {k + 1}" for k, p in enumerate(field.parcels)]
    union = shapely.union_all(parcels)
    if union.area + 1e-6 < sum(p.area for p in parcels):
        notes.append("parcels overlap; their union is surveyed")
    excl = shapely.union_all([e.polygon_en(ltp) for e in exclusions]) if exclusions else Polygon()
    target = union.difference(excl) if not excl.is_empty else union
    if target.is_empty or target.area <= 0.0:
        raise CoverageInputError("nothing to survey: the no-fly polygons cover the whole field")
    _check_position(field, ltp, union, max_start_distance_m)
    if origin_given is False and max(target.bounds[2] - target.bounds[0], target.bounds[3] - target.bounds[1]) > 20000.0:
        raise CoverageInputError("the field spans more than 20 km; check the coordinates (one stray vertex?)")

    discs = []
    for ob in obstacles:
        e, n, _ = ltp.to_enu(np.array([ob.lat_deg]), np.array([ob.lon_deg]), ltp.origin_alt_m)[0]
        discs.append(Point(float(e), float(n)).buffer(ob.radius_m + obstacle_margin_m, quad_segs=8))
    nofly_parts = ([excl.buffer(obstacle_margin_m)] if not excl.is_empty else []) + discs
    nofly = shapely.union_all(nofly_parts) if nofly_parts else Polygon()
    region = target.difference(nofly) if not nofly.is_empty else target
    if transit and not nofly.is_empty and nofly.contains(Point(0.0, 0.0)):
        raise CoverageInputError("the origin/home lies inside a no-fly area or obstacle margin; move home")

    # Bound the work before doing any of it.
    est_lanes, est_len, est_caps = _estimate_work(target, camera)
    estimate = (f"~{est_lanes:.0f} lanes, ~{est_len / 1000.0:.1f} km of lanes, ~{est_caps:.0f} captures "
                f"(swath {camera.swath_width_m:.3g} m, spacing {camera.lane_spacing_m:.3g} m, trigger "
                f"every {camera.trigger_distance_m:.3g} m)")
    if est_lanes > MAX_LANES or est_len > MAX_PATH_KM * 1000.0 or est_caps > MAX_CAPTURES:
        raise CoverageInputError(
            f"this plan would need {estimate}, beyond the limits ({MAX_LANES} lanes, "
            f"{MAX_PATH_KM:.0f} km, {MAX_CAPTURES} captures); raise the altitude or lower the overlaps"
        )
    if est_lanes > WARN_LANES or est_caps > WARN_CAPTURES or camera.overlap >= 0.9 or camera.front_overlap >= 0.95:
        warnings.append(f"large plan: {estimate}; check altitude and overlaps")

    simplify = min(0.5, 0.02 * camera.lane_spacing_m)
    many = est_lanes > 500

    def plan_cells(heading: float) -> list[_Cell]:
        cells = _cells_at(region, heading, camera, simplify, nofly)
        if heading_mode == "per-cell" and len(cells) > 0:
            out: list[_Cell] = []
            for c in cells:
                c_en = _from_lane_frame(c.poly_lane, heading)
                best = None
                for h in (_heading_candidates(c_en) if not many else [heading]):
                    sub = _cells_at(c_en, h, camera, 0.0, nofly)
                    cost = sum(s.cost(turn) for s in sub) + 2.0 * camera.lane_spacing_m * (len(sub) - 1)
                    if best is None or cost < best[0]:
                        best = (cost, sub)
                assert best is not None
                out.extend(best[1])
            cells = out
        return cells

    def assemble(cells: list[_Cell], exact_max: int = EXACT_MAX_CELLS
                 ) -> tuple[float, list[int], list[int], FloatArray, FloatArray]:
        ways = range(4)
        routes = [[_cell_route(c, w, turn, arc_step_deg, turnaround_m) for w in ways] for c in cells]
        entries = np.array([[r[0][0] for r in rs] for rs in routes])
        exits = np.array([[r[0][-1] for r in rs] for rs in routes])
        home = np.zeros(2) if transit else None
        order, way_idx, transit_len = order_cells(entries, exits, home, home, exact_max)
        inner = sum(_route_len(routes[i][w][0]) for i, w in zip(order, way_idx))
        return transit_len + inner, order, way_idx, entries, exits

    if lane_heading_deg is not None:
        heading0 = float(lane_heading_deg) % 180.0
        cells = plan_cells(heading0)
    else:
        cands = _heading_candidates(target)
        if many:
            cands = cands[:: max(1, len(cands) // 4)]
        best = None
        for h in cands:
            cs = plan_cells(h)
            if not cs:
                continue
            if len(cs) > EXACT_MAX_CELLS + 6:
                total = sum(c.cost(turn) for c in cs) + 2.0 * camera.lane_spacing_m * len(cs)
            else:
                # Comparing headings needs a good order, not the best: exact only when cheap.
                total = assemble(cs, exact_max=6)[0]
            # Ties (within a millimetre) go to fewer lanes, i.e. fewer turns.
            total += 1e-3 * sum(len(c.lanes) for c in cs)
            if best is None or total < best[0] - 1e-6:
                best = (total, h, cs)
        if best is None:
            raise CoverageInputError("no lane fits in the field; check the geometry")
        heading0, cells = best[1], best[2]
    if not cells:
        raise CoverageInputError("no lane fits in the field (no-fly areas and margins cover it?)")

    _, order, way_idx, _, _ = assemble(cells)
    router = TransitRouter(nofly if not nofly.is_empty else None)
    pts: list[FloatArray] = []
    flags: list[bool] = []

    def leg_to(p: FloatArray) -> None:
        if pts:
            for q in router.route(pts[-1], p):
                flags.append(False)
                pts.append(q)
            flags.append(False)
        pts.append(np.asarray(p, dtype=np.float64))

    if transit:
        pts.append(np.zeros(2))
    ordered_cells = [cells[i] for i in order]
    for i, w in zip(order, way_idx):
        wp, fl = _cell_route(cells[i], w, turn, arc_step_deg, turnaround_m)
        leg_to(wp[0])
        for p, f in zip(wp[1:], fl):
            if not f:
                if router.inside(p):
                    # a turn bulging into a no-fly area (the semicircle between two lanes
                    # clipped at a tree): the point is left out and the leg to the next point
                    # outside, at the latest the next lane's start, is routed around
                    continue
                for q in router.route(pts[-1], p):
                    flags.append(False)
                    pts.append(q)
            elif router.blocked(pts[-1], p):
                warnings.append("a lane passes through a no-fly margin; check the plot")
            flags.append(f)
            pts.append(np.asarray(p, dtype=np.float64))
    if transit:
        leg_to(np.zeros(2))
    en = np.asarray(pts)
    seg_flags = np.asarray(flags, dtype=bool)
    # Drop repeated points with their segments (a lane of length 0 keeps its point).
    keep = np.ones(len(en), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(en, axis=0), axis=1) > 1e-6
    seg_flags = seg_flags[keep[1:]]
    en = en[keep]

    # Captures: every trigger distance along each lane plus the lane end; points for 0-length lanes.
    d_trig = camera.trigger_distance_m
    caps: list[FloatArray] = []
    cap_h: list[float] = []
    lane_count = sum(len(c.lanes) for c in ordered_cells)
    for k in np.nonzero(seg_flags)[0]:
        a, b = en[k], en[k + 1]
        length = float(np.hypot(*(b - a)))
        h = math.degrees(math.atan2(b[0] - a[0], b[1] - a[1]))
        s = np.arange(0.0, length, d_trig)
        if length - s[-1] > 1e-6 * max(1.0, length):
            s = np.append(s, length)
        caps.append(a + (s[:, None] / length) * (b - a))
        cap_h.extend([h] * len(s))
    for cell in ordered_cells:
        for c, lo, hi in cell.lanes:
            if hi == lo:  # a single capture point
                u, w = _lane_axes(cell.heading_deg)
                caps.append((lo * u + c * w)[None, :])
                cap_h.append(cell.heading_deg)
    captures = np.vstack(caps) if caps else np.zeros((0, 2))
    capture_heading = np.asarray(cap_h, dtype=np.float64)

    frames = frame_polygons(captures, capture_heading, camera.footprint_length_m, camera.swath_width_m)
    covered = shapely.union_all(frames) if frames else Polygon()
    coverage = float(covered.intersection(target).area / target.area)
    parcel_targets = [p.difference(excl) if not excl.is_empty else p for p in parcels]
    per_parcel = tuple(
        float(covered.intersection(pt).area / pt.area) if pt.area > 0 else 1.0 for pt in parcel_targets
    )
    for name, share in zip(parcel_names, per_parcel):
        if share < min_coverage:
            warnings.append(f"{name}: planned coverage {100 * share:.2f} % is below {100 * min_coverage:.1f} %")

    h = camera.altitude_agl_m
    ned = np.column_stack([en[:, 1], en[:, 0], np.full(len(en), -h)])
    seg_len = np.linalg.norm(np.diff(en, axis=0), axis=1) if len(en) > 1 else np.zeros(0)
    lane_idx = np.nonzero(seg_flags)[0]
    first_lane, last_lane = (int(lane_idx[0]), int(lane_idx[-1]) + 1) if len(lane_idx) else (0, 0)
    survey_len = float(np.sum(seg_len[first_lane:last_lane]))
    lane_len = float(np.sum(seg_len[seg_flags]))
    total_len = float(np.sum(seg_len))
    bound = target.area / camera.lane_spacing_m
    lanes_geom = shapely.union_all([shapely.LineString([en[k], en[k + 1]]) for k in lane_idx]) if len(lane_idx) else None
    over_gap = float(lanes_geom.difference(target.buffer(1e-6)).length) if lanes_geom is not None else 0.0
    stats = {
        "path_length_m": total_len,
        "survey_length_m": survey_len,
        "lane_length_m": lane_len,
        "transit_length_m": total_len - lane_len,
        "transit_share": (total_len - lane_len) / total_len if total_len > 0 else 0.0,
        "area_m2": float(target.area),
        "area_swath_bound_m": float(bound),
        "survey_to_bound_ratio": survey_len / bound if bound > 0 else float("nan"),
        "lane_over_gap_m": over_gap,
        "lane_over_gap_share": over_gap / total_len if total_len > 0 else 0.0,
        "n_cells": float(len(ordered_cells)),
        "n_captures": float(len(captures)),
        "gsd_cm_px": camera.gsd_cm_px,
        "uncovered_m2": float(target.area - covered.intersection(target).area),
    }
    if len(lane_idx):
        d0 = en[lane_idx[0] + 1] - en[lane_idx[0]]
        first_heading = math.degrees(math.atan2(d0[0], d0[1])) % 360.0
    else:
        first_heading = heading0
    return CoveragePath(
        waypoints_ned=ned,
        altitude_agl_m=np.full(len(ned), h),
        segment_is_lane=seg_flags,
        origin=ltp,
        field_en=target,
        lane_heading_deg=float(first_heading),
        lane_spacing_m=camera.lane_spacing_m,
        swath_width_m=camera.swath_width_m,
        footprint_length_m=camera.footprint_length_m,
        n_lanes=lane_count,
        coverage_share=coverage,
        turn=turn,
        turn_radius_m=camera.lane_spacing_m / 2.0 if turn == "arc" else float("nan"),
        captures_en=captures,
        capture_heading_deg=capture_heading,
        trigger=trigger,
        trigger_distance_m=d_trig,
        terrain_m=None,
        parcels_en=tuple(parcel_targets),
        parcel_names=tuple(parcel_names),
        cells_en=tuple(_from_lane_frame(c.poly_lane, c.heading_deg) for c in ordered_cells),
        cell_heading_deg=tuple(c.heading_deg for c in ordered_cells),
        nofly_en=nofly,
        coverage_per_parcel=per_parcel,
        stats=stats,
        warnings=tuple(dict.fromkeys(warnings)),
        notes=tuple(notes),
    )


def _route_len(pts: FloatArray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))) if len(pts) > 1 else 0.0


def with_altitudes(path: CoveragePath, terrain_m: FloatArray, agl_m: FloatArray,
                   waypoints_en: FloatArray | None = None, segment_is_lane: BoolArray | None = None) -> CoveragePath:
    """A copy of ``path`` with new ground heights and AGL (and optionally new waypoints)."""
    en = path.waypoints_ned[:, [1, 0]] if waypoints_en is None else waypoints_en
    ned = np.column_stack([en[:, 1], en[:, 0], -(np.asarray(terrain_m) + np.asarray(agl_m))])
    return replace(path, waypoints_ned=ned, altitude_agl_m=np.asarray(agl_m, dtype=np.float64),
                   terrain_m=np.asarray(terrain_m, dtype=np.float64),
                   segment_is_lane=path.segment_is_lane if segment_is_lane is None else segment_is_lane)
