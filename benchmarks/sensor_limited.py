"""What the sensor gave in a campaign's collisions: re-fly each one with its log and say
whether the obstacle was hit off the scan plane, never returned, first returned inside the
bare stopping distance, or returned in time.

    python benchmarks/sensor_limited.py build/campaign/encounter [--profile spec] [--json] [--jobs N]

"Returned" = a nearest reading within 0.4 m of the true clearance (a return of the obstacle,
not of the ground under a tilted scan). The classes, in this order:

- hit off the scan plane: at contact, a gap-free scan in the lidar's actual scan plane (through
  the sensor, tilted with the vehicle; 720 rays 0.5 deg apart, the float64 reference sphere
  tracer, ground left out) returns nothing within 0.4 m of the true clearance. The part that
  was hit lies above or below the plane: a girt between two panels of a lattice tower, or a
  shallow brace whose crossing of the plane is farther than its nearest point. A 2D scan
  cannot show how close it is, however dense, so a law that keeps d_keep in the plane is
  met there by contact;
- never returned: no reading of the run returned the obstacle;
- first returned too late: the first return came inside the bare stopping distance
      v (latency + 1 / scan_rate) + v^2 / (2 a),
  v the speed at the first return and a the saturation's whole deceleration (the spec
  profile's a_brake divided by its brake_accel_frac) with no tracking delay: generous to any
  law;
- returned in time: the rest. For a lattice tower the member first returned need not be the
  one that was hit, so "in time" is an upper bound there.

The first three are collisions no law acting on the scan, and keeping d_keep in its plane,
could have avoided.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from bambi_fw.avoidance import AvoidanceParams
from bambi_fw.campaign.encounter import LOG_RATE_HZ, setup
from bambi_fw.campaign.space import physics_constants, sample
from bambi_fw.sim.reference import sphere_trace
from bambi_fw.sim.world import World

RETURN_TOL_M = 0.4
#: the gap-free scan of the off-plane test: rays per revolution
DENSE_RAYS = 720


def off_scan_plane(world: World, log: dict[str, np.ndarray],
                   mount_frd_m: tuple[float, float, float]) -> bool:
    """Whether, at the log's last sample, a gap-free scan in the lidar's scan plane returns
    nothing within RETURN_TOL_M of the logged clearance (the obstacle lies off the plane)."""
    # FRD -> NED of the logged ZYX Euler angles
    rot = Rotation.from_euler("ZYX", [log["yaw"][-1], log["pitch"][-1], log["roll"][-1]]).as_matrix()
    p_ned = np.array([log["pos_n"][-1], log["pos_e"][-1], log["pos_d"][-1]])
    sensor_ned = p_ned + rot @ np.asarray(mount_frd_m)
    scene = dataclasses.replace(world, ground=False)
    reach_m = float(log["clearance"][-1]) + RETURN_TOL_M
    for b in np.linspace(0.0, 2.0 * math.pi, DENSE_RAYS, endpoint=False):
        ray_ned = rot @ np.array([math.cos(b), math.sin(b), 0.0])
        if sphere_trace(scene, sensor_ned, ray_ned, reach_m) < reach_m:
            return False
    return True


def classify(seed: int, space: str, index: int, profile: str, a_full_m_s2: float) -> tuple[str, str]:
    """(obstacle type, class) of one encounter flown with ``profile``."""
    enc = sample(seed, index, space)
    sim, g = setup(enc, profile)
    log = sim.run(None, g["duration_s"], log_rate_hz=LOG_RATE_HZ).log
    if off_scan_plane(g["world"], log, sim.params.lidar.mount_frd_m):
        return enc.obstacle, "hit off the scan plane"
    seen = np.isfinite(log["lidar_min"]) & (np.abs(log["lidar_min"] - log["clearance"]) < RETURN_TOL_M)
    if not seen.any():
        return enc.obstacle, "never returned"
    k = int(np.argmax(seen))
    v = float(np.hypot(log["vel_n"][k], log["vel_e"][k]))
    need_m = v * (enc.latency_s + 1.0 / enc.scan_rate_hz) + v * v / (2.0 * a_full_m_s2)
    gap_m = float(log["clearance"][k] - g["radius_m"])
    return enc.obstacle, "first returned too late" if gap_m < need_m else "returned in time"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("campaign", type=Path, help="campaign directory (campaign.json, shards/)")
    ap.add_argument("--profile", default="spec")
    ap.add_argument("--json", action="store_true", help="print JSON only")
    ap.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    a = ap.parse_args(argv)
    manifest = json.loads((a.campaign / "campaign.json").read_text())
    shards = sorted((a.campaign / "shards").glob("*.parquet"))
    df = pd.concat([pd.read_parquet(f) for f in shards])
    hits = df[(df["profile"] == a.profile) & df["collision"]]
    a_full = physics_constants().a_brake_m_s2 / AvoidanceParams().brake_accel_frac
    per_type: dict[str, collections.Counter[str]] = collections.defaultdict(collections.Counter)
    idx = [int(i) for i in hits["index"]]
    with ProcessPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        classes = pool.map(classify, [int(manifest["seed"])] * len(idx),
                           [str(manifest["space"])] * len(idx), idx, [a.profile] * len(idx),
                           [a_full] * len(idx), chunksize=4)
        for kind, cls in classes:
            per_type[kind][cls] += 1
    total: collections.Counter[str] = collections.Counter()
    for c in per_type.values():
        total.update(c)
    out = {"campaign": str(a.campaign), "profile": a.profile, "collisions": int(len(hits)),
           "total": dict(total), "per_type": {k: dict(v) for k, v in sorted(per_type.items())}}
    if a.json:
        print(json.dumps(out))
    else:
        print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
