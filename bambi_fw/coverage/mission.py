"""Missions PX4 can fly and QGroundControl can open: MISSION_ITEM_INT lists and ``.plan`` files.

Each sortie is: NAV_TAKEOFF at home to the survey height, DO_CHANGE_SPEED, the waypoints of its
lanes (altitudes relative to home, frame GLOBAL_RELATIVE_ALT_INT), the camera commands and
NAV_RETURN_TO_LAUNCH. With ``trigger="distance"`` every lane starts with DO_SET_CAM_TRIGG_DIST
(distance, trigger once now) and ends with DO_SET_CAM_TRIGG_DIST(0, trigger once now), so the
first and last image of the lane are taken at its ends; a capture point (a field smaller than a
footprint) is a waypoint with a hold and IMAGE_START_CAPTURE. ``trigger="hover"`` stops at each
capture position instead. ``max_flight_min`` splits the lanes into sorties that each start and
end at home, greedily, by an estimate of the flight time (transit, lanes, climb and descent).

Files: :func:`write_plan` writes QGroundControl's Plan JSON (mission items, a geofence around
the field and path, the no-fly polygons as exclusion fences, a rally point at home);
:func:`write_mission_json` writes the MISSION_ITEM_INT fields one item per object. Both read
back with :func:`load_mission_items` for ``bambi-fw gcs --upload``.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import shapely
from shapely import LineString, MultiPoint, Polygon

from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.coverage.planner import CoveragePath
from bambi_fw.coverage.route import TransitRouter

# MAVLink numbers (common.xml), written out so this module needs no generated bindings.
MAV_FRAME_MISSION = 2
MAV_FRAME_GLOBAL_RELATIVE_ALT_INT = 6
MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_RETURN_TO_LAUNCH = 20
MAV_CMD_NAV_TAKEOFF = 22
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_CMD_DO_SET_CAM_TRIGG_DIST = 206
MAV_CMD_IMAGE_START_CAPTURE = 2000
MAV_AUTOPILOT_PX4 = 12
MAV_TYPE_QUADROTOR = 2
NAV_COMMANDS = (MAV_CMD_NAV_WAYPOINT, MAV_CMD_NAV_RETURN_TO_LAUNCH, MAV_CMD_NAV_TAKEOFF)


@dataclass(frozen=True)
class MissionItem:
    """The fields of one MISSION_ITEM_INT (target ids are set at upload).

    ``x``/``y`` are latitude/longitude in 1e-7 degrees, ``z`` the altitude in metres relative to
    home for frame 6; NaN params mean "unchanged" as in MAVLink.
    """

    seq: int
    frame: int
    command: int
    current: int
    autocontinue: int
    param1: float
    param2: float
    param3: float
    param4: float
    x: int
    y: int
    z: float
    mission_type: int = 0

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in d.items()}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> "MissionItem":
        def f(k: str) -> float:
            v = d.get(k, 0.0)
            return math.nan if v is None else float(v)

        try:
            return cls(int(d["seq"]), int(d["frame"]), int(d["command"]), int(d.get("current", 0)),
                       int(d.get("autocontinue", 1)), f("param1"), f("param2"), f("param3"), f("param4"),
                       int(d["x"]), int(d["y"]), f("z"), int(d.get("mission_type", 0)))
        except KeyError as exc:
            raise CoverageInputError(f"mission item lacks field {exc.args[0]!r}") from exc


@dataclass(frozen=True)
class Sortie:
    """One flight from home to home.

    Attributes:
        items: the mission items.
        lanes: (first, last) lane index (in path order) flown in this sortie.
        est_duration_s: estimated flight time, seconds.
        length_m: horizontal path length, metres.
        captures: images planned in this sortie.
    """

    items: tuple[MissionItem, ...]
    lanes: tuple[int, int]
    est_duration_s: float
    length_m: float
    captures: int


@dataclass(frozen=True)
class MissionSettings:
    """How the mission is flown.

    Attributes:
        speed_m_s: ground speed on lanes and transit (DO_CHANGE_SPEED), m/s.
        climb_m_s, descent_m_s: vertical speeds for the time estimate (PX4 MPC_Z_V_AUTO_UP/DN), m/s.
        hold_s: hold at a hover capture, seconds.
        corner_s: time lost per waypoint where the vehicle turns (PX4 slows down), seconds.
        max_flight_min: split into sorties of at most this estimated time, minutes (None: one).
        rtl_alt_m: return altitude for the rally point, metres above home.
    """

    speed_m_s: float = 5.0
    climb_m_s: float = 3.0
    descent_m_s: float = 1.0
    hold_s: float = 1.0
    corner_s: float = 2.0
    max_flight_min: float | None = None
    rtl_alt_m: float = 30.0
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("speed_m_s", "climb_m_s", "descent_m_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and 0.0 < v <= 50.0):
                raise CoverageInputError(f"{name}={v!r} must be in (0, 50] m/s")
        for name in ("hold_s", "corner_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and 0.0 <= v <= 600.0):
                raise CoverageInputError(f"{name}={v!r} must be in [0, 600] s")
        if self.max_flight_min is not None and not (math.isfinite(self.max_flight_min) and 1.0 <= self.max_flight_min <= 600.0):
            raise CoverageInputError(f"max_flight_min={self.max_flight_min!r} must be in [1, 600] minutes")


def _lanes(path: CoveragePath) -> list[tuple[int, int]]:
    """(first vertex, last vertex) of each lane or capture point, in path order."""
    flags = path.segment_is_lane
    out = []
    k = 0
    n = len(flags)
    while k < n:
        if flags[k]:
            j = k
            while j < n and flags[j]:
                j += 1
            out.append((k, j))
            k = j
        else:
            k += 1
    # Capture points (lanes of length 0) are vertices that match a capture and touch no lane.
    on_lane = np.zeros(len(path.waypoints_ned), dtype=bool)
    for a, b in out:
        on_lane[a : b + 1] = True
    en = path.waypoints_ned[:, [1, 0]]
    for c in path.captures_en:
        d = np.linalg.norm(en - c, axis=1)
        k = int(np.argmin(d))
        if d[k] < 1e-3 and not on_lane[k]:
            out.append((k, k))
    return sorted(set(out))


def build_sorties(path: CoveragePath, settings: MissionSettings = MissionSettings()) -> list[Sortie]:
    """Split ``path`` into sorties and give each its mission items."""
    lanes = _lanes(path)
    if not lanes:
        raise CoverageInputError("the path has no lane or capture point to fly")
    en = path.waypoints_ned[:, [1, 0]]
    up = -path.waypoints_ned[:, 2]
    home = np.zeros(2)
    router = TransitRouter(path.nofly_en if not path.nofly_en.is_empty else None)
    v = settings.speed_m_s
    cap_en = path.captures_en

    def leg(a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
        return [a, *router.route(a, b), b]

    def poly_len(pts: Sequence[np.ndarray]) -> float:
        return float(sum(np.hypot(*(q - p)) for p, q in zip(pts[:-1], pts[1:])))

    def captures_in(i0: int, i1: int) -> int:
        if len(cap_en) == 0:
            return 0
        line = LineString(en[i0 : i1 + 1]) if i1 > i0 else shapely.Point(en[i0])
        return int(np.sum(shapely.distance(shapely.points(cap_en), line) < 1e-3))

    def estimate(j0: int, j1: int) -> tuple[float, float, int]:
        i0, i1 = lanes[j0][0], lanes[j1][1]
        pts = leg(home, en[i0])[:-1] + list(en[i0 : i1 + 1]) + leg(en[i1], home)[1:]
        length = poly_len(pts)
        ncap = captures_in(i0, i1)
        climb = max(up[i0], 1.0)
        t = length / v + climb / settings.climb_m_s + climb / settings.descent_m_s
        t += settings.corner_s * (i1 - i0 + 2)
        if path.trigger == "hover":
            t += ncap * (settings.hold_s + 2.0 * settings.corner_s)
        return t, length, ncap

    groups: list[tuple[int, int]] = []
    if settings.max_flight_min is None:
        groups = [(0, len(lanes) - 1)]
    else:
        limit = settings.max_flight_min * 60.0
        j0 = 0
        while j0 < len(lanes):
            if estimate(j0, j0)[0] > limit:
                raise CoverageInputError(
                    f"lane {j0 + 1} alone needs about {estimate(j0, j0)[0] / 60.0:.1f} min with transit, "
                    f"more than max_flight_min={settings.max_flight_min:g}; raise max_flight_min or fly faster"
                )
            j1 = j0
            while j1 + 1 < len(lanes) and estimate(j0, j1 + 1)[0] <= limit:
                j1 += 1
            groups.append((j0, j1))
            j0 = j1 + 1

    lat_h, lon_h = path.origin.origin_lat_deg, path.origin.origin_lon_deg
    sorties = []
    for j0, j1 in groups:
        i0, i1 = lanes[j0][0], lanes[j1][1]
        items: list[tuple[int, int, tuple[float, float, float, float], float, float, float]] = []
        z0 = float(up[i0] - (path.terrain_m[0] if path.terrain_m is not None else 0.0))

        def wp(k: int | None, p: np.ndarray, z: float, hold: float = 0.0) -> None:
            lat, lon = _ll(path, p)
            items.append((MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, MAV_CMD_NAV_WAYPOINT, (hold, 0.0, 0.0, math.nan), lat, lon, z))

        def cmd(command: int, params: tuple[float, float, float, float]) -> None:
            items.append((MAV_FRAME_MISSION, command, params, 0.0, 0.0, 0.0))

        items.append((MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, MAV_CMD_NAV_TAKEOFF, (0.0, 0.0, 0.0, math.nan),
                      lat_h, lon_h, max(z0, 2.0)))
        cmd(MAV_CMD_DO_CHANGE_SPEED, (1.0, v, -1.0, 0.0))
        for q in leg(home, en[i0])[1:-1]:
            wp(None, q, float(up[i0]))
        lane_of_vertex = {a: b for a, b in lanes}
        k = i0
        while k <= i1:
            if k in lane_of_vertex:
                a, b = k, lane_of_vertex[k]
                if a == b:  # capture point
                    wp(a, en[a], float(up[a]), settings.hold_s)
                    cmd(MAV_CMD_IMAGE_START_CAPTURE, (0.0, 0.0, 1.0, 0.0))
                elif path.trigger == "hover":
                    seg_caps = [c for c in cap_en if shapely.distance(shapely.Point(c), LineString(en[a : b + 1])) < 1e-3]
                    order = np.argsort([np.hypot(*(c - en[a])) for c in seg_caps])
                    for idx in order:
                        c = seg_caps[int(idx)]
                        wp(None, c, float(up[a]), settings.hold_s)
                        cmd(MAV_CMD_IMAGE_START_CAPTURE, (0.0, 0.0, 1.0, 0.0))
                else:
                    wp(a, en[a], float(up[a]))
                    cmd(MAV_CMD_DO_SET_CAM_TRIGG_DIST, (path.trigger_distance_m, 0.0, 1.0, 0.0))
                    for m in range(a + 1, b + 1):
                        wp(m, en[m], float(up[m]))
                    cmd(MAV_CMD_DO_SET_CAM_TRIGG_DIST, (0.0, 0.0, 1.0, 0.0))
                k = b + 1
            else:
                wp(k, en[k], float(up[k]))
                k += 1
        items.append((MAV_FRAME_MISSION, MAV_CMD_NAV_RETURN_TO_LAUNCH, (0.0, 0.0, 0.0, 0.0), 0.0, 0.0, 0.0))
        mission = tuple(
            MissionItem(s, fr, c, int(s == 0), 1, *pr, int(round(la * 1e7)), int(round(lo * 1e7)), float(z))
            for s, (fr, c, pr, la, lo, z) in enumerate(items)
        )
        t, length, ncap = estimate(j0, j1)
        sorties.append(Sortie(mission, (j0, j1), t, length, ncap))
    return sorties


def _ll(path: CoveragePath, p_en: np.ndarray) -> tuple[float, float]:
    lat, lon, _ = path.origin.from_enu(np.array([[p_en[0], p_en[1], 0.0]]))
    return float(np.asarray(lat).reshape(-1)[0]), float(np.asarray(lon).reshape(-1)[0])


# == files ==========================================================================================
def write_mission_json(sortie: Sortie, path: CoveragePath, out: str | Path) -> Path:
    """The sortie as a JSON list of MISSION_ITEM_INT field sets (``bambi-mission`` file)."""
    o = path.origin
    doc = {
        "fileType": "bambi-mission",
        "version": 1,
        "home": [o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m],
        "est_duration_s": sortie.est_duration_s,
        "items": [it.to_json() for it in sortie.items],
    }
    p = Path(out)
    p.write_text(json.dumps(doc, indent=1), encoding="utf-8")
    return p


def _fence_polygon(path: CoveragePath, margin_m: float) -> list[list[float]]:
    en = path.waypoints_ned[:, [1, 0]]
    hull = shapely.union_all([path.field_en, MultiPoint(en).convex_hull, shapely.Point(0.0, 0.0)]).convex_hull
    fence = hull.buffer(margin_m, join_style="mitre").simplify(1.0)
    xy = np.asarray(fence.exterior.coords)[:-1]
    lat, lon, _ = path.origin.from_enu(np.column_stack([xy, np.zeros(len(xy))]))
    return np.column_stack([lat, lon]).tolist()


def plan_document(sortie: Sortie, path: CoveragePath, settings: MissionSettings = MissionSettings(),
                  fence_margin_m: float = 30.0) -> dict[str, Any]:
    """QGroundControl Plan JSON for one sortie."""
    o = path.origin
    items = []
    for it in sortie.items:
        params = [it.param1, it.param2, it.param3, it.param4]
        if it.frame == MAV_FRAME_GLOBAL_RELATIVE_ALT_INT or it.command in NAV_COMMANDS:
            params += [it.x * 1e-7, it.y * 1e-7, it.z]
        else:
            params += [0.0, 0.0, 0.0]
        item: dict[str, Any] = {
            "autoContinue": bool(it.autocontinue),
            "command": it.command,
            "doJumpId": it.seq + 1,
            "frame": 3 if it.frame == MAV_FRAME_GLOBAL_RELATIVE_ALT_INT else it.frame,
            "params": [None if isinstance(v, float) and math.isnan(v) else v for v in params],
            "type": "SimpleItem",
        }
        if it.frame == MAV_FRAME_GLOBAL_RELATIVE_ALT_INT:
            item.update({"AMSLAltAboveTerrain": None, "Altitude": it.z, "AltitudeMode": 1})
        items.append(item)
    exclusions = []
    for g in getattr(path.nofly_en, "geoms", [path.nofly_en]):
        if isinstance(g, Polygon) and not g.is_empty:
            xy = np.asarray(g.simplify(0.5).exterior.coords)[:-1]
            lat, lon, _ = o.from_enu(np.column_stack([xy, np.zeros(len(xy))]))
            exclusions.append({"inclusion": False, "polygon": np.column_stack([lat, lon]).tolist(), "version": 1})
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "bambi-fw",
        "mission": {
            "version": 2,
            "firmwareType": MAV_AUTOPILOT_PX4,
            "vehicleType": MAV_TYPE_QUADROTOR,
            "cruiseSpeed": settings.speed_m_s,
            "hoverSpeed": settings.speed_m_s,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": [o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m],
            "items": items,
        },
        "geoFence": {
            "version": 2,
            "circles": [],
            "polygons": [{"inclusion": True, "polygon": _fence_polygon(path, fence_margin_m), "version": 1}, *exclusions],
        },
        "rallyPoints": {"version": 2, "points": [[o.origin_lat_deg, o.origin_lon_deg, settings.rtl_alt_m]]},
    }


def write_plan(sortie: Sortie, path: CoveragePath, out: str | Path, settings: MissionSettings = MissionSettings()) -> Path:
    """Write the sortie as a QGroundControl ``.plan`` file."""
    p = Path(out)
    p.write_text(json.dumps(plan_document(sortie, path, settings), indent=1), encoding="utf-8")
    return p


def load_mission_items(file: str | Path) -> list[MissionItem]:
    """Mission items from a ``.plan`` (QGroundControl) or a ``bambi-mission`` JSON file."""
    p = Path(file)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise CoverageInputError(f"cannot read mission file {p}: {exc}") from exc
    if not isinstance(doc, dict):
        raise CoverageInputError(f"{p}: not a mission file (expected a JSON object)")
    if doc.get("fileType") == "bambi-mission":
        items = [MissionItem.from_json(d) for d in doc.get("items") or []]
    elif doc.get("fileType") == "Plan":
        items = []
        for k, d in enumerate((doc.get("mission") or {}).get("items") or []):
            if d.get("type") != "SimpleItem":
                raise CoverageInputError(f"{p}: item {k} is a {d.get('type')!r}; only SimpleItem is read")
            prm = [math.nan if v is None else float(v) for v in d.get("params", [])]
            if len(prm) != 7:
                raise CoverageInputError(f"{p}: item {k} needs 7 params, has {len(prm)}")
            frame = int(d.get("frame", 0))
            frame = MAV_FRAME_GLOBAL_RELATIVE_ALT_INT if frame == 3 else frame
            items.append(MissionItem(k, frame, int(d["command"]), int(k == 0), int(bool(d.get("autoContinue", True))),
                                     *prm[:4], int(round(prm[4] * 1e7)) if math.isfinite(prm[4]) else 0,
                                     int(round(prm[5] * 1e7)) if math.isfinite(prm[5]) else 0, prm[6]))
    else:
        raise CoverageInputError(f"{p}: fileType {doc.get('fileType')!r} is neither 'Plan' nor 'bambi-mission'")
    if not items:
        raise CoverageInputError(f"{p}: the mission has no items")
    for k, it in enumerate(items):
        if it.seq != k:
            raise CoverageInputError(f"{p}: item {k} has seq {it.seq}; sequence numbers must run 0..N-1")
        if it.frame == MAV_FRAME_GLOBAL_RELATIVE_ALT_INT and not (abs(it.x) <= 900_000_000 and abs(it.y) <= 1_800_000_000 and math.isfinite(it.z)):
            raise CoverageInputError(f"{p}: item {k} has an invalid position or altitude")
    return items
