"""Boustrophedon coverage path over a field polygon, in the local NED frame of an origin.

Lanes run along one heading, ``lane_spacing_m`` apart, and each is trimmed so the camera
footprint just reaches the field edge. Turns are either semicircles joining neighbouring lanes
(``turn="arc"``; a constant-speed generator can fly them at v^2/r lateral acceleration) or two
sharp corners (``turn="corner"``; the feasible generator then blends or stops there).
The ground is taken as flat at the origin's height, so ``down = -altitude_agl_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely import Polygon, box
from shapely.affinity import affine_transform

from bambi_fw.coverage.camera import Camera
from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.coverage.field import Field
from bambi_fw.geo import LocalTangentPlane

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
TurnKind = Literal["arc", "corner"]
Origin = LocalTangentPlane | Sequence[float] | None


@dataclass(frozen=True)
class CoveragePath:
    """A coverage path in the local NED frame of ``origin``.

    Attributes:
        waypoints_ned: (N, 3) waypoints, metres, NED about ``origin``; down = -altitude AGL.
        altitude_agl_m: (N,) height above ground at each waypoint, metres.
        segment_is_lane: (N-1,) True where the segment from waypoint k to k+1 is a survey lane.
        origin: the tangent plane the waypoints are expressed in.
        field_en: the field polygon in (east, north) metres about ``origin``.
        lane_heading_deg: heading of the first lane, degrees clockwise from north (NED yaw).
        lane_spacing_m: distance between lanes, metres.
        swath_width_m: footprint width across track, metres.
        footprint_length_m: footprint length along track, metres.
        n_lanes: number of survey lanes.
        coverage_share: share of the field area inside the lanes' footprints (turns excluded), 0..1.
        turn: "arc" or "corner".
        turn_radius_m: radius of the semicircle turns, metres (NaN for corner turns).
    """

    waypoints_ned: FloatArray
    altitude_agl_m: FloatArray
    segment_is_lane: BoolArray
    origin: LocalTangentPlane
    field_en: Polygon
    lane_heading_deg: float
    lane_spacing_m: float
    swath_width_m: float
    footprint_length_m: float
    n_lanes: int
    coverage_share: float
    turn: str
    turn_radius_m: float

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

    def to_geojson(self) -> dict[str, Any]:
        """The path as a GeoJSON FeatureCollection: the path LineString and the field Polygon.

        Path coordinates are (lon, lat, ellipsoidal height); the origin is stored in the
        properties so that readers can rebuild exactly the same local frame.
        """
        lat, lon, alt = self.waypoints_wgs84()
        ring = np.asarray(self.field_en.exterior.coords)
        enu = np.column_stack([ring, np.zeros(len(ring))])
        flat, flon, _ = self.origin.from_enu(enu)
        props = {
            "kind": "coverage_path",
            "origin_lat_deg": self.origin.origin_lat_deg,
            "origin_lon_deg": self.origin.origin_lon_deg,
            "origin_alt_m": self.origin.origin_alt_m,
            "altitude_agl_m": self.altitude_agl_m.tolist(),
            "segment_is_lane": self.segment_is_lane.tolist(),
            "lane_heading_deg": self.lane_heading_deg,
            "lane_spacing_m": self.lane_spacing_m,
            "swath_width_m": self.swath_width_m,
            "footprint_length_m": self.footprint_length_m,
            "n_lanes": self.n_lanes,
            "coverage_share": self.coverage_share,
            "turn": self.turn,
            "turn_radius_m": None if not math.isfinite(self.turn_radius_m) else self.turn_radius_m,
            "length_m": self.length_m,
        }
        return {
            "type": "FeatureCollection",
            "features": [
                {
                    "type": "Feature",
                    "properties": props,
                    "geometry": {
                        "type": "LineString",
                        "coordinates": np.column_stack([lon, lat, alt]).tolist(),
                    },
                },
                {
                    "type": "Feature",
                    "properties": {"kind": "field"},
                    "geometry": {
                        "type": "Polygon",
                        "coordinates": [np.column_stack([flon, flat]).tolist()],
                    },
                },
            ],
        }

    @classmethod
    def from_geojson(cls, data: dict[str, Any]) -> "CoveragePath":
        """Rebuild a path written by :meth:`to_geojson`."""
        feats = data.get("features") if isinstance(data, dict) else None
        if not feats:
            raise CoverageInputError("path GeoJSON must be a FeatureCollection from 'bambi-fw plan'")
        path_feat = next((f for f in feats if f.get("properties", {}).get("kind") == "coverage_path"), None)
        field_feat = next((f for f in feats if f.get("properties", {}).get("kind") == "field"), None)
        if path_feat is None:
            raise CoverageInputError(
                "path GeoJSON has no feature with properties.kind == 'coverage_path'; "
                "write it with 'bambi-fw plan'"
            )
        p = path_feat["properties"]
        try:
            origin = LocalTangentPlane(p["origin_lat_deg"], p["origin_lon_deg"], p["origin_alt_m"])
        except KeyError as exc:
            raise CoverageInputError(f"path GeoJSON properties lack {exc.args[0]!r}") from exc
        coords = np.asarray(path_feat["geometry"]["coordinates"], dtype=np.float64)
        if coords.ndim != 2 or coords.shape[1] != 3 or len(coords) < 2:
            raise CoverageInputError("path LineString needs >= 2 (lon, lat, alt) coordinates")
        ned = origin.to_ned(coords[:, 1], coords[:, 0], coords[:, 2])
        if field_feat is not None:
            ring = np.asarray(field_feat["geometry"]["coordinates"][0], dtype=np.float64)
            field_en = Polygon(origin.to_enu(ring[:, 1], ring[:, 0], origin.origin_alt_m)[:, :2])
        else:
            field_en = Polygon()
        radius = p.get("turn_radius_m")
        return cls(
            waypoints_ned=ned,
            altitude_agl_m=np.asarray(p.get("altitude_agl_m", -ned[:, 2]), dtype=np.float64),
            segment_is_lane=np.asarray(
                p.get("segment_is_lane", [True] * (len(ned) - 1)), dtype=bool
            ),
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
        )


def _resolve_origin(field: Field, origin: Origin) -> LocalTangentPlane:
    if isinstance(origin, LocalTangentPlane):
        return origin
    if origin is None:
        lat, lon = field.centroid_lat_lon_deg
        return LocalTangentPlane(lat, lon, 0.0)
    vals = [float(v) for v in origin]
    if len(vals) not in (2, 3):
        raise CoverageInputError(
            "origin must be a LocalTangentPlane or (lat_deg, lon_deg[, alt_m]); "
            f"got {len(vals)} numbers"
        )
    return LocalTangentPlane(vals[0], vals[1], vals[2] if len(vals) == 3 else 0.0)


def _lane_axes(heading_deg: float) -> tuple[FloatArray, FloatArray]:
    """Along-lane unit u and right-hand cross unit w, both in (east, north)."""
    psi = math.radians(heading_deg)
    u = np.array([math.sin(psi), math.cos(psi)])
    w = np.array([math.cos(psi), -math.sin(psi)])
    return u, w


def _to_lane_frame(poly_en: Polygon, heading_deg: float) -> Polygon:
    u, w = _lane_axes(heading_deg)
    # (a, c) = (p.u, p.w); shapely's affine matrix is [a, b, d, e, xoff, yoff].
    return affine_transform(poly_en, [u[0], u[1], w[0], w[1], 0.0, 0.0])


def _lane_centres(poly_lane: Polygon, camera: Camera) -> FloatArray:
    _, c_min, _, c_max = poly_lane.bounds
    extent = c_max - c_min
    spacing = camera.lane_spacing_m
    n = max(1, math.ceil((extent - camera.swath_width_m) / spacing - 1e-9) + 1)
    first = c_min + (extent - (n - 1) * spacing) / 2.0
    return np.asarray(first + spacing * np.arange(n), dtype=np.float64)


def _lane_extents(poly_lane: Polygon, centres: FloatArray, camera: Camera) -> list[tuple[float, float, float]]:
    """(c, a_lo, a_hi) per non-empty lane, trimmed by half a footprint length at each end."""
    a_min, _, a_max, _ = poly_lane.bounds
    half_s = camera.swath_width_m / 2.0
    half_f = camera.footprint_length_m / 2.0
    lanes = []
    for c in centres:
        strip = poly_lane.intersection(box(a_min - 1.0, c - half_s, a_max + 1.0, c + half_s))
        if strip.is_empty or strip.area <= 0.0:
            continue
        lo, _, hi, _ = strip.bounds
        a_lo, a_hi = lo + half_f, hi - half_f
        if a_lo > a_hi:  # strip shorter than one footprint: hover-through point at its middle
            a_lo = a_hi = (lo + hi) / 2.0
        lanes.append((float(c), a_lo, a_hi))
    return lanes


def _choose_heading(poly_en: Polygon, camera: Camera) -> float:
    best: tuple[int, float, float] | None = None
    for heading in np.arange(0.0, 180.0, 1.0):
        poly_lane = _to_lane_frame(poly_en, float(heading))
        centres = _lane_centres(poly_lane, camera)
        lanes = _lane_extents(poly_lane, centres, camera)
        length = sum(hi - lo for _, lo, hi in lanes)
        key = (len(lanes), length, float(heading))
        if best is None or key[:2] < best[:2]:
            best = key
    assert best is not None
    return best[2]


def _build_route(
    lanes: list[tuple[float, float, float]],
    reverse: bool,
    first_positive: bool,
    turn: TurnKind,
    arc_step_deg: float,
) -> tuple[list[tuple[float, float]], list[bool], list[tuple[float, float, float]]]:
    """Waypoints (a, c), segment lane flags and the flown lanes (c, a_lo, a_hi)."""
    order = list(reversed(lanes)) if reverse else list(lanes)
    flown = [[c, lo, hi] for c, lo, hi in order]
    # Extend both lanes at each turn to the outermost end so the turn is square to the lanes.
    for k in range(len(flown) - 1):
        positive = first_positive == (k % 2 == 0)
        if positive:
            a_t = max(flown[k][2], flown[k + 1][2])
            flown[k][2] = flown[k + 1][2] = a_t
        else:
            a_t = min(flown[k][1], flown[k + 1][1])
            flown[k][1] = flown[k + 1][1] = a_t
    pts: list[tuple[float, float]] = []
    flags: list[bool] = []
    for k, (c, lo, hi) in enumerate(flown):
        positive = first_positive == (k % 2 == 0)
        start, end = (lo, hi) if positive else (hi, lo)
        if pts:
            flags.append(False)
        pts.append((start, c))
        flags.append(True)
        pts.append((end, c))
        if k + 1 < len(flown) and turn == "arc":
            c_next = flown[k + 1][0]
            c_mid, r = (c + c_next) / 2.0, abs(c_next - c) / 2.0
            sign = 1.0 if positive else -1.0
            n = max(2, math.ceil(180.0 / arc_step_deg))
            for phi in np.linspace(0.0, math.pi, n + 1)[1:-1]:
                flags.append(False)
                pts.append((end + sign * r * math.sin(phi), c_mid + (c - c_mid) * math.cos(phi)))
    return pts, flags, [(c, lo, hi) for c, lo, hi in flown]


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
    edge_margin_m: float = 0.0,
) -> CoveragePath:
    """Plan a boustrophedon coverage path over ``field`` for ``camera``.

    Args:
        field: the field boundary (WGS84).
        camera: camera, height above ground and overlap; sets swath and lane spacing.
        origin: local frame origin and start/return point (PX4's EKF origin / home):
            a LocalTangentPlane or (lat_deg, lon_deg[, alt_m]); default the field centroid.
        lane_heading_deg: lane direction, degrees clockwise from north; None picks the
            direction with the fewest lanes (fewest turns), ties broken by lane length.
        turn: "arc" (semicircle of diameter = lane spacing) or "corner" (two sharp corners).
        arc_step_deg: angular step of the semicircle polyline, degrees.
        transit: start at the origin and return to it, at survey height.
        max_start_distance_m: refuse an origin farther than this from the field, metres.
        edge_margin_m: keep the footprints this far inside the boundary, metres (a hedge or a
            tree row at the edge that is not flown over); the strip is left out of the lanes
            and the coverage share is that of the whole field, so it falls below 1.

    Returns:
        The path in the origin's NED frame, with its coverage share.

    Raises:
        CoverageInputError: the footprint is wider than the field, the origin is too far away,
            or an option is out of range.
    """
    if turn not in ("arc", "corner"):
        raise CoverageInputError(f"turn={turn!r} is unknown; use 'arc' or 'corner'")
    if not (math.isfinite(arc_step_deg) and 0.0 < arc_step_deg <= 90.0):
        raise CoverageInputError(f"arc_step_deg={arc_step_deg!r} is invalid; use (0, 90] deg")
    if lane_heading_deg is not None and not math.isfinite(lane_heading_deg):
        raise CoverageInputError("lane_heading_deg must be finite degrees or None (automatic)")
    if not (math.isfinite(edge_margin_m) and edge_margin_m >= 0.0):
        raise CoverageInputError(f"edge_margin_m={edge_margin_m!r} is invalid; use metres >= 0")
    ltp = _resolve_origin(field, origin)
    poly_en = field.polygon_en(ltp)
    # the lanes are planned over the field less its edge strip; the share is the whole field's
    plan_en = poly_en.buffer(-edge_margin_m, join_style="mitre") if edge_margin_m > 0.0 else poly_en
    if plan_en.is_empty or plan_en.geom_type != "Polygon":
        raise CoverageInputError(
            f"edge_margin_m={edge_margin_m:g} m leaves no single polygon of the field to fly; "
            "use a smaller margin")
    start_distance = float(poly_en.distance(shapely.Point(0.0, 0.0)))
    if start_distance > max_start_distance_m:
        raise CoverageInputError(
            f"origin is {start_distance:.0f} m from the field (limit max_start_distance_m="
            f"{max_start_distance_m:.0f} m); give an origin near the field (the take-off point) "
            "or raise max_start_distance_m"
        )
    heading = _choose_heading(plan_en, camera) if lane_heading_deg is None else float(lane_heading_deg)
    heading = heading % 180.0
    poly_lane = _to_lane_frame(poly_en, heading)
    plan_lane = _to_lane_frame(plan_en, heading)
    _, c_min, _, c_max = plan_lane.bounds
    if camera.swath_width_m >= c_max - c_min:
        raise CoverageInputError(
            f"camera footprint ({camera.swath_width_m:.1f} m swath) is wider than the field "
            f"({c_max - c_min:.1f} m across lanes at heading {heading:.0f} deg); lower "
            "Camera.altitude_agl_m or Camera.hfov_deg, or survey the field by hand"
        )
    lanes = _lane_extents(plan_lane, _lane_centres(plan_lane, camera), camera)

    best = None
    for reverse in (False, True):
        for first_positive in (True, False):
            pts, flags, flown = _build_route(lanes, reverse, first_positive, turn, arc_step_deg)
            u, w = _lane_axes(heading)
            start_en = pts[0][0] * u + pts[0][1] * w
            dist = float(np.hypot(*start_en))
            if best is None or dist < best[0]:
                best = (dist, pts, flags, flown)
    assert best is not None
    _, pts, flags, flown = best

    u, w = _lane_axes(heading)
    ac = np.asarray(pts, dtype=np.float64)
    en = ac[:, :1] * u + ac[:, 1:2] * w
    lane_flags = list(flags)
    if transit:
        en = np.vstack([[0.0, 0.0], en, [0.0, 0.0]])
        lane_flags = [False] + lane_flags + [False]
    # Drop repeated points (zero-length lanes or a start on the first lane) with their segments.
    keep = np.ones(len(en), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(en, axis=0), axis=1) > 1e-9
    seg_flags = np.asarray(lane_flags, dtype=bool)[keep[1:]]
    en = en[keep]

    h = camera.altitude_agl_m
    ned = np.column_stack([en[:, 1], en[:, 0], np.full(len(en), -h)])
    half_f, half_s = camera.footprint_length_m / 2.0, camera.swath_width_m / 2.0
    swaths = [box(lo - half_f, c - half_s, hi + half_f, c + half_s) for c, lo, hi in flown]
    covered = shapely.union_all(swaths).intersection(poly_lane).area if swaths else 0.0
    first_dir = ac[1] - ac[0] if len(ac) > 1 else np.array([1.0, 0.0])
    first_heading = heading if first_dir[0] >= 0.0 else (heading + 180.0) % 360.0
    return CoveragePath(
        waypoints_ned=ned,
        altitude_agl_m=np.full(len(ned), h),
        segment_is_lane=seg_flags,
        origin=ltp,
        field_en=poly_en,
        lane_heading_deg=float(first_heading),
        lane_spacing_m=camera.lane_spacing_m,
        swath_width_m=camera.swath_width_m,
        footprint_length_m=camera.footprint_length_m,
        n_lanes=len(flown),
        coverage_share=float(covered / poly_lane.area),
        turn=turn,
        turn_radius_m=camera.lane_spacing_m / 2.0 if turn == "arc" else float("nan"),
    )
