"""What will be (or was) seen: coverage of the field by the frames along an actual track.

The track is a trajectory (50 Hz setpoints) or a flight log (ULog vehicle_local_position). The
camera is taken as recording where the track follows a planned lane: the nearest planned segment
is a lane and the cross-track distance is under half a lane spacing. There images are laid down
as a distance-triggered camera would take them: one at the start of each such stretch, then
every ``trigger_distance_m`` of flown distance, one at its end. Each frame is the footprint at
the actual height above ground, rotated with the actual yaw. The union of the frames, cut with
each parcel (shapely), gives the coverage per parcel and the uncovered pieces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely import Polygon

from bambi_fw.coverage.planner import CoveragePath, frame_polygons

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CoverageReport:
    """Coverage of the field by the frames along a track.

    Attributes:
        share: covered share of the surveyed area, 0..1.
        per_parcel: (name, share) per parcel.
        uncovered_m2: area left uncovered, m^2.
        gaps: the largest uncovered pieces: area m^2, centre (lat, lon) and (east, north) m.
        frames: number of frames laid down.
        max_cross_track_m: largest distance from the planned lanes while recording, metres.
        warnings: parcels below the threshold.
    """

    share: float
    per_parcel: tuple[tuple[str, float], ...]
    uncovered_m2: float
    gaps: tuple[dict[str, float], ...]
    frames: int
    max_cross_track_m: float
    warnings: tuple[str, ...] = field(default=())

    def as_dict(self) -> dict[str, Any]:
        return {"share": self.share, "per_parcel": dict(self.per_parcel), "uncovered_m2": self.uncovered_m2,
                "gaps": list(self.gaps), "frames": self.frames, "max_cross_track_m": self.max_cross_track_m,
                "warnings": list(self.warnings)}


def _nearest_segment(p: FloatArray, a: FloatArray, b: FloatArray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the nearest segment and the distance to it, for every point (chunked)."""
    idx = np.empty(len(p), dtype=np.int64)
    dist = np.empty(len(p))
    d = b - a
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
    for s in range(0, len(p), 4096):
        q = p[s : s + 4096]
        t = np.clip(((q[:, None, :] - a[None]) * d[None]).sum(-1) / dd[None], 0.0, 1.0)
        r = np.linalg.norm(q[:, None, :] - (a[None] + t[..., None] * d[None]), axis=-1)
        k = np.argmin(r, axis=1)
        idx[s : s + 4096] = k
        dist[s : s + 4096] = r[np.arange(len(q)), k]
    return idx, dist


def track_coverage(path: CoveragePath, pos_ned: FloatArray, yaw_rad: FloatArray | None = None,
                   ground_ned_down_m: FloatArray | float = 0.0, min_share: float = 0.995,
                   max_gaps: int = 5) -> CoverageReport:
    """Coverage of ``path``'s field by the frames along an actual track.

    Args:
        path: the plan (lanes, camera footprint at the planned height, trigger distance).
        pos_ned: (N, 3) track, metres NED about ``path.origin``.
        yaw_rad: (N,) NED yaw; None takes the direction of travel.
        ground_ned_down_m: ground height as NED down (0 = flat at the origin), scalar or (N,).
        min_share: warn for parcels below this share.
        max_gaps: how many uncovered pieces to list.
    """
    pos = np.asarray(pos_ned, dtype=np.float64)
    en = pos[:, [1, 0]]
    wp = path.waypoints_ned[:, [1, 0]]
    idx, dist = _nearest_segment(en, wp[:-1], wp[1:])
    on = path.segment_is_lane[idx] & (dist <= path.lane_spacing_m / 2.0)
    step = np.r_[0.0, np.linalg.norm(np.diff(en, axis=0), axis=1)]
    if yaw_rad is None:
        d = np.diff(en, axis=0, prepend=en[:1])
        yaw = np.arctan2(d[:, 0], d[:, 1])
        moving = np.hypot(d[:, 0], d[:, 1]) > 1e-6
        yaw = np.where(moving, yaw, np.nan)
        # hold the last direction where stationary
        last = 0.0
        for k in range(len(yaw)):
            if np.isnan(yaw[k]):
                yaw[k] = last
            else:
                last = yaw[k]
    else:
        yaw = np.asarray(yaw_rad, dtype=np.float64)
    agl = -(pos[:, 2] - np.asarray(ground_ned_down_m, dtype=np.float64))
    plan_agl = float(np.median(path.altitude_agl_m)) if len(path.altitude_agl_m) else 1.0
    take = np.zeros(len(pos), dtype=bool)
    travelled = 0.0
    for k in range(len(pos)):
        if not on[k]:
            if k > 0 and on[k - 1]:
                take[k - 1] = True  # last image of the stretch
            continue
        if k == 0 or not on[k - 1]:
            take[k] = True
            travelled = 0.0
            continue
        travelled += step[k]
        if travelled >= path.trigger_distance_m:
            take[k] = True
            travelled = 0.0
    if len(pos) and on[-1]:
        take[-1] = True
    # A hover capture point is seen when the vehicle passes within a metre of it.
    for c in path.captures_en:
        d = np.linalg.norm(en - c, axis=1)
        k = int(np.argmin(d))
        if d[k] < 1.0:
            take[k] = True
    scale = np.clip(agl / plan_agl, 0.0, None)[take]
    frames = frame_polygons(en[take], np.degrees(yaw[take]), path.footprint_length_m * scale,
                            path.swath_width_m * scale)
    covered = shapely.union_all(frames) if frames else Polygon()
    target = path.field_en
    seen = covered.intersection(target)
    share = float(seen.area / target.area) if target.area > 0 else 1.0
    names = path.parcel_names or ("field",)
    parcels = path.parcels_en or (target,)
    per = tuple((n, float(covered.intersection(p).area / p.area) if p.area > 0 else 1.0) for n, p in zip(names, parcels))
    holes = target.difference(covered)
    pieces = sorted((g for g in getattr(holes, "geoms", [holes]) if not g.is_empty), key=lambda g: -g.area)
    gaps = []
    for g in pieces[:max_gaps]:
        c = g.representative_point()
        lat, lon, _ = path.origin.from_enu(np.array([[c.x, c.y, 0.0]]))
        gaps.append({"area_m2": float(g.area), "lat_deg": float(np.ravel(lat)[0]), "lon_deg": float(np.ravel(lon)[0]),
                     "east_m": float(c.x), "north_m": float(c.y)})
    warns = tuple(f"{n}: coverage {100 * s:.2f} % below {100 * min_share:.1f} %" for n, s in per if s < min_share)
    max_ct = float(np.max(dist[on])) if np.any(on) else math.nan
    return CoverageReport(share, per, float(max(target.area - seen.area, 0.0)), tuple(gaps), len(frames), max_ct, warns)


def ulog_track(ulg_path: str, path: CoveragePath) -> tuple[FloatArray, FloatArray]:
    """(pos_ned (N, 3), yaw_rad (N,)) from a ULog's vehicle_local_position, in ``path``'s frame.

    The log's local frame is PX4's (about its EKF origin ``ref_lat``/``ref_lon``); positions are
    moved to the plan's origin through WGS84 when the log gives its reference.
    """
    from pyulog import ULog

    log = ULog(ulg_path, ["vehicle_local_position"])
    d = log.get_dataset("vehicle_local_position").data
    ned = np.column_stack([d["x"], d["y"], d["z"]]).astype(np.float64)
    yaw = np.asarray(d["heading"], dtype=np.float64) if "heading" in d else None
    if "ref_lat" in d and "ref_lon" in d and np.all(np.isfinite(d["ref_lat"])) and abs(float(d["ref_lat"][-1])) > 0:
        from bambi_fw.geo import LocalTangentPlane

        ref = LocalTangentPlane(float(d["ref_lat"][-1]), float(d["ref_lon"][-1]),
                                float(d["ref_alt"][-1]) if "ref_alt" in d else path.origin.origin_alt_m)
        lat, lon, alt = ref.from_ned(ned)
        ned = path.origin.to_ned(lat, lon, alt)
    return ned, (yaw if yaw is not None else np.zeros(len(ned)))
