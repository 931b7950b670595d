"""What the sensor gave in a campaign's collisions: re-fly each one with its log and say
whether the obstacle was never returned, first returned inside the bare stopping distance,
or returned in time.

    python benchmarks/sensor_limited.py build/campaign/encounter [--profile spec] [--json]

"Returned" = a nearest reading within 0.4 m of the true clearance (a return of the obstacle,
not of the ground under a tilted scan). The bare stopping distance is
    v (latency + 1 / scan_rate) + v^2 / (2 a),
v the speed at the first return and a the saturation's whole deceleration (the spec
profile's a_brake divided by its brake_accel_frac) with no tracking delay: generous to any
law. A collision whose obstacle was never returned, or first returned inside that distance,
is one no law acting on the scan could have avoided. For a lattice tower the member first
returned need not be the one that was hit, so "in time" is an upper bound there; and a
lattice collision whose member (the one nearest the vehicle at contact) lies wholly above or
below the vehicle's altitude, farther than its own radius (a girt between two panels), is
counted apart as "hit out of the scan plane": a level 2D scan never returns that member.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from bambi_fw.avoidance import AvoidanceParams
from bambi_fw.campaign.encounter import LOG_RATE_HZ, setup
from bambi_fw.campaign.space import physics_constants, sample
from bambi_fw.sim.reference import member_clearance
from bambi_fw.sim.world import World

RETURN_TOL_M = 0.4


def out_of_plane(world: World, p_ned: np.ndarray) -> bool:
    """Whether the member nearest p_ned (NED, m) lies wholly above or below p_ned's altitude
    by more than its radius (False for a world without members)."""
    if not world.members:
        return False
    m = min(world.members, key=lambda m: member_clearance(m, p_ned))
    lo, hi = sorted((m.a_ned_m[2], m.b_ned_m[2]))
    return bool(p_ned[2] < lo - m.radius_m or p_ned[2] > hi + m.radius_m)


def classify(seed: int, space: str, index: int, profile: str, a_full_m_s2: float) -> tuple[str, str]:
    """(obstacle type, class) of one encounter flown with ``profile``."""
    enc = sample(seed, index, space)
    sim, g = setup(enc, profile)
    log = sim.run(None, g["duration_s"], log_rate_hz=LOG_RATE_HZ).log
    contact_ned = np.array([log["pos_n"][-1], log["pos_e"][-1], log["pos_d"][-1]])
    if out_of_plane(g["world"], contact_ned):
        return enc.obstacle, "hit out of the scan plane"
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
    a = ap.parse_args(argv)
    manifest = json.loads((a.campaign / "campaign.json").read_text())
    shards = sorted((a.campaign / "shards").glob("*.parquet"))
    df = pd.concat([pd.read_parquet(f) for f in shards])
    hits = df[(df["profile"] == a.profile) & df["collision"]]
    a_full = physics_constants().a_brake_m_s2 / AvoidanceParams().brake_accel_frac
    per_type: dict[str, collections.Counter[str]] = collections.defaultdict(collections.Counter)
    for i in hits["index"].astype(int):
        kind, cls = classify(int(manifest["seed"]), str(manifest["space"]), i, a.profile, a_full)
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
